//! Fresnel reflectance.

use glam::Vec3;

/// Schlick 1994's approximation on v·h: F = F0 + (1 − F0)(1 − v·h)^5.
#[inline]
pub fn f_schlick(f0: Vec3, v_dot_h: f32) -> Vec3 {
    let m = (1.0 - v_dot_h.clamp(0.0, 1.0)).powi(5);
    f0 + (Vec3::ONE - f0) * m
}

/// Scalar Schlick Fresnel (clear coat, dielectric weights).
#[inline]
pub fn f_schlick_scalar(f0: f32, v_dot_h: f32) -> f32 {
    let m = (1.0 - v_dot_h.clamp(0.0, 1.0)).powi(5);
    f0 + (1.0 - f0) * m
}

/// F0 of a dielectric of index of refraction `ior` against air:
/// ((ior − 1)/(ior + 1))², 0.04 for ior 1.5.
#[inline]
pub fn f0_from_ior(ior: f32) -> f32 {
    let r = (ior - 1.0) / (ior + 1.0);
    r * r
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn schlick_limits() {
        let f0 = Vec3::splat(0.04);
        assert!((f_schlick(f0, 1.0) - f0).length() < 1e-7);
        assert!((f_schlick(f0, 0.0) - Vec3::ONE).length() < 1e-7);
        assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-7);
        assert!((f_schlick_scalar(0.04, 0.5) - (0.04 + 0.96 / 32.0)).abs() < 1e-7);
    }
}
