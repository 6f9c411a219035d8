// sampling.wgsl: twin of lumo-core/src/sampling.rs. Sample patterns and
// warps; every warp returns its direction with its pdf (solid angle unless
// stated). Local frames: z is the surface normal.

// Van der Corput radical inverse in base 2 (bit reversal), in [0, 1). The
// Rust twin scales in f64 and rounds once to f32; a u32 → f32 conversion
// (correctly rounded) followed by an exact ×2⁻³² is that same single rounding.
// Clamped to the largest f32 below 1 (1 − 2⁻²⁴).
fn sampling_radical_inverse_base2(i: u32) -> f32 {
    return min(f32(reverseBits(i)) * bitcast<f32>(0x2f800000u), bitcast<f32>(0x3f7fffffu));
}

// Radical inverse in base 3 (a Halton dimension), summed in f32 — within
// an ulp of lumo-core's f64 sum, clamped below 1 as Rust's
// radical_inverse::<3>.
fn sampling_radical_inverse3(i: u32) -> f32 {
    var n = i;
    var inv = 1.0 / 3.0;
    var x = 0.0;
    while n > 0u {
        x += f32(n % 3u) * inv;
        n /= 3u;
        inv /= 3.0;
    }
    return min(x, 0.99999988);
}

// The second dimension of the Sobol sequence (direction numbers
// v_k = v_{k-1} ^ (v_{k-1} >> 1) from v_0 = 2^31), 24 bits: with Φ₂ it is
// the (0, 2)-sequence the reference's sample j takes (lumo-cpu pixel.rs).
fn sampling_sobol_dim2(index: u32) -> f32 {
    var i = index;
    var r = 0u;
    var v = 1u << 31u;
    while i != 0u {
        if (i & 1u) != 0u {
            r ^= v;
        }
        i >>= 1u;
        v ^= v >> 1u;
    }
    return f32(r >> 8u) * (1.0 / 16777216.0);
}

// The i-th of n Hammersley points: (i/n, Φ₂(i)).
fn sampling_hammersley(i: u32, n: u32) -> vec2<f32> {
    return vec2<f32>(f32(i) / f32(n), sampling_radical_inverse_base2(i));
}

fn sampling_wrap_unit(x: f32) -> f32 {
    let y = x - math_floor_fast(x);
    if y >= 1.0 {
        return 0.0;
    }
    return y;
}

// Cranley-Patterson rotation: shift p by offset modulo 1.
fn sampling_cranley_patterson(p: vec2<f32>, offset: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(sampling_wrap_unit(p.x + offset.x), sampling_wrap_unit(p.y + offset.y));
}

// PCG hash (Jarzynski & Olano 2020); u32 arithmetic wraps in WGSL as wrapping_* in Rust.
fn sampling_pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// 32 random bits → [0, 1) with 24 bits of precision.
fn sampling_u32_to_unit(x: u32) -> f32 {
    return f32(x >> 8u) * (1.0 / 16777216.0);
}

// Per-pixel Cranley-Patterson offset for sample dimension pair `dim`,
// deterministic in (seed, pixel, dim).
fn sampling_pixel_rotation(seed: u32, x: u32, y: u32, dim: u32) -> vec2<f32> {
    let h = sampling_pixel_hash(seed, x, y, dim);
    return vec2<f32>(sampling_u32_to_unit(h), sampling_u32_to_unit(sampling_pcg_hash(h)));
}

// pixel_hash: 32 random bits per (seed, pixel, dimension id).
fn sampling_pixel_hash(seed: u32, x: u32, y: u32, dim: u32) -> u32 {
    return sampling_pcg_hash(seed ^ sampling_pcg_hash(x ^ sampling_pcg_hash(y ^ sampling_pcg_hash(dim))));
}

// permute: element i of a pseudo-random permutation of [0, l) chosen by p
// (Kensler 2013, "Correlated Multi-Jittered Sampling"; cycle-walking).
fn sampling_permute(i_in: u32, l: u32, p: u32) -> u32 {
    if l <= 1u {
        return 0u;
    }
    var w = l - 1u;
    w |= w >> 1u;
    w |= w >> 2u;
    w |= w >> 4u;
    w |= w >> 8u;
    w |= w >> 16u;
    var i = i_in;
    loop {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16u;
        i ^= (i & w) >> 4u;
        i ^= p >> 8u;
        i *= 0x0929eb3fu;
        i ^= p >> 23u;
        i ^= (i & w) >> 1u;
        i *= 1u | (p >> 27u);
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11u;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2u;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2u;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5u;
        if i < l {
            break;
        }
    }
    return (i + p) % l;
}

// Orthonormal frame around a unit normal (Duff et al. 2017).
struct Frame {
    t: vec3<f32>,
    b: vec3<f32>,
    n: vec3<f32>,
}

fn sampling_frame_new(n: vec3<f32>) -> Frame {
    let sign = math_copysign(1.0, n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bb = vec3<f32>(b, sign + n.y * n.y * a, -n.y);
    return Frame(t, bb, n);
}

fn sampling_frame_to_world(f: Frame, v: vec3<f32>) -> vec3<f32> {
    return f.t * v.x + f.b * v.y + f.n * v.z;
}

fn sampling_frame_to_local(f: Frame, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(v, f.t), dot(v, f.b), dot(v, f.n));
}

// A sampled direction and its pdf.
struct DirSample {
    dir: vec3<f32>,
    pdf: f32,
}

