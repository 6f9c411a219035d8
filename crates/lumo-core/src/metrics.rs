//! Image error metrics for comparing renders (mc against reference, CPU
//! against GPU, lumo against another renderer) and texel sets (a baked mip
//! against its ground truth). All pool the three channels of every pixel
//! and accumulate in f64.

use crate::image::Image;
use glam::Vec3;

/// Errors of `test` against `reference`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageErrors {
    /// √(mean (t − r)²).
    pub rmse: f64,
    /// √(Σ (t − r)² / Σ r²): the RMSE relative to the reference's RMS value.
    pub relative_rmse: f64,
    /// √(mean ((t − r)/(|r| + ε))²) with ε = 0.01: per-value relative error,
    /// dominated by the worst pixels.
    pub relative_rms_per_value: f64,
    /// Median of |t − r| / (|r| + ε).
    pub median_relative: f64,
    /// mean(t) / mean(r) − 1: a global bias.
    pub mean_bias: f64,
    pub max_abs: f64,
}

/// ε in the per-value relative errors, so black pixels do not divide by 0.
pub const RELATIVE_EPSILON: f64 = 0.01;

/// Compare two images of the same size; `None` when the sizes differ.
pub fn compare(test: &Image, reference: &Image) -> Option<ImageErrors> {
    if (test.width, test.height) != (reference.width, reference.height) || test.pixels.is_empty() {
        return None;
    }
    let (mut se, mut sr2, mut st, mut sr, mut max_abs, mut srel2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut rel = Vec::with_capacity(test.pixels.len() * 3);
    for (t, r) in test.pixels.iter().zip(&reference.pixels) {
        for c in 0..3 {
            let (tv, rv) = (t[c] as f64, r[c] as f64);
            let d = tv - rv;
            se += d * d;
            sr2 += rv * rv;
            st += tv;
            sr += rv;
            max_abs = max_abs.max(d.abs());
            let q = d / (rv.abs() + RELATIVE_EPSILON);
            srel2 += q * q;
            rel.push(q.abs());
        }
    }
    let n = rel.len() as f64;
    rel.sort_by(f64::total_cmp);
    Some(ImageErrors {
        rmse: (se / n).sqrt(),
        relative_rmse: if sr2 > 0.0 { (se / sr2).sqrt() } else { f64::INFINITY },
        relative_rms_per_value: (srel2 / n).sqrt(),
        median_relative: rel[rel.len() / 2],
        mean_bias: if sr != 0.0 { st / sr - 1.0 } else { 0.0 },
        max_abs,
    })
}

/// Relative RMSE of `test` against `truth` (the same texels, in order):
/// √(Σ|t − g|² / Σ|g|²), |·| the RGB vector's length, sums in f64 in the
/// texels' order; 0 when the truth is black (nothing to be relative to).
pub fn relative_rmse(test: &[Vec3], truth: &[Vec3]) -> f64 {
    let num: f64 = test
        .iter()
        .zip(truth)
        .map(|(x, y)| (*x - *y).as_dvec3().length_squared())
        .sum();
    let den: f64 = truth.iter().map(|y| y.as_dvec3().length_squared()).sum();
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        0.0
    }
}

/// The noise of one render, from two renders of the same scene with
/// different seeds over the same pixels (in order): the relative RMSE of
/// one render against the converged image, estimated as
/// √(Σ|a − b|² / 2 / Σ|(a + b)/2|²) — independent estimates a, b of the
/// same value differ by √2 times one's standard deviation. 0 when both
/// are black.
pub fn seed_noise(a: &[Vec3], b: &[Vec3]) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_dvec3(), y.as_dvec3());
        num += (x - y).length_squared() / 2.0;
        den += ((x + y) / 2.0).length_squared();
    }
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        0.0
    }
}

/// The largest channel of any of `values` (0 for none or all ≤ 0): the
/// brightest texel, whose ratio to a truth's shows fireflies.
pub fn max_channel(values: &[Vec3]) -> f64 {
    values.iter().map(|c| c.max_element() as f64).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_known_differences() {
        let r = Image::filled(4, 4, Vec3::splat(2.0));
        let t = Image::filled(4, 4, Vec3::splat(2.2));
        let e = compare(&t, &r).unwrap();
        assert!((e.rmse - 0.2).abs() < 1e-6);
        assert!((e.relative_rmse - 0.1).abs() < 1e-6);
        assert!((e.mean_bias - 0.1).abs() < 1e-6);
        assert!((e.median_relative - 0.2 / 2.01).abs() < 1e-6);
        assert!(compare(&t, &Image::filled(2, 2, Vec3::ONE)).is_none());
        assert_eq!(compare(&r, &r).unwrap().relative_rmse, 0.0);
    }

    #[test]
    fn seed_noise_estimates_one_render_s_deviation() {
        // Renders ±d about the truth g, every pairing of signs once (as
        // independent errors pair on average): one render's noise is d/|g|
        // (0.1), up to the means' own (g ± d)² in the denominator.
        let g = Vec3::new(1.0, 2.0, 2.0); // |g| = 3
        let d = Vec3::new(0.3, 0.0, 0.0);
        let n = seed_noise(&[g + d, g + d, g - d, g - d], &[g + d, g - d, g + d, g - d]);
        assert!((n - 0.1).abs() < 1e-3, "{n}");
        // A render off its twin everywhere by 2d is √2 d/|g| noisy.
        let n = seed_noise(&[g + d], &[g - d]);
        assert!((n - 2f64.sqrt() * 0.1).abs() < 1e-6, "{n}");
        assert_eq!(seed_noise(&[g], &[g]), 0.0);
        assert_eq!(seed_noise(&[Vec3::ZERO], &[Vec3::ZERO]), 0.0);
    }

    #[test]
    fn texel_metrics_of_known_differences() {
        // Every texel 10 % brighter: relative RMSE 0.1 whatever the colours.
        let truth = [Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.5, 0.0, 4.0), Vec3::splat(0.25)];
        let test = truth.map(|c| c * 1.1);
        assert!((relative_rmse(&test, &truth) - 0.1).abs() < 1e-6);
        assert_eq!(relative_rmse(&truth, &truth), 0.0);
        // One texel off by (3, 4, 0) (length 5) among truths of Σ|g|² = 25.
        let (g, t) = ([Vec3::new(3.0, 0.0, 4.0)], [Vec3::new(6.0, 4.0, 4.0)]);
        assert!((relative_rmse(&t, &g) - 1.0).abs() < 1e-12);
        assert_eq!(relative_rmse(&t, &[Vec3::ZERO]), 0.0);
        assert_eq!(max_channel(&truth), 4.0);
        assert_eq!(max_channel(&[]), 0.0);
        assert_eq!(max_channel(&[Vec3::splat(-1.0)]), 0.0);
    }
}
