//! The Charlie sheen lobe of KHR_materials_sheen (Estevez & Kulla 2017,
//! "Production Friendly Microfacet Sheen BRDF"), baked as glTF viewers use
//! it: a prefiltered cube (`charlie/sheen.ktx2`) and the lobe's directional
//! albedo (`lut_charlie.png`, `lut_sheen_E.png`).
//!
//! ```text
//!   D(h) = (2 + 1/α) sin^(1/α) θh / 2π,   α = r²  (r = sheenRoughness)
//!   V(l, v) = min(1, 1 / (4 (n·l + n·v − n·l n·v)))   (Ashikhmin & Premože
//!             2007, as Neubelt & Pettineo 2013 use it)
//!   f_sheen = D V                              (no Fresnel)
//! ```
//!
//! α = r² is the ratified extension's ("sheenRoughness … α = r²"); an
//! earlier draft used r itself. V is the visibility glTF-IBL-Sampler's
//! Charlie LUT integrates, clamped to 1 as its `V_Ashikhmin` is (cheaper
//! than Estevez–Kulla's fitted Λ).
//!
//! **Prefilter** (n = v = r, as for GGX): the radiance weighted by the
//! lobe's half-vector density and the cosine,
//! `∫ L(l) D(h) (n·l) dl / ∫ D(h) (n·l) dl`, h = (n + l)/|n + l| — what
//! the sampler's importance sampling (sin θh = ξ^(α/(2α+1)), pdf = D cos θh)
//! converges to. Here by deterministic quadrature over every texel of a
//! box-downsampled source level (the lobe is wide: most of its weight is
//! near grazing), so the mips are noise-free.
//!
//! **Albedo**: E(μ, r) = ∫ D V (n·l) dl over the hemisphere, by a midpoint
//! rule in (cos θl, φl); what a shader multiplies the prefiltered sheen by,
//! and the `sheen_albedo_scaling` = 1 − max(sheenColor)·E of the extension.
//! This V is not energy conserving at grazing view: on a 128² grid of
//! (μ, r) E exceeds 1 in 283 cells, all with μ < 0.075 and r < 0.32
//! (1.20 at μ = 0.04, r = 0.07; 1.78 at μ = 0.008 with r ≤ 0.07, the clamp). The
//! 8-bit LUTs saturate it at 1, as the sampler's PNG does, and both hold
//! the same E, so a viewer's sheen E·L plus the base scaled by
//! 1 − max(sheenColor)·E never reflects more than it receives. Estevez &
//! Kulla's own visibility 1/((1 + Λ(v) + Λ(l)) 4 n·l n·v), which the
//! extension names first, was measured too (2026-12-25) and does not cure
//! it: its fitted Λ gives E > 1 in 171 cells (μ < 0.051, r < 0.26) and
//! 2.64 at μ = 0.008, r ≤ 0.07, so lumo keeps the sampler's V.

use crate::environment::cube::{texel_nodes, CubeLevel};
use glam::{DVec3, Vec3};
use std::f64::consts::PI;

/// Smallest sheen roughness baked: below it sin^(1/α) θh underflows away
/// from grazing and the lobe leaves the hemisphere (the Sample Viewer
/// clamps too). 0.07 (α ≈ 0.005) keeps every weight representable.
pub const MIN_SHEEN_ROUGHNESS: f32 = 0.07;

/// Source resolution of the prefilter's quadrature (16²: 5.6° texels for a
/// lobe whose narrowest baked width is tens of degrees).
pub const SOURCE_SIZE: usize = 16;

fn alpha(r: f32) -> f64 {
    let r = r.clamp(MIN_SHEEN_ROUGHNESS, 1.0) as f64;
    r * r
}

/// D_Charlie at `n·h` for sheen roughness `r` (α = r², clamped).
pub fn d_charlie(r: f32, n_dot_h: f64) -> f64 {
    d_charlie_sin2(r, 1.0 - n_dot_h * n_dot_h)
}

