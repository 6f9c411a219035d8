//! The LOSSY_DCT scheme: un-RLE the AC coefficients, inverse DCT each 8x8
//! block, undo the colour transform for R/G/B triplets, round to half and map
//! the nonlinear values back to linear light.

use super::dct::{csc709_inverse, idct_8x8, idct_dc_only};
use super::tables::ZIGZAG;
use half::f16;

/// AC run-length codes: `0xff00` ends the block, `0xffNN` skips NN zeros.
const AC_END_OF_BLOCK: u16 = 0xff00;

/// Reader over the packed AC values shared by all lossy channels of a block.
pub(crate) struct AcCursor<'a> {
    pub values: &'a [u16],
    pub pos: usize,
}

impl AcCursor<'_> {
    /// Fill `zig[1..64]` (zig-zag order) from the stream; returns the index
    /// of the last non-zero coefficient (0 means "DC only").
    fn un_rle(&mut self, zig: &mut [u16; 64]) -> Result<usize, String> {
        let mut comp = 1;
        let mut last_non_zero = 0;
        while comp < 64 {
            let v = *self
                .values
                .get(self.pos)
                .ok_or_else(|| "AC stream ends early".to_string())?;
            self.pos += 1;
            if v == AC_END_OF_BLOCK {
                break;
            } else if v >> 8 == 0xff {
                comp += usize::from(v & 0xff);
            } else {
                zig[comp] = v;
                last_non_zero = comp;
                comp += 1;
            }
        }
        Ok(last_non_zero)
    }
}

/// Decode one lossy group (a single channel, or an R,G,B triplet when
/// `dc.len()` holds three planes) of `width` x `height` samples.
///
/// `dc` holds one DC value per 8x8 block and component, plane after plane;
/// `lut` maps the decoded nonlinear halves to linear ones (`None` for
/// channels stored linearly). Returns the half bits of each component.
pub(crate) fn decode_group(
    width: usize,
    height: usize,
    components: usize,
    ac: &mut AcCursor,
    dc: &[u16],
    lut: Option<&[u16]>,
) -> Result<Vec<Vec<u16>>, String> {
    let blocks_x = width.div_ceil(8);
    let blocks_y = height.div_ceil(8);
    let blocks = blocks_x * blocks_y;
    if dc.len() < components * blocks {
        return Err("DC stream ends early".into());
    }
    let mut out = vec![vec![0u16; width * height]; components];
    let mut data = [[0.0f32; 64]; 3];

    for by in 0..blocks_y {
        let rows = (height - by * 8).min(8);
        for bx in 0..blocks_x {
            let cols = (width - bx * 8).min(8);
            for (c, block) in data.iter_mut().enumerate().take(components) {
                let mut zig = [0u16; 64];
                zig[0] = dc[c * blocks + by * blocks_x + bx];
                if ac.un_rle(&mut zig)? == 0 {
                    block.fill(idct_dc_only(f16::from_bits(zig[0]).to_f32()));
                } else {
                    for (i, &bits) in zig.iter().enumerate() {
                        block[ZIGZAG[i]] = f16::from_bits(bits).to_f32();
                    }
                    idct_8x8(block);
                }
            }
            if components == 3 {
                let [y, cb, cr] = &mut data;
                for i in 0..64 {
                    csc709_inverse(&mut y[i], &mut cb[i], &mut cr[i]);
                }
            }
            for (c, block) in data.iter().enumerate().take(components) {
                let plane = &mut out[c];
                for y in 0..rows {
                    let row = (by * 8 + y) * width + bx * 8;
                    for x in 0..cols {
                        let bits = f16::from_f32(block[y * 8 + x]).to_bits();
                        plane[row + x] = match lut {
                            Some(t) => t[usize::from(bits)],
                            None => bits,
                        };
                    }
                }
            }
        }
    }
    Ok(out)
}
