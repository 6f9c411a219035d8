//! The environment's extracted bright sources (a sun, a studio's softboxes)
//! as analytic lights: spherical caps of uniform radiance, shaded with the
//! full BRDF at every pixel beside the split sum of the rest of the map
//! (issue 12; `environment::extract` finds them).
//!
//! The split sum's error is the n = v = r assumption (Karis 2013): it moves a
//! lobe's energy by up to −38 % … +130 % for one small bright source on a
//! GGX α = 0.5 sphere. Removing those sources from the map and integrating
//! them per pixel leaves the prefilter a map of small dynamic range, where
//! the approximation is good, and integrates what made it bad exactly:
//!
//! ```text
//!   L_o(v) = ∫_cap f(v, l) L_cap (n·l) dl  (+ the coat's mirror if r ∈ cap)
//! ```
//!
//! estimated per sub-pixel sample by two samples combined with the power
//! heuristic (Veach 1997, eq. 9.13 with β = 2, one sample from each
//! strategy), w_i = p_i² / (p_cap² + p_brdf²):
//!
//! ```text
//!   ⟨L⟩ = f L (n·l₁) p_cap / (p_cap² + p_brdf²)(l₁)  +  1[l₂ ∈ cap] f L (n·l₂) p_brdf / (p_cap² + p_brdf²)(l₂)
//! ```
//!
//! (the balance heuristic left a Lambert surface under a 0.02 sr softbox
//! 2 % noisy at 16 samples: its rare BRDF samples that land in the cap carry
//! a share p_brdf/(p_cap + p_brdf) of the value each; squared weights make
//! that share negligible).
//!
//! l₁ uniform in the cap (p_cap = 1/Ω), l₂ from the reference's BRDF mixture
//! (`reference::brdf_sample_with`, visible normals for GGX). A lobe much
//! wider than the cap makes the first term nearly constant (the cap is a
//! point to it), a lobe much narrower (a mirror under the sun) makes the
//! second one exact; between them MIS keeps either from blowing up. Both
//! samples take the sub-pixel sample's index k into a (0, 2)-sequence
//! point, rotated per pixel by the `CAP_*` sampling dimensions, so the
//! pixel's samples stratify the cap as they stratify its footprint and the
//! estimator is unbiased over seeds. GPU twin: shaders/estimate/caps.wgsl.

use super::reference::{brdf_pdf, brdf_sample_with};
use super::ShadingFrame;
use crate::material::SurfacePoint;
use crate::sampling::{
    cranley_patterson, dim, pixel_rotation, radical_inverse, radical_inverse_base2, reflect, sobol_dim2,
    spherical_dir_cs, Frame,
};
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// One extracted source: a spherical cap of uniform radiance around
/// `direction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapLight {
    /// Unit direction towards the cap's centre.
    pub direction: Vec3,
    /// 1 − cos θ_max of the cap's half-angle θ_max, kept as itself (not as
    /// cos θ_max) so that a sun's ~10⁻⁵ keeps its digits in f32.
    pub one_minus_cos: f32,
    /// Radiance over the cap (the source's power / solid angle).
    pub radiance: Vec3,
}

impl CapLight {
    /// A cap of `solid_angle` (sr, at most 4π) around `direction`.
    pub fn new(direction: Vec3, solid_angle: f32, radiance: Vec3) -> CapLight {
        CapLight {
            direction: direction.normalize(),
            one_minus_cos: (solid_angle / TAU).clamp(0.0, 2.0),
            radiance,
        }
    }

    /// Ω = 2π (1 − cos θ_max).
    #[inline]
    pub fn solid_angle(&self) -> f32 {
        TAU * self.one_minus_cos
    }

    /// Half-angle θ_max (radians).
    pub fn angular_radius(&self) -> f32 {
        (1.0 - self.one_minus_cos).clamp(-1.0, 1.0).acos()
    }

    /// L Ω: the cap's radiant "power" per unit area facing it, and its
    /// irradiance at normal incidence within a fraction of a percent for a
    /// cap this small (exactly: L π sin²θ_max).
    pub fn power(&self) -> Vec3 {
        self.radiance * self.solid_angle()
    }

