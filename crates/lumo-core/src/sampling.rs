//! Sample patterns and warps. Every warp returns its direction together with
//! its pdf (solid-angle measure unless stated), so estimators never guess.
//!
//! Local frames: z is the surface normal; [`Frame`] maps to world space.

use crate::brdf::distribution::{blinn_phong_exponent, d_beckmann_local, d_blinn_phong_local, d_ggx, d_ggx_local};
use crate::brdf::shadowing::g1_smith_ggx;
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI, TAU};

/// Van der Corput radical inverse in base 2 (bit reversal), in [0, 1).
#[inline]
pub fn radical_inverse_base2(i: u32) -> f32 {
    // Exact in f64, but rounding to f32 takes values above 1 − 2^-25
    // (i ≡ 2^25 − 1 mod 2^25) to 1.0: clamp to the largest f32 below 1.
    ((i.reverse_bits() as f64 * (1.0 / 4_294_967_296.0)) as f32).min(1.0 - f32::EPSILON / 2.0)
}

/// Radical inverse of `i` in prime base `B` (Halton dimensions). The base
/// is a constant so the digit loop divides by a constant (a multiply).
#[inline]
pub fn radical_inverse<const B: u32>(mut i: u32) -> f32 {
    let inv = 1.0 / B as f64; // a constant
    let mut r = 0.0f64;
    let mut f = inv;
    while i > 0 {
        r += (i % B) as f64 * f;
        f *= inv;
        i /= B;
    }
    (r as f32).min(1.0 - f32::EPSILON)
}

/// Second dimension of the Sobol' sequence (generator matrix of Joe & Kuo's
/// first direction numbers): with [`radical_inverse_base2`] it forms a
/// (0, 2)-sequence in base 2 — every dyadic box of the right volume holds
/// exactly one point of every aligned block of 2^m points.
#[inline]
pub fn sobol_dim2(mut i: u32) -> f32 {
    let mut r = 0u32;
    let mut v = 1u32 << 31;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    (r >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The i-th of n Hammersley points: (i/n, Φ₂(i)), as the lecture gives it.
#[inline]
pub fn hammersley(i: u32, n: u32) -> Vec2 {
    Vec2::new(i as f32 / n as f32, radical_inverse_base2(i))
}

/// Cranley-Patterson rotation: shift a point by `offset` modulo 1, which keeps
/// a low-discrepancy set low-discrepancy while decorrelating pixels.
#[inline]
pub fn cranley_patterson(p: Vec2, offset: Vec2) -> Vec2 {
    let w = |x: f32| {
        let y = x - crate::math::floor_fast(x);
        if y >= 1.0 {
            0.0
        } else {
            y
        }
    };
    Vec2::new(w(p.x + offset.x), w(p.y + offset.y))
}

/// A well-mixing 32-bit hash (Jarzynski & Olano 2020, "PCG hash").
#[inline]
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Map 32 random bits to [0, 1) with 24 bits of precision.
#[inline]
pub fn u32_to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Per-pixel Cranley-Patterson offset for sample dimension pair `dim`,
/// deterministic in (seed, pixel, dim) — the same image whatever the threads.
#[inline]
pub fn pixel_rotation(seed: u32, x: u32, y: u32, dim: u32) -> Vec2 {
    let h = pixel_hash(seed, x, y, dim);
    Vec2::new(u32_to_unit(h), u32_to_unit(pcg_hash(h)))
}

/// 32 random bits per (seed, pixel, dimension id): [`pixel_rotation`]'s
/// and [`permute`]'s keys.
#[inline]
pub fn pixel_hash(seed: u32, x: u32, y: u32, dim: u32) -> u32 {
    pcg_hash(seed ^ pcg_hash(x ^ pcg_hash(y ^ pcg_hash(dim))))
}

/// Element `i` of a pseudo-random permutation of [0, l) chosen by `p`
/// (Kensler 2013, "Correlated Multi-Jittered Sampling", Pixar Technical
/// Memo 13-01, `permute`): a hash that is a bijection on the next power of
/// two above l, cycle-walked until it lands below l, then rotated by p.
/// lumo's reference pads its sample dimensions with it — each strategy's
/// (0, 2) points are assigned to the sub-pixel positions in a per-pixel
/// random order, the set itself unchanged — because the same index in
/// both sequences correlates the positions' Halton (3, 5) digits with the
/// directions' base-2 ones. l = 0 or 1 gives 0.
#[inline]
pub fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    if l <= 1 {
        return 0;
    }
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p)) % l
}

