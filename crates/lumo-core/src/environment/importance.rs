//! Luminance importance sampling of an equirect environment, with a
//! density proportional to what the reference integrates: the map's
//! *bilinear* radiance (the ground-truth lookup, `Equirect::bilinear`),
//! as Mitsuba 3's environment emitter does (a continuous 2-D warp of the
//! bilinear luminance; the linear and bilinear inversions are those of
//! PBR 4th ed.'s `SampleLinear` / `SampleBilinear`).
//!
//! The bilinear lookup interpolates between texel centres (u wraps, v
//! clamps), so the luminance is bilinear on *patches* whose corners are
//! texel centres: patch (i, b) spans columns i → i + 1 (mod W) and node
//! rows b → b + 1, where node row r sits at v = (r − ½)/H for r = 1 … H
//! and two extra rows at the poles (v = 0 and v = 1) close the half-height
//! bands that the v-clamp leaves there. The density over (u, v) is the
//! bilinear interpolation of node values
//!
//! ```text
//!   N(r, i) = lum(texel i, r − 1) · sin θ_r     (0 at the poles, sin θ = 0)
//! ```
//!
//! — luminance times the equirect's area Jacobian — normalised by its
//! integral. Sampling picks a band by the marginal CDF of band masses, a
//! patch by the band's conditional CDF of patch masses (mass = area × mean
//! of the four corners), then (s, t) inside the patch exactly from the
//! bilinear density: t from the linear marginal, s from the linear
//! conditional (each a one-line inversion, [`sample_linear`]). The
//! uniforms' fractions inside the chosen bins feed the in-patch warp, so
//! stratified uniforms stay stratified. The solid-angle density is
//!
//! ```text
//!   p(ω) = p(u, v) / (2π² sin θ),   p(u, v) = N(u, v) / ∫∫ N du dv.
//! ```
//!
//! Against the piecewise-constant texel distribution it replaces (each
//! texel weighted by its 3×3 neighbourhood's maximum, so that the pdf was
//! positive wherever the bilinear radiance is), the ratio radiance / pdf is
//! now constant over the whole map but for sin θ being interpolated with
//! the luminance inside a band (a drift of ~Δθ·cot θ times the luminance's
//! relative change across the band; large only in the two rows next to a
//! pole): a small source is no longer sampled over a 3×3-dilated footprint
//! (9× its area for one hot texel).

use super::cdf::{build_cdf, GuidedCdfs};
use super::equirect::{dir_to_uv, uv_to_dir, Equirect};
use crate::color::luminance;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub struct EnvSampler {
    width: usize,
    height: usize,
    /// Node values N(r, i), row-major, H + 2 rows of W (rows 0 and H + 1
    /// are the poles' zeros).
    nodes: Vec<f32>,
    /// Normalised CDFs of patch masses within each band: H + 1 bands of W + 1.
    conditional_cdf: Vec<f32>,
    /// CDF over the H + 1 bands' masses (length H + 2).
    marginal_cdf: Vec<f32>,
    /// 1 / ∫∫ N du dv: p(u, v) = N(u, v) · this (0 for a black map).
    uv_scale: f32,
    /// Guide tables of the two CDFs (the same bins as a binary search).
    marginal_guide: GuidedCdfs,
    conditional_guide: GuidedCdfs,
}

/// A sampled environment direction (environment space).
#[derive(Clone, Copy, Debug)]
pub struct EnvSample {
    pub dir: Vec3,
    pub pdf: f32,
}

/// The sampler's tables as they are, for a GPU twin of
/// [`EnvSampler::sample`] and [`EnvSampler::pdf`].
#[derive(Clone, Copy, Debug)]
pub struct EnvTables<'a> {
    pub width: usize,
    pub height: usize,
    /// Node values, H + 2 rows of W.
    pub nodes: &'a [f32],
    /// H + 1 bands of W + 1.
    pub conditional_cdf: &'a [f32],
    /// H + 2 values.
    pub marginal_cdf: &'a [f32],
    pub uv_scale: f32,
}

/// t ∈ [0, 1) distributed with density ∝ (1 − t)·a + t·b (a, b ≥ 0) from
/// a uniform u: the inverse of the CDF (a t + (b − a) t²/2) / ((a + b)/2),
/// in the form u(a + b) / (a + √((1 − u)a² + u b²)), which stays exact as
/// b → a (PBR 4th ed., `SampleLinear`). Uniform when a = b = 0.
#[inline]
pub fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    let sum = a + b;
    if sum <= 0.0 {
        return u;
    }
    let den = a + ((1.0 - u) * a * a + u * b * b).sqrt();
    if den <= 0.0 {
        return u;
    }
    (u * sum / den).min(1.0 - f32::EPSILON)
}

/// The v of node row r (0 and 1 at the poles, texel row centres between).
#[inline]
fn node_v(r: usize, h: usize) -> f32 {
    if r == 0 {
        0.0
    } else if r > h {
        1.0
    } else {
        (r as f32 - 0.5) / h as f32
    }
}

