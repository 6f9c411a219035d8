//! Materials: the metallic-roughness model with a dielectric specular
//! strength, and the lecture's layered clear coat.
//!
//! Parameters: `base_color` (linear), `metallic`, perceptual `roughness`
//! with GGX `alpha = roughness²` — the lecture's "roughness m" is alpha —,
//! dielectric `f0` (0.04 by default, i.e. IOR 1.5), `specular` the strength
//! of the dielectric specular lobe (glTF KHR_materials_specular; 0 leaves a
//! pure Lambertian). Metals have no diffuse term; their F0 is `base_color`.
//!
//! Base BRDF (glTF 2.0 appendix B, with KHR_materials_specular):
//!
//! ```text
//!   F_d = Schlick(f0, v·h),  F_m = Schlick(base_color, v·h)
//!   f_base = (1 − metallic) [ (1 − s·max(F_d)) f_diffuse + s F_d f_spec ]
//!          + metallic F_m f_spec,          f_spec = D G / (4 n·l n·v)
//! ```
//!
//! Layered coat (the lecture's task 3), energy bookkeeping: the coat is a
//! thin, fully transparent film whose only interaction is a perfect mirror
//! reflection of weight c·F_c(n·v), F_c Schlick with F0 = 0.04. What it does
//! not reflect, 1 − c·F_c(n·v), reaches the layer below: there a white,
//! semi-transparent Lambertian layer of opacity m (m = white opacity × coat
//! mask) scatters m of it back with albedo 1, and lets 1 − m through to the
//! base. Reflected energy is therefore
//!
//! ```text
//!   E = c F_c + (1 − c F_c) [ m · 1 + (1 − m) E_base ]  ≤ 1  whenever E_base ≤ 1,
//! ```
//!
//! as glTF's KHR_materials_clearcoat attenuates the base by 1 − c F_c(n·v).

pub mod textures;

use crate::brdf::distribution::{d_beckmann_local, d_blinn_phong_local, d_ggx_local};
use crate::brdf::fresnel::{f_schlick, f_schlick_scalar};
use crate::brdf::shadowing::{g_cook_torrance, g_schlick_ggx, g_smith_correlated, g_smith_separable, g_tri_ace};
use crate::brdf::{clamp_dot, diffuse, BrdfModel, Diffuse, Distribution, Shadowing, MIN_ALPHA};
use crate::mask::Mask;
use crate::sampling::{beckmann_sample_half, blinn_phong_sample_half, ggx_sample_half, DirSample};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;
use std::sync::Arc;
use textures::{tangent_space_normal, MaterialTextures, TexCoords};

/// The rough clear coat's lobe: GGX with Smith height-correlated shadowing
/// whatever the base's model (glTF's KHR_materials_clearcoat uses its core
/// specular BRDF); the `prefiltered` mode reads this pair's DFG table.
pub const COAT_LOBE: (Distribution, Shadowing) = (Distribution::Ggx, Shadowing::SmithCorrelated);

/// How a material's alpha (glTF baseColorFactor.a × the texture's) is used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored: the surface is opaque.
    #[default]
    Opaque,
    /// The surface exists where alpha ≥ cutoff, is a hole elsewhere.
    Mask { cutoff: f32 },
    /// Alpha is coverage: the fraction of light the surface intercepts
    /// (the rest passes straight through) — what glTF's blending shows for
    /// a single layer; lumo does not sort layers, it traces through them.
    Blend,
}

/// Default dielectric F0 (IOR 1.5).
pub const DIELECTRIC_F0: f32 = 0.04;
/// The clear coat's F0 (the lecture's 0.04).
pub const CLEARCOAT_F0: f32 = 0.04;

