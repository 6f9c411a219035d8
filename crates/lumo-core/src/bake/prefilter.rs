//! GGX-prefiltered specular radiance, the first term of Karis 2013's split
//! sum ("Real Shading in Unreal Engine 4", SIGGRAPH 2013 course notes, p. 4).
//!
//! With the n = v = r assumption the filter for the output direction R is
//!
//!   L_pref(R) = Σ_k L(l_k) (n·l_k) / Σ_k (n·l_k),   n = v = R,
//!
//! over GGX half vectors h_k ([`ggx_sample_half`] of the Hammersley points),
//! l_k = reflect(v, h_k), keeping only n·l_k > 0. Its limit is the weighted
//! mean of L with weight D(h(l)) (n·l): the pdf of l is D(h)(n·h)/(4 v·h),
//! which is D(h)/4 when n = v.
//!
//! Filtered importance sampling (Křivánek & Colbert 2008, GPU Gems 3 ch. 20,
//! eq. 13, with their +1 bias): sample k reads the source cube at
//! lod = ½ log₂(Ω_s/Ω_p) + 1, Ω_s = 1/(N pdf_l) the solid angle the sample
//! stands for and Ω_p the source level-0 texel's mean solid angle. Each sample
//! thus averages the source over its own share of the lobe, so a tiny, very
//! bright sun is spread over the samples near it instead of being hit by a
//! few of them (fireflies) — as [`crate::environment::Environment::filtered_lod`]
//! does for the mc estimator.
//!
//! Roughness ↔ mip: mip m of M holds perceptual roughness r = m/(M − 1),
//! linear in perceptual roughness (α = r²), as glTF-IBL-Sampler and Bevy do;
//! mip 0 (r = 0) is the mirror, a copy of the source level 0.
//!
//! Everything here is a pure function of its inputs; callers parallelise
//! over texels (lumo-cpu's `bake` drives it with rayon).

use crate::brdf::distribution::{d_ggx_cs, d_ggx_local};
use crate::environment::cube::{face_dir, CubeMap};
use crate::sampling::{ggx_sample_half, hammersley, reflect, Frame};
use glam::Vec3;

/// Perceptual roughness held by mip `mip` of `mip_count`: m/(M − 1) (a
/// single-level chain holds roughness 0).
#[inline]
pub fn roughness_for_mip(mip: usize, mip_count: usize) -> f32 {
    if mip_count <= 1 {
        return 0.0;
    }
    (mip as f32 / (mip_count - 1) as f32).clamp(0.0, 1.0)
}

/// Fractional mip holding perceptual roughness `r`: r (M − 1), the inverse
/// of [`roughness_for_mip`]; sample the chain trilinearly at this level.
#[inline]
pub fn mip_for_roughness(r: f32, mip_count: usize) -> f32 {
    r.clamp(0.0, 1.0) * mip_count.saturating_sub(1) as f32
}

/// How the mips of a prefiltered chain map to perceptual roughness.
///
/// lumo writes the table of every mip's roughness into its KTX2 files
/// (`lumo.mipRoughness`); a file from another tool without such metadata is
/// read with [`RoughnessMapping::Linear`], the convention of
/// glTF-IBL-Sampler (`roughness = mip / (levels − 1)` in its `lib.cpp`), the
/// glTF Sample Viewer (`lod = roughness · (mipCount − 1)`) and Bevy.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum RoughnessMapping {
    /// Mip m of M holds m/(M − 1): [`roughness_for_mip`] / [`mip_for_roughness`].
    #[default]
    Linear,
    /// Mip m holds `table[m]`: strictly increasing, within [0, 1], one entry
    /// per mip (Filament's cmgen, for instance, is quadratic in lod).
    Table(Vec<f32>),
}

impl RoughnessMapping {
    /// A table mapping, checked: one finite entry per mip, within [0, 1],
    /// strictly increasing (so that every roughness has one lod).
    pub fn from_table(table: Vec<f32>, mip_count: usize) -> Result<Self, String> {
        if table.len() != mip_count {
            return Err(format!(
                "roughness table has {} entries for {mip_count} mips",
                table.len()
            ));
        }
        if let Some(r) = table.iter().find(|r| !(r.is_finite() && (0.0..=1.0).contains(*r))) {
            return Err(format!("roughness {r} outside 0..1 in the roughness table"));
        }
        if table.windows(2).any(|w| w[1] <= w[0]) {
            return Err("roughness table is not strictly increasing".into());
        }
        Ok(RoughnessMapping::Table(table))
    }