    /// Irradiance on a plane facing the cap's centre: L π sin²θ_max (W/m²).
    pub fn irradiance(&self) -> Vec3 {
        let t = self.one_minus_cos;
        self.radiance * (std::f32::consts::PI * t * (2.0 - t))
    }

    /// Whether unit direction `d` lies in the cap: 1 − d·c ≤ 1 − cos θ_max.
    #[inline]
    pub fn contains(&self, d: Vec3) -> bool {
        1.0 - d.dot(self.direction) <= self.one_minus_cos
    }

    /// pdf of [`Self::sample`] (solid angle): 1/Ω.
    #[inline]
    pub fn pdf(&self) -> f32 {
        1.0 / self.solid_angle()
    }

    /// A direction uniform in the cap: 1 − cos θ = u.x (1 − cos θ_max),
    /// φ = 2π u.y (sin θ from 1 − cos θ without cancellation).
    #[inline]
    pub fn sample(&self, u: Vec2) -> Vec3 {
        let t = u.x * self.one_minus_cos;
        let sin_theta = (t * (2.0 - t)).max(0.0).sqrt();
        Frame::new(self.direction).to_world(spherical_dir_cs(1.0 - t, sin_theta, TAU * u.y))
    }
}

/// The uniforms of one sub-pixel sample of the caps: `u_cap` the cap
/// strategy's point, `u_brdf` and `lobe` the BRDF strategy's.
#[derive(Clone, Copy, Debug)]
pub struct CapSample {
    pub u_cap: Vec2,
    pub u_brdf: Vec2,
    pub lobe: f32,
}

impl CapSample {
    /// Sub-pixel sample `k` of pixel (x, y): the (0, 2)-sequence point
    /// (Φ₂(k), Sobol₂(k)) rotated by the pixel's `CAP_DIR` and `CAP_BRDF`
    /// offsets, the lobe choice Φ₃(k) by its `CAP_LOBE` offset.
    #[inline]
    pub fn at_pixel(seed: u32, x: u32, y: u32, k: u32) -> CapSample {
        let p = Vec2::new(radical_inverse_base2(k), sobol_dim2(k));
        CapSample {
            u_cap: cranley_patterson(p, pixel_rotation(seed, x, y, dim::CAP_DIR)),
            u_brdf: cranley_patterson(p, pixel_rotation(seed, x, y, dim::CAP_BRDF)),
            lobe: (radical_inverse::<3>(k) + pixel_rotation(seed, x, y, dim::CAP_LOBE).x).fract(),
        }
    }
}

/// How much of each lobe the caps add: the prefiltered chain's mip 0 holds
/// the whole map (the lights included: a mirror sees the sun's and the
/// softboxes' true shapes), mips ≥ 1 the rest, so a lobe read at
/// fractional lod λ already has (1 − min(λ, 1)) of the lights from mip 0
/// and the caps add the rest: `specular` = min(λ(roughness), 1) for the
/// base's specular lobe, `coat` the same at the coat's roughness (0 for
/// lumo's mirror coat, read from mip 0). The diffuse lobe (SH of the rest)
/// always takes all of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeWeights {
    pub specular: f32,
    pub coat: f32,
}

impl LobeWeights {
    /// The caps in full: a chain that does not hold them at any mip.
    pub const ALL: LobeWeights = LobeWeights {
        specular: 1.0,
        coat: 1.0,
    };
}

/// The BRDF strategy's draw of one sample, shared by every cap: the local
/// direction (`None` below the horizon) and its world twin, and the coat's
/// mirror direction (world) when the coat is a mirror.
#[derive(Clone, Copy, Debug)]
pub struct CapBrdf {
    pub l: Option<Vec3>,
    pub l_world: Vec3,
    pub coat_dir: Option<Vec3>,
}

/// Draw the BRDF strategy's direction of sample `s` (once for all caps).
#[inline]
pub fn brdf_draw(sp: &SurfacePoint, sf: &ShadingFrame, s: &CapSample) -> CapBrdf {
    let l = brdf_sample_with(sp, sf.v, s.lobe, s.u_brdf);
    CapBrdf {
        l,
        l_world: l.map_or(Vec3::ZERO, |l| sf.frame.to_world(l)),
        coat_dir: sp
            .coat_is_mirror()
            .then(|| sf.frame.to_world(reflect(sf.v, sp.coat_normal))),
    }
}

