//! The error of every mip of a GGX-prefiltered chain against a ground truth
//! of the filter it claims to be (what `lumo bake-check` prints) — lumo's
//! own bakes, another tool's KTX2, or Filament cmgen's face images.
//!
//! The filter (Karis 2013, "Real Shading in Unreal Engine 4", p. 4; the same
//! in Filament's `CubemapIBL::roughnessFilter` and glTF-IBL-Sampler):
//!
//! ```text
//!   L_pref(R) = ∫ L(l) D(h)(n·l) dl / ∫ D(h)(n·l) dl,   n = v = R, α = r²
//! ```
//!
//! with the perceptual roughness r of each mip from the chain's mapping.
//! The source L is the chain's own mip 0 (its roughness-0 mirror level, a
//! copy of the tool's source cube at the chain's resolution), so each tool
//! is held to its own input, with bilinear lookups in it. Two truths, both
//! deterministic (`lumo_core::bake::truth`):
//!
//! - brute force: `prefilter_brute_force`, N (the CLI's default 2¹⁶)
//!   Hammersley GGX taps, every tap a bilinear lookup of mip 0 — converged
//!   for narrow lobes, but a tiny sun is hit by few taps of a wide one;
//! - texel quadrature (`TexelQuadrature`): every source texel once, with
//!   its exact solid angle — noise-free, but a midpoint rule that needs the
//!   lobe to span many texels.
//!
//! The headline truth is the brute force when the lobe (≈ 2α rad across)
//! spans fewer than [`QUADRATURE_MIN_TEXELS`] source texels, else the
//! quadrature; [`MipError`] holds both errors and the truths' own gap.
//! Errors are relative RMSE √(Σ|t − g|²/Σ|g|²) over the evaluated texels
//! (all of a small mip, else a uniform stride of `texels` of them), and the
//! brightest texel's ratio to the truth's (fireflies show as > 1). The
//! truths are evaluated in parallel (rayon); the results do not depend on
//! the thread count.

use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::truth::{prefilter_brute_force, TexelQuadrature};
use lumo_core::environment::cube::{dir_to_face, face_dir, texel_dir, CubeMap};
use lumo_core::glam::Vec3;
use lumo_core::metrics::{max_channel, relative_rmse};
use rayon::prelude::*;

/// The lobe width, in source texels, from which the texel quadrature is
/// the truth: its midpoint rule errs by O((texel/lobe)²) — a few tenths of
/// a percent at 8 texels — while the brute force's few taps on a small sun
/// only get worse as the lobe widens. [`MipError::truth_gap`] is the gap
/// between the two truths, so the choice is visible.
pub const QUADRATURE_MIN_TEXELS: f32 = 8.0;

/// One mip's errors.
#[derive(Clone, Debug, PartialEq)]
pub struct MipError {
    pub mip: usize,
    pub size: usize,
    pub roughness: f32,
    /// Texels evaluated.
    pub texels: usize,
    /// Whether the headline truth is the texel quadrature (else the brute
    /// force).
    pub truth_is_quadrature: bool,
    /// Relative RMSE against the headline truth.
    pub error: f64,
    /// Relative RMSE against the other truth.
    pub error_other: f64,
    /// Relative RMSE of the other truth against the headline one.
    pub truth_gap: f64,
    /// The mip's brightest channel over the truth's.
    pub max_ratio: f64,
}

/// Errors of mips 1.. of `chain` (mapping `mapping`) against the truths
/// built from its mip 0: at most about `texels` texels a mip, the brute
/// force with `brute_samples` taps. `lights`: the bright sources a lumo
/// bake extracted from mips 1.. (its `NAME.lights.json`; mip 0 holds them):
/// their filtered share (16² points per cap, `BrightTexels::from_caps`) is
/// added to each mip before it meets the truths of the whole mip 0.
pub fn check_chain(
    chain: &CubeMap,
    mapping: &RoughnessMapping,
    lights: &[lumo_core::estimate::caps::CapLight],
    texels: usize,
    brute_samples: u32,
) -> Vec<MipError> {
    let caps = lumo_core::bake::bright::BrightTexels::from_caps(lights, 16);
    let source = CubeMap {
        levels: vec![chain.levels[0].clone()],
    };
    let quad = TexelQuadrature::new(&chain.levels[0]);
    let n0 = chain.size() as f32;
    let texel_angle = std::f32::consts::FRAC_PI_2 / n0;
    let m_count = chain.mip_count();
    let mut out = Vec::new();
    for (m, level) in chain.levels.iter().enumerate().skip(1) {
        let n = level.size;
        let r = mapping.roughness(m, m_count);
        let total = 6 * n * n;
        let stride = total.div_ceil(texels.max(1)).max(1);
        let idx: Vec<usize> = (0..total).step_by(stride).collect();
        let dir = |i: usize| texel_dir(i / (n * n), i % n, (i / n) % n, n);
        let alpha = r * r;
        let inv_w = if caps.is_empty() || r == 0.0 {
            0.0
        } else {
            1.0 / lumo_core::bake::prefilter::lobe_normalization(alpha)
        };
        let ours: Vec<Vec3> = idx
            .iter()
            .map(|&i| level.faces[i / (n * n)][i % (n * n)] + caps.integrate(dir(i), alpha) * inv_w)
            .collect();
        let bf: Vec<Vec3> = idx
            .par_iter()
            .map(|&i| prefilter_brute_force(&source, dir(i), r, brute_samples))
            .collect();
        let qd: Vec<Vec3> = idx.par_iter().map(|&i| quad.apply(dir(i), r)).collect();
        let lobe_texels = 2.0 * r * r / texel_angle;
        let use_quad = lobe_texels >= QUADRATURE_MIN_TEXELS;
        let (truth, other) = if use_quad { (&qd, &bf) } else { (&bf, &qd) };
        out.push(MipError {
            mip: m,
            size: n,
            roughness: r,
            texels: idx.len(),
            truth_is_quadrature: use_quad,
            error: relative_rmse(&ours, truth),
            error_other: relative_rmse(&ours, other),
            truth_gap: relative_rmse(other, truth),
            max_ratio: max_channel(&ours) / max_channel(truth).max(f64::MIN_POSITIVE),
        });
    }
    out
}