    /// Filament's mapping (cmgen, `lodToPerceptualRoughness`): mip m of M
    /// holds perceptual roughness r with lod = m/(M − 1) = r (2 − r), i.e.
    /// r = 1 − √(1 − m/(M − 1)) — "a quadratic fit for log2(perceptual
    /// roughness) + iblMaxMipLevel" in Filament's words; its 5-level chain of
    /// a 256² cube holds 0, 0.134, 0.293, 0.5, 1.
    pub fn filament(mip_count: usize) -> Self {
        let n = mip_count.max(1);
        if n == 1 {
            return RoughnessMapping::Table(vec![0.0]);
        }
        RoughnessMapping::Table(
            (0..n)
                .map(|m| {
                    let lod = m as f64 / (n - 1) as f64;
                    (1.0 - (1.0 - lod).max(0.0).sqrt()) as f32
                })
                .collect(),
        )
    }

    /// Perceptual roughness held by mip `mip` of a `mip_count`-level chain.
    pub fn roughness(&self, mip: usize, mip_count: usize) -> f32 {
        match self {
            RoughnessMapping::Linear => roughness_for_mip(mip, mip_count),
            RoughnessMapping::Table(t) => t.get(mip).or(t.last()).copied().unwrap_or(0.0),
        }
    }

    /// Fractional lod of perceptual roughness `r` in a `mip_count`-level
    /// chain: the inverse of [`Self::roughness`], linear in roughness
    /// between two mips (for [`Self::Linear`] exactly r (M − 1)); clamped to
    /// the chain's range.
    #[inline]
    pub fn lod(&self, r: f32, mip_count: usize) -> f32 {
        match self {
            RoughnessMapping::Linear => mip_for_roughness(r, mip_count),
            RoughnessMapping::Table(t) => {
                let n = t.len().min(mip_count);
                if n <= 1 {
                    return 0.0;
                }
                if r <= t[0] {
                    return 0.0;
                }
                // First mip whose roughness is at least r (few mips: linear scan).
                let hi = (1..n).find(|&m| t[m] >= r).unwrap_or(n - 1);
                let (a, b) = (t[hi - 1], t[hi]);
                let f = ((r - a) / (b - a)).clamp(0.0, 1.0);
                (hi - 1) as f32 + f
            }
        }
    }
}

/// Default sample count for mip `mip` of `mip_count`: 1 for the mirror
/// (mip 0 is a copy); otherwise, with r = m/(M − 1) and k = 8r the mip's
/// place in a 9-level (256²) chain, N = 32 · 2^(k − 1) rounded to a power
/// of two (Hammersley points of 2^j form a (0, 2)-net: every dyadic box
/// holds its share) and clamped to [32, 2048]: 32, 64, 128, …, 2048 for
/// mips 1–7 of a 256² chain, 2048 for mip 8.
///
/// Why so few, and why they grow with roughness: the bake integrates the
/// source's brightest texels exactly ([`BrightTexels`], the driver's
/// default), so the taps only see the rest of the map; with filtered
/// importance sampling every tap is a box average over Ω_s = 1/(N pdf), and
/// the error is how evenly N overlapping blurred taps tile the lobe against
/// what detail is left. Near-mirror lobes span a few texels and are tiled by
/// few taps; wide lobes (up to a hemisphere) need more, and live on tiny
/// mips where taps are cheap: doubling N per mip while the texel count
/// quarters halves each mip's cost (3.1 M taps at mip 1 of 256², 6.3 M in
/// all). Measured on `sunrise` at 256² (docs/accuracy.md): relative RMSE
/// against the ground truth below 1 % at mips 2–8 and 3 % at mip 1, where
/// it is the two ground truths' own disagreement.
pub fn default_samples(mip: usize, mip_count: usize) -> u32 {
    if mip == 0 || mip_count <= 1 {
        return 1;
    }
    default_samples_for_roughness(roughness_for_mip(mip, mip_count))
}

