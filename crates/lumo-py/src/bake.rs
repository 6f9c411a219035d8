//! `lumo.bake`: lumo-app's bake (the one `lumo bake` runs) from an array,
//! a path or a built-in, and its result as arrays and files.

use crate::arrays::{from_level, from_rows};
use crate::env::{parse, source};
use crate::progress::{self, collecting, warn_all};
use crate::{lumo_err, OrLumo};
use lumo_app::bake::{Baked, MipMapping};
use lumo_app::bundle::{BundlePaths, IblBundle};
use lumo_app::target::settings::{Overrides, Settings};
use lumo_app::target::Target;
use lumo_app::Device;
use lumo_core::brdf::BrdfModel;
use lumo_io::ktx2::Ktx2Format;
use numpy::{PyArray2, PyArray3, PyArray4};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A finished bake: the GGX-prefiltered cube's mips, their roughness, SH9
/// irradiance and the DFG table; and for whom it was baked (the target,
/// its texel encoding) and under which name its files go.
#[pyclass(module = "lumo._lumo", name = "Bake", frozen)]
pub struct Bake {
    baked: Baked,
    settings: Settings,
    name: String,
}

#[pymethods]
impl Bake {
    /// Every mip as a (6, s, s, 3) float32 array (faces +X, −X, +Y, −Y, +Z, −Z).
    #[getter]
    fn specular<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray4<f32>>>> {
        self.baked.specular.levels.iter().map(|l| from_level(py, l)).collect()
    }

    /// The perceptual roughness each mip is filtered for.
    #[getter]
    fn roughness(&self) -> Vec<f32> {
        let m = self.baked.specular.mip_count();
        (0..m).map(|i| self.baked.mapping.roughness(i, m)).collect()
    }

    /// SH9 irradiance coefficients (9, 3), lumo's `.sh.json` order.
    #[getter]
    fn sh<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        from_rows(py, &self.baked.irradiance_sh.coeffs.map(|c| c.to_array()))
    }

    /// The DFG table (n, n, 3): scale, bias, diffuse; rows n·v, columns roughness.
    #[getter]
    fn dfg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let lut = &self.baked.dfg;
        let flat: Vec<f32> = lut.data.iter().flatten().copied().collect();
        let a = numpy::ndarray::Array3::from_shape_vec((lut.size, lut.size, 3), flat).or_lumo()?;
        Ok(numpy::IntoPyArray::into_pyarray(a, py))
    }

    /// The bright sources extracted from the map (the SH and mips ≥ 1 hold
    /// the rest; `NAME.lights.json`): one dict per cap, `direction` (unit,
    /// towards the light, environment frame), `solid_angle` (sr),
    /// `angular_radius_deg`, `radiance` and `irradiance` ([r, g, b]).
    #[getter]
    fn lights(&self, py: Python<'_>) -> PyResult<Vec<PyObject>> {
        self.baked
            .lights
            .iter()
            .map(|c| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("direction", c.direction.to_array())?;
                d.set_item("solid_angle", c.solid_angle())?;
                d.set_item("angular_radius_deg", c.angular_radius().to_degrees())?;
                d.set_item("radiance", c.radiance.to_array())?;
                d.set_item("irradiance", c.irradiance().to_array())?;
                Ok(d.into_any().unbind())
            })
            .collect()
    }

    /// Seconds per stage, in order.
    #[getter]
    fn stages(&self) -> Vec<(String, f64)> {
        self.baked.stages.clone()
    }

    /// Write the files `lumo bake` writes for the bake's target. For
    /// "lumo": the bundle `lumo bake -o PATH` writes — PATH (.ktx2, the
    /// chain), PATH.sh.json, PATH.dfg.exr; a folder gets `specular.ktx2` &
    /// co.; returns the .ktx2 path. For an engine target: its files in the
    /// folder PATH (created if missing) under `name` (default: the
    /// environment's), as `lumo bake ENV --target T -o PATH`; returns
    /// their paths. `format` (lumo only; default the bake's) picks the
    /// bundle's texel format.
    #[pyo3(signature = (path, format = None, faces = false, name = None))]
    fn write(
        &self,
        py: Python<'_>,
        path: PathBuf,
        format: Option<&str>,
        faces: bool,
        name: Option<String>,
    ) -> PyResult<PyObject> {
        let target = self.settings.target;
        if target != Target::Lumo {
            if format.is_some() || faces {
                return Err(lumo_err(format!(
                    "target '{}': its format is chosen at bake(..., format=), and it writes no faces",
                    target.name()
                )));
            }
            let name = name.unwrap_or_else(|| self.name.clone());
            let encoding = self.settings.encoding;
            let files = py
                .allow_threads(|| {
                    std::fs::create_dir_all(&path)
                        .map_err(|e| format!("{}: cannot create the output folder: {e}", path.display()))?;
                    target.encode_baked(&self.baked, &path, &name, encoding)?.commit()
                })
                .or_lumo()?;
            return Ok(files.into_pyobject(py)?.into_any().unbind());
        }
        let mut encoding = self.settings.encoding;
        if let Some(f) = format {
            encoding.format = parse::<Ktx2Format>("format", f)?;
        }
        let out = if path.is_dir() {
            path.join("specular.ktx2")
        } else {
            path
        };
        if out.extension().is_none_or(|e| !e.eq_ignore_ascii_case("ktx2")) {
            return Err(lumo_err(format!(
                "{}: the bake writes a .ktx2 (or give a folder)",
                out.display()
            )));
        }
        lumo_app::output::check_folder(&out).or_lumo()?;
        let b = &self.baked;
        let bundle = IblBundle::of(b, encoding, faces);
        py.allow_threads(|| bundle.write(&BundlePaths::of(&out))).or_lumo()?;
        Ok(out.into_pyobject(py)?.into_any().unbind())
    }

    /// The target the bake is for ("lumo", "bevy", "gltf", ...).
    #[getter]
    fn target(&self) -> &'static str {
        self.settings.target.name()
    }

    fn __repr__(&self) -> String {
        let l0 = self.baked.specular.levels.first().map_or(0, |l| l.size);
        format!("<lumo.Bake {l0}² × {} mips>", self.baked.specular.mip_count())
    }
}