/// Sample dimension ids: which Cranley-Patterson offset
/// ([`pixel_rotation`]`(seed, x, y, dim)`) each use of a pixel's sample
/// pattern is rotated by. One id per use, so that no two uses share an
/// offset: two sequences shifted alike would correlate (the diffuse and the
/// specular lobe would see the same directions' errors). The CPU renderer
/// uses these; the GPU shaders must use the same ids for the two renderers'
/// samples to agree one for one, and take them from [`dim::ALL`] (generated
/// WGSL constants, not copies).
/// The k-th sub-pixel position of every renderer, CPU and GPU — the one
/// sub-pixel plan: the Halton (3, 5) point k shifted on the torus by ½ +
/// [`seed_rotation`]`(seed)` (a Cranley-Patterson rotation, which keeps its
/// stratification), from the pixel's corner in [0, 1)², so that for seed 0
/// k = 0 is the centre. The same for every pixel, as a rasteriser's
/// per-frame jitter must be, so that lumo-gpu's frame k samples where
/// lumo-cpu's sample k does; the seed's rotation makes the mean over seeds
/// converge to the pixel's box-filtered value (each seed alone is a
/// deterministic quasi-Monte Carlo quadrature of the footprint); bases 3 and
/// 5 keep the positions independent of the directions' base-2
/// Hammersley/Sobol points of the same index.
#[inline]
pub fn subpixel_offset(k: u32, seed: u32) -> Vec2 {
    let r = seed_rotation(seed);
    let shift = |x: f32, r: f32| (x + 0.5 + r).fract();
    Vec2::new(shift(radical_inverse::<3>(k), r.x), shift(radical_inverse::<5>(k), r.y))
}

/// Seed s's rotation of the sub-pixel plan: the s-th point of Roberts' R2
/// sequence (multipliers 2³²/φ₂ and 2³²/φ₂², φ₂ the plastic number) in
/// 32-bit fixed point, 24 bits kept — 0 for seed 0, and the rotations of
/// seeds 0..N fill the unit square evenly, so averaging seeds averages the
/// whole footprint.
#[inline]
pub fn seed_rotation(seed: u32) -> Vec2 {
    let r = |m: u32| (seed.wrapping_mul(m) >> 8) as f32 * (1.0 / 16_777_216.0);
    Vec2::new(r(0xC13F_A9A9), r(0x91E1_0DA5))
}

pub mod dim {
    // 0 was the sub-pixel positions' rotation: they are one sequence for
    // every pixel now (`subpixel_offset`), as a rasteriser's jitter is.
    /// mc: the diffuse lobe's Hammersley points.
    pub const DIFFUSE: u32 = 1;
    /// mc: the specular lobe's Hammersley points.
    pub const SPECULAR: u32 = 2;
    /// reference: the environment strategy's (0, 2)-sequence directions.
    pub const ENV_DIR: u32 = 3;
    /// reference: the BRDF strategy's (0, 2)-sequence directions.
    pub const BRDF_DIR: u32 = 4;
    /// reference: the lobe choice (Φ₃, one offset in x).
    pub const LOBE: u32 = 5;
    /// Thin lens: the points on the aperture disc.
    pub const LENS: u32 = 6;
    /// prefiltered: the extracted caps' own samples (`estimate::caps`).
    pub const CAP_DIR: u32 = 7;
    /// prefiltered: the caps' BRDF-strategy directions.
    pub const CAP_BRDF: u32 = 8;
    /// prefiltered: the caps' BRDF-strategy lobe choice (one offset in x).
    pub const CAP_LOBE: u32 = 9;
    /// reference: the order of the environment strategy's points ([`super::permute`]).
    pub const ENV_ORDER: u32 = 10;
    /// reference: the order of the BRDF strategy's points.
    pub const BRDF_ORDER: u32 = 11;