/// [`default_samples`] by the mip's perceptual roughness r (for chains of
/// other mappings): 1 at r = 0, else 32 · 2^(8r − 1) rounded to a power of
/// two within [32, 2048].
pub fn default_samples_for_roughness(roughness: f32) -> u32 {
    if roughness <= 0.0 {
        return 1;
    }
    let k = 8.0 * roughness.min(1.0);
    let log2n = (5.0 + (k - 1.0)).round().clamp(5.0, 11.0);
    1u32 << log2n as u32
}

/// One precomputed tap: direction in the local frame (z = R), its weight
/// n·l and its level of detail.
#[derive(Clone, Copy, Debug)]
pub struct KernelTap {
    pub dir: Vec3,
    pub weight: f32,
    pub lod: f32,
}

/// The taps of the filter for one roughness: local directions, weights
/// and lods precomputed, so each texel is N rotations and trilinear lookups.
#[derive(Clone, Debug)]
pub struct PrefilterKernel {
    pub roughness: f32,
    pub taps: Vec<KernelTap>,
    /// Σ weights, > 0.
    pub weight_sum: f32,
}

impl PrefilterKernel {
    /// Kernel for perceptual `roughness` with `samples` Hammersley points;
    /// `source_texel_solid_angle` is Ω_p ([`CubeMap::texel_solid_angle`]).
    /// A zero (or near-zero) roughness gives the single mirror tap.
    pub fn new(roughness: f32, samples: u32, source_texel_solid_angle: f32) -> Self {
        Self::with_lod_bias(roughness, samples, source_texel_solid_angle, 1.0)
    }

    /// [`Self::new`] with another bias than Křivánek & Colbert's +1 in
    /// lod = ½ log₂(Ω_s/Ω_p) + bias (larger: smoother, wider).
    pub fn with_lod_bias(roughness: f32, samples: u32, source_texel_solid_angle: f32, bias: f32) -> Self {
        Self::build(roughness, samples, Some((source_texel_solid_angle, bias)))
    }

    /// The same taps, all at lod 0 (no filtering): the brute-force filter.
    pub fn unfiltered(roughness: f32, samples: u32) -> Self {
        Self::build(roughness, samples, None)
    }

    fn build(roughness: f32, samples: u32, omega_p: Option<(f32, f32)>) -> Self {
        let alpha = roughness * roughness;
        let n = samples.max(1);
        let mirror = PrefilterKernel {
            roughness,
            taps: vec![KernelTap {
                dir: Vec3::Z,
                weight: 1.0,
                lod: 0.0,
            }],
            weight_sum: 1.0,
        };
        if alpha < 1e-6 {
            return mirror;
        }
        let v = Vec3::Z;
        let mut taps = Vec::with_capacity(n as usize);
        for i in 0..n {
            let h = ggx_sample_half(hammersley(i, n), alpha).dir;
            let l = reflect(v, h);
            if l.z <= 0.0 {
                continue;
            }
            let lod = match omega_p {
                Some((op, bias)) if op > 0.0 => {
                    // pdf_l = D(h)(n·h)/(4 v·h) = D/4 at n = v.
                    let pdf = d_ggx_local(h, alpha) * 0.25;
                    // ½ log₂(Ω_s/Ω_p) + 1 with Ω_s = 1/(N pdf).
                    if pdf > 0.0 {
                        (bias - 0.5 * (n as f32 * pdf * op).log2()).max(0.0)
                    } else {
                        0.0
                    }
                }
                _ => 0.0,
            };
            taps.push(KernelTap {
                dir: l.normalize(),
                weight: l.z,
                lod,
            });
        }
        let weight_sum: f32 = taps.iter().map(|t| t.weight).sum();
        if taps.is_empty() || weight_sum <= 0.0 {
            return mirror;
        }
        PrefilterKernel {
            roughness,
            taps,
            weight_sum,
        }
    }

