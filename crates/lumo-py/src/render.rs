//! `lumo.render` and `lumo.compare`: lumo-app's render request (the one
//! `lumo render` runs, on the CPU or the GPU) and lumo-core's metrics.

use crate::arrays::{from_image, to_image};
use crate::env::{parse, source};
use crate::progress::{self, collecting, warn_all};
use crate::{lumo_err, OrLumo};
use lumo_app::plan::Counts;
use lumo_app::render::Request;
use lumo_app::scene::Overrides;
use lumo_app::Device;
use lumo_core::brdf::BrdfModel;
use lumo_core::estimate::Mode;
use lumo_core::image::Image;
use numpy::PyArray3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The scene: a built-in or file name, or TOML text (the Python side turns
/// a dict into it) whose relative paths resolve against the working folder.
fn scene(name: Option<&str>, toml: Option<&str>) -> PyResult<(lumo_core::scene::Scene, Vec<String>)> {
    match (name, toml) {
        (_, Some(text)) => {
            let base = std::env::current_dir().or_lumo()?.join("<scene dict>.toml");
            lumo_io::scene::parse_scene(text, &base)
                .map(|s| (s, Vec::new()))
                .or_lumo()
        }
        (name, None) => {
            let l = lumo_app::scene::load(name.unwrap_or("spheres")).or_lumo()?;
            Ok((l.scene, l.warnings))
        }
    }
}

/// render(scene=None, env=None, mode="mc", spp=None, width=None, height=None, seed=0,
///        device="cpu", ...) -> ndarray (H, W, 3) float32
///
/// The image `lumo render` computes for the same arguments (linear radiance).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scene = None, env = None, mode = "mc", spp = None, width = None, height = None, seed = 0,
    device = "cpu", brdf = None, bounces = 1, diffuse_spp = None, specular_spp = None, threads = None,
    progress = None, scene_toml = None))]
pub fn render<'py>(
    py: Python<'py>,
    scene: Option<&str>,
    env: Option<&Bound<'py, PyAny>>,
    mode: &str,
    spp: Option<u32>,
    width: Option<usize>,
    height: Option<usize>,
    seed: u32,
    device: &str,
    brdf: Option<&str>,
    bounces: u32,
    diffuse_spp: Option<u32>,
    specular_spp: Option<u32>,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
    scene_toml: Option<&str>,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let (mut s, warnings) = self::scene(scene, scene_toml)?;
    let mode: Mode = parse("mode", mode)?;
    let overrides = Overrides {
        env: None,
        rotation_deg: None,
        intensity: None,
        brdf: brdf.map(|b| parse::<BrdfModel>("brdf", b)).transpose()?,
        width,
        height,
    };
    overrides.apply(&mut s).or_lumo()?;
    if let Some(e) = env {
        s.environment.source = source(e)?;
    }
    let counts = Counts {
        spp,
        diffuse_spp,
        specular_spp,
        seed,
        bounces,
        ..Default::default()
    };
    let req = Request {
        settings: lumo_app::plan::settings(mode, &counts).or_lumo()?,
        scene: s,
        multiscatter: false,
        extract: true,
        device: parse::<Device>("device", device)?,
        adapter: Default::default(),
        frames: None,
        prepass: true,
        threads,
    };
    req.validate().or_lumo()?;
    let (notes, kept) = collecting();
    for w in &warnings {
        notes.warn(w);
    }
    let total = (req.scene.width * req.scene.height) as u64;
    let rendered = progress::run(py, total, progress, |tick| {
        lumo_app::render::run(&req, None, &notes, tick).map(|r| r.image)
    });
    warn_all(py, &kept)?;
    from_image(py, &rendered?)
}

/// The pixels of `img` where `mask` is true, as a 1-row image.
fn masked(img: &Image, mask: &[bool]) -> Image {
    let pixels: Vec<_> = img
        .pixels
        .iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .map(|(p, _)| *p)
        .collect();
    let n = pixels.len();
    Image::from_pixels(n, 1, pixels).unwrap_or_else(|| Image::filled(0, 1, Default::default()))
}

/// compare(test, reference, mask=None) -> dict
///
/// lumo's error metrics of `test` against `reference` (both (H, W, 3)),
/// over the pixels where the optional (H, W) `mask` is true.
#[pyfunction]
#[pyo3(signature = (test, reference, mask = None))]
pub fn compare<'py>(
    py: Python<'py>,
    test: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    mask: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut t, mut r) = (to_image(test, "test")?, to_image(reference, "reference")?);
    if (t.width, t.height) != (r.width, r.height) {
        return Err(lumo_err(format!(
            "compare: test is {}x{}, reference {}x{}",
            t.width, t.height, r.width, r.height
        )));
    }
    if let Some(m) = mask {
        let m: Vec<bool> = m
            .call_method1("astype", ("bool",))
            .and_then(|a| a.call_method0("ravel"))
            .and_then(|a| a.call_method0("tolist"))
            .and_then(|l| l.extract())
            .map_err(|_| lumo_err("mask: expected an (H, W) array of booleans"))?;
        if m.len() != t.pixels.len() {
            return Err(lumo_err(format!(
                "mask: {} values for a {}x{} image",
                m.len(),
                t.width,
                t.height
            )));
        }
        (t, r) = (masked(&t, &m), masked(&r, &m));
    }
    let e = lumo_core::metrics::compare(&t, &r).ok_or_else(|| lumo_err("compare: no pixels to compare"))?;
    let d = PyDict::new(py);
    d.set_item("relative_rmse", e.relative_rmse)?;
    d.set_item("rmse", e.rmse)?;
    d.set_item("relative_rms_per_value", e.relative_rms_per_value)?;
    d.set_item("median_relative", e.median_relative)?;
    d.set_item("mean_bias", e.mean_bias)?;
    d.set_item("max_abs", e.max_abs)?;
    Ok(d)
}
