//! Measurement, not a test (ignored): docs/accuracy.md's table of the
//! `prefiltered` mode against the `reference` on one sphere per material
//! and CC0 map, with and without bright-source extraction (issue 12).
//!
//! ```sh
//! cargo test --release -p lumo-cli --test accuracy_extract -- --ignored --nocapture
//! LUMO_MAPS=sunrise,studio LUMO_ACC_SPP=2048 cargo test …        # fewer, faster
//! ```
//!
//! Columns: the split sum as it was before issue 12 (no extraction, the
//! chain read in the mirror direction; relative RMSE, bias), with the
//! lobe's dominant direction only, and lumo's default (dominant direction
//! + extraction: relative RMSE, median, bias, lights, bake times).
//!
//! A unit sphere filling most of a 96² frame (camera 4 units away, 35°);
//! over the pixels whose normal faces the camera by n·v > 0.35 (no
//! silhouette): relative RMSE √(Σ|p − r|²/Σ|r|²), the median per-pixel
//! relative error |p − r|/|r| (luminance), and the bias of the sphere's
//! mean Σp/Σr − 1. The reference renders are cached as EXR under
//! `LUMO_ACC_CACHE` (default /tmp/lumo-acc-cache) keyed by map, material
//! and spp, so a re-run after a change to the prefiltered path costs only
//! the prefiltered renders.

use lumo_core::brdf::BrdfModel;
use lumo_core::color::luminance;
use lumo_core::environment::extract::ExtractOptions;
use lumo_core::environment::Environment;
use lumo_core::estimate::Mode;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_core::material::{Material, Preset};
use lumo_core::scene::Scene;
use lumo_cpu::RenderSettings;

fn one_sphere(material: Material, w: usize) -> Scene {
    let mut s = Scene::single_sphere(material, w);
    s.brdf = BrdfModel::Frostbite;
    s
}

/// The measured materials: Lambert, a mirror, GGX α = 0.05, 0.2, 0.5
/// (perceptual roughness √α) on silver.
fn materials() -> Vec<(&'static str, Material)> {
    let mut lambert = Preset::RedPlastic.material(1.0);
    lambert.specular = 0.0;
    lambert.base_color = Vec3::splat(0.8);
    let metal = |alpha: f32| Preset::Silver.material(alpha.sqrt());
    vec![
        ("Lambert 0.8", lambert),
        ("mirror", metal(0.0)),
        ("GGX α 0.05", metal(0.05)),
        ("GGX α 0.2", metal(0.2)),
        ("GGX α 0.5", metal(0.5)),
    ]
}

/// (relative RMSE, median relative error, bias of the mean).
fn metrics(test: &Image, reference: &Image, ids: &[usize]) -> (f64, f64, f64) {
    let (mut e2, mut r2, mut st, mut sr) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut rel = Vec::with_capacity(ids.len());
    for &i in ids {
        let (t, r) = (test.pixels[i].as_dvec3(), reference.pixels[i].as_dvec3());
        e2 += (t - r).length_squared();
        r2 += r.length_squared();
        st += t.element_sum();
        sr += r.element_sum();
        let (lt, lr) = (luminance(test.pixels[i]) as f64, luminance(reference.pixels[i]) as f64);
        rel.push((lt - lr).abs() / lr.max(1e-9));
    }
    rel.sort_by(f64::total_cmp);
    (
        (e2 / r2.max(1e-30)).sqrt(),
        rel[rel.len() / 2],
        st / sr.max(1e-30) - 1.0,
    )
}

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