    /// Prefiltered radiance of `source` for the (unit or not) direction `r`.
    #[inline]
    pub fn apply(&self, source: &CubeMap, r: Vec3) -> Vec3 {
        let frame = Frame::new(r.normalize());
        let mut acc = Vec3::ZERO;
        for t in &self.taps {
            acc += source.trilinear(frame.to_world(t.dir), t.lod) * t.weight;
        }
        acc / self.weight_sum
    }
}

/// W(α) = ∫_{n·l>0} D(h(l)) (n·l) dl at n = v: the normaliser of the
/// filter, so that L_pref = ∫ L D (n·l) dl / W. With l = reflect(v, h),
/// dl = 4 (v·h) dω_h and n·l = 2cos²θ_h − 1, W = 4 E[max(2cos²θ_h − 1, 0)]
/// under the density D(h) cosθ_h, whose inverse CDF is cos²θ_h =
/// (1 − u)/(1 + (α² − 1)u) (the sampler of `ggx_sample_half`): a 1-D
/// integral over u, here a 4096-point midpoint rule (the integrand is smooth
/// but for its kink at n·l = 0; relative error < 1e-5 against 65536 points).
pub fn lobe_normalization(alpha: f32) -> f32 {
    const N: usize = 4096;
    let a2 = (alpha as f64 * alpha as f64).max(1e-12);
    let mut sum = 0.0f64;
    for i in 0..N {
        let u = (i as f64 + 0.5) / N as f64;
        let c2 = (1.0 - u) / (1.0 + (a2 - 1.0) * u);
        sum += (2.0 * c2 - 1.0).max(0.0);
    }
    (4.0 * sum / N as f64) as f32
}

/// The brightest texels of a source level, split off so that the filter
/// integrates them exactly while the taps see only the smoother rest.
///
/// The filter is linear in L: with L = L_rest + L_bright,
///
/// ```text
///   L_pref(R) = ∫ L_rest D (n·l) dl / W  +  Σ_t L_t D(h_t) (n·l_t) Ω_t / W
/// ```
///
/// The first term is what the filtered taps estimate on a cube without the
/// bright texels (Σ L_rest(l_k)(n·l_k) / Σ (n·l_k)); the second is the texel
/// quadrature over the bright texels only — deterministic, so a sun of 10⁴×
/// the sky leaves neither fireflies nor the tap pattern's aliasing, and cheap
/// (a few dozen texels hold most of a sun map's energy: 53 texels above 64×
/// the mean luminance hold 60 % of `sunrise`'s at 256²). With n = v = R,
/// D(h) needs only μ = l·R: cos²θ_h = (1 + μ)/2, sin²θ_h = (1 − μ)/2.
#[derive(Clone, Debug, Default)]
pub struct BrightTexels {
    /// Unit texel-centre directions.
    pub dirs: Vec<Vec3>,
    /// L_t · Ω_t (radiance × exact texel solid angle).
    pub power: Vec<Vec3>,
}

