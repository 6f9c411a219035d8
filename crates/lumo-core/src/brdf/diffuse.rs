//! Diffuse lobes.

use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

/// Lambert: f = C/π, so a white surface (C = 1) reflects exactly what it
/// receives: ∫ (1/π) cosθ dω = 1.
#[inline]
pub fn lambert(albedo: Vec3) -> Vec3 {
    albedo * FRAC_1_PI
}

/// Disney diffuse, renormalised for energy conservation (Burley 2012; Lagarde
/// & de Rousiers 2014, "Moving Frostbite to PBR", listing 1):
/// f = C/π · F_D(n·l) F_D(n·v) · s, with F_D(x) = 1 + (f90 − 1)(1 − x)^5,
/// f90 = b + 2 (l·h)² r, b = 0.5 r, s = lerp(1, 1/1.51, r), r the
/// perceptual ("linear") roughness.
#[inline]
pub fn disney_renormalized(albedo: Vec3, n_dot_v: f32, n_dot_l: f32, l_dot_h: f32, roughness: f32) -> Vec3 {
    let energy_bias = 0.5 * roughness;
    let energy_factor = 1.0 + (1.0 / 1.51 - 1.0) * roughness;
    let f90 = energy_bias + 2.0 * l_dot_h * l_dot_h * roughness;
    let light = 1.0 + (f90 - 1.0) * (1.0 - n_dot_l.clamp(0.0, 1.0)).powi(5);
    let view = 1.0 + (f90 - 1.0) * (1.0 - n_dot_v.clamp(0.0, 1.0)).powi(5);
    albedo * (FRAC_1_PI * light * view * energy_factor)
}
