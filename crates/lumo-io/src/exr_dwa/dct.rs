//! Inverse 8x8 DCT and inverse Y'CbCr → R'G'B' transform of the DWA decoder.
//!
//! Results are rounded to half precision afterwards, so the order of the f32
//! operations matters for bit-exactness at rounding boundaries. The
//! operation order here mirrors the order of OpenEXR's AVX code path (the one
//! it uses on current x86-64 CPUs), which makes the output bit-identical to
//! libOpenEXR on such machines. (OpenEXR's SSE2 and scalar paths order the
//! sums differently and can differ from each other by one half ULP.)

const A: f32 = 3.535536e-01; // 0.5 * cos(pi / 4)
const B: f32 = 4.903927e-01; // 0.5 * cos(pi / 16)
const C: f32 = 4.619398e-01; // 0.5 * cos(pi / 8)
const D: f32 = 4.157349e-01; // 0.5 * cos(3 pi / 16)
const E: f32 = 2.777855e-01; // 0.5 * cos(5 pi / 16)
const F: f32 = 1.913422e-01; // 0.5 * cos(3 pi / 8)
const G: f32 = 9.754573e-02; // 0.5 * cos(7 pi / 16)

/// A block whose AC coefficients are all zero decodes to a constant.
#[inline]
pub(crate) fn idct_dc_only(dc: f32) -> f32 {
    dc * A * A
}

/// One 1D inverse DCT pass on 8 values, summed in OpenEXR's row-pass order:
/// each output is `(x0*m0 + x2*m1) + (x4*m2 + x6*m3)` for the even part and
/// the same pattern on the odd inputs.
#[inline]
fn idct_row(x: &mut [f32; 8]) {
    const M1: [[f32; 4]; 4] = [[A, A, A, A], [C, F, -F, -C], [A, -A, -A, A], [F, -C, C, -F]];
    const M2: [[f32; 4]; 4] = [[B, D, E, G], [D, -G, -B, -E], [E, -B, G, D], [G, -E, D, -B]];
    let mut even = [0.0f32; 4];
    let mut odd = [0.0f32; 4];
    for k in 0..4 {
        even[k] = (x[0] * M1[0][k] + x[2] * M1[1][k]) + (x[4] * M1[2][k] + x[6] * M1[3][k]);
        odd[k] = (x[1] * M2[0][k] + x[3] * M2[1][k]) + (x[5] * M2[2][k] + x[7] * M2[3][k]);
    }
    for k in 0..4 {
        x[k] = even[k] + odd[k];
        x[7 - k] = even[k] - odd[k];
    }
}

/// One 1D inverse DCT pass on a column, in OpenEXR's column-pass order
/// (which shares sub-expressions differently from the row pass).
#[inline]
fn idct_column(r: [f32; 8]) -> [f32; 8] {
    let odd0 = (B * r[1] + D * r[3]) + (E * r[5] + G * r[7]);
    let odd1 = (D * r[1] - (G * r[3] + B * r[5])) - E * r[7];
    let odd2 = ((E * r[1] - B * r[3]) + G * r[5]) + D * r[7];
    let odd3 = (G * r[1] + D * r[5]) - (E * r[3] + B * r[7]);

    let p = A * r[0] + A * r[4];
    let m = A * r[0] - A * r[4];
    let q = C * r[2] + F * r[6];
    let s = F * r[2] - C * r[6];
    let e0 = p + q;
    let e3 = p - q;
    let e1 = m + s;
    let e2 = m - s;

    [
        e0 + odd0,
        e1 + odd1,
        e2 + odd2,
        e3 + odd3,
        e3 - odd3,
        e2 - odd2,
        e1 - odd1,
        e0 - odd0,
    ]
}

/// Full inverse 8x8 DCT, in place, row-major. The forward transform is
/// orthonormal, so no extra scaling is needed.
pub(crate) fn idct_8x8(data: &mut [f32; 64]) {
    for row in data.chunks_exact_mut(8) {
        let mut x = [0.0f32; 8];
        x.copy_from_slice(row);
        idct_row(&mut x);
        row.copy_from_slice(&x);
    }
    for col in 0..8 {
        let mut r = [0.0f32; 8];
        for (i, v) in r.iter_mut().enumerate() {
            *v = data[i * 8 + col];
        }
        let out = idct_column(r);
        for (i, v) in out.iter().enumerate() {
            data[i * 8 + col] = *v;
        }
    }
}

/// Inverse Rec. 709 colour transform, Y'CbCr (with Cb = Cr = 0 for black,
/// no offsets or scaling) → R'G'B', in place.
#[inline]
pub(crate) fn csc709_inverse(y: &mut f32, cb: &mut f32, cr: &mut f32) {
    let (luma, b, r) = (*y, *cb, *cr);
    *y = luma + 1.5747 * r;
    *cb = (luma - 0.1873 * b) - 0.4682 * r;
    *cr = luma + 1.8556 * b;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_only_matches_full_idct() {
        let mut block = [0.0f32; 64];
        block[0] = 8.0;
        idct_8x8(&mut block);
        let dc = idct_dc_only(8.0);
        for v in block {
            assert!((v - dc).abs() < 1e-6, "{v} vs {dc}");
        }
    }

    #[test]
    fn csc_of_grey_is_grey() {
        let (mut y, mut cb, mut cr) = (0.5f32, 0.0f32, 0.0f32);
        csc709_inverse(&mut y, &mut cb, &mut cr);
        assert_eq!((y, cb, cr), (0.5, 0.5, 0.5));
    }
}
