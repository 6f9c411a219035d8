// brdf/shadowing.wgsl: twin of lumo-core/src/brdf/shadowing.rs.
// Geometric attenuation G(v, l, h) (never the visibility G/(4 n·l n·v)).

// Cook & Torrance 1982 / Blinn 1977: G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h)).
fn brdf_g_cook_torrance(n_dot_h: f32, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> f32 {
    let vh = max(v_dot_h, MIN_DOT);
    let g = min(2.0 * n_dot_h * n_dot_v / vh, 2.0 * n_dot_h * n_dot_l / vh);
    return clamp(g, 0.0, 1.0);
}

// Smith G1 for GGX (Walter et al. 2007, eq. 34): 1 / (1 + Λ).
fn brdf_g1_smith_ggx(n_dot_x: f32, alpha: f32) -> f32 {
    return 1.0 / (1.0 + brdf_lambda_ggx(n_dot_x, alpha));
}

// Separable Smith GGX: G = G1(v) G1(l).
fn brdf_g_smith_separable(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    return brdf_g1_smith_ggx(n_dot_v, alpha) * brdf_g1_smith_ggx(n_dot_l, alpha);
}

// Height-correlated Smith GGX (Heitz 2014, eq. 99): G = 1 / (1 + Λ(v) + Λ(l)).
fn brdf_g_smith_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    return 1.0 / (1.0 + brdf_lambda_ggx(n_dot_v, alpha) + brdf_lambda_ggx(n_dot_l, alpha));
}

// Schlick-GGX G1 = (n·x) / ((n·x)(1 − k) + k) (the Rust twin's closure).
fn brdf_g1_schlick_ggx(x: f32, k: f32) -> f32 {
    return x / max(x * (1.0 - k) + k, 1e-12f);
}

// Schlick-GGX (Karis 2013), k = α/2.
fn brdf_g_schlick_ggx(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let k = alpha * 0.5;
    return brdf_g1_schlick_ggx(n_dot_v, k) * brdf_g1_schlick_ggx(n_dot_l, k);
}

// tri-Ace's implicit term (Gotanda 2010): G = min(n·l, n·v).
fn brdf_g_tri_ace(n_dot_v: f32, n_dot_l: f32) -> f32 {
    return max(min(n_dot_v, n_dot_l), 0.0);
}
