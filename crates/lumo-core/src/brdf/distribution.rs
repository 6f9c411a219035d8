//! Normal distribution functions D(h), each normalised so that
//! ∫ D(h) (n·h) dω_h = 1 over the hemisphere (the projected-area condition).
//! All take `alpha` = roughness², the lecture's "m".
//!
//! Each comes in two forms: of n·h (the textbook signature), and of the
//! local half vector h (z = n), which gets sin²θ = h.x² + h.y² without the
//! cancellation of 1 − (n·h)²: near-mirror lobes (α ~ 1e-3) are narrower
//! than f32 can resolve through cos θ alone, since cos(1e-4) rounds to 1.

use glam::Vec3;
use std::f32::consts::PI;

/// GGX from cos²θ and sin²θ: α² / (π (cos²θ α² + sin²θ)²).
#[inline]
pub fn d_ggx_cs(cos2: f32, sin2: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = cos2 * a2 + sin2;
    a2 / (PI * d * d)
}

/// [`d_ggx`] of the local half vector (robust near the lobe's peak).
#[inline]
pub fn d_ggx_local(h: Vec3, alpha: f32) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    d_ggx_cs(h.z * h.z, h.x * h.x + h.y * h.y, alpha)
}

/// [`d_beckmann`] of the local half vector.
#[inline]
pub fn d_beckmann_local(h: Vec3, alpha: f32) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let c2 = h.z * h.z;
    let s2 = h.x * h.x + h.y * h.y;
    let a2 = alpha * alpha;
    (-(s2 / c2) / a2).exp() / (PI * a2 * c2 * c2)
}

/// [`d_blinn_phong`] of the local half vector: (cos θ)^n = exp(½ n ln(1 − sin²θ)).
#[inline]
pub fn d_blinn_phong_local(h: Vec3, alpha: f32) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let n = blinn_phong_exponent(alpha);
    let s2 = (h.x * h.x + h.y * h.y).min(1.0);
    (n + 2.0) / (2.0 * PI) * (0.5 * n * (-s2).ln_1p()).exp()
}

/// GGX / Trowbridge-Reitz (Walter et al. 2007, eq. 33):
/// D = α² / (π ((n·h)² (α² − 1) + 1)²).
#[inline]
pub fn d_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let c2 = n_dot_h * n_dot_h;
    d_ggx_cs(c2, (1.0 - c2).max(0.0), alpha)
}

/// Beckmann (Walter et al. 2007, eq. 25):
/// D = exp(−tan²θ/α²) / (π α² cos⁴θ).
#[inline]
pub fn d_beckmann(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let c2 = n_dot_h * n_dot_h;
    let a2 = alpha * alpha;
    let tan2 = (1.0 - c2) / c2;
    (-tan2 / a2).exp() / (PI * a2 * c2 * c2)
}

/// Exponent of the Blinn-Phong lobe equivalent to Beckmann/GGX `alpha`:
/// n = 2/α² − 2 (Walter et al. 2007, §5.2; Karis 2013).
#[inline]
pub fn blinn_phong_exponent(alpha: f32) -> f32 {
    (2.0 / (alpha * alpha) - 2.0).max(0.0)
}

/// Normalised Blinn-Phong: D = (n + 2)/(2π) (n·h)^n, with n from
/// [`blinn_phong_exponent`].
#[inline]
pub fn d_blinn_phong(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let n = blinn_phong_exponent(alpha);
    (n + 2.0) / (2.0 * PI) * n_dot_h.powf(n)
}

/// Smith Λ for GGX (Heitz 2014, eq. 72): Λ = (−1 + sqrt(1 + α² tan²θ)) / 2.
#[inline]
pub fn lambda_ggx(n_dot_x: f32, alpha: f32) -> f32 {
    let c2 = (n_dot_x * n_dot_x).max(1e-12);
    let tan2 = ((1.0 - c2) / c2).max(0.0);
    0.5 * (-1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}
