//! The `prefiltered` estimator: the real-time split-sum approximation
//! (Karis 2013) from precomputed data — no sampling at shading time.
//!
//! ```text
//!   specular ≈ L_pref(r, roughness) · (F0·A + B) · [1 + F0 (1/(A+B) − 1)]
//!   diffuse  ≈ (1 − metallic)(1 − s·max F_d(n·v)) · C/π · E_SH(n) · D_disney
//!   coat     = c F_c(n·v) L_pref(r, 0);  base × (1 − c F_c(n·v))
//! ```
//!
//! L_pref is the GGX-prefiltered cube (n = v = r assumption, `bake::prefilter`),
//! (A, B) the DFG table's scale and bias for this n·v and roughness,
//! the bracket the optional multiple-scattering energy compensation
//! (Fdez-Agüera 2019, Filament), E_SH the 9-coefficient irradiance
//! (`bake::sh`), D_disney the table's Disney diffuse albedo when the model's
//! diffuse is the renormalised Disney one (1 for Lambert). The Fresnel
//! weight of the diffuse lobe uses n·v in place of glTF's per-direction v·h
//! (the split sum has no per-direction term); F0 for the lobes is the
//! material's mix (1 − metallic)·s·f0 + metallic·base_color.
//!
//! With bright-source extraction (the default bake), the cube and the SH
//! hold the map without its sun or softboxes, and those are added per
//! sub-pixel sample as cap lights with the full BRDF ([`shade_sample`],
//! [`super::caps`]).

use super::caps::{CapLight, CapSample, LobeWeights};
use super::ShadingFrame;
use crate::bake::dfg::{self, DfgLut};
use crate::bake::roughness::RoughnessMapping;
use crate::bake::sh::Sh9;
use crate::brdf::fresnel::f_schlick;
use crate::brdf::Diffuse;
use crate::brdf::{Distribution, Shadowing};
use crate::environment::cube::CubeMap;
use crate::environment::YRotation;
use crate::material::SurfacePoint;
use crate::sampling::reflect;
use glam::Vec3;

/// Precomputed IBL of one environment (environment space; the rotation and
/// intensity are applied at lookup, as `Environment` does).
#[derive(Clone, Debug)]
pub struct PrefilteredIbl {
    /// The prefiltered chain; mip m holds the roughness `mapping` gives it.
    pub specular: CubeMap,
    /// Roughness ↔ mip of `specular` (lumo's own bakes: m/(M − 1)).
    pub mapping: RoughnessMapping,
    pub irradiance: Sh9,
    /// One DFG table per (distribution, shadowing) pair the scene uses.
    pub dfg: Vec<((Distribution, Shadowing), DfgLut)>,
    /// Multiple-scattering energy compensation (off by default, so that the
    /// mode approximates the single-scattering `reference`).
    pub multiscatter: bool,
    pub intensity: f32,
    rotation: YRotation,
    /// The map's extracted bright sources ([`super::caps`]) in environment
    /// space and the map's units (rotated and scaled at shading, as the
    /// cube is); empty without extraction (the cube and SH then hold the
    /// whole map).
    pub lights: Vec<CapLight>,
    /// Read the specular chain in the lobe's dominant direction
    /// ([`dominant_direction`]) instead of the mirror direction (on by
    /// default: measured in docs/accuracy.md).
    pub dominant_direction: bool,
    /// Whether the chain's mip 0 holds the whole map, `lights` included
    /// (lumo's extracting bakes: the mirror mip keeps the sources' true
    /// shapes), so that the caps add only what the lookup's lod leaves out
    /// ([`super::caps::LobeWeights`]); false: no mip holds them.
    pub lights_in_mip0: bool,
}

impl PrefilteredIbl {
    pub fn new(
        specular: CubeMap,
        irradiance: Sh9,
        dfg: Vec<((Distribution, Shadowing), DfgLut)>,
        rotation_deg: f32,
        intensity: f32,
    ) -> Self {
        PrefilteredIbl {
            specular,
            mapping: RoughnessMapping::Linear,
            irradiance,
            dfg,
            multiscatter: false,
            intensity,
            rotation: YRotation::from_degrees(rotation_deg),
            lights: Vec::new(),
            dominant_direction: true,
            lights_in_mip0: false,
        }
    }

    /// The same IBL with `lights` (environment space, the map's units: what
    /// `environment::extract` found and took out of `irradiance` and of
    /// every mip of `specular` but mip 0, which holds the whole map).
    pub fn with_lights(mut self, lights: &[CapLight]) -> Self {
        self.lights = lights.to_vec();
        self.lights_in_mip0 = !lights.is_empty();
        self
    }

