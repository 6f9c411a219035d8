//! The glTF ecosystem's prefiltered layout: what KhronosGroup's
//! glTF-IBL-Sampler writes (`lib.cpp`: mip i of N holds perceptual
//! roughness i/(N − 1), α = roughness², N = ⌊log2 size⌋ by default so the
//! chain stops at 2²; KTX2 R16G16B16A16_SFLOAT, uncompressed; the
//! Lambertian cube one level of E/π; the LUT an 8-bit RGB PNG with
//! x = n·v, y = roughness, row 0 = roughness 0, R = scale, G = bias) in the
//! folder layout of glTF-Sample-Environments (`lambertian/diffuse.ktx2`,
//! `ggx/specular.ktx2`, `lut_ggx.png`) that glTF viewers built on it load.
//! The glTF Sample Viewer samples `lod = roughness · (mipCount − 1)` and
//! applies no axis flip, so lumo's cube goes in as it is.
//!
//! Not yet written: the Charlie (sheen) cube and LUTs
//! (`charlie/sheen.ktx2`, `lut_charlie.png`, `lut_sheen_E.png`); the LUT's
//! B channel (Charlie) is 0.

use super::files::FileSet;
use super::{chain_ktx2, diffuse_cube, Preset, Target};
use crate::bake::Baked;
use std::path::{Path, PathBuf};

pub(super) fn preset(base: Preset) -> Preset {
    Preset {
        mips: |size| Some((size.trailing_zeros() as usize).max(1)),
        irradiance_size: Some(64),
        lut_size: 128,
        ..base
    }
}

pub(super) fn outputs(dir: &Path, name: &str) -> [PathBuf; 3] {
    let d = dir.join(name);
    [
        d.join("lambertian").join("diffuse.ktx2"),
        d.join("ggx").join("specular.ktx2"),
        d.join("lut_ggx.png"),
    ]
}

/// The DFG table as the sampler's PNG: 8-bit, R = scale, G = bias, B = 0.
pub(super) fn lut_png(lut: &lumo_core::bake::dfg::DfgLut) -> Result<Vec<u8>, String> {
    let n = lut.size;
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut rgb = Vec::with_capacity(3 * n * n);
    for j in 0..n {
        for i in 0..n {
            let t = lut.texel(i, j);
            rgb.extend_from_slice(&[q(t[0]), q(t[1]), 0]);
        }
    }
    lumo_io::png::encode_png_srgb8(n, n, &rgb).map_err(|e| e.to_string())
}

pub(super) fn encode(
    baked: &Baked,
    dir: &Path,
    name: &str,
    encoding: lumo_io::ktx2::Ktx2Encoding,
) -> Result<FileSet, String> {
    let [diffuse_path, specular_path, lut_path] = outputs(dir, name);
    let mut files = FileSet::default();
    let meta = [(lumo_io::ktx2::KEY_IRRADIANCE, lumo_io::ktx2::IRRADIANCE_DESCRIPTION)];
    let d = lumo_io::ktx2::encode_ktx2_cube(diffuse_cube(baked, Target::Gltf)?, encoding, &meta)
        .map_err(|e| e.to_string())?;
    files.add(diffuse_path, d);
    files.add(
        specular_path,
        chain_ktx2(&baked.specular, &baked.mapping, encoding, &[])?,
    );
    files.add(lut_path, lut_png(&baked.dfg)?);
    Ok(files)
}