/// A material as the scene describes it (masks not yet evaluated).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub base_color: Vec3,
    pub metallic: f32,
    /// Perceptual roughness; alpha = roughness².
    pub roughness: f32,
    pub f0: Vec3,
    pub specular: f32,
    /// Overrides the BRDF model's shadowing term.
    pub shadowing: Option<Shadowing>,
    /// Multiplies `roughness` at each point (glTF's roughness texture rule).
    pub roughness_mask: Option<Mask>,
    /// Clear-coat weight c in [0, 1] (0: no coat).
    pub clearcoat: f32,
    pub clearcoat_f0: f32,
    /// Opacity of the white layer under the coat where the mask is 1.
    pub clearcoat_white: f32,
    /// Where the white layer is (1) or is not (0); absent = nowhere.
    pub clearcoat_mask: Option<Mask>,
    /// Perceptual roughness of the clear coat (glTF clearcoatRoughnessFactor;
    /// lumo's own coat is the mirror, 0).
    pub clearcoat_roughness: f32,
    /// Emitted radiance, W/(m²·sr) per channel (glTF emissiveFactor ×
    /// KHR_materials_emissive_strength).
    pub emission: Vec3,
    /// glTF baseColorFactor.a, used as `alpha_mode` says.
    pub alpha: f32,
    pub alpha_mode: AlphaMode,
    /// Both faces are the surface (glTF doubleSided); a single-sided one is
    /// seen only from the front — from behind it is not there, as glTF's
    /// back-face culling shows it.
    pub double_sided: bool,
    /// A glTF material's textures; `None` for lumo's own materials.
    pub textures: Option<Arc<MaterialTextures>>,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            base_color: Vec3::splat(0.8),
            metallic: 0.0,
            roughness: 0.5,
            f0: Vec3::splat(DIELECTRIC_F0),
            specular: 1.0,
            shadowing: None,
            roughness_mask: None,
            clearcoat: 0.0,
            clearcoat_f0: CLEARCOAT_F0,
            clearcoat_white: 0.5,
            clearcoat_mask: None,
            clearcoat_roughness: 0.0,
            emission: Vec3::ZERO,
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            double_sided: true,
            textures: None,
        }
    }
}

/// A textured material at one point: the surface point and what else the
/// renderer needs of the textures there.
#[derive(Clone, Copy, Debug)]
pub struct TexturedPoint {
    pub sp: SurfacePoint,
    /// The normal map's tangent-space normal, if the material has one.
    pub normal_ts: Option<Vec3>,
    /// The clear coat's own normal map (tangent space), if any.
    pub coat_normal_ts: Option<Vec3>,
    /// Emitted radiance.
    pub emission: Vec3,
    /// Coverage as `alpha_mode` defines it: 1 opaque, 0 a hole.
    pub coverage: f32,
    /// Ambient occlusion (1: none), for the estimators without visibility.
    pub occlusion: f32,
}

/// The lecture's eight materials. Metal F0 (linear RGB) from Real-Time
/// Rendering 4th ed., Table 9.2 (after Hoffman 2015, "Physics and Math of
/// Shading"): iron (0.562, 0.565, 0.578), copper (0.955, 0.638, 0.538), gold
/// (1.000, 0.782, 0.344), aluminium (0.913, 0.922, 0.924), silver (0.972,
/// 0.960, 0.915). Plastics: F0 0.04 (same table: plastics/glass 0.04–0.05).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    RedPlastic,
    GreenPlastic,
    BluePlastic,
    Iron,
    Copper,
    Gold,
    Aluminium,
    Silver,
}

impl Preset {
    pub const ALL: [Preset; 8] = [
        Preset::RedPlastic,
        Preset::GreenPlastic,
        Preset::BluePlastic,
        Preset::Iron,
        Preset::Copper,
        Preset::Gold,
        Preset::Aluminium,
        Preset::Silver,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Preset::RedPlastic => "red-plastic",
            Preset::GreenPlastic => "green-plastic",
            Preset::BluePlastic => "blue-plastic",
            Preset::Iron => "iron",
            Preset::Copper => "copper",
            Preset::Gold => "gold",
            Preset::Aluminium => "aluminium",
            Preset::Silver => "silver",
        }
    }

    pub fn from_name(s: &str) -> Option<Preset> {
        let s = if s == "aluminum" { "aluminium" } else { s };
        Preset::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The preset at perceptual roughness `roughness`.
    pub fn material(self, roughness: f32) -> Material {
        let (base, metallic) = match self {
            Preset::RedPlastic => (Vec3::new(0.8, 0.05, 0.05), 0.0),
            Preset::GreenPlastic => (Vec3::new(0.05, 0.8, 0.05), 0.0),
            Preset::BluePlastic => (Vec3::new(0.05, 0.05, 0.8), 0.0),
            Preset::Iron => (Vec3::new(0.562, 0.565, 0.578), 1.0),
            Preset::Copper => (Vec3::new(0.955, 0.638, 0.538), 1.0),
            Preset::Gold => (Vec3::new(1.000, 0.782, 0.344), 1.0),
            Preset::Aluminium => (Vec3::new(0.913, 0.922, 0.924), 1.0),
            Preset::Silver => (Vec3::new(0.972, 0.960, 0.915), 1.0),
        };
        Material {
            base_color: base,
            metallic,
            roughness,
            ..Material::default()
        }
    }
}