impl BrightTexels {
    /// Split `level`: texels whose Rec. 709 luminance exceeds
    /// `over_mean` × the level's solid-angle-weighted mean luminance, at most
    /// `max` of them (the brightest), move to the returned set; the returned
    /// level holds the rest (those texels set to 0).
    pub fn split(
        level: &crate::environment::cube::CubeLevel,
        over_mean: f32,
        max: usize,
    ) -> (BrightTexels, crate::environment::cube::CubeLevel) {
        let n = level.size;
        let lum = |c: Vec3| crate::color::luminance(c);
        let omega = |x: usize, y: usize| {
            let inv = 2.0 / n as f32;
            let (s0, t0) = (x as f32 * inv - 1.0, y as f32 * inv - 1.0);
            face_rect_solid_angle(s0, t0, s0 + inv, t0 + inv)
        };
        let mut total = 0.0f64;
        for face in &level.faces {
            for y in 0..n {
                for x in 0..n {
                    total += (lum(face[y * n + x]) * omega(x, y)) as f64;
                }
            }
        }
        let mean = (total / (4.0 * std::f64::consts::PI)) as f32;
        let threshold = over_mean * mean;
        let mut picked: Vec<(f32, usize, usize)> = Vec::new();
        for (f, face) in level.faces.iter().enumerate() {
            for (i, &c) in face.iter().enumerate() {
                let l = lum(c);
                if l > threshold && l.is_finite() {
                    picked.push((l, f, i));
                }
            }
        }
        picked.sort_by(|a, b| b.0.total_cmp(&a.0));
        picked.truncate(max);
        let mut faces = level.faces.clone();
        let mut bright = BrightTexels::default();
        for &(_, f, i) in &picked {
            let (x, y) = (i % n, i / n);
            bright.dirs.push(texel_dir(f, x, y, n));
            bright.power.push(faces[f][i] * omega(x, y));
            faces[f][i] = Vec3::ZERO;
        }
        (bright, crate::environment::cube::CubeLevel::new(n, faces))
    }

    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// Σ_t L_t Ω_t D(h_t)(n·l_t) for output direction `r` (unit), GGX `alpha`:
    /// the bright texels' share of the filter's numerator (divide by W).
    #[inline]
    pub fn integrate(&self, r: Vec3, alpha: f32) -> Vec3 {
        let a2 = alpha * alpha;
        let mut acc = Vec3::ZERO;
        for (d, p) in self.dirs.iter().zip(&self.power) {
            let mu = d.dot(r);
            if mu <= 0.0 {
                continue;
            }
            // D = α²/(π (cos²θ_h α² + sin²θ_h)²), cos²θ_h = (1 + μ)/2.
            let q = 0.5 * ((1.0 + mu) * a2 + (1.0 - mu));
            acc += *p * (mu * a2 / (std::f32::consts::PI * q * q));
        }
        acc
    }
}

/// Centre direction (unit) of texel (x, y) of `face` in a `size`² face.
#[inline]
pub fn texel_dir(face: usize, x: usize, y: usize, size: usize) -> Vec3 {
    let n = size as f32;
    face_dir(face, (x as f32 + 0.5) / n * 2.0 - 1.0, (y as f32 + 0.5) / n * 2.0 - 1.0).normalize()
}

/// Prefiltered value of texel (x, y) of `face` of a `size`² output level
/// holding `roughness`. Roughness 0 is the mirror: the source read at the
/// level matching `size` (a plain copy when `size` is the source's).
/// Stateless and slow-ish (builds the kernel each call): bakes should build
/// one [`PrefilterKernel`] per mip.
pub fn prefilter_texel(
    source: &CubeMap,
    face: usize,
    x: usize,
    y: usize,
    size: usize,
    roughness: f32,
    samples: u32,
) -> Vec3 {
    let r = texel_dir(face, x, y, size);
    if roughness * roughness < 1e-6 {
        let lod = (source.size() as f32 / size.max(1) as f32).log2().max(0.0);
        return source.trilinear(r, lod);
    }
    PrefilterKernel::new(roughness, samples, source.texel_solid_angle()).apply(source, r)
}

/// The same filter without mip filtering: every tap a bilinear lookup of
/// the source level 0. Converges to the exact filter as `samples` grows;
/// with too few samples for the source's detail it sparkles.
pub fn prefilter_brute_force(source: &CubeMap, r: Vec3, roughness: f32, samples: u32) -> Vec3 {
    PrefilterKernel::unfiltered(roughness, samples).apply(source, r)
}

/// Exact solid angle of the face rectangle [x0, x1]×[y0, y1] in face
/// coordinates ∈ [−1, 1]²: Σ ± atan2(xy, √(x² + y² + 1)) over its corners.
#[inline]
pub fn face_rect_solid_angle(x0: f32, y0: f32, x1: f32, y1: f32) -> f32 {
    let a = |x: f32, y: f32| (x * y).atan2((x * x + y * y + 1.0).sqrt());
    a(x0, y0) - a(x0, y1) - a(x1, y0) + a(x1, y1)
}

