// environment/importance.wgsl: twin of lumo-core/src/environment/importance.rs
// — importance sampling of the equirect with a density ∝ the bilinear
// luminance × sin θ: node values at the texel centres (and zero rows at the
// poles), a band picked by the marginal CDF, a patch by the band's
// conditional CDF, (s, t) inside it exactly from the bilinear density
// (importance_sample_linear), the uv → direction Jacobian 1/(2π² sin θ).
// Also the equirect's full-resolution bilinear lookup (Equirect::bilinear),
// which reads the same buffer.
//
// The tables travel in one storage buffer, `env_tables`, declared here at
// the binding a pipeline that samples the environment reserves for it
// (SHADE_BINDING_ENV_TABLES, generated from lumo_gpu::bindings): the
// equirect's RGB texels (3 per texel), the node values (H + 2 rows of W),
// the conditional CDFs (H + 1 bands of W + 1) and the marginal CDF (H + 2), at the
// offsets of an `EnvTables` record (host: lumo_gpu::renderer::scene_data's
// `reference_tables`, from EnvSampler::tables).

@group(0) @binding(SHADE_BINDING_ENV_TABLES) var<storage, read> env_tables: array<f32>;

struct EnvTables {
    width: u32,
    height: u32,
    // 1 / ∫∫ N du dv: p(u, v) = N(u, v) · uv_scale; 0 for a black map (no sampling).
    uv_scale: f32,
    texels_offset: u32,
    nodes_offset: u32,
    conditional_offset: u32,
    marginal_offset: u32,
    // 1: the equirect is the ground truth (lod-0 lookups read it), 0: the
    // cube's level 0 is.
    equirect_truth: u32,
}

// The equirect texel at row-major index i.
fn importance_texel(t: EnvTables, i: u32) -> vec3<f32> {
    let k = t.texels_offset + 3u * i;
    return vec3<f32>(env_tables[k], env_tables[k + 1u], env_tables[k + 2u]);
}

// Equirect::bilinear at uv (u wraps, v clamps; texel centres at (x + ½)/W).
fn importance_equirect_bilinear(t: EnvTables, uv: vec2<f32>) -> vec3<f32> {
    let b = math_bilinear_taps_wrap_u(uv.x, uv.y, t.width, t.height);
    return math_bilinear_blend(
        b,
        importance_texel(t, b.index.x),
        importance_texel(t, b.index.y),
        importance_texel(t, b.index.z),
        importance_texel(t, b.index.w),
    );
}

struct CdfPick {
    index: u32,
    t: f32,
}

// sample_cdf: the index i with cdf[i] <= u < cdf[i + 1] of the n + 1 values
// at `offset` (partition_point: the first index whose value exceeds u,
// less one, clamped), and u's fraction in that bin.
fn importance_sample_cdf(offset: u32, n: u32, u: f32) -> CdfPick {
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
    var f = 0.5;
    if b > a {
        // 1 − f32::EPSILON, as Rust clamps.
        f = clamp((u - a) / (b - a), 0.0, 0.99999988);
    }
    return CdfPick(i, f);
}

struct EnvSample {
    // Environment-space direction.
    dir: vec3<f32>,
    pdf: f32,
}

// sample_linear: t ∈ [0, 1) with density ∝ (1 − t)·a + t·b from u.
fn importance_sample_linear(u: f32, a: f32, b: f32) -> f32 {
    let sum = a + b;
    if sum <= 0.0 {
        return u;
    }
    let den = a + sqrt((1.0 - u) * a * a + u * b * b);
    if den <= 0.0 {
        return u;
    }
    return min(u * sum / den, 0.99999988);
}

// node_v: node row r's v (0 and 1 at the poles, texel row centres between).
fn importance_node_v(r: u32, h: u32) -> f32 {
    if r == 0u {
        return 0.0;
    }
    if r > h {
        return 1.0;
    }
    return (f32(r) - 0.5) / f32(h);
}

// The four corners of patch (band b, column i): top i, top i + 1, bottom i, bottom i + 1.
fn importance_corners(t: EnvTables, b: u32, i: u32) -> vec4<f32> {
    let j = select(i + 1u, 0u, i + 1u == t.width);
    let top = t.nodes_offset + b * t.width;
    let bottom = top + t.width;
    return vec4<f32>(env_tables[top + i], env_tables[top + j], env_tables[bottom + i], env_tables[bottom + j]);
}

// EnvSampler::sample: a direction (environment space) from two uniforms.
fn importance_sample(t: EnvTables, u: vec2<f32>) -> EnvSample {
    let band = importance_sample_cdf(t.marginal_offset, t.height + 1u, u.y);
    let col = importance_sample_cdf(t.conditional_offset + band.index * (t.width + 1u), t.width, u.x);
    let c = importance_corners(t, band.index, col.index);
    let ft = importance_sample_linear(band.t, c.x + c.y, c.z + c.w);
    let left = c.x + (c.z - c.x) * ft;
    let right = c.y + (c.w - c.y) * ft;
    let fs = importance_sample_linear(col.t, left, right);
    let value = left + (right - left) * fs;
    let v0 = importance_node_v(band.index, t.height);
    let v1 = importance_node_v(band.index + 1u, t.height);
    let v = v0 + (v1 - v0) * ft;
    var uu = (f32(col.index) + 0.5 + fs) / f32(t.width);
    if uu >= 1.0 {
        uu -= 1.0;
    }
    let sin_theta = sin(v * PI);
    var pdf = 0.0;
    if sin_theta > 0.0 {
        pdf = value * t.uv_scale / (2.0 * PI * PI * sin_theta);
    }
    return EnvSample(environment_uv_to_dir(vec2<f32>(uu, v)), pdf);
}

// EnvSampler::pdf: the solid-angle density of importance_sample in the
// environment-space direction d (the nodes' bilinear interpolation at its uv).
fn importance_pdf(t: EnvTables, d: vec3<f32>) -> f32 {
    let uv = environment_dir_to_uv(d);
    let sin_theta = sin(uv.y * PI);
    if sin_theta <= 0.0 {
        return 0.0;
    }
    // band_of: the band holding v and v's fraction in it.
    let h = f32(t.height);
    let y = uv.y * h - 0.5;
    var band = 0u;
    var ft = 0.0;
    if y < 0.0 {
        ft = clamp(uv.y * h * 2.0, 0.0, 1.0);
    } else if y >= h - 1.0 {
        band = t.height;
        ft = clamp((y - (h - 1.0)) * 2.0, 0.0, 1.0);
    } else {
        let b = u32(y);
        band = b + 1u;
        ft = y - f32(b);
    }
    let x = uv.x * f32(t.width) - 0.5;
    let x0 = floor(x);
    let fs = x - x0;
    let w = i32(t.width);
    let i = u32(((i32(x0) % w) + w) % w);
    let c = importance_corners(t, band, i);
    let left = c.x + (c.z - c.x) * ft;
    let right = c.y + (c.w - c.y) * ft;
    return (left + (right - left) * fs) * t.uv_scale / (2.0 * PI * PI * sin_theta);
}
