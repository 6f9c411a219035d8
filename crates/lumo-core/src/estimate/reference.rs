//! The reference estimator: converged ground truth of the same lighting.
//!
//! One-sample multiple importance sampling (Veach 1997, §9.2.4) with the
//! balance heuristic: each sample picks the environment strategy with
//! probability c_env ([`env_fraction`]: ½, or 0 for a near-delta lobe) and
//! the BRDF strategy otherwise, and is weighted by the mixture density
//!
//! ```text
//!   ⟨L⟩ = f(v, l) L(l) (n·l) / ((1 − c_env) p_brdf(l) + c_env p_env(l))
//! ```
//!
//! which is unbiased wherever either pdf is positive where the integrand is
//! (the BRDF strategy covers the whole hemisphere through its diffuse or
//! VNDF lobes; the environment strategy the whole sphere where L > 0).
//! BRDF sampling mixes a cosine-weighted diffuse lobe and the specular lobe
//! (GGX: visible normals, Heitz 2018; Beckmann/Blinn-Phong: D(h)(n·h)),
//! chosen in proportion to their approximate reflectances. The coat's mirror
//! is added exactly. Radiance comes from the full-resolution bilinear
//! equirect (never a mip), so only noise separates it from the integral;
//! the environment strategy's density is proportional to that bilinear
//! radiance's luminance (`environment::importance`).

use super::{coat_mirror, ShadingFrame};
use crate::brdf::Distribution;
use crate::environment::Environment;
use crate::material::SurfacePoint;
use crate::sampling::{
    cosine_hemisphere, cosine_hemisphere_pdf, ggx_vndf_pdf, ggx_vndf_sample, half_to_light_pdf, reflect, Frame, Rng,
};
use glam::{Vec2, Vec3};

/// The share of a shading point's samples that draw from the environment
/// (the rest draw from the BRDF): ½, or 0 where environment sampling
/// cannot help — a black map, or a near-delta lobe alone (no diffuse, no
/// rough coat, specular α at most [`NEAR_DELTA_ALPHA`]). Such a lobe is
/// narrower than a texel of the map, so BRDF sampling alone integrates it
/// with almost no variance, while environment samples that land in it next
/// to a small bright source (a sun reflected in a mirror) carry weights as
/// large as the source is bright: at α = 10⁻³ the mirror's noise falls
/// several-fold at equal samples (docs/benchmarks.md).
pub fn env_fraction(env: &Environment, sp: &SurfacePoint, n_dot_v: f32) -> f32 {
    if !env.sampler.is_valid() {
        return 0.0;
    }
    if sp.alpha <= NEAR_DELTA_ALPHA && !sp.coat_is_rough() && sp.lobe_weights(n_dot_v).0 <= 0.0 {
        return 0.0;
    }
    0.5
}

/// The largest specular α treated as a near-delta lobe by [`env_fraction`]:
/// twice the clamp of roughness 0 ([`crate::brdf::MIN_ALPHA`]), a lobe of
/// ~0.1° — under a texel of a 2048-wide map (0.18°).
pub const NEAR_DELTA_ALPHA: f32 = 2.0e-3;

/// Probability of choosing the specular lobe in BRDF sampling.
#[inline]
fn specular_probability(sp: &SurfacePoint, n_dot_v: f32) -> f32 {
    let (d, s) = sp.lobe_weights(n_dot_v);
    if d + s <= 0.0 {
        0.5
    } else {
        s / (d + s)
    }
}

/// A rough coat's share of BRDF sampling (0 without one), and the
/// specular lobe's among the rest.
#[inline]
fn coat_probability(sp: &SurfacePoint, v: Vec3) -> f32 {
    let c = sp.coat_lobe_weight(v);
    if c <= 0.0 {
        return 0.0;
    }
    let (d, s) = sp.lobe_weights(v.z);
    c / (c + d + s)
}

/// The coat's frame: its normal as z.
#[inline]
fn coat_frame(sp: &SurfacePoint) -> Frame {
    Frame::new(sp.coat_normal)
}

