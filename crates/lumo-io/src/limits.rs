//! The limit policy of every loader, in one place (docs/reliability.md).
//!
//! lumo reads files it did not write: HDRIs from the web, models from any
//! exporter, bundles from other machines. A file may declare anything — a
//! 100000×100000 image in a 60-byte header, a 2 GB buffer backed by 10 KB,
//! a node graph that refers to itself — so every size a file declares is
//! checked against the bounds below *before* anything of that size is
//! allocated, and where the format allows, against the file's real length.
//! The aim, held by the fuzz targets (`fuzz/`, run with `-rss_limit_mb=4096
//! -timeout=10`): for any input file of at most 100 MB, at most 4 GiB of
//! memory and 10 s of time, and a one-line error naming the file and the
//! limit when a bound is hit.
//!
//! Why these values: [`MAX_TEXELS`] is a 16k HDRI (16384×8192, the largest
//! size the big CC0 libraries publish) and costs 1.5 GiB as linear RGB;
//! [`MAX_DECODED_BYTES`] keeps one file's decoded data, with the decoder's
//! own buffers, under 4 GiB; a model's triangles and textures share one
//! [`Budget`] of that size.

use std::path::Path;

/// Largest file read whole: an image, a model, a buffer beside a model.
pub const MAX_INPUT_BYTES: u64 = 1 << 31;
/// Largest scene description (TOML) read.
pub const MAX_TEXT_BYTES: u64 = 16 << 20;
/// Largest `.sh.json` / `.lights.json` read (a few hundred bytes are real).
pub const MAX_JSON_BYTES: usize = 1 << 20;
/// Largest width or height of any decoded image.
pub const MAX_SIDE: usize = 32768;
/// Largest texel count (width·height) of any decoded image: 16384×8192.
pub const MAX_TEXELS: usize = 1 << 27;
/// Memory one file's decoded data may take, the decoder's own buffers
/// included (estimated from the declared sizes before decoding).
pub const MAX_DECODED_BYTES: u64 = 3 << 30;
/// Largest side of a rendered image (scene files, `--width`, `--height`).
pub const MAX_RENDER_SIDE: usize = 16384;
/// Most cap lights in a `.lights.json`.
pub const MAX_LIGHTS: usize = 256;
/// Most samples (width·height·channels) a DWA-compressed EXR may declare.
pub const MAX_DWA_SAMPLES: usize = 1 << 30;
/// Deepest glTF node hierarchy walked.
pub const MAX_NODE_DEPTH: usize = 256;
/// Most root-to-node paths of a glTF scene (instancing multiplies them).
pub const MAX_NODE_VISITS: usize = 1 << 20;
/// Most triangles of a glTF model, instances included.
pub const MAX_TRIANGLES: usize = 1 << 24;
/// Largest side of a glTF texture.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Most texels of all a glTF model's textures together.
pub const MAX_MODEL_TEXELS: u64 = 1 << 27;

/// Bytes a model's vertex takes once loaded (position, normal, tangent,
/// two uv sets: lumo_core's `TriangleMesh`).
pub const VERTEX_BYTES: u64 = 12 + 12 + 16 + 8 + 8;
/// Bytes a texel of a model's texture takes once loaded (RGBA f32 and its
/// box mip chain, 4/3 of the level).
pub const TEXTURE_TEXEL_BYTES: u64 = 16 * 4 / 3;

/// Reject absurd image sizes before anything is allocated for them.
pub fn check_dimensions(width: usize, height: usize) -> Result<(), String> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE || width.saturating_mul(height) > MAX_TEXELS {
        Err(format!(
            "absurd dimensions {width}x{height} (each side must be 1..={MAX_SIDE} \
             and width*height at most 2^27)"
        ))
    } else {
        Ok(())
    }
}

/// Reject a decode whose estimated memory exceeds [`MAX_DECODED_BYTES`].
pub fn check_decoded(what: &str, bytes: u64) -> Result<(), String> {
    if bytes > MAX_DECODED_BYTES {
        Err(format!(
            "{what} would take {} MiB once decoded (at most {} MiB)",
            bytes >> 20,
            MAX_DECODED_BYTES >> 20
        ))
    } else {
        Ok(())
    }
}

/// Read a file of at most `max` bytes, its size checked before reading.
/// Errors begin with the path.
pub fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.len() > max {
        return Err(format!(
            "{}: {} bytes, more than the {max} lumo reads",
            path.display(),
            meta.len()
        ));
    }
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Memory one load may still take: a model's triangles and textures are
/// charged here before they are read or decoded.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    left: u64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            left: MAX_DECODED_BYTES,
        }
    }
}

impl Budget {
    /// Take `bytes` for `what`, or say why not.
    pub fn charge(&mut self, bytes: u64, what: &str) -> Result<(), String> {
        match self.left.checked_sub(bytes) {
            Some(left) => {
                self.left = left;
                Ok(())
            }
            None => Err(format!(
                "{what} would take the model past {} MiB of memory",
                MAX_DECODED_BYTES >> 20
            )),
        }
    }

    /// What is left, in bytes.
    pub fn left(&self) -> u64 {
        self.left
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimensions_are_bounded_per_side_and_in_total() {
        assert!(check_dimensions(16384, 8192).is_ok());
        assert!(check_dimensions(16384, 8193).is_err());
        assert!(check_dimensions(MAX_SIDE + 1, 1).is_err());
        assert!(check_dimensions(0, 1).is_err());
        assert!(check_dimensions(100_000, 100_000)
            .unwrap_err()
            .contains("100000x100000"));
    }

    #[test]
    fn a_budget_refuses_what_it_cannot_hold_and_keeps_what_it_had() {
        let mut b = Budget::default();
        assert!(b.charge(MAX_DECODED_BYTES - 10, "a").is_ok());
        let e = b.charge(11, "texture 3").unwrap_err();
        assert!(e.contains("texture 3"), "{e}");
        assert_eq!(b.left(), 10);
        assert!(b.charge(10, "b").is_ok());
        assert_eq!(b.left(), 0);
    }

    #[test]
    fn the_largest_image_fits_the_decoded_budget() {
        // A 16k HDRI as linear RGB plus the decoder's RGBE buffer.
        assert!(check_decoded("x", MAX_TEXELS as u64 * (12 + 4)).is_ok());
    }
}