/// Deterministic quadrature of the same filter over every texel of the
/// source level 0: Σ L_t D(h_t)(n·l_t) Ω_t / Σ D(h_t)(n·l_t) Ω_t, h the
/// half vector of l_t and R, Ω_t the texel's exact solid angle. Free of
/// sampling noise (no sparkles however bright the sun) but a midpoint rule
/// per texel: accurate once the lobe spans many source texels (rough mips).
pub fn prefilter_quadrature(source: &CubeMap, r: Vec3, roughness: f32) -> Vec3 {
    let r = r.normalize();
    let alpha = roughness * roughness;
    let level = &source.levels[0];
    if alpha < 1e-6 {
        return level.bilinear(r);
    }
    let n = level.size;
    let inv = 2.0 / n as f32;
    let (mut acc, mut wsum) = (Vec3::ZERO, 0.0f32);
    for (f, face) in level.faces.iter().enumerate() {
        for y in 0..n {
            let (t0, t1) = (y as f32 * inv - 1.0, (y + 1) as f32 * inv - 1.0);
            for x in 0..n {
                let (s0, s1) = (x as f32 * inv - 1.0, (x + 1) as f32 * inv - 1.0);
                let l = face_dir(f, 0.5 * (s0 + s1), 0.5 * (t0 + t1)).normalize();
                let n_dot_l = l.dot(r);
                if n_dot_l <= 0.0 {
                    continue;
                }
                let h = (l + r).normalize();
                let c = h.dot(r);
                let s2 = h.cross(r).length_squared();
                let w = d_ggx_cs(c * c, s2, alpha) * n_dot_l * face_rect_solid_angle(s0, t0, s1, t1);
                acc += face[y * n + x] * w;
                wsum += w;
            }
        }
    }
    if wsum > 0.0 {
        acc / wsum
    } else {
        level.bilinear(r)
    }
}

/// [`prefilter_quadrature`] with the source texels' directions and exact
/// solid angles computed once: a ground truth to evaluate at many output
/// texels (each costs one pass over the 6n² source texels).
#[derive(Clone, Debug)]
pub struct TexelQuadrature {
    dirs: Vec<Vec3>,
    omega: Vec<f32>,
    radiance: Vec<Vec3>,
}

impl TexelQuadrature {
    /// The quadrature over every texel of `level` (texel centres, exact
    /// solid angles [`face_rect_solid_angle`]).
    pub fn new(level: &crate::environment::cube::CubeLevel) -> Self {
        let n = level.size;
        let inv = 2.0 / n as f32;
        let cap = 6 * n * n;
        let (mut dirs, mut omega, mut radiance) = (
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
        );
        for (f, face) in level.faces.iter().enumerate() {
            for y in 0..n {
                let (t0, t1) = (y as f32 * inv - 1.0, (y + 1) as f32 * inv - 1.0);
                for x in 0..n {
                    let (s0, s1) = (x as f32 * inv - 1.0, (x + 1) as f32 * inv - 1.0);
                    dirs.push(face_dir(f, 0.5 * (s0 + s1), 0.5 * (t0 + t1)).normalize());
                    omega.push(face_rect_solid_angle(s0, t0, s1, t1));
                    radiance.push(face[y * n + x]);
                }
            }
        }
        TexelQuadrature { dirs, omega, radiance }
    }