/// D_Charlie from sin² θh (what the quadratures have without a square root).
fn d_charlie_sin2(r: f32, sin2: f64) -> f64 {
    let a = alpha(r);
    (2.0 + 1.0 / a) * sin2.max(0.0).powf(0.5 / a) / (2.0 * PI)
}

/// Ashikhmin & Premože's visibility 1/(4(n·l + n·v − n·l n·v)), clamped
/// to 1 as glTF-IBL-Sampler's `V_Ashikhmin` is (the clamp bites where n·l
/// and n·v are both grazing).
pub fn v_ashikhmin(n_dot_l: f64, n_dot_v: f64) -> f64 {
    (1.0 / (4.0 * (n_dot_l + n_dot_v - n_dot_l * n_dot_v)).max(1e-12)).min(1.0)
}

/// Directional albedo E(μ, r) of f = D V: `steps` × 2`steps` midpoint
/// nodes in (cos θl, φl). The integrand is even in φl (v lies in the xz
/// plane), so the nodes of φ ∈ (π, 2π) are those of (0, π) mirrored: half
/// of them are evaluated, each counted twice — the same sum.
pub fn albedo(mu: f32, r: f32, steps: usize) -> f32 {
    let mu = (mu as f64).clamp(1e-4, 1.0);
    let sv = (1.0 - mu * mu).sqrt();
    let (nt, np) = (steps.max(1), 2 * steps.max(1));
    let mut sum = 0.0;
    for i in 0..nt {
        let ct = (i as f64 + 0.5) / nt as f64;
        let st = (1.0 - ct * ct).sqrt();
        let vis = v_ashikhmin(ct, mu);
        for j in 0..np / 2 {
            let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
            // h = (l + v)/|l + v|, |l + v|² = 2 + 2 l·v: cos² θh.
            let l_dot_v = st * sv * phi.cos() + ct * mu;
            let cos2_h = (ct + mu) * (ct + mu) / (2.0 + 2.0 * l_dot_v).max(1e-300);
            sum += 2.0 * d_charlie_sin2(r, 1.0 - cos2_h) * vis * ct;
        }
    }
    (sum * (1.0 / nt as f64) * (2.0 * PI / np as f64)) as f32
}

/// The source texels of one level, for [`SheenQuadrature::apply`].
#[derive(Clone, Debug)]
pub struct SheenQuadrature {
    dirs: Vec<DVec3>,
    /// L_t · Ω_t, and Ω_t.
    power: Vec<(DVec3, f64)>,
}

impl SheenQuadrature {
    pub fn new(level: &CubeLevel) -> Self {
        let n = level.size;
        let (mut dirs, mut power) = (Vec::with_capacity(6 * n * n), Vec::with_capacity(6 * n * n));
        for t in texel_nodes(n) {
            dirs.push(t.dir.as_dvec3());
            let w = t.solid_angle as f64;
            power.push((level.faces[t.face][t.index].as_dvec3() * w, w));
        }
        SheenQuadrature { dirs, power }
    }

