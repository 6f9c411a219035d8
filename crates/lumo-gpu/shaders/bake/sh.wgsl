// bake/sh.wgsl: twin of lumo-core/src/bake/sh.rs. Diffuse irradiance from
// nine spherical-harmonic coefficients of radiance (Ramamoorthi & Hanrahan
// 2001, "An Efficient Representation for Irradiance Environment Maps"):
//
//   E(n) = Σ_lm Â_l L_lm Y_lm(n),   Â_0 = π, Â_1 = 2π/3, Â_2 = π/4   (their eq. 7)
//
// with the real basis of bands 0–2 and the paper's constants (eq. 3, the
// prelude's SH_Y* generated from lumo_core::bake::sh), evaluated on the
// components of a unit direction in the environment frame as they are (+Y
// up); coefficient order l(l+1)+m. Exact for radiance of bands ≤ 2; the
// paper bounds the truncation by 9 % at worst (~1–3 % on average). E can
// dip below zero behind bright lobes (ringing): the clamp to 0 belongs to
// the caller, as in Rust (PrefilteredIbl::irradiance,
// estimate/prefiltered.wgsl's prefiltered_irradiance).

// Nine RGB coefficients of radiance, one vec4 each (rgb used, w = 0).
// Host layout: lumo_gpu::prefiltered::GpuSh9 (tests/layout.rs).
struct Sh9 {
    coeffs: array<vec4<f32>, 9>,
}

// The nine basis functions Y_lm at unit direction d (order as Sh9).
fn sh_basis(d: vec3<f32>) -> array<f32, 9> {
    let x = d.x;
    let y = d.y;
    let z = d.z;
    return array<f32, 9>(
        SH_Y00,
        SH_Y1 * y,
        SH_Y1 * z,
        SH_Y1 * x,
        SH_Y2_OFF * x * y,
        SH_Y2_OFF * y * z,
        SH_Y20 * (3.0 * z * z - 1.0),
        SH_Y2_OFF * x * z,
        SH_Y22 * (x * x - y * y),
    );
}

// Irradiance at unit normal n (environment frame): Σ Â_l L_lm Y_lm(n),
// summed in the Rust twin's order (index 0 first), not clamped.
fn sh_irradiance(sh: Sh9, n: vec3<f32>) -> vec3<f32> {
    let y = sh_basis(n);
    var s = vec3<f32>(0.0);
    s = s + sh.coeffs[0].xyz * (SH_A_HAT_0 * y[0]);
    s = s + sh.coeffs[1].xyz * (SH_A_HAT_1 * y[1]);
    s = s + sh.coeffs[2].xyz * (SH_A_HAT_1 * y[2]);
    s = s + sh.coeffs[3].xyz * (SH_A_HAT_1 * y[3]);
    s = s + sh.coeffs[4].xyz * (SH_A_HAT_2 * y[4]);
    s = s + sh.coeffs[5].xyz * (SH_A_HAT_2 * y[5]);
    s = s + sh.coeffs[6].xyz * (SH_A_HAT_2 * y[6]);
    s = s + sh.coeffs[7].xyz * (SH_A_HAT_2 * y[7]);
    s = s + sh.coeffs[8].xyz * (SH_A_HAT_2 * y[8]);
    return s;
}
