// estimate/caps.wgsl: twin of lumo-core/src/estimate/caps.rs — the map's
// extracted bright sources (a sun, softboxes) as spherical caps of uniform
// radiance, shaded with the full BRDF beside the split sum of the rest of
// the map (issue 12). Per sub-pixel sample k, one direction uniform in each
// cap and one from the reference's BRDF mixture (shared by every cap),
// combined by the power heuristic (Veach 1997, eq. 9.13, β = 2):
//
//   ⟨L⟩ = f L (n·l₁) p_cap / (p_cap² + p_brdf²)(l₁)
//       + 1[l₂ ∈ cap] f L (n·l₂) p_brdf / (p_cap² + p_brdf²)(l₂)
//       + 1[r_coat ∈ cap] L c F_c(n_c·v)           (a mirror coat)
//
// WGSL cannot pass runtime-sized arrays to functions, so the caller loops
// over its storage array of caps (render/shade.wgsl's `caps`):
//
//   let s = caps_sample_at_pixel(seed, px.x, px.y, k);
//   let b = caps_brdf_draw(sp, sf, s);
//   let w = prefiltered_lobe_weights(prefiltered, sp);
//   for (var i = 0u; i < count; i++) { c += caps_shade_one(caps[i], sp, sf, s, b, w); }

// Host twin: lumo_gpu::prefiltered::GpuCapLight (tests/layout.rs).
struct CapLight {
    // Unit direction towards the cap's centre (world space).
    direction: vec3<f32>,
    // 1 − cos θ_max (a sun's ~1e-5 keeps its digits).
    one_minus_cos: f32,
    // Radiance over the cap, the environment's intensity applied.
    radiance: vec3<f32>,
    _pad: f32,
}

struct CapSample {
    u_cap: vec2<f32>,
    u_brdf: vec2<f32>,
    lobe: f32,
}

// LobeWeights: the caps' share of the base's specular lobe and of the coat
// (min(λ, 1) of the chain's lod at each roughness when the chain's mip 0
// holds the whole map; 1 otherwise), prefiltered_lobe_weights.
struct CapLobeWeights {
    specular: f32,
    coat: f32,
}

// CapBrdf: the BRDF strategy's local direction (l.z <= 0: none) and its
// world twin, and the mirror coat's direction (coat false: no mirror coat).
struct CapBrdf {
    l: vec3<f32>,
    l_world: vec3<f32>,
    coat_dir: vec3<f32>,
    coat: bool,
}

fn caps_solid_angle(c: CapLight) -> f32 {
    return TAU * c.one_minus_cos;
}

fn caps_pdf(c: CapLight) -> f32 {
    return 1.0 / caps_solid_angle(c);
}

fn caps_contains(c: CapLight, d: vec3<f32>) -> bool {
    return 1.0 - dot(d, c.direction) <= c.one_minus_cos;
}

// CapLight::sample: 1 − cos θ = u.x (1 − cos θ_max), φ = 2π u.y.
fn caps_sample(c: CapLight, u: vec2<f32>) -> vec3<f32> {
    let t = u.x * c.one_minus_cos;
    let sin_theta = sqrt(max(t * (2.0 - t), 0.0));
    return sampling_frame_to_world(sampling_frame_new(c.direction),
        sampling_spherical_dir_cs(1.0 - t, sin_theta, TAU * u.y));
}

// CapSample::at_pixel: the (0, 2)-sequence point k rotated by the pixel's
// CAP_DIR and CAP_BRDF offsets, the lobe choice Φ₃(k) by its CAP_LOBE one.
fn caps_sample_at_pixel(seed: u32, x: u32, y: u32, k: u32) -> CapSample {
    let p = vec2<f32>(sampling_radical_inverse_base2(k), sampling_sobol_dim2(k));
    var s: CapSample;
    s.u_cap = sampling_cranley_patterson(p, sampling_pixel_rotation(seed, x, y, SAMPLING_DIM_CAP_DIR));
    s.u_brdf = sampling_cranley_patterson(p, sampling_pixel_rotation(seed, x, y, SAMPLING_DIM_CAP_BRDF));
    s.lobe = fract(sampling_radical_inverse3(k) + sampling_pixel_rotation(seed, x, y, SAMPLING_DIM_CAP_LOBE).x);
    return s;
}

fn caps_brdf_draw(sp: SurfacePoint, sf: ShadingFrame, s: CapSample) -> CapBrdf {
    var b: CapBrdf;
    b.l = reference_brdf_sample(sp, sf.v, s.lobe, s.u_brdf);
    b.l_world = vec3<f32>(0.0);
    if b.l.z > 0.0 {
        b.l_world = sampling_frame_to_world(sf.frame, b.l);
    }
    b.coat = material_coat_is_mirror(sp);
    b.coat_dir = vec3<f32>(0.0);
    if b.coat {
        b.coat_dir = sampling_frame_to_world(sf.frame, sampling_reflect(sf.v, sp.coat_normal));
    }
    return b;
}

fn caps_shade_one(c: CapLight, sp: SurfacePoint, sf: ShadingFrame, s: CapSample, b: CapBrdf, w: CapLobeWeights) -> vec3<f32> {
    let p_cap = caps_pdf(c);
    var sum = vec3<f32>(0.0);
    // Cap strategy.
    let l = sampling_frame_to_local(sf.frame, caps_sample(c, s.u_cap));
    if l.z > 0.0 {
        let f = material_eval_weighted(sp, sf.v, l, w.specular, w.coat);
        if any(f != vec3<f32>(0.0)) {
            let p_brdf = reference_brdf_pdf(sp, sf.v, l);
            sum += f * c.radiance * (l.z * p_cap / (p_cap * p_cap + p_brdf * p_brdf));
        }
    }
    // BRDF strategy: only the directions that land in the cap.
    if b.l.z > 0.0 && caps_contains(c, b.l_world) {
        let f = material_eval_weighted(sp, sf.v, b.l, w.specular, w.coat);
        let p_brdf = reference_brdf_pdf(sp, sf.v, b.l);
        sum += f * c.radiance * (b.l.z * p_brdf / (p_cap * p_cap + p_brdf * p_brdf));
    }
    // The coat's mirror is a delta lobe: the cap is in it or not.
    if b.coat && caps_contains(c, b.coat_dir) {
        sum += c.radiance * (material_coat_reflectance(sp, material_coat_n_dot_v(sp, sf.v)) * w.coat);
    }
    return sum;
}
