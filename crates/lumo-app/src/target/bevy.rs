//! Bevy's `EnvironmentMapLight` (bevy_light `probe.rs`, bevy_pbr
//! `environment_map.wgsl`, bevy 0.20-dev, 2026-08):
//!
//! - `diffuse_map`: sampled at LOD 0 along the normal and multiplied by the
//!   diffuse colour alone, so it holds E/π (glTF-IBL-Sampler's Lambertian
//!   cube); Bevy's own assets are 32² rgb9e5 + zstd, one level.
//! - `specular_map`: mip = perceptual roughness × (levels − 1), linear, any
//!   level count (Bevy's runtime filter writes the full chain).
//! - Both are looked up at (x, y, −z) ("cube maps are left-handed"), so the
//!   texel at c holds lumo's radiance from (c.x, c.y, −c.z).
//! - Loader (bevy_image `ktx2.rs`): vkFormat 97/109/122/123 as they are,
//!   Zstandard supercompression by default, faceCount 6 → a cube view; a
//!   valid DFD is required (the `ktx2` crate parses it).
//! - Units: texel × `intensity` = cd/m²; `intensity` defaults to 0, so set
//!   it (1.0 shows the map's values as nits).
//!
//! Files: `NAME_diffuse_{fmt}.ktx2` and `NAME_specular_{fmt}.ktx2`, the
//! names of Bevy's shipped assets (`pisa_diffuse_rgb9e5_zstd.ktx2`).

use super::files::FileSet;
use super::{chain_ktx2, diffuse_cube, Preset, Target};
use crate::bake::Baked;
use lumo_core::environment::reorient::{remap_cube, AxisMap};
use lumo_io::ktx2::{Ktx2Encoding, Ktx2Format, DEFAULT_ZSTD_LEVEL};
use std::path::{Path, PathBuf};

/// KTX2 key saying which frame the texels are in.
const FRAME: (&str, &str) = (
    "lumo.frame",
    "bevy: the texel at direction (x, y, z) holds the radiance from world direction (x, y, -z)",
);

pub(super) fn preset(base: Preset) -> Preset {
    Preset {
        encoding: Ktx2Encoding {
            format: Ktx2Format::E5B9G9R9Ufloat,
            zstd_level: Some(DEFAULT_ZSTD_LEVEL),
        },
        irradiance_size: Some(32),
        ..base
    }
}

/// `rgb9e5_zstd`, `rgba16f`, …: the format part of Bevy's asset names.
fn tag(encoding: Ktx2Encoding) -> String {
    let f = encoding.format.name();
    match encoding.zstd_level {
        Some(_) => format!("{f}_zstd"),
        None => f.to_string(),
    }
}

pub(super) fn paths(dir: &Path, name: &str, encoding: Ktx2Encoding) -> [PathBuf; 2] {
    let t = tag(encoding);
    [
        dir.join(format!("{name}_diffuse_{t}.ktx2")),
        dir.join(format!("{name}_specular_{t}.ktx2")),
    ]
}

pub(super) fn encode(baked: &Baked, dir: &Path, name: &str, encoding: Ktx2Encoding) -> Result<FileSet, String> {
    let [diffuse_path, specular_path] = paths(dir, name, encoding);
    let diffuse = remap_cube(diffuse_cube(baked, Target::Bevy)?, AxisMap::NEGATE_Z);
    let specular = remap_cube(&baked.specular, AxisMap::NEGATE_Z);
    let mut files = FileSet::default();
    let meta = [
        FRAME,
        (lumo_io::ktx2::KEY_IRRADIANCE, lumo_io::ktx2::IRRADIANCE_DESCRIPTION),
    ];
    let d = lumo_io::ktx2::encode_ktx2_cube(&diffuse, encoding, &meta).map_err(|e| e.to_string())?;
    files.add(diffuse_path, d);
    files.add(
        specular_path,
        chain_ktx2(&specular, &baked.mapping, encoding, &[FRAME])?,
    );
    Ok(files)
}