    /// Every id with its name, in order: what a shader generator writes out
    /// (e.g. `const SAMPLING_DIM_DIFFUSE: u32 = 1u;`).
    pub const ALL: [(&str, u32); 11] = [
        ("DIFFUSE", DIFFUSE),
        ("SPECULAR", SPECULAR),
        ("ENV_DIR", ENV_DIR),
        ("BRDF_DIR", BRDF_DIR),
        ("LOBE", LOBE),
        ("LENS", LENS),
        ("CAP_DIR", CAP_DIR),
        ("CAP_BRDF", CAP_BRDF),
        ("CAP_LOBE", CAP_LOBE),
        ("ENV_ORDER", ENV_ORDER),
        ("BRDF_ORDER", BRDF_ORDER),
    ];
}

/// PCG32 (O'Neill 2014): small, fast, statistically solid; the reference
/// estimator's independent random numbers.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

impl Rng {
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut r = Rng {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        u32_to_unit(self.next_u32())
    }

    #[inline]
    pub fn next_vec2(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }
}

/// Orthonormal frame around a unit normal (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited": no branch-free singularity at n = −z).
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

impl Frame {
    #[inline]
    pub fn new(n: Vec3) -> Self {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let bb = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { t, b: bb, n }
    }
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }
}

/// A sampled direction and its pdf.
#[derive(Clone, Copy, Debug)]
pub struct DirSample {
    pub dir: Vec3,
    pub pdf: f32,
}

