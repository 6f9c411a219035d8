//! `lumo bench --reference MAPS`: the reference mode's noise against its
//! time on one-sphere cases over the CC0 maps (issue 13), and the same
//! cases in Mitsuba 3 when `--mitsuba PYTHON` names a Python with it.
//!
//! Every case renders twice (seeds 1 and 2) at `--spp`; its noise is one
//! render's relative RMSE against the converged image, estimated from the
//! two seeds ([`lumo_core::metrics::seed_noise`]) over the pixels whose
//! normal faces the camera by n·v > 0.35 (the silhouette's sub-pixel
//! coverage is not what the estimators differ in). Its efficiency is
//! 1 / (noise² · seconds): the time to reach a given noise is inversely
//! proportional to it, so the ratio of two renderers' efficiencies is
//! their speed at equal noise — `(t_M / t_L)·(σ_M / σ_L)²`.
//!
//! Mitsuba's side runs `bench/mitsuba/sphere.py` (or `--mitsuba-script`)
//! on the same scene: its own seconds (render only, after a warm-up that
//! JIT-compiles the kernels), its image read back and measured the same
//! way. Its `spp` is a path = one emitter and one BSDF sample; lumo's
//! `--spp` counts both strategies, so Mitsuba renders `--spp / 2`.

use lumo_core::brdf::Shadowing;
use lumo_core::estimate::Mode;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_core::material::{Material, Preset};
use lumo_core::metrics::seed_noise;
use lumo_core::scene::{EnvSource, EnvironmentSpec, Scene};
use lumo_cpu::RenderSettings;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// A measured case: a material on one CC0 map.
struct Case {
    label: &'static str,
    map: &'static str,
    /// GGX α of silver; `None`: Lambert 0.8.
    alpha: Option<f32>,
}

/// The cases: each kind of lobe under the kind of map that is hard
/// for it (an indoor window, softboxes, a low small sun, dappled sun, a
/// mirror under a sun, small street lamps).
const CASES: [Case; 6] = [
    Case {
        label: "GGX α 0.2",
        map: "interior",
        alpha: Some(0.2),
    },
    Case {
        label: "Lambert 0.8",
        map: "studio",
        alpha: None,
    },
    Case {
        label: "GGX α 0.5",
        map: "sunrise",
        alpha: Some(0.5),
    },
    Case {
        label: "GGX α 0.05",
        map: "forest",
        alpha: Some(0.05),
    },
    Case {
        label: "mirror",
        map: "sunset",
        alpha: Some(0.0),
    },
    Case {
        label: "GGX α 0.05",
        map: "night",
        alpha: Some(0.05),
    },
];

/// The size of the frame (the sphere fills most of it).
const SIZE: usize = 96;
/// The pixels measured: normal towards the camera by more than this.
const MIN_COS: f32 = 0.35;

impl Case {
    fn material(&self) -> Material {
        match self.alpha {
            Some(a) => {
                let mut m = Preset::Silver.material(a.sqrt());
                // Mitsuba's roughconductor: separable Smith G1(v)·G1(l).
                m.shadowing = Some(Shadowing::SmithSeparable);
                m
            }
            None => {
                let mut m = Preset::RedPlastic.material(1.0);
                m.specular = 0.0;
                m.base_color = Vec3::splat(0.8);
                m
            }
        }
    }

    /// Mitsuba's material arguments.
    fn mitsuba_material(&self) -> Vec<String> {
        match self.alpha {
            Some(a) if a > 0.0 => vec!["--material".into(), "ggx".into(), "--alpha".into(), a.to_string()],
            Some(_) => vec!["--material".into(), "mirror".into()],
            None => vec!["--material".into(), "lambert".into()],
        }
    }

    /// The map's file in `maps` (.exr preferred, as the CC0 set ships both).
    fn map_path(&self, maps: &Path) -> Result<PathBuf, String> {
        ["exr", "hdr"]
            .iter()
            .map(|ext| maps.join(format!("{}.{ext}", self.map)))
            .find(|p| p.exists())
            .ok_or_else(|| format!("{}: no {}.exr or {}.hdr there", maps.display(), self.map, self.map))
    }
}

