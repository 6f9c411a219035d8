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
/// place in a 9-level (256²) chain, N = 64 · 4^(k − 1) rounded to a power
/// of two (Hammersley points of 2^j form a (0, 2)-net: every dyadic box
/// holds its share) and clamped to [64, 2048]: 64, 256, 1024, then 2048 for
/// mips 4–8 of a 256² chain.
///
/// Why this grows with roughness: with filtered importance sampling every
/// tap is already a box average over Ω_s = 1/(N pdf), so the error is not
/// Monte Carlo noise but how evenly N overlapping blurred taps tile the
/// lobe — the residual is the tap pattern aliasing against small bright
/// features (a sun). Near-mirror lobes span a few texels and are tiled by
/// few taps; wide lobes (up to a hemisphere) need many. Quadrupling N per mip
/// while the texel count quarters keeps each mip's cost equal (6.3 M taps at
/// 256²), and the cap bounds the tiny last mips where more taps no longer pay.
/// Measured on the built-in sky at 256² (sun 10⁴× the sky), relative RMSE
/// against the exact filter, sun texels over-weighted: about 4 % at mip 1,
/// 2–3 % at mips 2–5, 4–7 % at the 1–4-texel last mips.
pub fn default_samples(mip: usize, mip_count: usize) -> u32 {
    if mip == 0 || mip_count <= 1 {
        return 1;
    }
    let k = 8.0 * roughness_for_mip(mip, mip_count);
    let log2n = (6.0 + 2.0 * (k - 1.0)).round().clamp(6.0, 11.0);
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
