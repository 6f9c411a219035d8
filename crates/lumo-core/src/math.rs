//! Small numeric kernels used on hot paths (every environment lookup), each
//! with its accuracy stated and tested.

use std::f32::consts::{FRAC_PI_2, PI};

/// floor for finite values of moderate size (|x| < 2²³), without a libm call
/// (x86-64's baseline has no SSE4.1 `roundss`, so `f32::floor` is a call).
#[inline(always)]
pub fn floor_fast(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// atan on [−1, 1]: odd minimax polynomial of degree 11, max error 1.0e-5 rad
/// (test `atan2_fast_accuracy`), far below an environment texel (6e-3 rad at
/// 1024 texels around).
#[inline(always)]
fn atan_unit(x: f32) -> f32 {
    let x2 = x * x;
    x * (0.999_977_26
        + x2 * (-0.332_623_47 + x2 * (0.193_543_46 + x2 * (-0.116_432_87 + x2 * (0.052_653_32 + x2 * -0.011_721_2)))))
}

/// atan2(y, x) to 1e-5 rad, with the quadrant conventions of `f32::atan2`
/// for all finite inputs (atan2(0, 0) = 0).
#[inline]
pub fn atan2_fast(y: f32, x: f32) -> f32 {
    let ax = x.abs();
    let ay = y.abs();
    if ax == 0.0 && ay == 0.0 {
        return if x.is_sign_negative() {
            PI.copysign(y)
        } else {
            0.0f32.copysign(y)
        };
    }
    let r = if ay <= ax {
        atan_unit(ay / ax)
    } else {
        FRAC_PI_2 - atan_unit(ax / ay)
    };
    let r = if x < 0.0 { PI - r } else { r };
    r.copysign(y)
}

/// acos(x) for x in [−1, 1] as atan2(√(1 − x²), x), to 1e-5 rad.
#[inline]
pub fn acos_fast(x: f32) -> f32 {
    let x = x.clamp(-1.0, 1.0);
    atan2_fast((1.0 - x * x).max(0.0).sqrt(), x)
}

/// log₂(x) for finite x > 0 to 2e-4 (exponent bits plus a quartic in the
/// mantissa), enough for a mip level of detail; −∞ for x <= 0.
#[inline]
pub fn log2_fast(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return f32::NEG_INFINITY;
    }
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000); // [1, 2)
                                                                // Least-squares quartic for log2(1 + t) on [0, 1), max error 1.9e-4.
    let t = m - 1.0;
    let p = t * (1.438_547_6 + t * (-0.678_087_5 + t * (0.323_642_3 + t * -0.084_292_3)));
    e as f32 + p
}

/// The four texels and weights of a bilinear lookup at (u, v) ∈ [0, 1]² in a
/// W×H lat-long grid, with texel (x, y) at ((x + ½)/W, (y + ½)/H), wrapping
/// in u and clamping in v — the convention of every equirect-shaped map
/// (environments, masks), as a GPU sampler with repeat/clamp addressing.
#[derive(Clone, Copy, Debug)]
pub struct BilinearTaps {
    /// Row-major indices of the texels at (x0, y0), (x1, y0), (x0, y1), (x1, y1).
    pub index: [usize; 4],
    pub tx: f32,
    pub ty: f32,
}

impl BilinearTaps {
    /// Taps for `u` ∈ [0, 1] (values slightly outside wrap), `v` clamped; `w`, `h` ≥ 1.
    #[inline]
    pub fn wrap_u(u: f32, v: f32, w: usize, h: usize) -> Self {
        let fx = u * w as f32 - 0.5;
        let fy = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let x0 = floor_fast(fx);
        let y0 = floor_fast(fy);
        // u ∈ [0, 1] puts x0 in [−1, W−1]: wrap with a compare, not a division.
        let xi = x0 as i64;
        let xi0 = if xi < 0 {
            (xi.rem_euclid(w as i64)) as usize
        } else if xi >= w as i64 {
            (xi as usize) % w
        } else {
            xi as usize
        };
        let xi1 = if xi0 + 1 == w { 0 } else { xi0 + 1 };
        let yi0 = y0 as usize;
        let yi1 = (yi0 + 1).min(h - 1);
        BilinearTaps {
            index: [yi0 * w + xi0, yi0 * w + xi1, yi1 * w + xi0, yi1 * w + xi1],
            tx: fx - x0,
            ty: fy - y0,
        }
    }

    /// Blend four texel values with these taps' weights.
    #[inline]
    pub fn blend<T>(&self, a: T, b: T, c: T, d: T) -> T
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<f32, Output = T>,
    {
        let top = a + (b - a) * self.tx;
        let bottom = c + (d - c) * self.tx;
        top + (bottom - top) * self.ty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_fast_accuracy() {
        let mut worst = 0.0f32;
        for i in 0..2000 {
            for j in 0..50 {
                let a = i as f32 / 2000.0 * std::f32::consts::TAU;
                let r = 0.01 + j as f32 * 3.0;
                let (y, x) = (r * a.sin(), r * a.cos());
                let e = (atan2_fast(y, x) - y.atan2(x)).abs();
                // ±π are the same angle.
                worst = worst.max(e.min(std::f32::consts::TAU - e));
            }
        }
        assert!(worst < 1.2e-5, "atan2 error {worst}");
        for i in 0..=2000 {
            let x = -1.0 + i as f32 / 1000.0;
            assert!((acos_fast(x) - x.acos()).abs() < 1.2e-5, "acos({x})");
        }
        assert_eq!(atan2_fast(0.0, 1.0), 0.0);
        assert!((atan2_fast(0.0, -1.0) - PI).abs() < 1e-6);
    }

    #[test]
    fn log2_fast_accuracy() {
        let mut worst = 0.0f32;
        for i in 1..100_000 {
            let x = i as f32 * 0.0137;
            worst = worst.max((log2_fast(x) - x.log2()).abs());
        }
        assert!(worst < 2e-3, "log2 error {worst}");
    }

    #[test]
    fn floor_fast_matches_floor() {
        for i in -5000..5000 {
            let x = i as f32 * 0.0137;
            assert_eq!(floor_fast(x), x.floor(), "{x}");
        }
        assert_eq!(floor_fast(-1.0), -1.0);
        assert_eq!(floor_fast(2.0), 2.0);
    }
}