    /// The prefiltered sheen radiance around the unit normal `n` for sheen
    /// roughness `r` (see the module docs).
    pub fn apply(&self, n: Vec3, r: f32) -> Vec3 {
        let n = n.as_dvec3();
        let (mut acc, mut weight) = (DVec3::ZERO, 0.0);
        for (d, (p, omega)) in self.dirs.iter().zip(&self.power) {
            let c = d.dot(n);
            if c <= 0.0 {
                continue;
            }
            // h = (d + n)/|d + n|: cos² θh = (1 + c)/2, sin² θh = (1 − c)/2.
            let w = d_charlie_sin2(r, 0.5 * (1.0 - c)) * c;
            acc += *p * w;
            weight += omega * w;
        }
        if weight > 0.0 {
            (acc / weight).as_vec3()
        } else {
            Vec3::ZERO
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::cube::texel_dir;

    /// ∫ D(h) (n·h) dω_h = 1 over the hemisphere: the microfacet
    /// normalisation, by a fine midpoint rule in cos θh.
    #[test]
    fn the_distribution_is_normalised() {
        for r in [0.1f32, 0.3, 0.6, 1.0] {
            let n = 20000;
            let s: f64 = (0..n)
                .map(|i| {
                    let c = (i as f64 + 0.5) / n as f64;
                    d_charlie(r, c) * c * 2.0 * PI / n as f64
                })
                .sum();
            assert!((s - 1.0).abs() < 1e-3, "r {r}: {s}");
        }
    }

    /// A constant environment prefilters to itself at every roughness (a
    /// weighted mean), and a bright +Y half shows brighter around +Y.
    #[test]
    fn prefilter_is_a_normalised_mean() {
        let n = 8;
        let level = CubeLevel::new(n, std::array::from_fn(|_| vec![Vec3::new(2.0, 1.0, 0.5); n * n]));
        let q = SheenQuadrature::new(&level);
        for r in [0.07f32, 0.4, 1.0] {
            let v = q.apply(Vec3::new(0.2, 0.9, -0.3).normalize(), r);
            assert!((v - Vec3::new(2.0, 1.0, 0.5)).abs().max_element() < 1e-4, "r {r}: {v}");
        }
        let faces = std::array::from_fn(|f| {
            (0..n * n)
                .map(|i| {
                    Vec3::splat(if texel_dir(f, i % n, i / n, n).y > 0.0 {
                        1.0
                    } else {
                        0.0
                    })
                })
                .collect()
        });
        let q = SheenQuadrature::new(&CubeLevel::new(n, faces));
        assert!(q.apply(Vec3::Y, 0.5).x > q.apply(-Vec3::Y, 0.5).x);
    }

    /// The albedo by the (cos θ, φ) rule agrees with an independent rule
    /// over a cube's texels, and stays within [0, 1] away from grazing.
    #[test]
    fn albedo_agrees_with_a_cube_quadrature() {
        let nodes: Vec<_> = texel_nodes(64).collect();
        for (mu, r) in [(0.9f32, 0.5f32), (0.3, 0.8), (0.6, 0.2)] {
            let v = DVec3::new((1.0 - (mu * mu) as f64).sqrt(), 0.0, mu as f64);
            let cube: f64 = nodes
                .iter()
                .filter(|t| t.dir.z > 0.0)
                .map(|t| {
                    let l = t.dir.as_dvec3();
                    d_charlie(r, (l + v).normalize().z) * v_ashikhmin(l.z, mu as f64) * l.z * t.solid_angle as f64
                })
                .sum();
            let e = albedo(mu, r, 256) as f64;
            assert!((e - cube).abs() < 2e-3 * e.max(0.1), "μ {mu} r {r}: {e} vs {cube}");
            assert!((0.0..=1.0).contains(&e), "{e}");
        }
    }

    /// Where the lobe may reflect more than it receives (module docs): E
    /// stays within [0, 1] everywhere outside μ < 0.075 ∧ r < 0.32, so it
    /// may exceed 1 only inside that region (it does at μ = 0.04, r = 0.07:
    /// 1.2), the one the LUTs saturate.
    #[test]
    fn albedo_exceeds_one_only_at_grazing_low_roughness() {
        for i in 0..32 {
            for j in 0..32 {
                let (mu, r) = ((i as f32 + 0.5) / 32.0, (j as f32 + 0.5) / 32.0);
                if mu >= 0.075 || r >= 0.32 {
                    let e = albedo(mu, r, 32);
                    assert!((0.0..=1.0).contains(&e), "μ {mu} r {r}: {e}");
                }
            }
        }
        let e = albedo(0.04, 0.07, 256);
        assert!((e - 1.202).abs() < 0.005, "{e}");
    }
}
