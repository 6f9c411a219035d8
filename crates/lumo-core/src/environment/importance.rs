//! Luminance importance sampling of an equirect environment (Pharr, Jakob &
//! Humphreys, PBR 3rd ed. §14.2.4): a piecewise-constant 2-D distribution
//! over texels, marginal over rows and conditional within each row.
//!
//! Each texel's weight is the largest luminance in its 3×3 neighbourhood
//! (so the pdf is positive wherever the *bilinear* radiance is: a bilinear
//! value inside texel (x, y) mixes only its 3×3 neighbours) times sin θ of
//! the row centre (the equirect's area Jacobian). A direction inside texel
//! (x, y), drawn uniformly in (u, v), has solid-angle density
//!
//! ```text
//!   p(ω) = p(u, v) / (2π² sin θ),   p(u, v) = W·H · w(x, y) / Σ w
//! ```

use super::equirect::{dir_to_uv, uv_to_dir, Equirect};
use crate::color::luminance;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub struct EnvSampler {
    width: usize,
    height: usize,
    /// Row-major normalised CDFs of each row (length W+1 per row).
    conditional_cdf: Vec<f32>,
    /// Per-row integral (sum of weights).
    row_sum: Vec<f32>,
    /// CDF over rows, length H+1.
    marginal_cdf: Vec<f32>,
    /// W·H / Σw: p(u, v) = weight · this.
    uv_scale: f32,
    weights: Vec<f32>,
}

/// A sampled environment direction (environment space).
#[derive(Clone, Copy, Debug)]
pub struct EnvSample {
    pub dir: Vec3,
    pub pdf: f32,
}

fn build_cdf(values: &[f32], out: &mut Vec<f32>) -> f32 {
    let start = out.len();
    let mut acc = 0.0f64;
    out.push(0.0);
    for &v in values {
        acc += v as f64;
        out.push(acc as f32);
    }
    let total = acc as f32;
    if total > 0.0 {
        for c in &mut out[start..] {
            *c /= total;
        }
    } else {
        // A black row/map: uniform.
        let n = values.len() as f32;
        for (i, c) in out[start..].iter_mut().enumerate() {
            *c = i as f32 / n;
        }
    }
    if let Some(last) = out.last_mut() {
        *last = 1.0;
    }
    total
}

/// Index i with cdf[i] <= u < cdf[i+1], and the fraction within that bin.
fn sample_cdf(cdf: &[f32], u: f32) -> (usize, f32) {
    let n = cdf.len() - 1;
    // partition_point: first index with cdf[i] > u.
    let i = cdf.partition_point(|&c| c <= u).saturating_sub(1).min(n - 1);
    let lo = cdf[i];
    let hi = cdf[i + 1];
    let t = if hi > lo {
        ((u - lo) / (hi - lo)).clamp(0.0, 1.0 - f32::EPSILON)
    } else {
        0.5
    };
    (i, t)
}

impl EnvSampler {
    pub fn new(eq: &Equirect) -> Self {
        let (w, h) = (eq.width(), eq.height());
        let lum: Vec<f32> = eq.image().pixels.iter().map(|&c| luminance(c).max(0.0)).collect();
        let mut weights = vec![0.0f32; w * h];
        for y in 0..h {
            let sin_theta = ((y as f32 + 0.5) / h as f32 * PI).sin();
            for x in 0..w {
                let mut m = 0.0f32;
                for dy in -1i64..=1 {
                    let yy = (y as i64 + dy).clamp(0, h as i64 - 1) as usize;
                    for dx in -1i64..=1 {
                        let xx = (x as i64 + dx).rem_euclid(w as i64) as usize;
                        m = m.max(lum[yy * w + xx]);
                    }
                }
                weights[y * w + x] = m * sin_theta;
            }
        }
        let mut conditional_cdf = Vec::with_capacity((w + 1) * h);
        let mut row_sum = Vec::with_capacity(h);
        for y in 0..h {
            row_sum.push(build_cdf(&weights[y * w..(y + 1) * w], &mut conditional_cdf));
        }
        let mut marginal_cdf = Vec::with_capacity(h + 1);
        let total = build_cdf(&row_sum, &mut marginal_cdf);
        let uv_scale = if total > 0.0 { (w * h) as f32 / total } else { 0.0 };
        EnvSampler {
            width: w,
            height: h,
            conditional_cdf,
            row_sum,
            marginal_cdf,
            uv_scale,
            weights,
        }
    }

    /// Whether the map carries any energy (a black map cannot be sampled).
    pub fn is_valid(&self) -> bool {
        self.uv_scale > 0.0
    }

    /// Draw a direction (environment space) from two uniforms.
    pub fn sample(&self, u: Vec2) -> EnvSample {
        let (y, fy) = sample_cdf(&self.marginal_cdf, u.y);
        let row = &self.conditional_cdf[y * (self.width + 1)..(y + 1) * (self.width + 1)];
        let (x, fx) = sample_cdf(row, u.x);
        let uv = Vec2::new(
            (x as f32 + fx) / self.width as f32,
            (y as f32 + fy) / self.height as f32,
        );
        let dir = uv_to_dir(uv);
        let sin_theta = (uv.y * PI).sin();
        let pdf_uv = self.weights[y * self.width + x] * self.uv_scale;
        let pdf = if sin_theta > 0.0 {
            pdf_uv / (2.0 * PI * PI * sin_theta)
        } else {
            0.0
        };
        EnvSample { dir, pdf }
    }

    /// Solid-angle density of [`Self::sample`] in direction `d` (environment space).
    pub fn pdf(&self, d: Vec3) -> f32 {
        let uv = dir_to_uv(d);
        let x = ((uv.x * self.width as f32) as usize).min(self.width - 1);
        let y = ((uv.y * self.height as f32) as usize).min(self.height - 1);
        let sin_theta = (uv.y * PI).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        self.weights[y * self.width + x] * self.uv_scale / (2.0 * PI * PI * sin_theta)
    }

    /// The tables as they are, for a GPU twin of [`Self::sample`] and
    /// [`Self::pdf`]: (width, height, weights (W·H, row-major), conditional
    /// CDFs (H rows of W + 1), marginal CDF (H + 1), uv_scale).
    pub fn tables(&self) -> (usize, usize, &[f32], &[f32], &[f32], f32) {
        (
            self.width,
            self.height,
            &self.weights,
            &self.conditional_cdf,
            &self.marginal_cdf,
            self.uv_scale,
        )
    }

    /// Sum of weights of row `y` (for diagnostics and tests).
    pub fn row_weight(&self, y: usize) -> f32 {
        self.row_sum[y]
    }
}