    /// Σ L_t D(h_t)(n·l_t) Ω_t / Σ D(h_t)(n·l_t) Ω_t for output direction
    /// `r` (n = v = r) and perceptual `roughness` > 0 (sums in f64).
    pub fn apply(&self, r: Vec3, roughness: f32) -> Vec3 {
        let r = r.normalize();
        let alpha = (roughness * roughness).max(1e-6);
        let (mut acc, mut wsum) = (glam::DVec3::ZERO, 0.0f64);
        for ((l, &om), &rad) in self.dirs.iter().zip(&self.omega).zip(&self.radiance) {
            let n_dot_l = l.dot(r);
            if n_dot_l <= 0.0 {
                continue;
            }
            let h = (*l + r).normalize();
            let c = h.dot(r);
            let s2 = h.cross(r).length_squared();
            let w = (d_ggx_cs(c * c, s2, alpha) * n_dot_l * om) as f64;
            acc += rad.as_dvec3() * w;
            wsum += w;
        }
        if wsum > 0.0 {
            (acc / wsum).as_vec3()
        } else {
            Vec3::ZERO
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_mip_round_trip() {
        for m in 0..9 {
            let r = roughness_for_mip(m, 9);
            assert!((mip_for_roughness(r, 9) - m as f32).abs() < 1e-5);
        }
        assert_eq!(roughness_for_mip(0, 1), 0.0);
        assert_eq!(roughness_for_mip(8, 9), 1.0);
    }

    #[test]
    fn table_mapping_inverts_and_interpolates() {
        let lin: Vec<f32> = (0..9).map(|m| roughness_for_mip(m, 9)).collect();
        let table = RoughnessMapping::from_table(lin, 9).unwrap();
        for r in [0.0, 0.03, 0.125, 0.4, 0.77, 1.0] {
            let (a, b) = (table.lod(r, 9), RoughnessMapping::Linear.lod(r, 9));
            assert!((a - b).abs() < 1e-5, "{r}: {a} vs {b}");
        }
        // A quadratic table: mip 2 of 5 holds 0.25, half-way to 0.5 is lod 2.5.
        let q = RoughnessMapping::from_table(vec![0.0, 0.0625, 0.25, 0.5625, 1.0], 5).unwrap();
        assert!((q.lod(0.25, 5) - 2.0).abs() < 1e-6);
        assert!((q.lod(0.40625, 5) - 2.5).abs() < 1e-6);
        assert_eq!(q.lod(2.0, 5), 4.0);
        for m in 0..5 {
            assert!((q.lod(q.roughness(m, 5), 5) - m as f32).abs() < 1e-6);
        }
        assert!(RoughnessMapping::from_table(vec![0.0, 0.5], 3).is_err());
        assert!(RoughnessMapping::from_table(vec![0.0, 0.5, 0.5], 3).is_err());
        assert!(RoughnessMapping::from_table(vec![0.0, f32::NAN, 1.0], 3).is_err());
        assert!(RoughnessMapping::from_table(vec![0.0, 0.5, 1.5], 3).is_err());
    }

    #[test]
    fn kernel_taps_are_in_the_upper_hemisphere() {
        let k = PrefilterKernel::new(0.7, 256, 1e-3);
        assert!(!k.taps.is_empty() && k.taps.len() <= 256);
        assert!(k.taps.iter().all(|t| t.dir.z > 0.0 && t.weight > 0.0 && t.lod >= 0.0));
        let mirror = PrefilterKernel::new(0.0, 256, 1e-3);
        assert_eq!(mirror.taps.len(), 1);
    }

    #[test]
    fn filament_mapping_matches_cmgen() {
        // cmgen 1.9 prints for --size=256 (5 levels, min LOD 16):
        // perceptual roughness 0, 0.134, 0.293, 0.5, 1.
        let RoughnessMapping::Table(t) = RoughnessMapping::filament(5) else {
            panic!("a table")
        };
        for (a, b) in t.iter().zip([0.0, 0.134, 0.293, 0.5, 1.0]) {
            assert!((a - b).abs() < 5e-4, "{t:?}");
        }
        assert!(RoughnessMapping::from_table(t, 5).is_ok());
    }

    #[test]
    fn texel_quadrature_is_prefilter_quadrature() {
        let faces = std::array::from_fn(|f| {
            (0..64)
                .map(|i| Vec3::new(f as f32 + 1.0, i as f32 * 0.1, 1.0))
                .collect()
        });
        let level = crate::environment::cube::CubeLevel::new(8, faces);
        let cube = CubeMap { levels: vec![level] };
        let q = TexelQuadrature::new(&cube.levels[0]);
        for (d, r) in [
            (Vec3::X, 0.3),
            (Vec3::new(0.2, -0.7, 0.4), 0.8),
            (Vec3::new(-1.0, 1.0, 1.0), 1.0),
        ] {
            let (a, b) = (q.apply(d, r), prefilter_quadrature(&cube, d, r));
            assert!(((a - b) / b).abs().max_element() < 1e-4, "{a} vs {b}");
        }
    }

    #[test]
    fn lobe_normalization_limits() {
        // α = 1: D = 1/π, W = ∫ (n·l)/π dl over the hemisphere = 1 exactly.
        assert!(
            (lobe_normalization(1.0) - 1.0).abs() < 1e-4,
            "{}",
            lobe_normalization(1.0)
        );
        // α → 0: l → n and dl = 4 (v·h) dω_h, W → 4 ∫ D cosθ_h dω_h = 4.
        assert!(
            (lobe_normalization(1e-3) - 4.0).abs() < 1e-3,
            "{}",
            lobe_normalization(1e-3)
        );
        let w = [0.05f32, 0.2, 0.5, 0.8].map(lobe_normalization);
        assert!(w.windows(2).all(|p| p[1] < p[0]), "{w:?}");
    }

    /// A 32² cube: a smooth background and a few very bright texels.
    fn sun_cube() -> crate::environment::cube::CubeLevel {
        let n = 32;
        let faces = std::array::from_fn(|f| {
            (0..n * n)
                .map(|i| {
                    let d = texel_dir(f, i % n, i / n, n);
                    let mut c = Vec3::new(0.5 + 0.3 * d.x, 0.6 + 0.2 * d.y, 0.4);
                    if f == 2 && (i == 5 * n + 7 || i == 5 * n + 8) || (f == 4 && i == 100) {
                        c = Vec3::new(3000.0, 2500.0, 2000.0);
                    }
                    c
                })
                .collect()
        });
        crate::environment::cube::CubeLevel::new(n, faces)
    }

    #[test]
    fn bright_split_keeps_the_energy_and_caps_the_count() {
        let level = sun_cube();
        let (bright, rest) = BrightTexels::split(&level, 16.0, 8);
        assert_eq!(bright.dirs.len(), 3, "exactly the three suns");
        let (b2, _) = BrightTexels::split(&level, 16.0, 2);
        assert_eq!(b2.dirs.len(), 2, "capped at the brightest two");
        let energy = |l: &crate::environment::cube::CubeLevel| -> Vec3 {
            let q = TexelQuadrature::new(l);
            q.radiance
                .iter()
                .zip(&q.omega)
                .fold(Vec3::ZERO, |s, (c, o)| s + *c * *o)
        };
        let split_energy = energy(&rest) + bright.power.iter().fold(Vec3::ZERO, |s, p| s + *p);
        let e = energy(&level);
        assert!(((split_energy - e) / e).abs().max_element() < 1e-5);
        let (none, same) = BrightTexels::split(&level, 1e9, 8);
        assert!(none.is_empty() && same.faces == level.faces);
    }

    #[test]
    fn bright_texels_integrate_as_the_quadrature() {
        // Only the suns: the split's exact part over W must be the texel
        // quadrature of the same texels (whose normaliser is the discrete
        // Σ D (n·l) Ω, within a fraction of a percent of W for lobes this
        // wide).
        let level = sun_cube();
        let (bright, _) = BrightTexels::split(&level, 16.0, 8);
        let mut only = level.faces.clone();
        for face in only.iter_mut() {
            for c in face.iter_mut() {
                if c.x < 1000.0 {
                    *c = Vec3::ZERO;
                }
            }
        }
        let q = TexelQuadrature::new(&crate::environment::cube::CubeLevel::new(32, only));
        for roughness in [0.5f32, 0.8] {
            let alpha = roughness * roughness;
            let w = lobe_normalization(alpha);
            for r in [
                Vec3::Y,
                Vec3::new(0.3, 0.9, 0.2).normalize(),
                Vec3::new(0.1, 0.3, 1.0).normalize(),
            ] {
                let (a, b) = (bright.integrate(r, alpha) / w, q.apply(r, roughness));
                assert!(
                    ((a - b) / b).abs().max_element() < 0.01,
                    "r {roughness} {r}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn face_solid_angles_sum_to_4pi() {
        let n = 8;
        let mut total = 0.0;
        for y in 0..n {
            for x in 0..n {
                let s = |i: usize| i as f32 / n as f32 * 2.0 - 1.0;
                total += face_rect_solid_angle(s(x), s(y), s(x + 1), s(y + 1));
            }
        }
        assert!((6.0 * total - 4.0 * std::f32::consts::PI).abs() < 1e-4, "{total}");
    }
}