    /// The caps' share of each lobe at `sp` ([`LobeWeights`]): min(λ, 1) of
    /// the chain's lod λ at the lobe's roughness when mip 0 holds the
    /// lights, all of them otherwise.
    #[inline]
    pub fn lobe_weights(&self, sp: &SurfacePoint) -> LobeWeights {
        if !self.lights_in_mip0 {
            return LobeWeights::ALL;
        }
        let m = self.specular.mip_count();
        let w = |roughness: f32| self.mapping.lod(roughness, m).clamp(0.0, 1.0);
        let coat_roughness = if sp.coat_is_rough() {
            sp.clearcoat_alpha.sqrt()
        } else {
            0.0
        };
        LobeWeights {
            specular: w(sp.roughness),
            coat: w(coat_roughness),
        }
    }

    /// `sf` with its frame turned into the environment's space (the caps'
    /// space; the local view direction is unchanged).
    #[inline]
    pub fn to_env_frame(&self, sf: &ShadingFrame) -> ShadingFrame {
        let f = &sf.frame;
        ShadingFrame {
            frame: crate::sampling::Frame {
                t: self.to_env(f.t),
                b: self.to_env(f.b),
                n: self.to_env(f.n),
            },
            v: sf.v,
        }
    }

    /// World → environment direction (as `Environment::to_env`).
    #[inline]
    fn to_env(&self, d: Vec3) -> Vec3 {
        self.rotation.to_env(d)
    }

    /// Prefiltered radiance towards world direction `d` at perceptual roughness `r`.
    #[inline]
    pub fn specular_radiance(&self, d: Vec3, roughness: f32) -> Vec3 {
        let lod = self.mapping.lod(roughness, self.specular.mip_count());
        self.specular.trilinear(self.to_env(d), lod) * self.intensity
    }

    /// The DFG table of a surface point's distribution and shadowing.
    #[inline]
    pub fn dfg_for(&self, sp: &SurfacePoint) -> Option<&DfgLut> {
        self.dfg_of((sp.distribution, sp.shadowing))
    }

    /// The DFG table of a (distribution, shadowing) pair, if baked.
    #[inline]
    pub fn dfg_of(&self, pair: (Distribution, Shadowing)) -> Option<&DfgLut> {
        self.dfg.iter().find(|(k, _)| *k == pair).map(|(_, l)| l)
    }

    /// Irradiance on a surface of world normal `n`.
    #[inline]
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        self.irradiance.irradiance(self.to_env(n)).max(Vec3::ZERO) * self.intensity
    }
}

/// The direction the prefiltered chain is read in for a lobe of GGX
/// `alpha` about unit normal `n` with mirror direction `r`: the lobe's
/// dominant direction, which leans from r towards n as the surface
/// roughens and the view grazes (the off-specular peak the n = v = r
/// prefilter cannot produce) — Lagarde & de Rousiers 2014, "Moving
/// Frostbite to PBR", §4.9.3, listing 22: lerp(n, r, s(√s + α)), s = 1 − α.
/// Measured on one sphere under `sunrise` (GGX α = 0.5, the sun behind it):
/// relative RMSE 52 % → 15 %, bias of the mean +29 % → +8 %.
#[inline]
pub fn dominant_direction(n: Vec3, r: Vec3, alpha: f32) -> Vec3 {
    let s = (1.0 - alpha).clamp(0.0, 1.0);
    let t = s * (s.sqrt() + alpha);
    (n + (r - n) * t).normalize()
}

/// F0 of the split sum's specular lobe: the material's mix
/// (1 − metallic)·s·f0 + metallic·base_color.
#[inline]
pub fn lobe_f0(sp: &SurfacePoint) -> Vec3 {
    sp.f0 * sp.specular * (1.0 - sp.metallic) + sp.base_color * sp.metallic
}

/// The specular lobe's single-scattering albedo in split-sum form from the
/// DFG scale and bias (A, B) at its n·v and roughness, weighted as
/// `specular_fresnel`: s(1 − m)(f0 A + B) + m(C A + B) — the dielectric part
/// scaled by the specular strength s (s = 0: no lobe at all), exact for
/// Schlick's Fresnel ([`dfg::specular_albedo`] of each part).
#[inline]
pub fn specular_albedo(sp: &SurfacePoint, a: f32, b: f32) -> Vec3 {
    let ab = [a, b, 0.0];
    let e_dielectric = dfg::specular_albedo(ab, sp.f0) * (sp.specular * (1.0 - sp.metallic));
    let e_metal = dfg::specular_albedo(ab, sp.base_color) * sp.metallic;
    e_dielectric + e_metal
}

