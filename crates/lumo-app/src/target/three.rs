//! three.js builds its own prefiltered map at runtime (`PMREMGenerator.
//! fromEquirectangular`, cube size = width / 4, 1024×512 the documented
//! sweet spot), so what helps it is the map itself, cleaned: `NAME.hdr`
//! (Radiance RGBE, which `HDRLoader`/`RGBELoader` read), NaN, ±Inf and
//! negative texels set to 0, turned to three's panorama convention —
//! `equirectUv`: u = atan2(z, x)/2π + ½ puts +X at the centre where lumo
//! puts −Z, a quarter turn of the columns (lumo_core::environment::
//! reorient::equirect_turned), so that world directions agree. With
//! `--extract`, `NAME.rest.hdr` is the map without its bright sources,
//! for a scene that adds them as lights from `NAME.lights.gltf`.

use super::files::FileSet;
use lumo_core::environment::reorient::equirect_turned;
use lumo_core::image::Image;
use std::path::{Path, PathBuf};

/// Quarter turns from lumo's panorama to three.js'.
pub const THREE_QUARTER_TURNS: i32 = 1;

pub(super) fn outputs(dir: &Path, name: &str) -> [PathBuf; 1] {
    [dir.join(format!("{name}.hdr"))]
}

pub(super) fn rest_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.rest.hdr"))
}

pub(super) fn encode(whole: &Image, rest: Option<&Image>, dir: &Path, name: &str) -> FileSet {
    let mut files = FileSet::default();
    let [path] = outputs(dir, name);
    files.add(
        path,
        lumo_io::hdr::encode_hdr(&equirect_turned(whole, THREE_QUARTER_TURNS)),
    );
    if let Some(rest) = rest {
        files.add(
            rest_path(dir, name),
            lumo_io::hdr::encode_hdr(&equirect_turned(rest, THREE_QUARTER_TURNS)),
        );
    }
    files
}
