// material.wgsl: twin of lumo-core/src/material.rs (SurfacePoint's methods).
// The metallic-roughness base with a dielectric specular strength, under the
// lecture's clear coat and white layer:
//
//   f_base = (1 − metallic) [ (1 − s·max(F_d)) f_diffuse + s F_d f_spec ]
//          + metallic F_m f_spec,          f_spec = D G / (4 n·l n·v)
//   f      = f_base (1 − c F_c(n_c·v)) (1 − m) + m/π (1 − c F_c(n_c·v)) + f_c
//
// n_c the coat's normal (the base's unless a glTF clearcoatNormalTexture
// bends it). lumo's own coat (clearcoat_alpha = MIN_ALPHA) is a mirror, a
// delta lobe the estimators add as one exact lookup (estimate/estimate.wgsl),
// f_c = 0; a glTF rough coat is the GGX lobe f_c of material_eval_coat_lobe.

// A material evaluated at one surface point, in the shading frame (z = n).
// Host layout: lumo_gpu::GpuSurfacePoint (tests/layout.rs holds them equal).
struct SurfacePoint {
    base_color: vec3<f32>,
    metallic: f32,
    f0: vec3<f32>,
    roughness: f32,
    alpha: f32,
    specular: f32,
    clearcoat: f32,
    clearcoat_f0: f32,
    white: f32,
    distribution: u32,
    shadowing: u32,
    diffuse: u32,
    // The coat's normal in the shading frame (+z: the base's).
    coat_normal: vec3<f32>,
    // GGX α of the coat: MIN_ALPHA is lumo's mirror coat, above it a rough
    // (glTF) coat whose lobe material_eval includes.
    clearcoat_alpha: f32,
}

// D(h) of the local half vector h.
fn material_d(sp: SurfacePoint, h: vec3<f32>) -> f32 {
    switch sp.distribution {
        case DISTRIBUTION_BECKMANN: {
            return brdf_d_beckmann_local(h, sp.alpha);
        }
        case DISTRIBUTION_BLINN_PHONG: {
            return brdf_d_blinn_phong_local(h, sp.alpha);
        }
        default: {
            return brdf_d_ggx_local(h, sp.alpha);
        }
    }
}

