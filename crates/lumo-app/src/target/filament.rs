//! Filament's IBL as `cmgen -x DIR/NAME --format=ktx --size=S` writes it
//! and `filament::IndirectLight` / the samples' `IBL::loadFromKtx` load it
//! (google/filament tools/cmgen, libs/ktxreader `Ktx1Reader.cpp`,
//! shaders `surface_light_indirect.fs`; checked against Debian's cmgen
//! 1.9.25):
//!
//! - `NAME/NAME_ibl.ktx`: KTX 1.1 R11F_G11F_B10F (lumo_io::ktx1), the GGX
//!   chain from S² down to 16² (log2 S − 3 levels, cmgen's
//!   `--ibl-min-lod-size 16`), mip k of L holding perceptual roughness
//!   1 − √(1 − k/(L − 1)) (the shader reads lod = (L − 1)·r(2 − r)); key
//!   `sh`: the nine pre-scaled SH, one "r g b" line each;
//! - `NAME/NAME_skybox.ktx`: the unfiltered base cube, one level;
//! - `NAME/sh.txt`: the same nine numbers as cmgen prints them.
//!
//! Orientation: Filament samples cubes with world vectors in the GL cube
//! convention, lumo's, so the texels go in as they are. cmgen's own output
//! differs by half a turn about +Y (its panorama puts +Z at the centre,
//! lumo's −Z): a cmgen bake of the same .hdr is lumo's turned by
//! [`lumo_core::environment::reorient::AxisMap::HALF_TURN_Y`].

use super::files::FileSet;
use super::Preset;
use crate::bake::{Baked, MipMapping};
use lumo_core::environment::cube::CubeMap;
use std::path::{Path, PathBuf};

pub(super) fn preset(base: Preset) -> Preset {
    Preset {
        mips: |size| Some((size.trailing_zeros() as usize).saturating_sub(3).max(1)),
        mapping: MipMapping::Filament,
        encoding: lumo_io::ktx2::Ktx2Format::B10G11R11Ufloat.into(),
        fixed_format: true,
        no_zstd: true,
        ..base
    }
}

pub(super) fn outputs(dir: &Path, name: &str) -> [PathBuf; 3] {
    let d = dir.join(name);
    [
        d.join(format!("{name}_ibl.ktx")),
        d.join(format!("{name}_skybox.ktx")),
        d.join("sh.txt"),
    ]
}

const LABELS: [&str; 9] = ["L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22"];

/// The `sh` key's value: nine "r g b" lines.
pub(super) fn sh_key(c: &[lumo_core::glam::Vec3; 9]) -> String {
    c.iter().map(|v| format!("{} {} {}\n", v.x, v.y, v.z)).collect()
}

/// `sh.txt` as cmgen writes it (15 decimals, width 18).
pub(super) fn sh_txt(c: &[lumo_core::glam::Vec3; 9]) -> String {
    c.iter()
        .zip(LABELS)
        .map(|(v, l)| {
            format!(
                "({:18.15}, {:18.15}, {:18.15}); // {l}, irradiance, pre-scaled base\n",
                v.x, v.y, v.z
            )
        })
        .collect()
}

pub(super) fn encode(baked: &Baked, dir: &Path, name: &str) -> Result<FileSet, String> {
    let [ibl_path, skybox_path, sh_path] = outputs(dir, name);
    let c = baked.irradiance_sh.prescaled_irradiance_over_pi();
    let sh = sh_key(&c);
    let mut files = FileSet::default();
    let ibl = lumo_io::ktx1::encode_ktx1_cube(&baked.specular, &[("sh", &sh)]).map_err(|e| e.to_string())?;
    files.add(ibl_path, ibl);
    let base = baked.specular.levels.first().ok_or("the bake has no levels")?.clone();
    let skybox = lumo_io::ktx1::encode_ktx1_cube(&CubeMap { levels: vec![base] }, &[]).map_err(|e| e.to_string())?;
    files.add(skybox_path, skybox);
    files.add(sh_path, sh_txt(&c).into_bytes());
    Ok(files)
}