/// The band holding `v` and v's fraction t in it.
#[inline]
fn band_of(v: f32, h: usize) -> (usize, f32) {
    let y = v * h as f32 - 0.5;
    if y < 0.0 {
        (0, ((v * h as f32) * 2.0).clamp(0.0, 1.0))
    } else if y >= (h - 1) as f32 {
        (h, ((y - (h - 1) as f32) * 2.0).clamp(0.0, 1.0))
    } else {
        let b = y as usize;
        (b + 1, y - b as f32)
    }
}

impl EnvSampler {
    pub fn new(eq: &Equirect) -> Self {
        let (w, h) = (eq.width(), eq.height());
        let texels = &eq.image().pixels;
        let mut nodes = vec![0.0f32; w * (h + 2)];
        for r in 1..=h {
            let sin_theta = (node_v(r, h) * PI).sin();
            for i in 0..w {
                nodes[r * w + i] = luminance(texels[(r - 1) * w + i]).max(0.0) * sin_theta;
            }
        }
        // Patch masses: area (1/W × the band's height) × the corners' mean.
        let mut conditional_cdf = Vec::with_capacity((w + 1) * (h + 1));
        let mut band_mass = Vec::with_capacity(h + 1);
        let mut masses = vec![0.0f32; w];
        for b in 0..=h {
            let dv = node_v(b + 1, h) - node_v(b, h);
            let (top, bottom) = (&nodes[b * w..(b + 1) * w], &nodes[(b + 1) * w..(b + 2) * w]);
            for i in 0..w {
                let j = if i + 1 == w { 0 } else { i + 1 };
                masses[i] = (top[i] + top[j] + bottom[i] + bottom[j]) * 0.25 * dv / w as f32;
            }
            band_mass.push(build_cdf(&masses, &mut conditional_cdf));
        }
        let mut marginal_cdf = Vec::with_capacity(h + 2);
        let total = build_cdf(&band_mass, &mut marginal_cdf);
        // One guide cell per band, one per 4 patches of a band: a search
        // reads the guide and a bracket of ~2 values on average.
        let marginal_guide = GuidedCdfs::new(&marginal_cdf, h + 2, h + 1);
        let conditional_guide = GuidedCdfs::new(&conditional_cdf, w + 1, w.div_ceil(4));
        EnvSampler {
            width: w,
            height: h,
            nodes,
            conditional_cdf,
            marginal_cdf,
            uv_scale: if total > 0.0 { 1.0 / total } else { 0.0 },
            marginal_guide,
            conditional_guide,
        }
    }

    /// Whether the map carries any energy (a black map cannot be sampled).
    pub fn is_valid(&self) -> bool {
        self.uv_scale > 0.0
    }

    /// The four corners of patch (band b, column i): (top i, top i + 1,
    /// bottom i, bottom i + 1).
    #[inline]
    fn corners(&self, b: usize, i: usize) -> [f32; 4] {
        let w = self.width;
        let j = if i + 1 == w { 0 } else { i + 1 };
        let (top, bottom) = (b * w, (b + 1) * w);
        [
            self.nodes[top + i],
            self.nodes[top + j],
            self.nodes[bottom + i],
            self.nodes[bottom + j],
        ]
    }

    /// Draw a direction (environment space) from two uniforms.
    pub fn sample(&self, u: Vec2) -> EnvSample {
        let (b, fy) = self.marginal_guide.sample(0, &self.marginal_cdf, u.y);
        let row = &self.conditional_cdf[b * (self.width + 1)..(b + 1) * (self.width + 1)];
        let (i, fx) = self.conditional_guide.sample(b, row, u.x);
        let [a, bb, c, d] = self.corners(b, i);
        // The patch's marginal in t is linear from (a + b)/2 to (c + d)/2;
        // given t, the density in s is linear between the two edges.
        let t = sample_linear(fy, a + bb, c + d);
        let (left, right) = (a + (c - a) * t, bb + (d - bb) * t);
        let s = sample_linear(fx, left, right);
        let value = left + (right - left) * s;
        let (v0, v1) = (node_v(b, self.height), node_v(b + 1, self.height));
        let v = v0 + (v1 - v0) * t;
        let mut uu = (i as f32 + 0.5 + s) / self.width as f32;
        if uu >= 1.0 {
            uu -= 1.0;
        }
        let sin_theta = (v * PI).sin();
        let pdf = if sin_theta > 0.0 {
            value * self.uv_scale / (2.0 * PI * PI * sin_theta)
        } else {
            0.0
        };
        EnvSample {
            dir: uv_to_dir(Vec2::new(uu, v)),
            pdf,
        }
    }