// G(v, l, h); zero when either direction is below the horizon.
fn material_g(sp: SurfacePoint, n_dot_h: f32, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> f32 {
    if n_dot_v <= 0.0 || n_dot_l <= 0.0 {
        return 0.0;
    }
    switch sp.shadowing {
        case SHADOWING_SMITH_SEPARABLE: {
            return brdf_g_smith_separable(n_dot_v, n_dot_l, sp.alpha);
        }
        case SHADOWING_SMITH_CORRELATED: {
            return brdf_g_smith_correlated(n_dot_v, n_dot_l, sp.alpha);
        }
        case SHADOWING_SCHLICK_GGX: {
            return brdf_g_schlick_ggx(n_dot_v, n_dot_l, sp.alpha);
        }
        case SHADOWING_TRI_ACE: {
            return brdf_g_tri_ace(n_dot_v, n_dot_l);
        }
        default: {
            return brdf_g_cook_torrance(n_dot_h, n_dot_v, n_dot_l, v_dot_h);
        }
    }
}

// Sample a half vector from D (pdf over half vectors: D(h)(n·h)).
fn material_sample_half(sp: SurfacePoint, u: vec2<f32>) -> DirSample {
    switch sp.distribution {
        case DISTRIBUTION_BECKMANN: {
            return sampling_beckmann_sample_half(u, sp.alpha);
        }
        case DISTRIBUTION_BLINN_PHONG: {
            return sampling_blinn_phong_sample_half(u, sp.alpha);
        }
        default: {
            return sampling_ggx_sample_half(u, sp.alpha);
        }
    }
}

// pdf of material_sample_half: D(h)(n·h), h local.
fn material_half_pdf(sp: SurfacePoint, h: vec3<f32>) -> f32 {
    return material_d(sp, h) * max(h.z, 0.0);
}

// Fresnel weight of the specular lobe at v·h: (1 − metallic) s F_d + metallic F_m,
// one Schlick weight (1 − v·h)^5 for both F0s.
fn material_specular_fresnel(sp: SurfacePoint, v_dot_h: f32) -> vec3<f32> {
    let w = math_pow5(1.0 - clamp(v_dot_h, 0.0, 1.0));
    let fd = (sp.f0 + (vec3<f32>(1.0) - sp.f0) * w) * sp.specular;
    let fm = sp.base_color + (vec3<f32>(1.0) - sp.base_color) * w;
    return fd * (1.0 - sp.metallic) + fm * sp.metallic;
}

// Scale of the diffuse lobe at v·h: (1 − metallic)(1 − s·max(F_d)).
fn material_diffuse_scale(sp: SurfacePoint, v_dot_h: f32) -> f32 {
    if sp.metallic >= 1.0 {
        return 0.0; // metals have no diffuse term
    }
    let fd = brdf_f_schlick(sp.f0, v_dot_h) * sp.specular;
    return (1.0 - sp.metallic) * (1.0 - max(max(fd.x, fd.y), fd.z));
}

// The diffuse BRDF value (without the Fresnel scale).
fn material_diffuse_brdf(sp: SurfacePoint, n_dot_v: f32, n_dot_l: f32, l_dot_h: f32) -> vec3<f32> {
    switch sp.diffuse {
        case DIFFUSE_DISNEY_RENORMALIZED: {
            return brdf_disney_renormalized(sp.base_color, n_dot_v, n_dot_l, l_dot_h, sp.roughness);
        }
        default: {
            return brdf_lambert(sp.base_color);
        }
    }
}

// Weight of the coat's reflection: c F_c(n·v) (`n_dot_v` with the coat's
// normal, material_coat_n_dot_v).
fn material_coat_reflectance(sp: SurfacePoint, n_dot_v: f32) -> f32 {
    return sp.clearcoat * brdf_f_schlick_scalar(sp.clearcoat_f0, n_dot_v);
}

// A rough (glTF) coat: a GGX lobe in material_eval, not a mirror.
fn material_coat_is_rough(sp: SurfacePoint) -> bool {
    return sp.clearcoat > 0.0 && sp.clearcoat_alpha > MIN_ALPHA;
}

// A mirror coat the estimators add as one exact lookup.
fn material_coat_is_mirror(sp: SurfacePoint) -> bool {
    return sp.clearcoat > 0.0 && sp.clearcoat_alpha <= MIN_ALPHA;
}

// n_c·v for the coat's normal (v.z exactly when it is the base's, as Rust).
fn material_coat_n_dot_v(sp: SurfacePoint, v: vec3<f32>) -> f32 {
    if all(sp.coat_normal == vec3<f32>(0.0, 0.0, 1.0)) {
        return v.z;
    }
    return dot(sp.coat_normal, v);
}

// A rough coat's lobe c F(v·h) D G / (4 (n_c·l)(n_c·v)) about the coat's
// normal: GGX with the height-correlated Smith G (lumo-core's COAT_LOBE,
// glTF's clear coat), foreshortened by the coat's own n_c·l (glTF sample
// viewer: clearcoatNdotL). The estimators multiply material_eval by the
// shading normal's n·l = l.z, so the lobe is returned as
// f_c (n_c·l)/(n·l) = c F D G / (4 (n·l)(n_c·v)); for n_c = n the two are
// one. D from cos²θ and 1 − cos²θ of n_c·h, as the Rust twin.
fn material_eval_coat_lobe(sp: SurfacePoint, v: vec3<f32>, l: vec3<f32>) -> f32 {
    if !material_coat_is_rough(sp) {
        return 0.0;
    }
    let n = sp.coat_normal;
    let n_dot_v = dot(n, v);
    let n_dot_l = dot(n, l);
    if n_dot_v <= 0.0 || n_dot_l <= 0.0 || l.z <= 0.0 {
        return 0.0;
    }
    let h = normalize(v + l);
    let n_dot_h = max(dot(n, h), 0.0);
    let v_dot_h = max(dot(v, h), 0.0);
    let cos2 = n_dot_h * n_dot_h;
    let d = brdf_d_ggx_cs(cos2, max(1.0 - cos2, 0.0), sp.clearcoat_alpha);
    let g = brdf_g_smith_correlated(n_dot_v, n_dot_l, sp.clearcoat_alpha);
    return sp.clearcoat * brdf_f_schlick_scalar(sp.clearcoat_f0, v_dot_h) * d * g
        / (4.0 * brdf_clamp_dot(l.z) * brdf_clamp_dot(n_dot_v));
}

// What the coat passes to the layers below: 1 − c F_c(n·v).
fn material_coat_transmittance(sp: SurfacePoint, n_dot_v: f32) -> f32 {
    return 1.0 - material_coat_reflectance(sp, n_dot_v);
}

// Diffuse part of the base: (1 − metallic)(1 − s max F_d) f_diffuse.
fn material_eval_diffuse_lobe(sp: SurfacePoint, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> vec3<f32> {
    let scale = material_diffuse_scale(sp, v_dot_h);
    if scale <= 0.0 {
        return vec3<f32>(0.0);
    }
    // l·h = v·h for the half vector of v and l.
    return material_diffuse_brdf(sp, n_dot_v, n_dot_l, v_dot_h) * scale;
}

// Specular part of the base: F D G / (4 n·l n·v), clamped denominators.
fn material_eval_specular_lobe(sp: SurfacePoint, n_dot_v: f32, n_dot_l: f32, h: vec3<f32>, v_dot_h: f32) -> vec3<f32> {
    let g = material_g(sp, max(h.z, 0.0), n_dot_v, n_dot_l, v_dot_h);
    let d = material_d(sp, h);
    return material_specular_fresnel(sp, v_dot_h) * (d * g / (4.0 * brdf_clamp_dot(n_dot_l) * brdf_clamp_dot(n_dot_v)));
}

// The non-delta BRDF f(v, l) (local frame), coat attenuation (with the coat's
// n_c·v), white layer and a rough coat's lobe included.
fn material_eval(sp: SurfacePoint, v: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    return material_eval_weighted(sp, v, l, 1.0, 1.0);
}

// SurfacePoint::eval_weighted: the base's specular lobe scaled by w_spec,
// a rough coat's lobe by w_coat (the extracted caps' share beyond the
// chain's mip 0, estimate/caps.wgsl).
fn material_eval_weighted(sp: SurfacePoint, v: vec3<f32>, l: vec3<f32>, w_spec: f32, w_coat: f32) -> vec3<f32> {
    let n_dot_v = v.z;
    let n_dot_l = l.z;
    if n_dot_v <= 0.0 || n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let h = normalize(v + l);
    let v_dot_h = max(dot(v, h), 0.0);
    let base = material_eval_diffuse_lobe(sp, n_dot_v, n_dot_l, v_dot_h)
        + material_eval_specular_lobe(sp, n_dot_v, n_dot_l, h, v_dot_h) * w_spec;
    let t = material_coat_transmittance(sp, material_coat_n_dot_v(sp, v));
    let layered = base * t * (1.0 - sp.white) + vec3<f32>(sp.white * FRAC_1_PI * t);
    if material_coat_is_rough(sp) {
        return layered + vec3<f32>(material_eval_coat_lobe(sp, v, l) * w_coat);
    }
    return layered;
}

// How much a rough coat's lobe reflects towards v (0 for none or a
// mirror), beside material_lobe_weights, for choosing a lobe.
fn material_coat_lobe_weight(sp: SurfacePoint, v: vec3<f32>) -> f32 {
    if material_coat_is_rough(sp) {
        return material_coat_reflectance(sp, max(material_coat_n_dot_v(sp, v), 0.0));
    }
    return 0.0;
}

// Rough (diffuse, specular) reflectances towards v, for choosing a lobe.
fn material_lobe_weights(sp: SurfacePoint, n_dot_v: f32) -> vec2<f32> {
    let t = material_coat_transmittance(sp, n_dot_v);
    let spec = color_luminance(material_specular_fresnel(sp, n_dot_v)) * (1.0 - sp.white) * t;
    let diff = (color_luminance(sp.base_color) * material_diffuse_scale(sp, n_dot_v) * (1.0 - sp.white) + sp.white) * t;
    return vec2<f32>(max(diff, 0.0), max(spec, 0.0));
}
