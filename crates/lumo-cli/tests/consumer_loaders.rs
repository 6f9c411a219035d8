//! `lumo bake --target T` loaded by T's own loader, run as that consumer
//! runs it (Node.js, `tests/consumers/load.mjs`): three.js' HDRLoader on
//! `--target three`, CesiumJS' KTX2 worker on `--target cesium`. What each
//! loader produced is compared with an independent reader of the same file
//! (the `image` crate's Radiance decoder, the `ktx2` crate's levels).
//!
//! Needs Node.js and `npm ci --prefix crates/lumo-cli/tests/consumers`
//! (three 0.188.0 and @cesium/engine 26.6.0, pinned by its lock file);
//! `.ci/run` does both. Without them each test prints why and passes —
//! except under `CI`, where that is a failure.

mod common;

use common::{lumo, ok, scratch, write_input};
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
    assert!(
        std::env::var_os("CI").is_none(),
        "consumer loaders cannot run in CI: {why}"
    );
    eprintln!("consumer loaders skipped: {why}");
    None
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

#[test]
fn threes_hdr_loader_reads_the_three_target() {
    let Some(js) = loaders() else { return };
    let dir = scratch("three");
    write_input(&dir);
    ok(&lumo(
        &dir,
        &["bake", "env.hdr", "--target", "three", "-q", "-o", "out"],
    ));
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
    let dir = scratch("cesium");
    write_input(&dir);
    let args = [
        "bake",
        "env.hdr",
        "--target",
        "cesium",
        "--size",
        "32",
        "--samples",
        "64",
        "-q",
        "-o",
        "out",
    ];
    ok(&lumo(&dir, &args));
    let file = dir.join("out/env.ktx2");
    let meta = load(&js, "cesium-ktx2", &file, &dir.join("cesium"));
    let bytes = std::fs::read(&file).unwrap();
    let reader = ktx2::Reader::new(&bytes[..]).unwrap();
    assert_eq!(
        reader.header().supercompression_scheme,
        None,
        "Cesium reads no supercompression"
    );
    let levels: Vec<&[u8]> = reader.levels().map(|l| l.data).collect();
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
