//! One entry point per loader, taking untrusted bytes: what the fuzz
//! targets (`fuzz/fuzz_targets/*.rs`, libFuzzer) call, and what the stable
//! regression test (`tests/fuzz_corpus.rs`) replays over the seed corpora
//! and every input a fuzzer ever found.
//!
//! Each entry decodes as the CLI does and, when the decode succeeds,
//! asserts what the loader promises ([`crate::limits`]): sizes within the
//! bounds, buffers as long as their sizes say, indices inside their
//! vertices. An error is a correct answer to a bad file; a panic, a hang or
//! an allocation past the limits is a bug the fuzzer reports.

use crate::limits::{MAX_LIGHTS, MAX_SIDE, MAX_TEXELS, MAX_TRIANGLES};
use glam::Mat4;
use lumo_core::environment::cube::CubeMap;
use lumo_core::image::Image;
use std::path::Path;

/// A loader under test: its name (the fuzz target's and the corpus
/// folder's) and its entry point.
pub struct Target {
    pub name: &'static str,
    pub run: fn(&[u8]) -> Result<(), String>,
}

/// Every loader, by the fuzz target's name.
pub const TARGETS: [Target; 9] = [
    Target { name: "hdr", run: hdr },
    Target { name: "exr", run: exr },
    Target {
        name: "ktx2",
        run: ktx2,
    },
    Target {
        name: "ktx1",
        run: ktx1,
    },
    Target {
        name: "png_mask",
        run: png_mask,
    },
    Target {
        name: "scene_toml",
        run: scene_toml,
    },
    Target {
        name: "sh_json",
        run: sh_json,
    },
    Target {
        name: "lights_json",
        run: lights_json,
    },
    Target {
        name: "gltf",
        run: gltf,
    },
];

/// The name errors carry (no file behind the bytes).
const NAME: &str = "fuzz-input";
/// Where a scene's or model's relative paths point: a folder that does
/// not exist, so the bytes alone are tested.
const NO_FOLDER: &str = "/nonexistent-lumo-fuzz";

fn image(i: &Image) {
    assert!(i.width >= 1 && i.height >= 1 && i.width <= MAX_SIDE && i.height <= MAX_SIDE);
    assert!(i.width * i.height <= MAX_TEXELS);
    assert_eq!(i.pixels.len(), i.width * i.height);
}

fn cube(c: &CubeMap) {
    assert!(!c.levels.is_empty());
    let size = c.levels[0].size;
    assert!(size >= 1 && size * size <= MAX_TEXELS);
    for (k, l) in c.levels.iter().enumerate() {
        assert_eq!(l.size, (size >> k).max(1), "level {k}");
        for f in &l.faces {
            assert_eq!(f.len(), l.size * l.size);
        }
    }
}

/// Radiance `.hdr`.
pub fn hdr(bytes: &[u8]) -> Result<(), String> {
    let i = crate::hdr::decode_hdr(bytes, Path::new(NAME)).map_err(|e| e.to_string())?;
    image(&i);
    // RGBE holds non-negative radiance, never NaN; dividing a tiny
    // EXPOSURE out may overflow to +Inf, which the environment loader
    // zeroes and counts like any Inf texel (found by the fuzzer:
    // regressions/hdr/ok_exposure_overflow.hdr).
    assert!(i.pixels.iter().all(|p| p.cmpge(glam::Vec3::ZERO).all()));
    Ok(())
}

/// OpenEXR, DWAA/DWAB included.
pub fn exr(bytes: &[u8]) -> Result<(), String> {
    let i = crate::exr::decode_exr(bytes, Path::new(NAME)).map_err(|e| e.to_string())?;
    image(&i);
    Ok(())
}

/// KTX2 cube maps (lumo's bundles and the engine targets').
pub fn ktx2(bytes: &[u8]) -> Result<(), String> {
    let (c, _) = crate::ktx2::decode_ktx2_cube(bytes, Path::new(NAME)).map_err(|e| e.to_string())?;
    cube(&c);
    Ok(())
}

/// KTX 1.1 cube maps (Filament's cmgen).
pub fn ktx1(bytes: &[u8]) -> Result<(), String> {
    let (c, _) = crate::ktx1::decode_ktx1_cube(bytes)?;
    cube(&c);
    Ok(())
}

/// PNG roughness masks.
pub fn png_mask(bytes: &[u8]) -> Result<(), String> {
    let (w, h, v) = crate::png::decode_png_luma(bytes, Path::new(NAME)).map_err(|e| e.to_string())?;
    assert!(w * h <= MAX_TEXELS);
    assert_eq!(v.len(), w * h);
    assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
    Ok(())
}

/// Scene TOML (models and maps it names are looked for in a folder that
/// does not exist).
pub fn scene_toml(bytes: &[u8]) -> Result<(), String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8".to_string())?;
    let path = Path::new(NO_FOLDER).join("scene.toml");
    let s = crate::scene::parse_scene(text, &path).map_err(|e| e.to_string())?;
    assert!(s.width >= 1 && s.height >= 1);
    assert!(s.width <= crate::limits::MAX_RENDER_SIDE && s.height <= crate::limits::MAX_RENDER_SIDE);
    for sphere in &s.spheres {
        assert!(sphere.material < s.materials.len());
    }
    Ok(())
}

/// A bundle's `.sh.json`.
pub fn sh_json(bytes: &[u8]) -> Result<(), String> {
    let sh = crate::sh_json::decode_sh_json(bytes)?;
    assert!(sh.coeffs.iter().all(|c| c.is_finite()));
    Ok(())
}

/// A bundle's `.lights.json`.
pub fn lights_json(bytes: &[u8]) -> Result<(), String> {
    let lights = crate::lights_json::decode_lights_json(bytes)?;
    assert!(lights.len() <= MAX_LIGHTS);
    for l in &lights {
        assert!(l.direction.is_finite() && l.radiance.is_finite() && l.one_minus_cos.is_finite());
    }
    Ok(())
}

/// glTF 2.0, `.gltf` JSON or `.glb` (buffers and images embedded or
/// `data:` URIs; a file URI names nothing).
pub fn gltf(bytes: &[u8]) -> Result<(), String> {
    let m = crate::gltf::decode_model(bytes, Path::new(NO_FOLDER), Mat4::IDENTITY)?;
    let mut triangles = 0;
    for mesh in &m.meshes {
        let n = mesh.positions.len();
        triangles += mesh.indices.len();
        assert!(mesh.indices.iter().flatten().all(|&i| (i as usize) < n));
        assert_eq!(mesh.normals.len(), n);
        assert!(mesh.material < m.materials.len());
    }
    assert!(triangles <= MAX_TRIANGLES);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_target_refuses_empty_input_without_panicking() {
        for t in &TARGETS {
            assert!((t.run)(b"").is_err(), "{}", t.name);
        }
    }
}
