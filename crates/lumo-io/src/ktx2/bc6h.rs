//! BC6H faces (Microsoft's BC6H format, Vulkan `BC6H_UFLOAT_BLOCK`): the
//! block coder is the `block_compression` crate (a Rust port of Intel's
//! ISPC Texture Compressor kernel, the encoder most engines' tools use);
//! this file only lays a face out as 4×4 blocks and back.
//!
//! Why BC6H: it is the HDR format a desktop GPU samples without decoding
//! (1 byte per texel against rgb9e5's 4), which is what it takes to bring
//! Bevy's 256² specular chain plus its 32² diffuse cube under 0.5 MB
//! (docs/targets.md).

use block_compression::{decode::decode_block_bc6h_float, encode::compress_rgba16, BC6HSettings, CompressionVariant};
use glam::Vec3;
use half::f16;

use super::packed::f32_to_half_saturating;

/// The encoder's effort: Intel's "basic" profile (two refinement passes of
/// the one- and two-region modes). Measured on a 256² Bevy chain of a
/// 1024×512 map (docs/targets.md): "very fast" is several times quicker but
/// costs accuracy on the sharp mips; "slow" adds time for no figure the
/// prefilter's own error would show.
pub const BC6H_SETTINGS: BC6HSettings = BC6HSettings::basic();

/// Bytes of one 4×4 block.
const BLOCK_BYTES: usize = 16;

/// Encode an `n`×`n` face (rows top first) as ⌈n/4⌉² BC6H blocks, row of
/// blocks by row of blocks. Texels go through the half conversion the
/// other formats use (negatives and NaN → 0, saturating at 65504); a face
/// smaller than a block, or not a multiple of 4, is padded by repeating its
/// last row and column, so the padding never pulls a block's endpoints.
pub(super) fn encode_face(face: &[Vec3], n: usize, out: &mut Vec<u8>) {
    debug_assert_eq!(face.len(), n * n);
    let m = n.div_ceil(4) * 4;
    let mut rgba = vec![f16::ZERO; m * m * 4];
    for y in 0..m {
        for x in 0..m {
            let v = face[y.min(n - 1) * n + x.min(n - 1)];
            let t = &mut rgba[(y * m + x) * 4..][..4];
            t[0] = f32_to_half_saturating(v.x);
            t[1] = f32_to_half_saturating(v.y);
            t[2] = f32_to_half_saturating(v.z);
            t[3] = f16::ONE;
        }
    }
    let start = out.len();
    out.resize(start + (m / 4) * (m / 4) * BLOCK_BYTES, 0);
    // m is a multiple of 4 and the buffer holds every block: the crate's
    // two assertions hold by construction.
    compress_rgba16(
        CompressionVariant::BC6H(BC6H_SETTINGS),
        &rgba,
        &mut out[start..],
        m as u32,
        m as u32,
        (m * 4) as u32,
    );
}

/// Decode an `n`×`n` face from its ⌈n/4⌉² blocks (`bytes` holds exactly
/// those); `signed` for `BC6H_SFLOAT_BLOCK`. Texels beyond the face (the
/// padding of a small mip) are dropped.
pub(super) fn decode_face(bytes: &[u8], n: usize, signed: bool) -> Vec<Vec3> {
    let blocks = n.div_ceil(4);
    debug_assert_eq!(bytes.len(), blocks * blocks * BLOCK_BYTES);
    let mut face = vec![Vec3::ZERO; n * n];
    let mut texels = [0f32; 48];
    for (i, block) in bytes.chunks_exact(BLOCK_BYTES).enumerate() {
        let (bx, by) = (i % blocks, i / blocks);
        texels.fill(0.0);
        // A reserved mode leaves the block as given: zeros.
        decode_block_bc6h_float(block, &mut texels, 12, signed);
        for y in 0..4 {
            for x in 0..4 {
                let (fx, fy) = (bx * 4 + x, by * 4 + y);
                if fx < n && fy < n {
                    let t = &texels[y * 12 + x * 3..][..3];
                    face[fy * n + fx] = Vec3::new(t[0], t[1], t[2]);
                }
            }
        }
    }
    face
}
