//! `lumo render --device gpu` as a user runs it, against `--device cpu` on
//! the same scene: the whole image (silhouettes and background included),
//! since progressive GPU frames box-filter the pixel with new sub-pixel
//! positions as lumo-cpu's stratified sub-pixel samples do.

use lumo_core::metrics::compare;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lumo(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumo"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .expect("run lumo")
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gpu-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Render `args` with `--device cpu` and `--device gpu` (EXR) and compare
/// the GPU image against the CPU's.
fn cpu_vs_gpu(d: &Path, args: &[&str]) -> lumo_core::metrics::ImageErrors {
    let mut cpu = args.to_vec();
    cpu.extend(["-o", "cpu.exr"]);
    ok(&lumo(d, &cpu));
    let mut gpu = args.to_vec();
    gpu.extend(["--device", "gpu", "-o", "gpu.exr"]);
    ok(&lumo(d, &gpu));
    let c = lumo_io::exr::read_exr(&d.join("cpu.exr")).unwrap();
    let g = lumo_io::exr::read_exr(&d.join("gpu.exr")).unwrap();
    compare(&g, &c).unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "lumo failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn gpu_progressive_render_matches_the_cpu_reference() {
    let d = scratch("vs-cpu");
    let size = ["--width", "128", "--height", "128"];
    let mut cpu = vec![
        "render",
        "--env",
        "axes",
        "--mode",
        "reference",
        "--spp",
        "1024",
        "-o",
        "cpu.exr",
        "-q",
    ];
    cpu.extend(size);
    ok(&lumo(&d, &cpu));
    let mut gpu = vec![
        "render", "--env", "axes", "--device", "gpu", "--frames", "64", "--spp", "8", "-o", "gpu.exr",
    ];
    gpu.extend(size);
    let o = lumo(&d, &gpu);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rendering on"), "names the adapter: {err}");
    assert!(err.contains("64 progressive mc"), "{err}");
    let c = lumo_io::exr::read_exr(&d.join("cpu.exr")).unwrap();
    let g = lumo_io::exr::read_exr(&d.join("gpu.exr")).unwrap();
    let e = compare(&g, &c).unwrap();
    eprintln!("GPU 64 frames × 8+8 vs CPU reference 1024 spp, spheres 128²: {e:?}");
    // Measured on lavapipe: relative RMSE 1.4 %, bias −0.01 %. The floor is
    // the 64-sphere grid's 1024 samples per pixel on each side (≈1 % each
    // on this smooth map) and the half-float cube vs the bilinear equirect
    // (≈0.2 %).
    assert!(e.relative_rmse < 0.03, "{e:?}");
    assert!(e.mean_bias.abs() < 0.005, "{e:?}");
}

/// `--mode reference --device gpu`: the GPU twin of the reference estimator
/// (MIS of environment and BRDF sampling) against the CPU's reference at the
/// same total samples per pixel. On the smooth `axes` map: on the sky the
/// mirror spheres' one-pixel sun glints dominate any whole-image RMSE
/// (tests/progressive.rs in lumo-gpu measures the sky on rough spheres).
#[test]
fn gpu_reference_mode_matches_the_cpu_reference() {
    let d = scratch("reference");
    let common = [
        "render",
        "--mode",
        "reference",
        "--env",
        "axes",
        "--width",
        "128",
        "--height",
        "128",
        "--spp",
        "1024",
        "-q",
    ];
    let e = cpu_vs_gpu(&d, &common);
    eprintln!("axes, GPU reference 1024 spp (8 frames of 64+64) vs CPU reference 1024 spp: {e:?}");
    // Two independent 1024-sample estimates (≈1 % each, as the mc test
    // above) and the same conventions: well under 3 %, bias under 0.5 %.
    assert!(e.relative_rmse < 0.03, "{e:?}");
    assert!(e.mean_bias.abs() < 0.005, "{e:?}");
}

/// `--mode prefiltered --device gpu`: the split sum on the GPU (the CPU's
/// in-memory bake uploaded) against the CPU's prefiltered render; both
/// average 16 sub-pixel positions (stratified on the CPU, Halton frames on
/// the GPU), so they differ at silhouettes and by the GPU's half floats.
#[test]
fn gpu_prefiltered_mode_matches_the_cpu() {
    let d = scratch("prefiltered");
    let common = [
        "render",
        "--mode",
        "prefiltered",
        "--env",
        "axes",
        "--width",
        "128",
        "--height",
        "128",
        "-q",
    ];
    let e = cpu_vs_gpu(&d, &common);
    eprintln!("axes, GPU prefiltered vs CPU prefiltered (16 sub-pixel positions each): {e:?}");
    // Measured on lavapipe: 1.8 % (silhouette pixels), median 0.24 %, bias −0.03 %.
    assert!(e.relative_rmse < 0.03, "{e:?}");
    assert!(e.median_relative < 0.003, "{e:?}");
    assert!(e.mean_bias.abs() < 0.003, "{e:?}");
}

#[test]
fn gpu_only_options_need_the_gpu() {
    let d = scratch("flags");
    let o = lumo(&d, &["render", "--frames", "4", "-o", "x.png"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--device gpu"), "{err}");
    let o = lumo(&d, &["render", "--device", "gpu", "--frames", "0", "-o", "x.png"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--frames 0"));
    assert!(!d.join("x.png").exists());
}

/// A GPU PNG is tone mapped on the GPU (the WGSL twins of lumo-core's tone
/// mappers and sRGB encoding): it equals lumo-core's encoding of the same
/// render's linear EXR within one 8-bit step (the half-ULP cases of f32
/// rounding), nearly everywhere exactly.
#[test]
fn gpu_png_is_the_gpu_tone_mapped_render() {
    let d = scratch("png");
    for tonemap in ["aces", "agx"] {
        let base = [
            "render",
            "--device",
            "gpu",
            "--width",
            "96",
            "--height",
            "64",
            "--spp",
            "4",
            "--exposure",
            "0.5",
            "--tonemap",
            tonemap,
            "-q",
        ];
        let mut png = base.to_vec();
        png.extend(["-o", "a.png"]);
        ok(&lumo(&d, &png));
        let mut exr = base.to_vec();
        exr.extend(["-o", "a.exr"]);
        ok(&lumo(&d, &exr));
        let img = lumo_io::exr::read_exr(&d.join("a.exr")).unwrap();
        let t: lumo_core::tonemap::Tonemap = tonemap.parse().unwrap();
        let want = lumo_core::tonemap::to_display_srgb8(&img, 0.5, t);
        let got = image::open(d.join("a.png")).unwrap().to_rgb8().into_raw();
        assert_eq!(got.len(), want.len());
        let worst = got.iter().zip(&want).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
        let exact = got.iter().zip(&want).filter(|(a, b)| a == b).count();
        eprintln!("{tonemap}: worst {worst} LSB, {exact} of {} bytes exact", got.len());
        assert!(worst <= 1, "{tonemap}: {worst}");
        assert!(exact * 100 >= got.len() * 99, "{tonemap}: {exact} of {}", got.len());
    }
}

/// `lumo bake --device gpu` (lumo-gpu's compute shaders) writes the chain
/// the CPU bake writes, within the GPU bake's stated tolerance: relative
/// RMSE per mip < 2e-3 (half-float source texels, the seamless filter's
/// edge convention; lumo-gpu's tests/bake.rs measures ≤ 7.9e-4).
#[test]
fn gpu_bake_matches_the_cpu_bake() {
    let d = scratch("bake");
    ok(&lumo(&d, &["bake", "sky", "--size", "64", "-o", "cpu.ktx2", "-q"]));
    let o = lumo(
        &d,
        &["bake", "sky", "--size", "64", "--device", "gpu", "-o", "gpu.ktx2"],
    );
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("baking on"));
    let (c, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("cpu.ktx2")).unwrap();
    let (g, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("gpu.ktx2")).unwrap();
    assert_eq!(c.levels.len(), g.levels.len());
    for (m, (lc, lg)) in c.levels.iter().zip(&g.levels).enumerate() {
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for f in 0..6 {
            for (a, b) in lg.faces[f].iter().zip(&lc.faces[f]) {
                num += (*a - *b).length_squared() as f64;
                den += b.length_squared() as f64;
            }
        }
        let e = (num / den.max(1e-30)).sqrt();
        eprintln!("mip {m}: GPU vs CPU bake relative RMSE {e:.2e}");
        assert!(e < 2e-3, "mip {m}: {e}");
    }
}
