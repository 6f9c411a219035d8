// render/reference.wgsl: the reference estimator on the GPU (composed after
// render/mc.wgsl, whose Globals and bindings it uses).
//
// Twin of lumo-core's estimate::reference (multi-sample MIS, balance
// heuristic, Veach 1997 eq. 9.12) with the environment strategy of
// environment::importance (luminance × sin θ piecewise-constant 2-D
// distribution, PBR 3rd ed. §14.2.4) and the ground-truth radiance of
// Environment::radiance (bilinear full-resolution equirect, u wraps, v
// clamps). Per frame each pixel draws N_e = diffuse_samples environment
// samples and N_b = specular_samples BRDF samples, each weighted
//   f L (n·l) / (N_e p_env + N_b p_brdf),
// so the sum over both sets is unbiased; progressive frames (new rotations)
// average to the converged reference.
//
// `env_tables` (binding 7) holds, at the offsets in Globals: the equirect's
// RGB texels (3 per texel), the importance weights (W·H), the conditional
// CDFs (H rows of W + 1) and the marginal CDF (H + 1).

@group(0) @binding(7) var<storage, read> env_tables: array<f32>;

// Rotation dimension ids of the reference strategies (mc uses 1 and 2).
const DIM_ENV: u32 = 3u;
const DIM_BRDF: u32 = 4u;
const DIM_LOBE: u32 = 5u;

// The equirect texel at row-major index i (EnvSampler's and Equirect's layout).
fn reference_texel(i: u32) -> vec3<f32> {
    let k = globals.env_texels_offset + 3u * i;
    return vec3<f32>(env_tables[k], env_tables[k + 1u], env_tables[k + 2u]);
}

// Equirect::bilinear at uv.
fn reference_equirect_bilinear(uv: vec2<f32>) -> vec3<f32> {
    let t = math_bilinear_taps_wrap_u(uv.x, uv.y, globals.env_width, globals.env_height);
    return math_bilinear_blend(
        t,
        reference_texel(t.index.x),
        reference_texel(t.index.y),
        reference_texel(t.index.z),
        reference_texel(t.index.w),
    );
}

// Environment::radiance: world direction → ground-truth radiance.
fn reference_radiance(d: vec3<f32>) -> vec3<f32> {
    let e = environment_to_env(d, globals.cos_rot, globals.sin_rot);
    return reference_equirect_bilinear(environment_dir_to_uv(e)) * globals.intensity;
}