/// The multiple-scattering energy compensation of the lobe,
/// 1 + F0 (1/(A + B) − 1) with F0 = [`lobe_f0`] ([`dfg::compensation`];
/// Fdez-Agüera 2019, Filament), to multiply [`specular_albedo`] by; `None`
/// where A + B ≤ 0 (nothing reflected, nothing to compensate).
#[inline]
pub fn multiscatter_compensation(sp: &SurfacePoint, a: f32, b: f32) -> Option<Vec3> {
    (a + b > 0.0).then(|| dfg::compensation(a + b, lobe_f0(sp)))
}

/// One sub-pixel sample of the prefiltered mode: the split sum of the
/// map's remainder ([`shade`]) plus the extracted lights' sample `s`
/// ([`super::caps::shade`]; nothing without extraction).
#[inline]
pub fn shade_sample(ibl: &PrefilteredIbl, sp: &SurfacePoint, sf: &ShadingFrame, s: CapSample) -> Vec3 {
    let base = shade(ibl, sp, sf);
    if ibl.lights.is_empty() {
        return base;
    }
    // The caps live in the environment's space: shade there (the frame
    // turned, the local directions the same) and scale as the cube is.
    let w = ibl.lobe_weights(sp);
    base + super::caps::shade(&ibl.lights, sp, &ibl.to_env_frame(sf), s, &w) * ibl.intensity
}

/// Reflected radiance towards the viewer by the split sum.
pub fn shade(ibl: &PrefilteredIbl, sp: &SurfacePoint, sf: &ShadingFrame) -> Vec3 {
    let n = sf.frame.n;
    let n_dot_v = sf.v.z.clamp(crate::brdf::MIN_DOT, 1.0);
    let r = sf.frame.to_world(reflect(sf.v, Vec3::Z));
    let [a, b, disney] = match ibl.dfg_for(sp) {
        Some(lut) => lut.lookup(n_dot_v, sp.roughness),
        None => [1.0, 0.0, 1.0], // no table: Fresnel-free mirror approximation
    };
    let mut e_spec = specular_albedo(sp, a, b);
    if ibl.multiscatter {
        if let Some(c) = multiscatter_compensation(sp, a, b) {
            e_spec *= c;
        }
    }
    let r_spec = if ibl.dominant_direction {
        dominant_direction(n, r, sp.alpha)
    } else {
        r
    };
    let specular = ibl.specular_radiance(r_spec, sp.roughness) * e_spec;
    let fd = f_schlick(sp.f0, n_dot_v) * sp.specular;
    let diffuse_scale = (1.0 - sp.metallic) * (1.0 - fd.max_element());
    let diffuse_albedo = match sp.diffuse {
        Diffuse::Lambert => 1.0,
        Diffuse::DisneyRenormalized => disney,
    };
    let e = ibl.irradiance(n);
    let diffuse = sp.base_color * (diffuse_scale * diffuse_albedo) * e * std::f32::consts::FRAC_1_PI;
    // The coat reflects about its own normal (the base's unless a glTF
    // coat normal map bends it).
    let nv_c = sp.coat_n_dot_v(sf.v).clamp(crate::brdf::MIN_DOT, 1.0);
    let t = sp.coat_transmittance(nv_c);
    let white = e * (sp.white * std::f32::consts::FRAC_1_PI);
    let coat = if sp.coat_is_mirror() {
        let rc = if sp.coat_normal == Vec3::Z {
            r
        } else {
            sf.frame.to_world(reflect(sf.v, sp.coat_normal))
        };
        ibl.specular_radiance(rc, 0.0) * sp.coat_reflectance(nv_c)
    } else if sp.coat_is_rough() {
        // A rough coat's split sum: the prefiltered radiance at its
        // roughness about its normal × c (F0_c A + B) of its lobe.
        let rc = sf.frame.to_world(reflect(sf.v, sp.coat_normal));
        let roughness = sp.clearcoat_alpha.sqrt();
        let [ac, bc, _] = match ibl.dfg_of(crate::material::COAT_LOBE) {
            Some(lut) => lut.lookup(nv_c, roughness),
            None => [1.0, 0.0, 1.0],
        };
        ibl.specular_radiance(rc, roughness) * (sp.clearcoat * (sp.clearcoat_f0 * ac + bc))
    } else {
        Vec3::ZERO
    };
    ((specular + diffuse) * (1.0 - sp.white) + white) * t + coat
}
