//! Geometric attenuation (masking-shadowing) G(v, l, h).

use super::distribution::lambda_ggx;
use super::MIN_DOT;

/// Cook & Torrance 1982 / Blinn 1977, the lecture's form:
/// G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h)).
#[inline]
pub fn g_cook_torrance(n_dot_h: f32, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> f32 {
    let vh = v_dot_h.max(MIN_DOT);
    let g = (2.0 * n_dot_h * n_dot_v / vh).min(2.0 * n_dot_h * n_dot_l / vh);
    g.clamp(0.0, 1.0)
}

/// Smith G1 for GGX (Walter et al. 2007, eq. 34): 2 / (1 + sqrt(1 + α² tan²θ)).
#[inline]
pub fn g1_smith_ggx(n_dot_x: f32, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda_ggx(n_dot_x, alpha))
}

/// Separable Smith GGX (Walter et al. 2007): G = G1(v) G1(l).
#[inline]
pub fn g_smith_separable(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    g1_smith_ggx(n_dot_v, alpha) * g1_smith_ggx(n_dot_l, alpha)
}

/// Height-correlated Smith GGX (Heitz 2014, eq. 99): G = 1 / (1 + Λ(v) + Λ(l)).
#[inline]
pub fn g_smith_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda_ggx(n_dot_v, alpha) + lambda_ggx(n_dot_l, alpha))
}

/// Schlick-GGX (Karis 2013, UE4): G1 = (n·x) / ((n·x)(1 − k) + k) with
/// k = α/2, the value Karis gives for image-based lighting.
#[inline]
pub fn g_schlick_ggx(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let k = alpha * 0.5;
    let g1 = |x: f32| x / (x * (1.0 - k) + k).max(1e-12);
    g1(n_dot_v) * g1(n_dot_l)
}

/// tri-Ace's implicit term (Gotanda 2010): the visibility 1/(4 max(n·l, n·v)),
/// i.e. G = (n·l)(n·v)/max(n·l, n·v) = min(n·l, n·v).
#[inline]
pub fn g_tri_ace(n_dot_v: f32, n_dot_l: f32) -> f32 {
    n_dot_v.min(n_dot_l).max(0.0)
}
