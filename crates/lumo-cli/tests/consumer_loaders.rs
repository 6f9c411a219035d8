//! `lumo bake --target T` loaded by T's own loader, run as that consumer
//! runs it: Bevy's KTX2 loader on `--target bevy` (bevy_image 0.20.1,
//! `tests/consumers/bevy`); three.js' HDRLoader on `--target three` and
//! CesiumJS' KTX2 worker on `--target cesium` (Node.js,
//! `tests/consumers/load.mjs`);
//! Filament's KtxBundle, `ktx::createTexture` and IndirectLight on
//! `--target filament` (C++ against Debian's libfilament-dev, no-op
//! backend, `tests/consumers/filament_ktx.cpp`). What each loader produced
//! is compared with an independent reader of the same file (the `image`
//! crate's Radiance decoder, the `ktx2` crate's levels, a KTX 1.1 parser
//! from the specification).
//!
//! Needs `cargo build --manifest-path
//! crates/lumo-cli/tests/consumers/bevy/Cargo.toml`, Node.js and `npm ci
//! --prefix crates/lumo-cli/tests/consumers`
//! (three 0.188.0 and @cesium/engine 26.6.0, pinned by its lock file), and
//! a C++ compiler with `libfilament-dev`; `.ci/run` installs them. Without
//! them a test prints why and passes — except under `CI`, where that is a
//! failure.

mod common;

use common::{ktx1, ktx2_levels, lumo, ok, scratch, write_input};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The loaders' folder, or None (after saying why) where they cannot run.
fn loaders() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/consumers");
    let node = Command::new("node").arg("--version").output();
    let why = match node {
        Ok(o) if o.status.success() => {
            if dir.join("node_modules/three").is_dir() && dir.join("node_modules/@cesium/engine").is_dir() {
                return Some(dir);
            }
            format!(
                "no {}/node_modules: run `npm ci --prefix crates/lumo-cli/tests/consumers`",
                dir.display()
            )
        }
        _ => "no `node` on PATH (Node.js ≥ 18)".to_string(),
    };
    skip(&why);
    None
}

/// Say why a loader cannot run: a failure under CI, a line otherwise.
fn skip(why: &str) {
    assert!(
        std::env::var_os("CI").is_none(),
        "consumer loaders cannot run in CI: {why}"
    );
    eprintln!("consumer loaders skipped: {why}");
}

/// Bevy's loader as `tests/consumers/bevy` builds it, or None (after
/// saying why).
fn bevy_loader() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/consumers/bevy");
    let exe = dir.join("target/debug/bevy-ktx2-loader");
    if exe.is_file() {
        return Some(exe);
    }
    skip(&format!(
        "no {}: run `cargo build --manifest-path {}`",
        exe.display(),
        dir.join("Cargo.toml").display()
    ));
    None
}

const FILAMENT_INCLUDE: &str = "/usr/include/filament-1.9";

/// `tests/consumers/filament_ktx.cpp` built against Debian's
/// libfilament-dev (1.9.25) into the test's temp dir, or None (after
/// saying why).
fn filament_loader() -> Option<PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/consumers/filament_ktx.cpp");
    if !Path::new(FILAMENT_INCLUDE).join("image/KtxBundle.h").is_file() {
        skip("no Filament headers: install Debian's libfilament-dev");
        return None;
    }
    let exe = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("filament_ktx");
    let built = Command::new("c++")
        .args(["-std=c++17", "-O1", "-I", FILAMENT_INCLUDE])
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .args([
            "-lfilament",
            "-lfilament_image",
            "-lfilament_utils",
            "-lfilament_backend",
        ])
        .output();
    match built {
        Ok(o) if o.status.success() => Some(exe),
        Ok(o) => panic!(
            "{} does not build: {}",
            src.display(),
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => {
            skip(&format!("no C++ compiler (c++): {e}"));
            None
        }
    }
}

/// Run `load.mjs KIND FILE OUT`: its JSON summary (the texels are in OUT).
fn load(js: &Path, kind: &str, file: &Path, out: &Path) -> serde_json::Value {
    let o = Command::new("node")
        .arg(js.join("load.mjs"))
        .arg(kind)
        .arg(file)
        .arg(out)
        .output()
        .expect("run node");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{kind} on {}: {err}", file.display());
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{kind}: {e}: {}", String::from_utf8_lossy(&o.stdout)))
}