#[test]
#[ignore]
fn print_prefiltered_with_extraction_against_reference() {
    let assets = std::env::var("LUMO_ASSETS").unwrap_or_else(|_| "/work/shared/assets/envmaps".into());
    let maps = std::env::var("LUMO_MAPS")
        .unwrap_or_else(|_| "sunrise,sunset,city,interior,night,studio,forest,courtyard".into());
    let cache =
        std::path::PathBuf::from(std::env::var("LUMO_ACC_CACHE").unwrap_or_else(|_| "/tmp/lumo-acc-cache".into()));
    let _ = std::fs::create_dir_all(&cache);
    let spp = env_u32("LUMO_ACC_SPP", 4096);
    let size = env_u32("LUMO_ACC_SIZE", 96) as usize;
    let sub = env_u32("LUMO_ACC_SUBPIXEL", 16);
    // The extraction's threshold (× the mean luminance) and light budget.
    let opts = ExtractOptions {
        over_mean: env_u32("LUMO_ACC_OVER", ExtractOptions::default().over_mean as u32) as f32,
        max_lights: env_u32("LUMO_ACC_LIGHTS", ExtractOptions::default().max_lights as u32) as usize,
        ..ExtractOptions::default()
    };
    let mut rows = Vec::new();
    for map in maps.split(',') {
        let path = std::path::Path::new(&assets).join(format!("{map}.exr"));
        let (img, _) = lumo_io::image_file::read_linear_image(&path).expect("CC0 map");
        let env = Environment::from_equirect(img, 0.0, 1.0);
        for (mi, (name, material)) in materials().into_iter().enumerate() {
            let scene = one_sphere(material, size);
            let ids: Vec<usize> = scene
                .pixels_facing(0.35)
                .into_iter()
                .map(|(x, y)| y * scene.width + x)
                .collect();
            let settings = |mode: Mode, seed: u32| RenderSettings {
                mode,
                reference_spp: spp,
                subpixel_samples: sub,
                seed,
                ..RenderSettings::default()
            };
            let key = cache.join(format!("{map}.m{mi}.{size}.{spp}.exr"));
            let reference = match lumo_io::image_file::read_linear_image(&key) {
                Ok((img, _)) => img,
                Err(_) => {
                    let r = lumo_cpu::render_with(&scene, &env, None, &settings(Mode::Reference, 1), &|_| {});
                    lumo_io::exr::write_exr(&key, &r).expect("cache the reference");
                    r
                }
            };
            let t = std::time::Instant::now();
            let mut plain = lumo_cpu::bake::bake_ibl_with(&scene, &env, None, &|_| {});
            let t_plain = t.elapsed().as_secs_f64();
            let t = std::time::Instant::now();
            let split = lumo_cpu::bake::bake_ibl_with(&scene, &env, Some(&opts), &|_| {});
            let t_split = t.elapsed().as_secs_f64();
            let pre = |ibl: &lumo_core::estimate::prefiltered::PrefilteredIbl| {
                lumo_cpu::render_with(&scene, &env, Some(ibl), &settings(Mode::Prefiltered, 0), &|_| {})
            };
            // Three columns: the split sum as it was (no extraction, the
            // mirror direction), with the dominant direction only, and
            // lumo's default (both).
            let dominant = metrics(&pre(&plain), &reference, &ids);
            plain.dominant_direction = false;
            let b = metrics(&pre(&plain), &reference, &ids);
            let a = metrics(&pre(&split), &reference, &ids);
            println!(
                "| {map} | {name} | {:.1} % | {:+.1} % | {:.1} % | {:+.1} % | {:.1} % | {:.1} % | {:+.1} % | {} | {:.2} / {:.2} s |",
                100.0 * b.0,
                100.0 * b.2,
                100.0 * dominant.0,
                100.0 * dominant.2,
                100.0 * a.0,
                100.0 * a.1,
                100.0 * a.2,
                split.lights.len(),
                t_plain,
                t_split
            );
            rows.push((b, dominant, a));
        }
    }
    type Row = ((f64, f64, f64), (f64, f64, f64), (f64, f64, f64));
    let summary = |label: &str, f: &dyn Fn(&Row) -> (f64, f64, f64)| {
        let mut rmse: Vec<f64> = rows.iter().map(|r| f(r).0).collect();
        rmse.sort_by(f64::total_cmp);
        let worst_bias = rows.iter().map(|r| f(r).2.abs()).fold(0.0, f64::max);
        println!(
            "{label}: relative RMSE median {:.1} %, worst {:.1} %; worst |mean bias| {:.1} %",
            100.0 * rmse[rmse.len() / 2],
            100.0 * rmse[rmse.len() - 1],
            100.0 * worst_bias
        );
    };
    summary("split sum, mirror direction, no extraction", &|r| r.0);
    summary("dominant direction, no extraction", &|r| r.1);
    summary("dominant direction + extraction (default)", &|r| r.2);
    assert!(rows.iter().all(|r| r.2 .0.is_finite()));
}