/// One cap's share of sample `s` (the module's estimator): its own
/// direction, the BRDF strategy's `b` if it lands in the cap, and the
/// coat's mirror of it.
#[inline]
pub fn shade_one(
    cap: &CapLight,
    sp: &SurfacePoint,
    sf: &ShadingFrame,
    s: &CapSample,
    b: &CapBrdf,
    w: &LobeWeights,
) -> Vec3 {
    let p_cap = cap.pdf();
    let mut sum = Vec3::ZERO;
    // Cap strategy.
    let l = sf.frame.to_local(cap.sample(s.u_cap));
    if l.z > 0.0 {
        let f = sp.eval_weighted(sf.v, l, w.specular, w.coat);
        if f != Vec3::ZERO {
            let p_brdf = brdf_pdf(sp, sf.v, l);
            sum += f * cap.radiance * (l.z * p_cap / (p_cap * p_cap + p_brdf * p_brdf));
        }
    }
    // BRDF strategy: only the directions that land in the cap.
    if let Some(l) = b.l {
        if cap.contains(b.l_world) {
            let f = sp.eval_weighted(sf.v, l, w.specular, w.coat);
            let p_brdf = brdf_pdf(sp, sf.v, l);
            sum += f * cap.radiance * (l.z * p_brdf / (p_cap * p_cap + p_brdf * p_brdf));
        }
    }
    // The coat's mirror is a delta lobe: the cap is in it or not.
    if let Some(rc) = b.coat_dir {
        if cap.contains(rc) {
            sum += cap.radiance * (sp.coat_reflectance(sp.coat_n_dot_v(sf.v)) * w.coat);
        }
    }
    sum
}