/// A scratch folder holding `env.hdr` baked with `--target T ARGS -o out`.
fn baked(target: &str, args: &[&str]) -> PathBuf {
    let dir = scratch(target);
    write_input(&dir);
    let mut a = vec!["bake", "env.hdr", "--target", target, "-q", "-o", "out"];
    a.extend_from_slice(args);
    ok(&lumo(&dir, &a));
    dir
}

#[test]
fn threes_hdr_loader_reads_the_three_target() {
    let Some(js) = loaders() else { return };
    let dir = baked("three", &[]);
    let file = dir.join("out/env.hdr");
    let meta = load(&js, "three-hdr", &file, &dir.join("three"));
    let spec = image::open(&file).unwrap().to_rgb32f();
    let (w, h) = spec.dimensions();
    assert_eq!(
        (meta["width"].as_u64(), meta["height"].as_u64()),
        (Some(w as u64), Some(h as u64))
    );
    assert_eq!(meta["type"], "float");
    // Rows top first, as in the file; three flips them at upload.
    assert_eq!(meta["flipY"], true);
    let texels: Vec<f32> = std::fs::read(dir.join("three/texels.f32"))
        .unwrap()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    assert_eq!(texels.len(), 4 * (w * h) as usize);
    // three decodes m · 2^(e − 128) / 255 (HDRLoader's RGBEByteToRGBFloat),
    // the Radiance format (and the image crate) m · 2^(e − 136): every
    // texel 256/255 (+0.39 %) of the specification's value, and nothing
    // else differs — rows, columns, channels, exponents.
    for (i, p) in spec.pixels().enumerate() {
        for c in 0..3 {
            let (got, want) = (texels[4 * i + c] as f64, p[c] as f64 * 256.0 / 255.0);
            assert!(
                (got - want).abs() <= 1e-6 * want,
                "texel {i} channel {c}: three {got}, spec×256/255 {want}"
            );
        }
        assert_eq!(texels[4 * i + 3], 1.0);
    }
}

#[test]
fn cesiums_ktx2_worker_reads_the_cesium_target() {
    let Some(js) = loaders() else { return };
    let dir = baked("cesium", &["--size", "32", "--samples", "64"]);
    let file = dir.join("out/env.ktx2");
    let meta = load(&js, "cesium-ktx2", &file, &dir.join("cesium"));
    let (header, levels) = ktx2_levels(&file);
    assert_eq!(header.supercompression_scheme, None, "Cesium reads no supercompression");
    let meta = meta.as_array().expect("one entry per level");
    assert_eq!(meta.len(), levels.len());
    // Cesium's names of the KTX2 faces, in file order: the GL cube targets
    // it uploads each to.
    let faces = [
        "positiveX",
        "negativeX",
        "positiveY",
        "negativeY",
        "positiveZ",
        "negativeZ",
    ];
    for (i, level) in levels.iter().enumerate() {
        let side = 32u64 >> i;
        let face_bytes = (side * side * 8) as usize;
        assert_eq!(level.len(), 6 * face_bytes, "level {i}");
        for (f, name) in faces.iter().enumerate() {
            let m = &meta[i][*name];
            assert_eq!(
                (m["width"].as_u64(), m["height"].as_u64()),
                (Some(side), Some(side)),
                "{i} {name}"
            );
            // GL_RGBA and HALF_FLOAT_OES: the RGBA16F texture Cesium makes.
            assert_eq!(
                (m["internalFormat"].as_u64(), m["datatype"].as_u64()),
                (Some(6408), Some(36193))
            );
            let got = std::fs::read(dir.join(format!("cesium/L{i}_{name}.bin"))).unwrap();
            assert!(
                got == level[f * face_bytes..(f + 1) * face_bytes],
                "level {i} face {name} differs"
            );
        }
    }
}

