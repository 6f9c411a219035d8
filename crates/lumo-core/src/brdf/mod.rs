//! Microfacet and diffuse BRDF terms, and the named models built from them.
//!
//! A specular microfacet BRDF is (Cook & Torrance 1982; Walter et al. 2007)
//!
//! ```text
//!   f_s(v, l) = F(v·h) · D(h) · G(v, l, h) / (4 (n·l) (n·v)),   h = normalize(v + l)
//! ```
//!
//! `G` here is always the geometric attenuation itself (never the
//! "visibility" V = G / (4 n·l n·v)), so one estimator serves every model.
//! Dot products that divide are clamped to at least [`MIN_DOT`], as the
//! lecture prescribes.
//!
//! Adding a BRDF model touches: [`model`] (the enum and its parts), the
//! term's own file ([`distribution`], [`shadowing`], [`diffuse`] or
//! [`fresnel`]), and the CLI/scene name parsing in `model.rs`'s `FromStr`.

pub mod diffuse;
pub mod distribution;
pub mod fresnel;
pub mod model;
pub mod shadowing;

/// Smallest value a dot product takes where it divides (the lecture's 0.001).
pub const MIN_DOT: f32 = 0.001;

/// Smallest alpha: roughness 0 is a mirror, represented by a lobe of
/// half-width ~1e-3 rad (0.06°), a tenth of a texel of even a 4096-wide
/// equirect (1.5e-3 rad), so every formula stays finite in f32 (with the
/// local-frame forms of D, see `distribution`).
pub const MIN_ALPHA: f32 = 1.0e-3;

/// `max(x, MIN_DOT)`: the lecture's clamp for dot products in denominators.
#[inline]
pub fn clamp_dot(x: f32) -> f32 {
    x.max(MIN_DOT)
}

pub use model::{BrdfModel, Diffuse, Distribution, Shadowing};