/// A material evaluated at one surface point (masks applied, model chosen):
/// everything an estimator needs, in the shading frame (z = normal).
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    pub alpha: f32,
    pub f0: Vec3,
    pub specular: f32,
    pub distribution: Distribution,
    pub shadowing: Shadowing,
    pub diffuse: Diffuse,
    pub clearcoat: f32,
    pub clearcoat_f0: f32,
    /// Opacity m of the white layer at this point.
    pub white: f32,
    /// GGX α of the clear coat: [`MIN_ALPHA`] (roughness 0) is lumo's
    /// mirror coat, a delta lobe the estimators look up exactly; above it a
    /// glTF rough coat, a GGX lobe (Smith height-correlated G) of F0 0.04
    /// that [`Self::eval`] includes.
    pub clearcoat_alpha: f32,
    /// The coat's normal in the shading frame (+Z: the base's); glTF's
    /// clearcoatNormalTexture.
    pub coat_normal: Vec3,
}

impl Material {
    /// Has a rough (glTF) clear coat somewhere: a GGX lobe, not lumo's mirror.
    pub fn has_rough_coat(&self) -> bool {
        self.clearcoat > 0.0 && self.clearcoat_roughness > 0.0
    }

    /// The material at a textured point (glTF's rules, [`textures`]'s
    /// docs): factors × texels, then lumo's masks at uv set 0 as [`Self::at`].
    pub fn at_textured(&self, tc: &TexCoords, model: BrdfModel) -> TexturedPoint {
        let mut m = std::borrow::Cow::Borrowed(self);
        let mut normal_ts = None;
        let mut coat_normal_ts = None;
        let mut emission = self.emission;
        let mut alpha = self.alpha;
        let mut occlusion = 1.0;
        if let Some(t) = &self.textures {
            let m = m.to_mut();
            if let Some(s) = &t.base_color {
                let c = s.sample(tc);
                m.base_color *= c.truncate();
                alpha *= c.w;
            }
            if let Some(s) = &t.metallic_roughness {
                let c = s.sample(tc);
                m.roughness *= c.y;
                m.metallic *= c.z;
            }
            if let Some(s) = &t.specular {
                m.specular *= s.sample(tc).w;
            }
            if let Some(s) = &t.specular_color {
                m.f0 = (m.f0 * s.sample(tc).truncate()).min(Vec3::ONE);
            }
            if let Some(s) = &t.clearcoat {
                m.clearcoat *= s.sample(tc).x;
            }
            if let Some(s) = &t.clearcoat_roughness {
                m.clearcoat_roughness *= s.sample(tc).y;
            }
            if let Some(s) = &t.emissive {
                emission *= s.sample(tc).truncate();
            }
            if let Some(s) = &t.occlusion {
                occlusion = 1.0 + s.scale * (s.sample(tc).x - 1.0);
            }
            normal_ts = t.normal.as_ref().map(|s| tangent_space_normal(s.sample(tc), s.scale));
            coat_normal_ts = t
                .clearcoat_normal
                .as_ref()
                .map(|s| tangent_space_normal(s.sample(tc), s.scale));
        }
        let coverage = match self.alpha_mode {
            AlphaMode::Opaque => 1.0,
            AlphaMode::Mask { cutoff } => {
                if alpha >= cutoff {
                    1.0
                } else {
                    0.0
                }
            }
            AlphaMode::Blend => alpha.clamp(0.0, 1.0),
        };
        TexturedPoint {
            sp: m.at(tc.uv[0], model),
            normal_ts,
            coat_normal_ts,
            emission,
            coverage,
            occlusion: occlusion.clamp(0.0, 1.0),
        }
    }