/// One sample of the radiance the caps reflect towards the viewer (every
/// cap with the same uniforms), the coat's mirror of a cap included.
/// Unshadowed, like the environment in the real-time modes.
pub fn shade(caps: &[CapLight], sp: &SurfacePoint, sf: &ShadingFrame, s: CapSample, w: &LobeWeights) -> Vec3 {
    if caps.is_empty() {
        return Vec3::ZERO;
    }
    let b = brdf_draw(sp, sf, &s);
    caps.iter().map(|cap| shade_one(cap, sp, sf, &s, &b, w)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::BrdfModel;
    use crate::material::Preset;
    use crate::sampling::Rng;

    /// Mean of `n` samples of `shade` (pixel (3, 5) of `seed`'s plan).
    fn mean(caps: &[CapLight], sp: &SurfacePoint, sf: &ShadingFrame, n: u32, seed: u32) -> Vec3 {
        (0..n)
            .map(|k| shade(caps, sp, sf, CapSample::at_pixel(seed, 3, 5, k), &LobeWeights::ALL))
            .sum::<Vec3>()
            / n as f32
    }

    #[test]
    fn samples_are_uniform_in_the_cap() {
        // Every sample inside, and the mean direction on the axis at the
        // uniform cap's 1 − (1 − cos θ_max)/2.
        let cap = CapLight::new(Vec3::new(0.3, 0.8, -0.5), 0.05, Vec3::ONE);
        let mut rng = Rng::new(3, 1);
        let mut m = Vec3::ZERO;
        let n = 20000;
        for _ in 0..n {
            let d = cap.sample(rng.next_vec2());
            assert!((d.length() - 1.0).abs() < 1e-5);
            assert!(1.0 - d.dot(cap.direction) <= cap.one_minus_cos * (1.0 + 1e-3) + 1e-6);
            m += d;
        }
        let axial = (m / n as f32).dot(cap.direction);
        assert!((axial - (1.0 - cap.one_minus_cos / 2.0)).abs() < 2e-4, "{axial}");
        // A sun: the digits survive.
        let sun = CapLight::new(Vec3::Y, 6.8e-5, Vec3::ONE);
        assert!((sun.solid_angle() - 6.8e-5).abs() < 1e-9);
        assert!((sun.angular_radius() - (1.0 - 6.8e-5 / TAU).acos()).abs() < 1e-4);
    }

    #[test]
    fn lambert_under_a_cap_is_the_analytic_irradiance() {
        // A cap wholly above the horizon at angle β from n delivers
        // E = L π sin²θ_max cos β (the disc's form factor), so a Lambert
        // surface of albedo C reflects C/π E.
        let sp = Preset::RedPlastic.material(1.0).at(Vec2::ZERO, BrdfModel::CookTorrance);
        let mut lambert = sp;
        lambert.specular = 0.0;
        lambert.base_color = Vec3::splat(0.8);
        let n = Vec3::new(0.0, 0.0, 1.0);
        let sf = ShadingFrame::new(n, Vec3::new(0.2, 0.1, 1.0).normalize());
        for (beta, omega) in [(0.3f32, 0.02f32), (1.0, 0.2), (0.0, 1e-4)] {
            let cap = CapLight::new(Vec3::new(beta.sin(), 0.0, beta.cos()), omega, Vec3::splat(10.0));
            let want = 0.8 / std::f32::consts::PI * cap.irradiance().x * beta.cos();
            let got = mean(&[cap], &lambert, &sf, 256, 1).x;
            assert!((got / want - 1.0).abs() < 2e-3, "β {beta} Ω {omega}: {got} vs {want}");
        }
    }

    #[test]
    fn converges_to_the_brdf_integral_for_every_lobe_width() {
        // Against plain Monte Carlo of ∫_cap f L (n·l) dl with many uniform
        // cap samples: a mirror-like lobe (α = 10⁻³) under a small cap, a
        // GGX 0.05 and 0.5 lobe, the layered coat, each within 1 %.
        let v = Vec3::new(0.4, 0.0, 0.9).normalize();
        let sf = ShadingFrame::new(Vec3::Z, v);
        let r = reflect(sf.v, Vec3::Z);
        for (preset, roughness, omega) in [
            (Preset::Gold, 0.0f32, 0.002f32),
            (Preset::Iron, 0.05, 0.002),
            (Preset::Copper, 0.5, 0.01),
            (Preset::BluePlastic, 0.2, 0.005),
        ] {
            let sp = preset.material(roughness).at(Vec2::ZERO, BrdfModel::Frostbite);
            // Off the mirror direction by a third of the cap's radius: the
            // lobe's peak inside, its edge crossing the cap for narrow lobes.
            let axis = (r + Vec3::new(0.0, 0.3 * (omega / std::f32::consts::PI).sqrt(), 0.0)).normalize();
            let cap = CapLight::new(axis, omega, Vec3::splat(5.0));
            let got = mean(&[cap], &sp, &sf, 4096, 2);
            let mut rng = Rng::new(11, 3);
            let n = 400_000;
            let mut want = Vec3::ZERO;
            for _ in 0..n {
                let l = cap.sample(rng.next_vec2());
                if l.z > 0.0 {
                    want += sp.eval(sf.v, l) * cap.radiance * l.z / cap.pdf();
                }
            }
            want /= n as f32;
            let err = ((got - want) / want).abs().max_element();
            assert!(err < 0.01, "{preset:?} r {roughness}: {got} vs {want}");
        }
    }

    #[test]
    fn the_coat_mirrors_a_cap_it_faces() {
        let mut m = Preset::RedPlastic.material(0.3);
        m.clearcoat = 1.0;
        let sp = m.at(Vec2::ZERO, BrdfModel::CookTorrance);
        assert!(sp.coat_is_mirror());
        let sf = ShadingFrame::new(Vec3::Z, Vec3::new(0.3, 0.0, 0.95).normalize());
        let r = reflect(sf.v, Vec3::Z);
        let on = CapLight::new(r, 0.001, Vec3::splat(100.0));
        let off = CapLight::new((r + Vec3::new(0.0, 0.5, 0.0)).normalize(), 0.001, Vec3::splat(100.0));
        let mirror = 100.0 * sp.coat_reflectance(sp.coat_n_dot_v(sf.v));
        let (a, b) = (mean(&[on], &sp, &sf, 64, 1), mean(&[off], &sp, &sf, 64, 1));
        assert!(a.x - b.x > 0.9 * mirror, "{a} {b} {mirror}");
    }
}