#[test]
fn filaments_ktx_loader_reads_the_filament_target() {
    let Some(exe) = filament_loader() else { return };
    let dir = baked("filament", &["--size", "64", "--samples", "64"]);
    let (ibl, sky) = (dir.join("out/env/env_ibl.ktx"), dir.join("out/env/env_skybox.ktx"));
    std::fs::create_dir_all(dir.join("filament")).unwrap();
    let o = Command::new(&exe)
        .arg(&ibl)
        .arg(&sky)
        .arg(dir.join("filament"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "Filament refused: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("filament/filament.json")).unwrap()).unwrap();
    // Filament's own mapping of the KTX header (KtxUtility.h) and its
    // IndirectLight built from the cube and the `sh` key.
    assert_eq!(meta["indirect_light"], true);
    for (name, file, levels) in [("ibl", &ibl, 3u64), ("skybox", &sky, 1)] {
        let m = &meta[name];
        assert_eq!(m["format"], "R11F_G11F_B10F", "{name}");
        assert_eq!(
            (m["data_format"].as_str(), m["type"].as_str()),
            (Some("RGB"), Some("UINT_10F_11F_11F_REV"))
        );
        assert_eq!(
            (m["cubemap"].as_bool(), m["compressed"].as_bool()),
            (Some(true), Some(false))
        );
        // 64² down to cmgen's 16² floor for the IBL; one level of sky.
        assert_eq!(
            (m["side"].as_u64(), m["levels"].as_u64()),
            (Some(64), Some(levels)),
            "{name}"
        );
        let (_, _, faces) = ktx1(file);
        assert_eq!(faces.len() as u64, levels);
        for (l, level) in faces.iter().enumerate() {
            let face_bytes = level.len() / 6;
            for f in 0..6 {
                let got = std::fs::read(dir.join(format!("filament/{name}_L{l}_F{f}.bin"))).unwrap();
                assert!(
                    got == level[f * face_bytes..(f + 1) * face_bytes],
                    "{name} level {l} face {f} differs"
                );
            }
        }
    }
    // The SH Filament parsed from the key are sh.txt's nine lines.
    let text = std::fs::read_to_string(dir.join("out/env/sh.txt")).unwrap();
    let want: Vec<f64> = text
        .lines()
        .flat_map(|l| {
            let inner = &l[l.find('(').unwrap() + 1..l.find(')').unwrap()];
            inner
                .split(',')
                .map(|v| v.trim().parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    let got: Vec<f64> = meta["sh"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()))
        .collect();
    assert_eq!((got.len(), want.len()), (27, 27));
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-6 * w.abs().max(1e-3),
            "SH {i}: Filament {g}, sh.txt {w}"
        );
    }
}

#[test]
fn bevys_ktx2_loader_reads_the_bevy_pair() {
    let Some(exe) = bevy_loader() else { return };
    for (format, bevy_format, args) in [
        ("rgb9e5", "Rgb9e5Ufloat", &["--size", "32", "--samples", "64"][..]),
        (
            "bc6h",
            "Bc6hRgbUfloat",
            &["--size", "32", "--samples", "64", "--format", "bc6h"][..],
        ),
    ] {
        let dir = baked("bevy", args);
        for (cube, side) in [("diffuse", 32u64), ("specular", 32)] {
            let file = dir.join(format!("out/env_{cube}_{format}_zstd.ktx2"));
            let out = dir.join(format!("bevy-{cube}"));
            let o = Command::new(&exe).arg(&file).arg(&out).output().unwrap();
            assert!(
                o.status.success(),
                "Bevy refused {}: {}",
                file.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("bevy.json")).unwrap()).unwrap();
            // The independent reading: the ktx2 crate's levels, inflated by
            // libzstd (Bevy inflates with ruzstd).
            let (header, levels) = ktx2_levels(&file);
            let want = levels.concat();
            let what = format!("{format} {cube}");
            assert_eq!(m["format"], bevy_format, "{what}");
            assert_eq!(
                (m["width"].as_u64(), m["height"].as_u64(), m["layers"].as_u64()),
                (Some(side), Some(side), Some(6)),
                "{what}"
            );
            assert_eq!(m["mips"].as_u64(), Some(header.level_count as u64), "{what}");
            // A cube view, data in wgpu's mip-major order, as uploaded.
            assert_eq!(
                (m["view"].as_str(), m["order"].as_str()),
                (Some("Cube"), Some("MipMajor")),
                "{what}"
            );
            let got = std::fs::read(out.join("bevy.bin")).unwrap();
            assert!(
                got == want,
                "{what}: Bevy's data ({} bytes) differs from the file's levels ({} bytes)",
                got.len(),
                want.len()
            );
        }
    }
}