/// One renderer's figures on a case.
struct Measured {
    seconds: f64,
    noise: f64,
    mean: Vec3,
}

impl Measured {
    fn efficiency(&self) -> f64 {
        1.0 / (self.noise * self.noise * self.seconds).max(1e-30)
    }
}

/// Pixels of `img` at `ids`.
fn pick(img: &Image, ids: &[(usize, usize)]) -> Vec<Vec3> {
    ids.iter().map(|&(x, y)| img.pixels[y * img.width + x]).collect()
}

fn mean(v: &[Vec3]) -> Vec3 {
    v.iter().copied().sum::<Vec3>() / v.len().max(1) as f32
}

/// Two renders' figures: seconds the mean of both.
fn measure(a: &Image, b: &Image, secs: [f64; 2], ids: &[(usize, usize)]) -> Measured {
    let (pa, pb) = (pick(a, ids), pick(b, ids));
    Measured {
        seconds: (secs[0] + secs[1]) / 2.0,
        noise: seed_noise(&pa, &pb),
        mean: (mean(&pa) + mean(&pb)) / 2.0,
    }
}

/// Options of the run.
pub struct ReferenceBench<'a> {
    pub maps: &'a Path,
    pub spp: u32,
    pub bounces: u32,
    pub mitsuba: Option<&'a Path>,
    pub mitsuba_script: &'a Path,
    pub pool: &'a lumo_app::pool::Pool,
}

/// lumo's side of a case.
fn lumo_case(case: &Case, env_path: &Path, opts: &ReferenceBench) -> Result<(Measured, Vec<(usize, usize)>), String> {
    let mut scene = Scene::single_sphere(case.material(), SIZE);
    scene.environment = EnvironmentSpec {
        source: EnvSource::File(env_path.to_path_buf()),
        ..EnvironmentSpec::default()
    };
    let env = lumo_app::environment::load(&scene.environment)?.env;
    let ids = scene.pixels_facing(MIN_COS);
    let mut images = Vec::new();
    let mut secs = [0.0; 2];
    for (i, seed) in [1u32, 2].into_iter().enumerate() {
        let settings = RenderSettings {
            mode: Mode::Reference,
            reference_spp: opts.spp,
            bounces: opts.bounces,
            seed,
            ..RenderSettings::default()
        };
        let t = Instant::now();
        images.push(opts.pool.install(|| lumo_cpu::render(&scene, &env, &settings, &|_| {})));
        secs[i] = t.elapsed().as_secs_f64();
    }
    Ok((measure(&images[0], &images[1], secs, &ids), ids))
}