/// Max |Δ| across face edges over mean |Δ| inside faces, at mip 0: about 1
/// for faces that fit together, far above for a wrong face layout (1 for a
/// level under 4² texels, too small to tell).
pub fn seam_ratio(chain: &CubeMap) -> f64 {
    let l = &chain.levels[0];
    let n = l.size;
    if n < 4 {
        return 1.0;
    }
    let (mut edge, mut ne, mut inner, mut ni) = (0.0f64, 0usize, 0.0f64, 0usize);
    for f in 0..6 {
        for i in 0..n {
            // Across the right edge: this face's last column vs the texel one
            // step beyond, looked up through its direction (another face).
            let d_out = face_dir(
                f,
                (n as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
            );
            let (fo, st) = dir_to_face(d_out);
            let xo = ((st.x * n as f32) as usize).min(n - 1);
            let yo = ((st.y * n as f32) as usize).min(n - 1);
            edge += (l.faces[f][i * n + n - 1] - l.faces[fo][yo * n + xo])
                .abs()
                .element_sum() as f64;
            ne += 1;
            inner += (l.faces[f][i * n + n - 2] - l.faces[f][i * n + n - 1])
                .abs()
                .element_sum() as f64;
            ni += 1;
        }
    }
    (edge / ne as f64) / (inner / ni as f64).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::prefilter_cube;
    use lumo_core::environment::cube::CubeLevel;

    /// A smooth 16² source (no sun: both truths converge on it).
    fn smooth_source() -> CubeMap {
        let n = 16;
        let faces = std::array::from_fn(|f| {
            (0..n * n)
                .map(|i| {
                    let d = texel_dir(f, i % n, i / n, n);
                    Vec3::new(1.0 + 0.6 * d.x, 0.8 + 0.3 * d.y * d.y, 0.5 + 0.4 * d.z.max(0.0))
                })
                .collect()
        });
        CubeMap::with_mips(CubeLevel::new(n, faces))
    }

    #[test]
    fn a_good_chain_passes_and_a_wrong_mip_shows() {
        // lumo's own bake of a smooth map (256 taps a mip) against truths of
        // its mip 0: within 3 % at every mip (measured 0.2 % at mip 1 up to
        // 1.1 % at the 1² mip of roughness 1, where the filtered taps' +1
        // lod bias blurs most), and the two truths within 0.5 % of each
        // other (measured ≤ 0.05 %: 4096 taps and the midpoint rule both
        // converge on a smooth map).
        let chain = prefilter_cube(&smooth_source(), 16, 5, &|_| 256, &|_| {});
        let errors = check_chain(&chain, &RoughnessMapping::Linear, &[], 200, 4096);
        assert_eq!(errors.iter().map(|e| e.mip).collect::<Vec<_>>(), [1, 2, 3, 4]);
        for e in &errors {
            assert!(e.error < 0.03 && e.truth_gap < 0.005, "{e:?}");
            assert!((e.max_ratio - 1.0).abs() < 0.03, "{e:?}");
            // The truth follows the lobe width: 2α/(π/2 / 16) texels ≥ 8.
            let lobe = 2.0 * e.roughness * e.roughness / (std::f32::consts::FRAC_PI_2 / 16.0);
            assert_eq!(e.truth_is_quadrature, lobe >= QUADRATURE_MIN_TEXELS, "{e:?}");
            // Every texel of a mip of at most 200, else a stride of ~200.
            let all = 6 * e.size * e.size;
            assert!(
                e.texels == all || (all > 200 && (100..=200).contains(&e.texels)),
                "{e:?}"
            );
        }
        // Mip 2 made 50 % too bright: its error is 0.5 (± 1.5 × the bake's
        // own 0.3 %), its brightest texel 1.5×, the other mips unchanged.
        let mut wrong = chain.clone();
        let l = &wrong.levels[2];
        wrong.levels[2] = CubeLevel::new(
            l.size,
            l.faces.clone().map(|f| f.into_iter().map(|c| c * 1.5).collect()),
        );
        let bad = check_chain(&wrong, &RoughnessMapping::Linear, &[], 200, 4096);
        assert!(
            (bad[1].error - 0.5).abs() < 0.02 && (bad[1].max_ratio - 1.5).abs() < 0.02,
            "{:?}",
            bad[1]
        );
        for m in [0, 2, 3] {
            assert_eq!(bad[m], errors[m]);
        }
    }

    #[test]
    fn seam_ratio_finds_a_wrong_face_layout() {
        // Faces that fit: a step across an edge is like a step inside a face.
        let good = smooth_source();
        let r = seam_ratio(&good);
        assert!(r > 0.5 && r < 2.0, "{r}");
        // +X and −X swapped: every edge of those faces jumps by the map's
        // x-variation (1.2 in red between the two faces' centres).
        let mut faces = good.levels[0].faces.clone();
        faces.swap(0, 1);
        let swapped = CubeMap::with_mips(CubeLevel::new(16, faces));
        assert!(seam_ratio(&swapped) > 5.0, "{}", seam_ratio(&swapped));
    }
}