    /// The density over (u, v) at `uv` (u ∈ [0, 1], v ∈ [0, 1]): the
    /// nodes' bilinear interpolation, normalised.
    #[inline]
    pub fn pdf_uv(&self, uv: Vec2) -> f32 {
        let (b, t) = band_of(uv.y, self.height);
        let x = uv.x * self.width as f32 - 0.5;
        let x0 = x.floor();
        let s = x - x0;
        let i = (x0 as i64).rem_euclid(self.width as i64) as usize;
        let [a, bb, c, d] = self.corners(b, i);
        let (left, right) = (a + (c - a) * t, bb + (d - bb) * t);
        (left + (right - left) * s) * self.uv_scale
    }

    /// Solid-angle density of [`Self::sample`] in direction `d` (environment space).
    pub fn pdf(&self, d: Vec3) -> f32 {
        let uv = dir_to_uv(d);
        let sin_theta = (uv.y * PI).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        self.pdf_uv(uv) / (2.0 * PI * PI * sin_theta)
    }

    /// The tables as they are, for a GPU twin of [`Self::sample`] and [`Self::pdf`].
    pub fn tables(&self) -> EnvTables<'_> {
        EnvTables {
            width: self.width,
            height: self.height,
            nodes: &self.nodes,
            conditional_cdf: &self.conditional_cdf,
            marginal_cdf: &self.marginal_cdf,
            uv_scale: self.uv_scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;
    use crate::sampling::Rng;

    /// A 64×32 map: a smooth sky and isolated hot texels near the equator
    /// (one on the u seam).
    fn map() -> Equirect {
        let (w, h) = (64, 32);
        let mut px = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                px.push(Vec3::splat(0.2 + 0.1 * ((x as f32) * 0.3).sin() + 0.01 * y as f32));
            }
        }
        let mut img = Image::from_pixels(w, h, px).unwrap();
        img.set(7, 15, Vec3::splat(5000.0));
        img.set(30, 16, Vec3::splat(800.0));
        img.set(63, 14, Vec3::splat(2000.0));
        Equirect::new(img)
    }

    #[test]
    fn density_is_proportional_to_the_bilinear_luminance() {
        // luminance(bilinear radiance) / pdf over solid angle — the weight
        // an environment sample carries — is the same everywhere (the map's
        // ∫L dω), up to sin θ being interpolated linearly between node rows
        // with the luminance: next to a hot texel the ratio drifts by up to
        // Δθ·|cot θ| (Δθ = π/32, |cot θ| ≤ 0.16 at rows 14–16: 1.6 %),
        // across the sky's gradients by ~Δθ·|cot θ|·(relative change of L
        // per row). The 3×3-maximum texel weights this
        // replaces let it fall to a fraction of the mean next to a hot texel.
        let eq = map();
        let s = EnvSampler::new(&eq);
        let mut rng = Rng::new(7, 3);
        let mut ratios = Vec::new();
        for _ in 0..40000 {
            let d = crate::sampling::uniform_sphere(rng.next_vec2()).dir;
            let uv = dir_to_uv(d);
            // Within two rows of a pole sin θ triples from one node row to
            // the next, so any gradient of the sky is interpolated ~10 % off
            // there (a small solid angle: 0.5 % of the sphere at 512 rows).
            if (2.0 / 32.0..30.0 / 32.0).contains(&uv.y) {
                ratios.push(luminance(eq.bilinear(uv)) / s.pdf(d));
            }
        }
        // Near the hot texels too.
        for k in 0..4000 {
            let uv = Vec2::new(
                (7.0 + (k % 40) as f32 / 20.0) / 64.0,
                (15.0 + (k / 40) as f32 / 50.0) / 32.0,
            );
            // L read where the pdf is (the direction's round trip moves
            // the uv by ~1e-7; next to a hot texel that matters).
            let d = uv_to_dir(uv);
            let r = luminance(eq.bilinear(dir_to_uv(d))) / s.pdf(d);
            ratios.push(r);
        }
        let mean = ratios.iter().sum::<f32>() / ratios.len() as f32;
        let worst = ratios.iter().map(|r| (r / mean - 1.0).abs()).fold(0.0, f32::max);
        assert!(worst < 0.02, "L/p varies by {worst} about {mean}");
    }

    #[test]
    fn sample_linear_inverts_its_cdf() {
        for (a, b) in [(1.0f32, 1.0), (0.0, 1.0), (1.0, 0.0), (0.3, 7.0), (5.0, 0.01)] {
            for k in 0..=10 {
                let u = k as f32 / 10.0 * (1.0 - f32::EPSILON);
                let t = sample_linear(u, a, b);
                // CDF(t) = (a t + (b − a) t²/2) / ((a + b)/2).
                let cdf = (a * t + (b - a) * t * t / 2.0) / ((a + b) / 2.0);
                assert!((cdf - u).abs() < 1e-5, "a {a} b {b} u {u}: t {t}, cdf {cdf}");
            }
        }
        assert_eq!(sample_linear(0.25, 0.0, 0.0), 0.25);
    }
}
