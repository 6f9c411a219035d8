//! What every CLI test binary shares: running the built `lumo` in a
//! folder, and a fresh scratch folder per test.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the built `lumo` with `args` in `dir`.
pub fn lumo(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumo"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .expect("run lumo")
}

/// An empty folder `<test binary>-<name>` under the target's temp dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{}-{name}", env!("CARGO_CRATE_NAME")));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `o` succeeded (else fail with its stderr).
pub fn ok(o: &Output) {
    assert!(o.status.success(), "lumo failed: {}", stderr(o));
}

/// `dir/env.hdr`, a 128×64 equirect: a smooth sky with distinct colours per
/// direction (so a wrong reflection or turn shows), values exact in RGBE
/// (k/16).
pub fn write_input(dir: &Path) {
    use lumo_core::glam::Vec3;
    let (w, h) = (128, 64);
    let mut px = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let q = |c: f32| (c * 16.0).round() / 16.0;
            px.push(Vec3::new(
                q(0.5 + 1.5 * u),
                q(2.0 - 1.5 * v),
                q(0.25 + (std::f32::consts::TAU * u).sin().abs()),
            ));
        }
    }
    let image = lumo_core::image::Image::from_pixels(w, h, px).unwrap();
    lumo_io::hdr::write_hdr(&dir.join("env.hdr"), &image).unwrap();
}
