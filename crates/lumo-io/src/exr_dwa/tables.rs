//! The fixed tables of the DWA lossy path: the zig-zag scan order and the
//! nonlinear → linear half-float transfer lookup.

use half::f16;
use std::sync::OnceLock;

/// `ZIGZAG[i]` is the row-major position (row * 8 + column) of the `i`-th
/// coefficient in DWA's zig-zag scan, the same order as JPEG.
pub(crate) const ZIGZAG: [usize; 64] = [
    0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5, 12, 19, 26, 33, 40, 48, 41, 34, 27, 20, 13, 6, 7, 14, 21,
    28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51, 58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54,
    47, 55, 62, 63,
];

/// Map one nonlinear half value (as bits) to its linear-light half value.
///
/// The DWA encoder stores lossy channels in a perceptual space: `x^(1/2.2)`
/// for |x| <= 1 and a log curve above, blended smoothly at 1. Decoding
/// inverts that: `|y|^2.2` for |y| <= 1, `(e^2.2)^(|y| - 1)` above; sign is
/// kept and Inf/NaN inputs map to 0. The arithmetic is done in f32 exactly as
/// OpenEXR's table generator does it, so the table matches its
/// `dwaCompressorToLinear` bit for bit.
fn to_linear_bits(bits: u16) -> u16 {
    if bits == 0 || bits & 0x7c00 == 0x7c00 {
        return 0;
    }
    let h = f16::from_bits(bits).to_f32();
    let sign = if h < 0.0 { -1.0f32 } else { 1.0f32 };
    let mag = h.abs();
    // e^2.2 computed in double and rounded to float, as the generator does,
    // from its truncated literal for e (which the table depends on).
    #[allow(clippy::approx_constant)]
    let log_base = 2.718_281_8_f64.powf(2.2) as f32;
    let linear = if mag <= 1.0 {
        sign * mag.powf(2.2f32)
    } else {
        sign * log_base.powf(mag - 1.0)
    };
    f16::from_f32(linear).to_bits()
}

/// The full 65536-entry nonlinear → linear table, built once on first use.
pub(crate) fn to_linear_table() -> &'static [u16] {
    static TABLE: OnceLock<Vec<u16>> = OnceLock::new();
    TABLE.get_or_init(|| (0..=u16::MAX).map(to_linear_bits).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zigzag_is_a_permutation() {
        let mut seen = [false; 64];
        for &i in &ZIGZAG {
            assert!(!seen[i]);
            seen[i] = true;
        }
    }

    #[test]
    fn to_linear_fixed_points() {
        let t = to_linear_table();
        assert_eq!(t[0x3c00], 0x3c00); // 1.0 -> 1.0
        assert_eq!(t[0xbc00], 0xbc00); // -1.0 -> -1.0
        assert_eq!(t[0x8000], 0x0000); // -0 -> +0
        assert_eq!(t[0x7c00], 0); // inf -> 0
        assert_eq!(t[0x7e00], 0); // NaN -> 0
        assert_eq!(t[0x3800], 0x32f7); // 0.5 -> 0.5^2.2
        assert_eq!(t[0x4400], 0x61be); // 4.0 -> e^6.6
        assert_eq!(t[0x4c00], 0x7c00); // 16.0 overflows to +inf
    }

    /// FNV-1a over the 65536 entries of libOpenEXR 3.1's compiled-in
    /// `dwaCompressorToLinear` (extracted from the shared library).
    #[test]
    fn to_linear_matches_openexr_table() {
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for &v in to_linear_table() {
            hash ^= u64::from(v);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
        assert_eq!(hash, 0x7320_3539_c90e_e08d);
    }
}
