// brdf/diffuse.wgsl: twin of lumo-core/src/brdf/diffuse.rs.

// Lambert: f = C/π.
fn brdf_lambert(albedo: vec3<f32>) -> vec3<f32> {
    return albedo * FRAC_1_PI;
}

// Disney diffuse, renormalised (Burley 2012; Lagarde & de Rousiers 2014,
// listing 1): f = C/π · F_D(n·l) F_D(n·v) · s, F_D(x) = 1 + (f90 − 1)(1 − x)^5,
// f90 = 0.5 r + 2 (l·h)² r, s = lerp(1, 1/1.51, r), r perceptual roughness.
fn brdf_disney_renormalized(albedo: vec3<f32>, n_dot_v: f32, n_dot_l: f32, l_dot_h: f32, roughness: f32) -> vec3<f32> {
    let energy_bias = 0.5 * roughness;
    let energy_factor = 1.0 + (1.0 / 1.51 - 1.0) * roughness;
    let f90 = energy_bias + 2.0 * l_dot_h * l_dot_h * roughness;
    let light = 1.0 + (f90 - 1.0) * math_pow5(1.0 - clamp(n_dot_l, 0.0, 1.0));
    let view = 1.0 + (f90 - 1.0) * math_pow5(1.0 - clamp(n_dot_v, 0.0, 1.0));
    return albedo * (FRAC_1_PI * light * view * energy_factor);
}