    /// Whether [`Self::at`] reads its `uv` (a mask is present).
    #[inline]
    pub fn needs_uv(&self) -> bool {
        self.roughness_mask.is_some() || (self.clearcoat > 0.0 && self.clearcoat_mask.is_some())
    }

    /// Evaluate masks at `uv` under `model`.
    pub fn at(&self, uv: Vec2, model: BrdfModel) -> SurfacePoint {
        let roughness = match &self.roughness_mask {
            Some(m) => self.roughness * m.sample(uv),
            None => self.roughness,
        }
        .clamp(0.0, 1.0);
        let white = match &self.clearcoat_mask {
            Some(m) if self.clearcoat > 0.0 => self.clearcoat_white * m.sample(uv),
            _ => 0.0,
        };
        SurfacePoint {
            base_color: self.base_color,
            metallic: self.metallic.clamp(0.0, 1.0),
            roughness,
            alpha: (roughness * roughness).max(MIN_ALPHA),
            f0: self.f0,
            specular: self.specular.clamp(0.0, 1.0),
            distribution: model.distribution(),
            shadowing: self.shadowing.unwrap_or(model.shadowing()),
            diffuse: model.diffuse(),
            clearcoat: self.clearcoat.clamp(0.0, 1.0),
            clearcoat_f0: self.clearcoat_f0,
            white: white.clamp(0.0, 1.0),
            clearcoat_alpha: (self.clearcoat_roughness.clamp(0.0, 1.0).powi(2)).max(MIN_ALPHA),
            coat_normal: Vec3::Z,
        }
    }
}

impl SurfacePoint {
    /// D(h) of the local half vector h (z = n).
    #[inline]
    pub fn d(&self, h: Vec3) -> f32 {
        match self.distribution {
            Distribution::Ggx => d_ggx_local(h, self.alpha),
            Distribution::Beckmann => d_beckmann_local(h, self.alpha),
            Distribution::BlinnPhong => d_blinn_phong_local(h, self.alpha),
        }
    }

