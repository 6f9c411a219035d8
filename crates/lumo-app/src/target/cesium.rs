//! CesiumJS `ImageBasedLighting` (packages/engine Source/Scene
//! `ImageBasedLighting.js`, shader builtin `czm_sphericalHarmonics`):
//!
//! - `specularEnvironmentMaps`: the URL of a KTX2 cube with its mips,
//!   uncompressed R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT (its
//!   uncompressed path reads level data raw: no Zstandard), lod =
//!   roughness × (levels − 1), linear;
//! - `sphericalHarmonicCoefficients`: nine Cartesian3 in the order L00,
//!   L1−1, L10, L11, L2−2, L2−1, L20, L21, L22 — Filament's pre-scaled
//!   E/π numbers (Cesium's docs: take them from cmgen), evaluated by the
//!   same polynomial.
//!
//! Files: `NAME.ktx2` and `NAME.cesium.json`, the options object ready for
//! `new Cesium.ImageBasedLighting({ specularEnvironmentMaps,
//! sphericalHarmonicCoefficients: coeffs.map(c => new Cesium.Cartesian3(...c)) })`.
//! The cube's frame is Cesium's model frame after its y-up → z-up
//! conversion (+Y up, right-handed, as lumo's), so texels go in as they are.

use super::files::FileSet;
use super::{chain_ktx2, Preset};
use crate::bake::Baked;
use std::path::{Path, PathBuf};

pub(super) fn preset(base: Preset) -> Preset {
    Preset { no_zstd: true, ..base }
}

pub(super) fn outputs(dir: &Path, name: &str) -> [PathBuf; 2] {
    [
        dir.join(format!("{name}.ktx2")),
        dir.join(format!("{name}.cesium.json")),
    ]
}

pub(super) fn options_json(ktx2_name: &str, c: &[lumo_core::glam::Vec3; 9]) -> String {
    let coeffs: Vec<[f32; 3]> = c.iter().map(|v| v.to_array()).collect();
    let v = serde_json::json!({
        "specularEnvironmentMaps": ktx2_name,
        "sphericalHarmonicCoefficients": coeffs,
        "note": "sphericalHarmonicCoefficients: L00, L1-1, L10, L11, L2-2, L2-1, L20, L21, L22, pre-scaled E/pi (Filament's convention)",
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

pub(super) fn encode(
    baked: &Baked,
    dir: &Path,
    name: &str,
    encoding: lumo_io::ktx2::Ktx2Encoding,
) -> Result<FileSet, String> {
    let [ktx2_path, json_path] = outputs(dir, name);
    let mut files = FileSet::default();
    files.add(ktx2_path, chain_ktx2(&baked.specular, &baked.mapping, encoding, &[])?);
    let c = baked.irradiance_sh.prescaled_irradiance_over_pi();
    files.add(json_path, options_json(&format!("{name}.ktx2"), &c).into_bytes());
    Ok(files)
}