// Environment → world: R_y(rotation)·d (YRotation::to_world).
fn reference_to_world(d: vec3<f32>) -> vec3<f32> {
    let c = globals.cos_rot;
    let s = globals.sin_rot;
    return vec3<f32>(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
}

struct CdfPick {
    index: u32,
    t: f32,
}

// importance::sample_cdf: index i with cdf[i] <= u < cdf[i + 1] (the first
// index whose value exceeds u, less one, clamped), and u's fraction in it.
fn reference_sample_cdf(offset: u32, n: u32, u: f32) -> CdfPick {
    // partition_point over cdf[0..=n]: the first index with cdf > u.
    var lo = 0u;
    var hi = n + 1u;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if env_tables[offset + mid] <= u {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    let i = min(select(lo - 1u, 0u, lo == 0u), n - 1u);
    let a = env_tables[offset + i];
    let b = env_tables[offset + i + 1u];
    var t = 0.5;
    if b > a {
        // 1 − f32::EPSILON, as Rust clamps.
        t = clamp((u - a) / (b - a), 0.0, 0.99999988);
    }
    return CdfPick(i, t);
}

struct EnvDirSample {
    // World direction.
    dir: vec3<f32>,
    pdf: f32,
}

// EnvSampler::sample + Environment::sample (to world).
fn reference_env_sample(u: vec2<f32>) -> EnvDirSample {
    let w = globals.env_width;
    let h = globals.env_height;
    let row = reference_sample_cdf(globals.env_marginal_offset, h, u.y);
    let col = reference_sample_cdf(globals.env_conditional_offset + row.index * (w + 1u), w, u.x);
    let uv = vec2<f32>((f32(col.index) + col.t) / f32(w), (f32(row.index) + row.t) / f32(h));
    let dir = environment_uv_to_dir(uv);
    let sin_theta = sin(uv.y * PI);
    let pdf_uv = env_tables[globals.env_weights_offset + row.index * w + col.index] * globals.env_uv_scale;
    var pdf = 0.0;
    if sin_theta > 0.0 {
        pdf = pdf_uv / (2.0 * PI * PI * sin_theta);
    }
    return EnvDirSample(reference_to_world(dir), pdf);
}

// EnvSampler::pdf of a world direction.
fn reference_env_pdf(d: vec3<f32>) -> f32 {
    let uv = environment_dir_to_uv(environment_to_env(d, globals.cos_rot, globals.sin_rot));
    let w = globals.env_width;
    let h = globals.env_height;
    let x = min(u32(uv.x * f32(w)), w - 1u);
    let y = min(u32(uv.y * f32(h)), h - 1u);
    let sin_theta = sin(uv.y * PI);
    if sin_theta <= 0.0 {
        return 0.0;
    }
    return env_tables[globals.env_weights_offset + y * w + x] * globals.env_uv_scale / (2.0 * PI * PI * sin_theta);
}

// reference::specular_probability.
fn reference_specular_probability(sp: SurfacePoint, n_dot_v: f32) -> f32 {
    let w = material_lobe_weights(sp, n_dot_v);
    if w.x + w.y <= 0.0 {
        return 0.5;
    }
    return w.y / (w.x + w.y);
}

// reference::brdf_pdf (local frame).
fn reference_brdf_pdf(sp: SurfacePoint, v: vec3<f32>, l: vec3<f32>) -> f32 {
    if l.z <= 0.0 {
        return 0.0;
    }
    let ps = reference_specular_probability(sp, v.z);
    let h = normalize(v + l);
    let v_dot_h = dot(v, h);
    var spec = 0.0;
    if v_dot_h > 0.0 {
        var pdf_h: f32;
        if sp.distribution == DISTRIBUTION_GGX {
            pdf_h = sampling_ggx_vndf_pdf(v, h, sp.alpha);
        } else {
            pdf_h = material_half_pdf(sp, h);
        }
        spec = sampling_half_to_light_pdf(pdf_h, v_dot_h);
    }
    return ps * spec + (1.0 - ps) * sampling_cosine_hemisphere_pdf(l.z);
}

// reference::brdf_sample_with: l (local) or z <= 0 for none.
fn reference_brdf_sample(sp: SurfacePoint, v: vec3<f32>, choose: f32, u: vec2<f32>) -> vec3<f32> {
    let ps = reference_specular_probability(sp, v.z);
    if choose < ps {
        var h: vec3<f32>;
        if sp.distribution == DISTRIBUTION_GGX {
            h = sampling_ggx_vndf_sample(u, v, sp.alpha).dir;
        } else {
            h = material_sample_half(sp, u).dir;
        }
        return sampling_reflect(v, h);
    }
    return sampling_cosine_hemisphere(u).dir;
}

// The radical inverse in base 3 (the lobe choice's stratification).
fn reference_radical_inverse3(i: u32) -> f32 {
    var n = i;
    var inv = 1.0 / 3.0;
    var x = 0.0;
    while n > 0u {
        x += f32(n % 3u) * inv;
        n /= 3u;
        inv /= 3.0;
    }
    return x;
}

// One direction's MIS-weighted term f L (n·l) / (N_e p_env + N_b p_brdf).
fn reference_term(sp: SurfacePoint, sf: ShadingFrame, l_world: vec3<f32>, n_env: f32, n_brdf: f32) -> vec3<f32> {
    let l = sampling_frame_to_local(sf.frame, l_world);
    if l.z <= 0.0 {
        return vec3<f32>(0.0);
    }
    let f = material_eval(sp, sf.v, l);
    if all(f == vec3<f32>(0.0)) {
        return vec3<f32>(0.0);
    }
    let pdf = n_brdf * reference_brdf_pdf(sp, sf.v, l) + n_env * reference_env_pdf(l_world);
    if pdf <= 0.0 {
        return vec3<f32>(0.0);
    }
    return f * reference_radiance(l_world) * (l.z / pdf);
}

// The frame's reference estimate at one surface point, the coat's exact
// mirror included once.
fn render_reference_shade(sp: SurfacePoint, sf: ShadingFrame, px: vec2<u32>) -> vec3<f32> {
    // A black map cannot be importance-sampled: BRDF samples only (c_env = 0).
    var ne = globals.diffuse_samples;
    if globals.env_uv_scale <= 0.0 {
        ne = 0u;
    }
    let nb = globals.specular_samples;
    let n_env = f32(ne);
    let n_brdf = f32(nb);
    let rot_e = sampling_pixel_rotation(globals.seed, px.x, px.y, DIM_ENV);
    let rot_b = sampling_pixel_rotation(globals.seed, px.x, px.y, DIM_BRDF);
    let rot_l = sampling_pixel_rotation(globals.seed, px.x, px.y, DIM_LOBE).x;
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < ne; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, ne), rot_e);
        sum += reference_term(sp, sf, reference_env_sample(u).dir, n_env, n_brdf);
    }
    for (var i = 0u; i < nb; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, nb), rot_b);
        let choose = sampling_wrap_unit(reference_radical_inverse3(i) + rot_l);
        let l = reference_brdf_sample(sp, sf.v, choose, u);
        if l.z > 0.0 {
            sum += reference_term(sp, sf, sampling_frame_to_world(sf.frame, l), n_env, n_brdf);
        }
    }
    let coat = estimate_coat_mirror(sp, sf, reference_radiance(estimate_coat_mirror_dir(sf)));
    return sum + coat;
}