    /// G(v, l, h); zero when either direction is below the horizon.
    #[inline]
    pub fn g(&self, n_dot_h: f32, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> f32 {
        if n_dot_v <= 0.0 || n_dot_l <= 0.0 {
            return 0.0;
        }
        match self.shadowing {
            Shadowing::CookTorrance => g_cook_torrance(n_dot_h, n_dot_v, n_dot_l, v_dot_h),
            Shadowing::SmithSeparable => g_smith_separable(n_dot_v, n_dot_l, self.alpha),
            Shadowing::SmithCorrelated => g_smith_correlated(n_dot_v, n_dot_l, self.alpha),
            Shadowing::SchlickGgx => g_schlick_ggx(n_dot_v, n_dot_l, self.alpha),
            Shadowing::TriAce => g_tri_ace(n_dot_v, n_dot_l),
        }
    }

    /// Sample a half vector from D (pdf over half vectors: D(h)(n·h)).
    #[inline]
    pub fn sample_half(&self, u: Vec2) -> DirSample {
        match self.distribution {
            Distribution::Ggx => ggx_sample_half(u, self.alpha),
            Distribution::Beckmann => beckmann_sample_half(u, self.alpha),
            Distribution::BlinnPhong => blinn_phong_sample_half(u, self.alpha),
        }
    }

    /// pdf of [`Self::sample_half`]: D(h)(n·h), h local.
    #[inline]
    pub fn half_pdf(&self, h: Vec3) -> f32 {
        self.d(h) * h.z.max(0.0)
    }

    /// Fresnel weight of the specular lobe at v·h:
    /// (1 − metallic) s F_d + metallic F_m.
    #[inline]
    pub fn specular_fresnel(&self, v_dot_h: f32) -> Vec3 {
        // One Schlick weight (1 − v·h)^5 for both F0s.
        let w = (1.0 - v_dot_h.clamp(0.0, 1.0)).powi(5);
        let fd = (self.f0 + (Vec3::ONE - self.f0) * w) * self.specular;
        let fm = self.base_color + (Vec3::ONE - self.base_color) * w;
        fd * (1.0 - self.metallic) + fm * self.metallic
    }

    /// Scale of the diffuse lobe at v·h: (1 − metallic)(1 − s·max(F_d)).
    #[inline]
    pub fn diffuse_scale(&self, v_dot_h: f32) -> f32 {
        if self.metallic >= 1.0 {
            return 0.0; // metals have no diffuse term
        }
        let fd = f_schlick(self.f0, v_dot_h) * self.specular;
        (1.0 - self.metallic) * (1.0 - fd.max_element())
    }

    /// The diffuse BRDF value (without the Fresnel scale).
    #[inline]
    pub fn diffuse_brdf(&self, n_dot_v: f32, n_dot_l: f32, l_dot_h: f32) -> Vec3 {
        match self.diffuse {
            Diffuse::Lambert => diffuse::lambert(self.base_color),
            Diffuse::DisneyRenormalized => {
                diffuse::disney_renormalized(self.base_color, n_dot_v, n_dot_l, l_dot_h, self.roughness)
            }
        }
    }

    /// Weight of the coat's reflection: c F_c(n·v) (`n_dot_v` with the
    /// coat's normal, [`Self::coat_n_dot_v`]).
    #[inline]
    pub fn coat_reflectance(&self, n_dot_v: f32) -> f32 {
        self.clearcoat * f_schlick_scalar(self.clearcoat_f0, n_dot_v)
    }

    /// A rough (glTF) coat: a GGX lobe in [`Self::eval`], not a mirror.
    #[inline]
    pub fn coat_is_rough(&self) -> bool {
        self.clearcoat > 0.0 && self.clearcoat_alpha > MIN_ALPHA
    }

    /// A mirror coat the estimators add as one exact lookup.
    #[inline]
    pub fn coat_is_mirror(&self) -> bool {
        self.clearcoat > 0.0 && self.clearcoat_alpha <= MIN_ALPHA
    }

    /// n_c·v for the coat's normal (v.z when it is the base's).
    #[inline]
    pub fn coat_n_dot_v(&self, v: Vec3) -> f32 {
        if self.coat_normal == Vec3::Z {
            v.z
        } else {
            self.coat_normal.dot(v)
        }
    }

    /// A rough coat's lobe c F(v·h) D G / (4 (n_c·l)(n_c·v)), in the coat's
    /// normal: GGX with the height-correlated Smith G (glTF's clear coat),
    /// whose foreshortening is the coat's too, n_c·l (glTF sample viewer:
    /// `clearcoatNdotL`). Estimators multiply `eval` by the shading normal's
    /// n·l = l.z, so the lobe is returned as f_c (n_c·l)/(n·l) =
    /// c F D G / (4 (n·l)(n_c·v)); for n_c = n the two are one.
    pub fn eval_coat_lobe(&self, v: Vec3, l: Vec3) -> f32 {
        if !self.coat_is_rough() {
            return 0.0;
        }
        let n = self.coat_normal;
        let (n_dot_v, n_dot_l) = (n.dot(v), n.dot(l));
        if n_dot_v <= 0.0 || n_dot_l <= 0.0 || l.z <= 0.0 {
            return 0.0;
        }
        let h = (v + l).normalize();
        let n_dot_h = n.dot(h).max(0.0);
        let v_dot_h = v.dot(h).max(0.0);
        let cos2 = n_dot_h * n_dot_h;
        let d = crate::brdf::distribution::d_ggx_cs(cos2, (1.0 - cos2).max(0.0), self.clearcoat_alpha);
        let g = g_smith_correlated(n_dot_v, n_dot_l, self.clearcoat_alpha);
        self.clearcoat * f_schlick_scalar(self.clearcoat_f0, v_dot_h) * d * g
            / (4.0 * clamp_dot(l.z) * clamp_dot(n_dot_v))
    }

    /// What the coat passes to the layers below: 1 − c F_c(n·v).
    #[inline]
    pub fn coat_transmittance(&self, n_dot_v: f32) -> f32 {
        1.0 - self.coat_reflectance(n_dot_v)
    }

    /// The non-delta BRDF f(v, l) (local frame, z = n), coat attenuation and
    /// white layer included; the coat's mirror is a delta lobe, handled by the
    /// estimators as one exact lookup.
    #[inline]
    pub fn eval(&self, v: Vec3, l: Vec3) -> Vec3 {
        self.eval_weighted(v, l, 1.0, 1.0)
    }

    /// [`Self::eval`] with the base's specular lobe scaled by `w_spec` and a
    /// rough coat's lobe by `w_coat` (the diffuse and white layers as they
    /// are): the share of the extracted caps that the prefiltered chain's
    /// lowest mip does not already hold (`estimate::caps`). Weights of 1
    /// give `eval` bit for bit.
    pub fn eval_weighted(&self, v: Vec3, l: Vec3, w_spec: f32, w_coat: f32) -> Vec3 {
        let n_dot_v = v.z;
        let n_dot_l = l.z;
        if n_dot_v <= 0.0 || n_dot_l <= 0.0 {
            return Vec3::ZERO;
        }
        let h = (v + l).normalize();
        let v_dot_h = v.dot(h).max(0.0);
        let base = self.eval_diffuse_lobe(n_dot_v, n_dot_l, v_dot_h)
            + self.eval_specular_lobe(n_dot_v, n_dot_l, h, v_dot_h) * w_spec;
        let t = self.coat_transmittance(self.coat_n_dot_v(v));
        let layered = base * t * (1.0 - self.white) + Vec3::splat(self.white * FRAC_1_PI * t);
        if self.coat_is_rough() {
            layered + Vec3::splat(self.eval_coat_lobe(v, l) * w_coat)
        } else {
            layered
        }
    }

    /// Diffuse part of the base: (1 − metallic)(1 − s max F_d) f_diffuse.
    #[inline]
    pub fn eval_diffuse_lobe(&self, n_dot_v: f32, n_dot_l: f32, v_dot_h: f32) -> Vec3 {
        let scale = self.diffuse_scale(v_dot_h);
        if scale <= 0.0 {
            return Vec3::ZERO;
        }
        // l·h = v·h for the half vector of v and l.
        self.diffuse_brdf(n_dot_v, n_dot_l, v_dot_h) * scale
    }

    /// Specular part of the base: F D G / (4 n·l n·v) with clamped
    /// denominators; `h` the local half vector.
    #[inline]
    pub fn eval_specular_lobe(&self, n_dot_v: f32, n_dot_l: f32, h: Vec3, v_dot_h: f32) -> Vec3 {
        let g = self.g(h.z.max(0.0), n_dot_v, n_dot_l, v_dot_h);
        let d = self.d(h);
        self.specular_fresnel(v_dot_h) * (d * g / (4.0 * clamp_dot(n_dot_l) * clamp_dot(n_dot_v)))
    }

    /// How much a rough coat's lobe reflects towards v (0 for none or a
    /// mirror), beside [`Self::lobe_weights`], for choosing a lobe.
    pub fn coat_lobe_weight(&self, v: Vec3) -> f32 {
        if self.coat_is_rough() {
            self.coat_reflectance(self.coat_n_dot_v(v).max(0.0))
        } else {
            0.0
        }
    }

    /// Rough estimate of how much the diffuse (incl. white layer) and specular
    /// lobes reflect towards v, for choosing a lobe when sampling.
    pub fn lobe_weights(&self, n_dot_v: f32) -> (f32, f32) {
        let t = self.coat_transmittance(n_dot_v);
        let spec = crate::color::luminance(self.specular_fresnel(n_dot_v)) * (1.0 - self.white) * t;
        let diff = (crate::color::luminance(self.base_color) * self.diffuse_scale(n_dot_v) * (1.0 - self.white)
            + self.white)
            * t;
        (diff.max(0.0), spec.max(0.0))
    }
}
