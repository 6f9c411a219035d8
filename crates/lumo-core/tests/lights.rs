//! Punctual lights and photometry: the inverse-square law, the lecture's
//! non-area-light shading relation, the spot's flux convention, and the
//! sun estimate of an environment map.

use lumo_core::brdf::BrdfModel;
use lumo_core::environment::builtin::{builtin_image, sun_direction, SUN_ANGULAR_RADIUS, SUN_RADIANCE};
use lumo_core::environment::equirect::Equirect;
use lumo_core::environment::sun::estimate_sun;
use lumo_core::estimate::{punctual, ShadingFrame};
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::light::{point_intensity_from_flux, spot_intensity_from_flux, Light};
use lumo_core::material::Material;
use std::f32::consts::PI;

#[test]
fn point_light_follows_the_inverse_square_law() {
    let light = Light::Point {
        position: Vec3::new(1.0, 2.0, 3.0),
        intensity: Vec3::new(10.0, 20.0, 30.0),
    };
    for d in [0.5f32, 1.0, 2.0, 7.5, 100.0] {
        let p = Vec3::new(1.0, 2.0, 3.0) + Vec3::new(0.6, 0.0, 0.8) * d;
        let s = light.illuminate(p).unwrap();
        let want = Vec3::new(10.0, 20.0, 30.0) / (d * d);
        assert!(
            (s.irradiance - want).abs().max_element() <= want.max_element() * 1e-5,
            "d = {d}"
        );
        assert!((s.l - (-Vec3::new(0.6, 0.0, 0.8))).length() < 1e-5);
    }
    // Flux → intensity: Φ / 4π, so 4π W give 1 W/sr.
    assert!((point_intensity_from_flux(Vec3::splat(4.0 * PI)) - Vec3::ONE).length() < 1e-6);
}

#[test]
fn lambert_under_a_directional_light_is_c_over_pi_e_cos() {
    // L = (C/π)·E·cos θ for a white-furnace-exact Lambert (specular 0).
    let c = Vec3::new(0.8, 0.5, 0.2);
    let mat = Material {
        base_color: c,
        specular: 0.0,
        ..Material::default()
    };
    let sp = mat.at(Vec2::ZERO, BrdfModel::CookTorrance);
    let e = Vec3::new(3.0, 2.0, 1.0);
    let light = Light::Directional {
        direction: Vec3::new(0.0, -1.0, 0.0),
        irradiance: e,
    };
    for deg in [0.0f32, 10.0, 30.0, 60.0, 85.0, 95.0] {
        let t = deg.to_radians();
        let n = Vec3::new(t.sin(), t.cos(), 0.0);
        let sf = ShadingFrame::new(n, Vec3::new(0.0, 0.6, 0.8).normalize());
        let got = punctual(&[light], &sp, &sf, Vec3::ZERO);
        let want = c / PI * e * t.cos().max(0.0);
        assert!((got - want).abs().max_element() <= 1e-5, "{deg}°: {got} vs {want}");
    }
}

#[test]
fn spot_cone_and_flux_convention() {
    // A hard cone (inner = outer) of flux Φ emits exactly Φ: integrate I(θ)
    // over the sphere at unit distance (E = I/d² = I for d = 1).
    let flux = 100.0f32;
    for outer_deg in [10.0f32, 30.0, 60.0] {
        let outer = outer_deg.to_radians();
        let i0 = spot_intensity_from_flux(Vec3::splat(flux), outer);
        let hard = Light::spot(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), i0, outer, outer);
        let soft = Light::spot(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), i0, 0.5 * outer, outer);
        let (mut emitted_hard, mut emitted_soft) = (0.0f64, 0.0f64);
        let n = 20000;
        for k in 0..n {
            // Rings of equal solid angle around the −Z axis.
            let cos_t = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let sin_t = (1.0 - cos_t * cos_t).sqrt();
            let p = Vec3::new(sin_t as f32, 0.0, -cos_t as f32);
            let ring = 4.0 * std::f64::consts::PI / n as f64;
            if let Some(s) = hard.illuminate(p) {
                emitted_hard += s.irradiance.x as f64 * ring;
            }
            if let Some(s) = soft.illuminate(p) {
                emitted_soft += s.irradiance.x as f64 * ring;
            }
        }
        assert!(
            (emitted_hard - flux as f64).abs() < 0.01 * flux as f64,
            "{outer_deg}°: {emitted_hard}"
        );
        assert!(emitted_soft < emitted_hard && emitted_soft > 0.3 * emitted_hard);
        // Full intensity inside the inner cone, none outside the outer.
        let axis = soft.illuminate(Vec3::new(0.0, 0.0, -2.0)).unwrap().irradiance;
        assert!((axis - i0 / 4.0).abs().max_element() < 1e-4 * i0.x);
        let out = (outer + 0.01).tan();
        assert!(soft.illuminate(Vec3::new(out, 0.0, -1.0)).is_none());
    }
}

#[test]
fn the_built_in_sun_is_found_with_its_irradiance() {
    let eq = Equirect::new(builtin_image("sky").unwrap());
    let sun = estimate_sun(&eq).expect("a sun");
    let angle = sun.direction.dot(sun_direction()).clamp(-1.0, 1.0).acos().to_degrees();
    assert!(angle < 0.2, "direction off by {angle}°");
    // Analytic: L_sun · Ω_disc (the disc is small: cos weighting ≈ 1).
    let omega = 2.0 * PI * (1.0 - SUN_ANGULAR_RADIUS.cos());
    let want = SUN_RADIANCE * omega;
    // The rasterised disc's edge texels are partly sky: within 3 %.
    let rel = ((sun.irradiance - want) / want).abs().max_element();
    assert!(rel < 0.03, "irradiance {} vs {want} ({rel})", sun.irradiance);
    // A uniform map has no sun.
    assert!(estimate_sun(&Equirect::new(builtin_image("white").unwrap())).is_none());
}