/// Mitsuba's side of a case: the script's seconds and image for seeds 1, 2.
fn mitsuba_case(
    case: &Case,
    env_path: &Path,
    python: &Path,
    opts: &ReferenceBench,
    ids: &[(usize, usize)],
) -> Result<Measured, String> {
    let dir = std::env::temp_dir().join(format!("lumo-bench-mitsuba-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut images = Vec::new();
    let mut secs = [0.0; 2];
    for (i, seed) in [1u32, 2].into_iter().enumerate() {
        let out = dir.join(format!("seed{seed}.exr"));
        let run = Command::new(python)
            .arg(opts.mitsuba_script)
            .arg("--env")
            .arg(env_path)
            .args(case.mitsuba_material())
            .args(["--spp", &(opts.spp / 2).max(1).to_string(), "--seed", &seed.to_string()])
            .args([
                "--size",
                &SIZE.to_string(),
                "--max-depth",
                &(opts.bounces + 1).to_string(),
            ])
            .arg("--output")
            .arg(&out)
            .output()
            .map_err(|e| format!("{}: {e}", python.display()))?;
        let stdout = String::from_utf8_lossy(&run.stdout);
        if !run.status.success() {
            let err = String::from_utf8_lossy(&run.stderr);
            let last = err.lines().last().unwrap_or("no message");
            return Err(format!("{}: mitsuba failed: {last}", opts.mitsuba_script.display()));
        }
        let line = stdout
            .lines()
            .rev()
            .find(|l| l.trim_start().starts_with('{'))
            .unwrap_or("");
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| format!("{}: no JSON result line ({e})", opts.mitsuba_script.display()))?;
        secs[i] = v["seconds"]
            .as_f64()
            .ok_or_else(|| format!("{}: the result has no \"seconds\"", opts.mitsuba_script.display()))?;
        let (img, _) = lumo_io::image_file::read_linear_image(&out).map_err(|e| e.to_string())?;
        if (img.width, img.height) != (SIZE, SIZE) {
            return Err(format!(
                "{}: {}×{}, expected {SIZE}²",
                out.display(),
                img.width,
                img.height
            ));
        }
        images.push(img);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(measure(&images[0], &images[1], secs, ids))
}

/// Mitsuba's version, or the reason it cannot run.
fn mitsuba_version(python: &Path) -> Result<String, String> {
    let out = Command::new(python)
        .args([
            "-c",
            "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); print(mi.__version__)",
        ])
        .output()
        .map_err(|e| format!("{}: {e}", python.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(err.lines().last().unwrap_or("import failed").to_string());
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

pub fn run(opts: &ReferenceBench) -> Result<(), String> {
    if !opts.maps.is_dir() {
        return Err(format!("{}: not a folder of environment maps", opts.maps.display()));
    }
    // Every map first: a missing one is an error before any output.
    let maps = CASES
        .iter()
        .map(|c| c.map_path(opts.maps))
        .collect::<Result<Vec<_>, _>>()?;
    let mitsuba = match opts.mitsuba {
        None => {
            crate::outln!("mitsuba: skipped (give --mitsuba PYTHON; bench/mitsuba/install.sh sets one up)");
            None
        }
        Some(py) => match mitsuba_version(py) {
            Ok(v) => {
                crate::outln!("mitsuba {v} (llvm_ad_rgb) through {}", opts.mitsuba_script.display());
                Some(py)
            }
            Err(e) => {
                crate::outln!("mitsuba: skipped ({e})");
                None
            }
        },
    };
    crate::outln!(
        "lumo bench --reference: one sphere {SIZE}², {} spp, {} bounce(s), seeds 1 and 2, {} threads; noise over n·v > {MIN_COS}",
        opts.spp,
        opts.bounces,
        opts.pool.current_num_threads()
    );
    crate::outln!(
        "{:<12} {:<9} {:>8} {:>8} {:>10} {:>8} {:>8} {:>10} {:>8} {:>9}",
        "case",
        "map",
        "lumo s",
        "noise %",
        "1/(σ²t)",
        "mts s",
        "noise %",
        "1/(σ²t)",
        "means",
        "speed ×"
    );
    let mut speeds = Vec::new();
    for (case, env_path) in CASES.iter().zip(&maps) {
        let (l, ids) = lumo_case(case, env_path, opts)?;
        let mts = match mitsuba {
            Some(py) => Some(mitsuba_case(case, env_path, py, opts, &ids)?),
            None => None,
        };
        let (mts_cols, ratio) = match &mts {
            Some(m) => {
                let speed = l.efficiency() / m.efficiency();
                speeds.push(speed);
                let means = l.mean.element_sum() / m.mean.element_sum().max(1e-30) - 1.0;
                (
                    format!(
                        "{:>8.2} {:>8.3} {:>10.3e} {:>+7.1}%",
                        m.seconds,
                        m.noise * 100.0,
                        m.efficiency(),
                        means * 100.0
                    ),
                    format!("{speed:>9.2}"),
                )
            }
            None => (
                format!("{:>8} {:>8} {:>10} {:>8}", "-", "-", "-", "-"),
                format!("{:>9}", "-"),
            ),
        };
        crate::outln!(
            "{:<12} {:<9} {:>8.2} {:>8.3} {:>10.3e} {mts_cols} {ratio}",
            case.label,
            case.map,
            l.seconds,
            l.noise * 100.0,
            l.efficiency()
        );
    }
    if !speeds.is_empty() {
        let geo = (speeds.iter().map(|s| s.ln()).sum::<f64>() / speeds.len() as f64).exp();
        let worst = speeds.iter().copied().fold(f64::INFINITY, f64::min);
        crate::outln!("equal-noise speed of lumo against Mitsuba: geometric mean {geo:.2}×, worst case {worst:.2}×");
    }
    Ok(())
}