// Direction from spherical angles in a local frame (z up).
fn sampling_spherical_dir(cos_theta: f32, phi: f32) -> vec3<f32> {
    let sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    return vec3<f32>(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}

// Direction from cos θ and sin θ given separately, and φ.
fn sampling_spherical_dir_cs(cos_theta: f32, sin_theta: f32, phi: f32) -> vec3<f32> {
    return vec3<f32>(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}

// Uniform hemisphere, the lecture's: φ = 2π u₁, cosθ = u₂; pdf = 1/(2π).
fn sampling_uniform_hemisphere(u: vec2<f32>) -> DirSample {
    return DirSample(sampling_spherical_dir(u.y, TAU * u.x), 1.0 / TAU);
}

// Cosine-weighted hemisphere (Malley): cosθ = sqrt(1 − u₂); pdf = cosθ/π.
fn sampling_cosine_hemisphere(u: vec2<f32>) -> DirSample {
    let cos_theta = sqrt(max(1.0 - u.y, 0.0));
    return DirSample(sampling_spherical_dir(cos_theta, TAU * u.x), cos_theta * FRAC_1_PI);
}

fn sampling_cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    return max(cos_theta, 0.0) * FRAC_1_PI;
}

// GGX half-vector sampling, the lecture's formula (Walter et al. 2007, eq. 35):
// φ = 2π u₁, cosθ = sqrt((1 − u₂)/(1 + (α² − 1) u₂)); pdf of h: D(h)(n·h).
fn sampling_ggx_sample_half(u: vec2<f32>, alpha: f32) -> DirSample {
    // Denominator as (1 − u) + α²u and sin²θ = α²u / denominator: exact in
    // f32 for near-mirror α (as sampling.rs).
    let a2 = alpha * alpha;
    let denom = max((1.0 - u.y) + a2 * u.y, 1e-30f);
    let cos_theta = sqrt(clamp((1.0 - u.y) / denom, 0.0, 1.0));
    let sin_theta = sqrt(clamp(a2 * u.y / denom, 0.0, 1.0));
    let h = sampling_spherical_dir_cs(cos_theta, sin_theta, TAU * u.x);
    return DirSample(h, brdf_d_ggx_local(h, alpha) * h.z);
}

// Beckmann half-vector sampling: tan²θ = −α² ln(1 − u₂); pdf D(h)(n·h).
fn sampling_beckmann_sample_half(u: vec2<f32>, alpha: f32) -> DirSample {
    let tan2 = -alpha * alpha * log(max(1.0 - u.y, 1e-30f));
    let cos_theta = 1.0 / sqrt(1.0 + tan2);
    let sin_theta = sqrt(tan2 / (1.0 + tan2));
    let h = sampling_spherical_dir_cs(cos_theta, sin_theta, TAU * u.x);
    return DirSample(h, brdf_d_beckmann_local(h, alpha) * h.z);
}

// Normalised Blinn-Phong half-vector sampling: cosθ = u₂^(1/(n+2)); pdf D(h)(n·h).
fn sampling_blinn_phong_sample_half(u: vec2<f32>, alpha: f32) -> DirSample {
    let n = brdf_blinn_phong_exponent(alpha);
    let cos_theta = math_powf(1.0 - u.y, 1.0 / (n + 2.0));
    let h = sampling_spherical_dir(cos_theta, TAU * u.x);
    return DirSample(h, brdf_d_blinn_phong_local(h, alpha) * h.z);
}

// GGX distribution of visible normals (Heitz 2018, listing 1); v local (z up).
// pdf of h: G1(v) max(0, v·h) D(h) / (n·v).
fn sampling_ggx_vndf_sample(u: vec2<f32>, v: vec3<f32>, alpha: f32) -> DirSample {
    // Stretch the view vector to the hemisphere configuration.
    let vh = normalize(vec3<f32>(alpha * v.x, alpha * v.y, v.z));
    // Orthonormal basis around vh (with the special case vh = z).
    let len2 = vh.x * vh.x + vh.y * vh.y;
    var t1 = vec3<f32>(1.0, 0.0, 0.0);
    if len2 > 0.0 {
        t1 = vec3<f32>(-vh.y, vh.x, 0.0) / sqrt(len2);
    }
    let t2 = cross(vh, t1);
    // Uniform point on the projected disk, warped onto the visible half.
    let r = sqrt(u.x);
    let phi = TAU * u.y;
    let p1 = r * cos(phi);
    var p2 = r * sin(phi);
    let s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * p2;
    let nh = t1 * p1 + t2 * p2 + vh * sqrt(max(1.0 - p1 * p1 - p2 * p2, 0.0));
    // Unstretch.
    let h = normalize(vec3<f32>(alpha * nh.x, alpha * nh.y, max(nh.z, 0.0)));
    return DirSample(h, sampling_ggx_vndf_pdf(v, h, alpha));
}

// pdf over half vectors of sampling_ggx_vndf_sample (Heitz 2018, eq. 3).
fn sampling_ggx_vndf_pdf(v: vec3<f32>, h: vec3<f32>, alpha: f32) -> f32 {
    if v.z <= 0.0 {
        return 0.0;
    }
    return brdf_g1_smith_ggx(v.z, alpha) * max(dot(v, h), 0.0) * brdf_d_ggx_local(h, alpha) / v.z;
}

// Mirror v about h: l = 2 (v·h) h − v (not WGSL's reflect, which negates).
fn sampling_reflect(v: vec3<f32>, h: vec3<f32>) -> vec3<f32> {
    return 2.0 * dot(v, h) * h - v;
}

// Jacobian of the reflection map: pdf_l = pdf_h / (4 |v·h|) (Walter 2007, eq. 14).
fn sampling_half_to_light_pdf(pdf_h: f32, v_dot_h: f32) -> f32 {
    return pdf_h / (4.0 * max(abs(v_dot_h), 1e-12f));
}