/// Direction from spherical angles in a local frame (z up).
#[inline]
pub fn spherical_dir(cos_theta: f32, phi: f32) -> Vec3 {
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

/// Concentric map of the unit square onto the unit disc (Shirley & Chiu
/// 1997): area-preserving, low distortion.
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let a = 2.0 * u - Vec2::ONE;
    if a.x == 0.0 && a.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if a.x.abs() > a.y.abs() {
        (a.x, std::f32::consts::FRAC_PI_4 * (a.y / a.x))
    } else {
        (
            a.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (a.x / a.y),
        )
    };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Direction from cos θ and sin θ given separately (no cancellation in
/// √(1 − cos²θ) near the pole), and φ.
#[inline]
pub fn spherical_dir_cs(cos_theta: f32, sin_theta: f32, phi: f32) -> Vec3 {
    Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

/// Uniform hemisphere, exactly the lecture's: φ = 2π u₁, cosθ = u₂;
/// pdf = 1/(2π).
#[inline]
pub fn uniform_hemisphere(u: Vec2) -> DirSample {
    DirSample {
        dir: spherical_dir(u.y, TAU * u.x),
        pdf: 1.0 / TAU,
    }
}

/// Uniform sphere: cosθ = 1 − 2u₂; pdf = 1/(4π).
#[inline]
pub fn uniform_sphere(u: Vec2) -> DirSample {
    DirSample {
        dir: spherical_dir(1.0 - 2.0 * u.y, TAU * u.x),
        pdf: 1.0 / (4.0 * PI),
    }
}

/// Cosine-weighted hemisphere (Malley's method): cosθ = sqrt(1 − u₂);
/// pdf = cosθ/π.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> DirSample {
    let cos_theta = (1.0 - u.y).max(0.0).sqrt();
    DirSample {
        dir: spherical_dir(cos_theta, TAU * u.x),
        pdf: cos_theta * FRAC_1_PI,
    }
}

#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * FRAC_1_PI
}

/// GGX half-vector sampling, the lecture's formula (Walter et al. 2007,
/// eq. 35 in cosine form): φ = 2π u₁, cosθ = sqrt((1 − u₂)/(1 + (α² − 1) u₂)).
/// Returned pdf is of the half vector h: D(h) (n·h).
#[inline]
pub fn ggx_sample_half(u: Vec2, alpha: f32) -> DirSample {
    // The same formula with its denominator written as (1 − u) + α²u and
    // sin²θ = α²u / denominator computed directly: both exact in f32 even
    // for near-mirror α, where 1 − cos²θ would cancel.
    let a2 = alpha * alpha;
    let denom = ((1.0 - u.y) + a2 * u.y).max(1e-30);
    let cos_theta = ((1.0 - u.y) / denom).clamp(0.0, 1.0).sqrt();
    let sin_theta = (a2 * u.y / denom).clamp(0.0, 1.0).sqrt();
    half_vector_sample(cos_theta, sin_theta, u.x, alpha, d_ggx_local)
}

/// The half vector of polar angle (cosθ, sinθ) and azimuth φ = 2π u₁ of a
/// distribution sampled by its D(h)(n·h) (the half-vector samplers here),
/// with that pdf: `d` is the distribution's D of a local half vector.
#[inline(always)]
fn half_vector_sample(cos_theta: f32, sin_theta: f32, u1: f32, alpha: f32, d: fn(Vec3, f32) -> f32) -> DirSample {
    let h = spherical_dir_cs(cos_theta, sin_theta, TAU * u1);
    DirSample {
        dir: h,
        pdf: d(h, alpha) * h.z,
    }
}

/// pdf of [`ggx_sample_half`] over half vectors: D(h)(n·h).
#[inline]
pub fn ggx_half_pdf(n_dot_h: f32, alpha: f32) -> f32 {
    d_ggx(n_dot_h, alpha) * n_dot_h.max(0.0)
}

/// Beckmann half-vector sampling: tan²θ = −α² ln(1 − u₂); pdf D(h)(n·h).
#[inline]
pub fn beckmann_sample_half(u: Vec2, alpha: f32) -> DirSample {
    let tan2 = -alpha * alpha * (1.0 - u.y).max(1e-30).ln();
    let cos_theta = 1.0 / (1.0 + tan2).sqrt();
    let sin_theta = (tan2 / (1.0 + tan2)).sqrt();
    half_vector_sample(cos_theta, sin_theta, u.x, alpha, d_beckmann_local)
}

/// Normalised Blinn-Phong half-vector sampling: cosθ = u₂^(1/(n+2));
/// pdf D(h)(n·h).
#[inline]
pub fn blinn_phong_sample_half(u: Vec2, alpha: f32) -> DirSample {
    let n = blinn_phong_exponent(alpha);
    let cos_theta = (1.0 - u.y).powf(1.0 / (n + 2.0));
    // sinθ as spherical_dir computes it.
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    half_vector_sample(cos_theta, sin_theta, u.x, alpha, d_blinn_phong_local)
}

/// GGX distribution of visible normals (Heitz 2018, "Sampling the GGX
/// Distribution of Visible Normals", listing 1). `v` is the local view
/// direction (z up). Returned pdf is of h: G1(v) max(0, v·h) D(h) / (n·v).
#[inline]
pub fn ggx_vndf_sample(u: Vec2, v: Vec3, alpha: f32) -> DirSample {
    ggx_vndf_sample_disk(vndf_disk_point(u), v, alpha)
}

/// The uniform point on the unit disk that [`ggx_vndf_sample`] draws from
/// `u` (polar: r = √u.x, φ = 2π u.y). It depends on `u` alone, so a caller
/// that reuses one point set for many (v, α) — the DFG table — computes it
/// once; [`ggx_vndf_sample_disk`] of it is bit-identical to the sample.
#[inline]
pub fn vndf_disk_point(u: Vec2) -> Vec2 {
    let r = u.x.sqrt();
    let phi = TAU * u.y;
    Vec2::new(r * phi.cos(), r * phi.sin())
}

/// [`ggx_vndf_sample`] from its disk point ([`vndf_disk_point`]).
#[inline]
pub fn ggx_vndf_sample_disk(disk: Vec2, v: Vec3, alpha: f32) -> DirSample {
    // Stretch the view vector to the hemisphere configuration.
    let vh = Vec3::new(alpha * v.x, alpha * v.y, v.z).normalize();
    // Orthonormal basis around vh (with the special case vh = z).
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    // Uniform point on the projected disk, warped onto the visible half.
    let p1 = disk.x;
    let mut p2 = disk.y;
    let s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    // Unstretch.
    let h = Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize();
    DirSample {
        dir: h,
        pdf: ggx_vndf_pdf(v, h, alpha),
    }
}

/// pdf over half vectors of [`ggx_vndf_sample`] (Heitz 2018, eq. 3).
#[inline]
pub fn ggx_vndf_pdf(v: Vec3, h: Vec3, alpha: f32) -> f32 {
    if v.z <= 0.0 {
        return 0.0;
    }
    g1_smith_ggx(v.z, alpha) * v.dot(h).max(0.0) * d_ggx_local(h, alpha) / v.z
}

/// Box filter of `f` over texel (x, y) of a `w`×`h` grid: the mean of
/// `k`×`k` stratified samples at cell centres, `f` taking the continuous
/// coordinates (s, t) ∈ [0, 1]² of the whole grid. Used to rasterise
/// analytic maps and to resample one map into another.
pub fn texel_box_mean(x: usize, y: usize, w: usize, h: usize, k: usize, f: impl Fn(f32, f32) -> Vec3) -> Vec3 {
    let k = k.max(1);
    let mut acc = Vec3::ZERO;
    for j in 0..k {
        for i in 0..k {
            let s = (x as f32 + (i as f32 + 0.5) / k as f32) / w as f32;
            let t = (y as f32 + (j as f32 + 0.5) / k as f32) / h as f32;
            acc += f(s, t);
        }
    }
    acc / (k * k) as f32
}

/// Mirror `v` about `h`: l = 2 (v·h) h − v.
#[inline]
pub fn reflect(v: Vec3, h: Vec3) -> Vec3 {
    2.0 * v.dot(h) * h - v
}

/// Jacobian of the reflection map: pdf_l = pdf_h / (4 |v·h|) (Walter 2007, eq. 14).
#[inline]
pub fn half_to_light_pdf(pdf_h: f32, v_dot_h: f32) -> f32 {
    pdf_h / (4.0 * v_dot_h.abs().max(1e-12))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_permutation_and_depends_on_its_key() {
        for l in [1u32, 2, 3, 7, 64, 100, 1000, 1024] {
            for p in [0u32, 1, 0xdead_beef, 12345] {
                let mut seen = vec![false; l as usize];
                for i in 0..l {
                    let j = permute(i, l, p) as usize;
                    assert!(j < l as usize && !seen[j], "l {l} p {p}: {i} → {j} twice or outside");
                    seen[j] = true;
                }
            }
        }
        let order = |p| (0..64).map(|i| permute(i, 64, p)).collect::<Vec<_>>();
        assert_ne!(order(1), order(2));
        assert_ne!(order(1), (0..64).collect::<Vec<_>>());
    }

    #[test]
    fn subpixel_plan_starts_at_the_centre_and_seeds_spread_it() {
        assert_eq!(subpixel_offset(0, 0), Vec2::splat(0.5));
        // One seed: the first 9 positions cover the 9 x-strata, 25 the 25
        // y-strata (Halton (3, 5) keeps them under any rotation).
        for seed in [0, 1, 77, u32::MAX] {
            let (mut xs, mut ys) = ([0; 9], [0; 25]);
            for k in 0..25 {
                let p = subpixel_offset(k, seed);
                assert!(p.cmpge(Vec2::ZERO).all() && p.cmplt(Vec2::ONE).all(), "{seed} {k}: {p}");
                if k < 9 {
                    xs[(p.x * 9.0) as usize] += 1;
                }
                ys[(p.y * 25.0) as usize] += 1;
            }
            assert!(
                xs.iter().all(|&n| n == 1) && ys.iter().all(|&n| n == 1),
                "{seed}: {xs:?} {ys:?}"
            );
        }
        // Seeds' rotations (R2) fill the square evenly: 64 seeds put 2 to 6
        // in each of 16 cells (4 expected; i.i.d. points would leave some
        // cells with 0 or 9).
        let mut cells = [0; 16];
        for seed in 0..64 {
            let r = seed_rotation(seed);
            cells[(r.y * 4.0) as usize * 4 + (r.x * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&n| (2..=6).contains(&n)), "{cells:?}");
    }

    #[test]
    fn dimension_ids_are_distinct_and_listed_once() {
        // ALL lists every id once, in order (from 1: 0 was retired with the
        // per-pixel sub-pixel rotation), under distinct names.
        for (i, (name, id)) in dim::ALL.iter().enumerate() {
            assert_eq!(*id as usize, i + 1, "{name}");
            assert!(dim::ALL[..i].iter().all(|(n, _)| n != name), "{name} twice");
        }
        // Distinct ids give distinct offsets at a pixel: the uses decorrelate.
        for (x, y) in [(0, 0), (17, 3), (1023, 511)] {
            let r: Vec<Vec2> = dim::ALL.iter().map(|&(_, d)| pixel_rotation(5, x, y, d)).collect();
            for i in 0..r.len() {
                assert!(r[i].cmpge(Vec2::ZERO).all() && r[i].cmplt(Vec2::ONE).all());
                assert!(r[..i].iter().all(|o| *o != r[i]), "({x}, {y}): {r:?}");
            }
        }
    }
}
