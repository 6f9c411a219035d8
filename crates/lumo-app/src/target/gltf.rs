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
//! The sheen (KHR_materials_sheen) set beside it: `charlie/sheen.ktx2`,
//! the Charlie lobe prefiltered (lumo_core::bake::sheen; mip i of N at
//! sheen roughness i/(N − 1), min(size, 64)², ⌊log2⌋ levels),
//! `lut_charlie.png` (B = the lobe's directional albedo E(n·v, r), the
//! channel the viewer reads) and `lut_sheen_E.png` (R = the same E, for
//! the extension's albedo scaling). The GGX LUT's B channel is 0.

use super::files::FileSet;
use super::{chain_ktx2, diffuse_cube, Preset, Target};
use crate::bake::Baked;
use lumo_core::bake::{irradiance, sheen};
use lumo_core::environment::cube::{texel_dir, CubeLevel, CubeMap};
use lumo_core::glam::Vec3;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

pub(super) fn preset(base: Preset) -> Preset {
    Preset {
        mips: |size| Some((size.trailing_zeros() as usize).max(1)),
        irradiance_size: Some(64),
        lut_size: 128,
        ..base
    }
}

pub(super) fn outputs(dir: &Path, name: &str) -> [PathBuf; 6] {
    let d = dir.join(name);
    [
        d.join("lambertian").join("diffuse.ktx2"),
        d.join("ggx").join("specular.ktx2"),
        d.join("lut_ggx.png"),
        d.join("charlie").join("sheen.ktx2"),
        d.join("lut_charlie.png"),
        d.join("lut_sheen_E.png"),
    ]
}

/// Largest face of the sheen cube (its lobe is wide; 64² resolves it).
const SHEEN_SIZE: usize = 64;
/// Midpoint steps in cos θ of the sheen albedo (×2 in φ).
const SHEEN_ALBEDO_STEPS: usize = 32;

/// The Charlie-prefiltered cube of `base` (the unfiltered map), mip i of N
/// at sheen roughness i/(N − 1).
fn sheen_cube(base: &CubeLevel, size: usize) -> CubeMap {
    let n0 = size.clamp(2, SHEEN_SIZE);
    let mips = (n0.trailing_zeros() as usize).max(1);
    let src = CubeMap::with_mips(base.clone());
    let level = irradiance::source_level(&src.levels, sheen::SOURCE_SIZE).unwrap_or(base);
    let q = sheen::SheenQuadrature::new(level);
    let levels = (0..mips)
        .map(|m| {
            let n = (n0 >> m).max(1);
            let r = lumo_core::bake::roughness::roughness_for_mip(m, mips);
            let rows: Vec<Vec<Vec3>> = (0..6 * n)
                .into_par_iter()
                .map(|fy| (0..n).map(|x| q.apply(texel_dir(fy / n, x, fy % n, n), r)).collect())
                .collect();
            let mut it = rows.into_iter();
            CubeLevel::new(n, std::array::from_fn(|_| it.by_ref().take(n).flatten().collect()))
        })
        .collect();
    CubeMap { levels }
}

/// E(n·v, r) of the Charlie lobe on a `size`² grid (texel centres; row j
/// = roughness (j + ½)/size), and the two PNGs holding it.
fn sheen_luts(size: usize) -> Result<(Vec<u8>, Vec<u8>), String> {
    let n = size.max(1);
    let e: Vec<f32> = (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % n, k / n);
            sheen::albedo(
                (i as f32 + 0.5) / n as f32,
                (j as f32 + 0.5) / n as f32,
                SHEEN_ALBEDO_STEPS,
            )
        })
        .collect();
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let charlie: Vec<u8> = e.iter().flat_map(|&v| [0, 0, q(v)]).collect();
    let sheen_e: Vec<u8> = e.iter().flat_map(|&v| [q(v), 0, 0]).collect();
    let png = |rgb: &[u8]| lumo_io::png::encode_png_srgb8(n, n, rgb).map_err(|e| e.to_string());
    Ok((png(&charlie)?, png(&sheen_e)?))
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
    let [diffuse_path, specular_path, lut_path, sheen_path, charlie_path, sheen_e_path] = outputs(dir, name);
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
    let base = baked.specular.levels.first().ok_or("the bake has no levels")?;
    let sheen = sheen_cube(base, baked.specular.size());
    let meta = [(
        lumo_io::ktx2::KEY_FILTER,
        "Charlie sheen (KHR_materials_sheen, alpha = r^2), n = v = r, D N.L weighted quadrature; mip i of N at sheen roughness i/(N-1)",
    )];
    let s = lumo_io::ktx2::encode_ktx2_cube(&sheen, encoding, &meta).map_err(|e| e.to_string())?;
    files.add(sheen_path, s);
    let (charlie, sheen_e) = sheen_luts(baked.dfg.size)?;
    files.add(charlie_path, charlie);
    files.add(sheen_e_path, sheen_e);
    Ok(files)
}