/// bake(env, size=None, samples=None, brdf="frostbite", target="lumo", mips=None,
///      lut_size=None, mapping=None, device="cpu", threads=None, progress=None,
///      extract=None, format=None, zstd=None, irradiance_size=None) -> Bake
///
/// The prefiltered IBL `lumo bake` computes (see the `lumo` package docs):
/// every `None` is the target's preset, resolved as the command resolves
/// its flags (lumo-app `target::settings`), so `lumo.bake(x, target=T,
/// size=S).write(DIR)` writes what `lumo bake x --target T --size S -o
/// DIR` writes.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (env, size = None, samples = None, brdf = "frostbite", target = "lumo", mips = None,
    lut_size = None, mapping = None, device = "cpu", threads = None, progress = None, extract = None,
    format = None, zstd = None, irradiance_size = None))]
pub fn bake(
    py: Python<'_>,
    env: &Bound<'_, PyAny>,
    size: Option<usize>,
    samples: Option<u32>,
    brdf: &str,
    target: &str,
    mips: Option<usize>,
    lut_size: Option<usize>,
    mapping: Option<&str>,
    device: &str,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
    extract: Option<bool>,
    format: Option<&str>,
    zstd: Option<i32>,
    irradiance_size: Option<usize>,
) -> PyResult<Bake> {
    let t = parse::<Target>("target", target)?;
    if !t.bakes_chain() {
        return Err(lumo_err(format!(
            "target '{target}': three.js prefilters the map itself; `lumo bake ENV --target three -o DIR` \
             writes the cleaned panorama it loads"
        )));
    }
    let overrides = Overrides {
        size,
        mips,
        mapping: mapping.map(|m| parse::<MipMapping>("mapping", m)).transpose()?,
        samples,
        format: format.map(|f| parse::<Ktx2Format>("format", f)).transpose()?,
        zstd,
        brdf: parse::<BrdfModel>("brdf", brdf)?,
        lut_size,
        irradiance_cube: false,
        irradiance_size,
        extract,
        device: parse::<Device>("device", device)?,
        adapter: Default::default(),
        threads,
    };
    let settings = Settings::resolve(t, &overrides).or_lumo()?;
    let mut req = settings.template.clone();
    req.source = source(env)?;
    let name = lumo_app::environment::source_name(&req.source);
    let n_mips = req.validate().or_lumo()?;
    let (notes, kept) = collecting();
    let baked = progress::run(py, req.texels(n_mips), progress, |tick| {
        lumo_app::bake::run(&req, &notes, tick)
    });
    warn_all(py, &kept)?;
    Ok(Bake {
        baked: baked?,
        settings,
        name,
    })
}