/// pdf of sampling a rough coat's lobe (visible normals about the coat's
/// normal) for direction l.
fn coat_pdf(sp: &SurfacePoint, v: Vec3, l: Vec3) -> f32 {
    let f = coat_frame(sp);
    let (vc, lc) = (f.to_local(v), f.to_local(l));
    if vc.z <= 0.0 || lc.z <= 0.0 {
        return 0.0;
    }
    let h = (vc + lc).normalize();
    let v_dot_h = vc.dot(h);
    if v_dot_h <= 0.0 {
        return 0.0;
    }
    half_to_light_pdf(ggx_vndf_pdf(vc, h, sp.clearcoat_alpha), v_dot_h)
}

/// pdf (solid angle, local frame) of BRDF sampling for direction l.
#[inline]
pub fn brdf_pdf(sp: &SurfacePoint, v: Vec3, l: Vec3) -> f32 {
    if l.z <= 0.0 {
        return 0.0;
    }
    let pc = coat_probability(sp, v);
    if pc > 0.0 {
        return pc * coat_pdf(sp, v, l) + (1.0 - pc) * base_pdf(sp, v, l);
    }
    base_pdf(sp, v, l)
}

/// pdf of sampling the layers below the coat (diffuse and specular lobes).
#[inline]
fn base_pdf(sp: &SurfacePoint, v: Vec3, l: Vec3) -> f32 {
    let ps = specular_probability(sp, v.z);
    let h = (v + l).normalize();
    let v_dot_h = v.dot(h);
    let spec = if v_dot_h > 0.0 {
        let pdf_h = match sp.distribution {
            Distribution::Ggx => ggx_vndf_pdf(v, h, sp.alpha),
            _ => sp.half_pdf(h),
        };
        half_to_light_pdf(pdf_h, v_dot_h)
    } else {
        0.0
    };
    ps * spec + (1.0 - ps) * cosine_hemisphere_pdf(l.z)
}

/// Draw l from the BRDF mixture (local frame); `None` when below the horizon.
#[inline]
pub fn brdf_sample(sp: &SurfacePoint, v: Vec3, rng: &mut Rng) -> Option<Vec3> {
    let choose = rng.next_f32();
    let u = rng.next_vec2();
    brdf_sample_with(sp, v, choose, u)
}

/// [`brdf_sample`] from explicit uniforms: `choose` picks the lobe, `u` the direction.
#[inline]
pub fn brdf_sample_with(sp: &SurfacePoint, v: Vec3, choose: f32, u: Vec2) -> Option<Vec3> {
    let pc = coat_probability(sp, v);
    if pc > 0.0 {
        if choose < pc {
            let f = coat_frame(sp);
            let vc = f.to_local(v);
            if vc.z <= 0.0 {
                return None;
            }
            let lc = reflect(vc, ggx_vndf_sample(u, vc, sp.clearcoat_alpha).dir);
            // Below the coat's horizon (or the base's) the lobe is zero:
            // such samples are lost, as `coat_pdf` leaves them out.
            let l = f.to_world(lc);
            return (lc.z > 0.0 && l.z > 0.0).then_some(l);
        }
        return base_sample_with(sp, v, (choose - pc) / (1.0 - pc), u);
    }
    base_sample_with(sp, v, choose, u)
}

/// Sample the layers below the coat: `choose` picks the diffuse or specular lobe.
#[inline]
fn base_sample_with(sp: &SurfacePoint, v: Vec3, choose: f32, u: Vec2) -> Option<Vec3> {
    let ps = specular_probability(sp, v.z);
    let l = if choose < ps {
        let h = match sp.distribution {
            Distribution::Ggx => ggx_vndf_sample(u, v, sp.alpha).dir,
            _ => sp.sample_half(u).dir,
        };
        reflect(v, h)
    } else {
        cosine_hemisphere(u).dir
    };
    (l.z > 0.0).then_some(l)
}

/// One reference sample at a shading point (the coat's exact mirror term
/// included, so the mean of samples is the full reflected radiance).
pub fn sample(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, rng: &mut Rng) -> Vec3 {
    let strategy = rng.next_f32();
    let lobe = rng.next_f32();
    let u = rng.next_vec2();
    sample_with(env, sp, sf, strategy, lobe, u)
}

/// [`sample`] from explicit uniforms — `strategy` picks environment or BRDF
/// sampling, `lobe` the BRDF lobe, `u` the direction — so a renderer can
/// feed stratified (randomised quasi-Monte Carlo) points.
pub fn sample_with(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, strategy: f32, lobe: f32, u: Vec2) -> Vec3 {
    let c_env = env_fraction(env, sp, sf.v.z);
    sample_strategy(env, sp, sf, strategy < c_env, c_env, lobe, u)
}

/// One sample of a fixed strategy (`use_env`) of the multi-sample balance
/// heuristic (Veach 1997, eq. 9.12) where a fraction `c_env` of all samples
/// draws from the environment and the rest from the BRDF:
/// f L (n·l) / (c_env p_env + (1 − c_env) p_brdf). Averaged over all samples
/// (in those proportions) it is unbiased, and it equals the one-sample
/// estimator when the strategy is drawn with probability `c_env`.
pub fn sample_strategy(
    env: &Environment,
    sp: &SurfacePoint,
    sf: &ShadingFrame,
    use_env: bool,
    c_env: f32,
    lobe: f32,
    u: Vec2,
) -> Vec3 {
    let p_env_choice = c_env;
    let l_world;
    let l_local;
    if use_env {
        let (d, _) = env.sample(u);
        l_world = d;
        l_local = sf.frame.to_local(d);
    } else {
        match brdf_sample_with(sp, sf.v, lobe, u) {
            Some(l) => {
                l_local = l;
                l_world = sf.frame.to_world(l);
            }
            None => return coat_mirror(env, sp, sf),
        }
    }
    let mut result = coat_mirror(env, sp, sf);
    if l_local.z > 0.0 {
        let f = sp.eval(sf.v, l_local);
        if f != Vec3::ZERO {
            let pdf = (1.0 - p_env_choice) * brdf_pdf(sp, sf.v, l_local) + p_env_choice * env.pdf(l_world);
            if pdf > 0.0 {
                result += f * env.radiance(l_world) * (l_local.z / pdf);
            }
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::BrdfModel;
    use crate::image::Image;
    use crate::material::Preset;

    #[test]
    fn only_a_near_delta_lobe_alone_skips_environment_sampling() {
        let env = Environment::from_equirect(Image::filled(8, 4, Vec3::ONE), 0.0, 1.0);
        let black = Environment::from_equirect(Image::filled(8, 4, Vec3::ZERO), 0.0, 1.0);
        let at = |m: crate::material::Material| m.at(Vec2::ZERO, BrdfModel::CookTorrance);
        let mirror = at(Preset::Silver.material(0.0));
        assert_eq!(env_fraction(&env, &mirror, 0.7), 0.0);
        // Roughness 0.05 (α = 0.0025) is a lobe of its own, sampled both ways.
        assert_eq!(env_fraction(&env, &at(Preset::Silver.material(0.05)), 0.7), 0.5);
        // A smooth plastic's diffuse lobe wants the environment's samples.
        assert_eq!(env_fraction(&env, &at(Preset::RedPlastic.material(0.0)), 0.7), 0.5);
        // So does a rough coat over a mirror metal.
        let mut coated = Preset::Silver.material(0.0);
        coated.clearcoat = 1.0;
        coated.clearcoat_roughness = 0.3;
        assert_eq!(env_fraction(&env, &at(coated), 0.7), 0.5);
        // A black map cannot be sampled at all.
        assert_eq!(env_fraction(&black, &at(Preset::Silver.material(0.3)), 0.7), 0.0);
    }
}
