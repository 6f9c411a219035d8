//! Environment lighting: an HDR radiance map around the scene at infinity.
//!
//! The ground truth of the radiance in a direction is the bilinear lookup of
//! the equirect source at full resolution ([`equirect`] states the
//! convention). Derived from it: a cube map with a box-filtered mip chain for
//! filtered (pre-blurred) lookups, and a luminance importance sampler.
//!
//! Rotation is about +Y, in degrees, right-handed (counter-clockwise seen
//! from above): a feature at environment direction d appears in world
//! direction R_y(rotation)·d. Texel values are scaled by `intensity`.

pub mod builtin;
pub mod cube;
pub mod equirect;
pub mod importance;
pub mod sun;

use crate::image::Image;
use cube::CubeMap;
use equirect::Equirect;
use glam::{Vec2, Vec3};
use importance::EnvSampler;

/// A rotation about +Y by an angle in degrees, right-handed (counter-
/// clockwise seen from above): the one place the environment rotation is
/// written, shared by every view of an environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YRotation {
    cos: f32,
    sin: f32,
}

impl YRotation {
    pub fn from_degrees(deg: f32) -> Self {
        let r = deg.to_radians();
        YRotation {
            cos: r.cos(),
            sin: r.sin(),
        }
    }

    /// World direction → environment direction: R_y(−rotation)·d.
    #[inline]
    pub fn to_env(&self, d: Vec3) -> Vec3 {
        Vec3::new(self.cos * d.x - self.sin * d.z, d.y, self.sin * d.x + self.cos * d.z)
    }

    /// Environment direction → world direction: R_y(rotation)·d.
    #[inline]
    pub fn to_world(&self, d: Vec3) -> Vec3 {
        Vec3::new(self.cos * d.x + self.sin * d.z, d.y, -self.sin * d.x + self.cos * d.z)
    }
}

/// An environment ready for rendering.
#[derive(Clone, Debug)]
pub struct Environment {
    pub equirect: Equirect,
    pub cube: CubeMap,
    pub sampler: EnvSampler,
    pub intensity: f32,
    rotation_deg: f32,
    rotation: YRotation,
}

/// Cube face size matching an equirect's texel density at the equator (W/4),
/// rounded to a power of two for an even mip chain, at least 8.
pub fn cube_size_for(width: usize) -> usize {
    (width / 4).max(8).next_power_of_two()
}

impl Environment {
    /// Build from an equirect radiance image (already sanitised).
    pub fn from_equirect(image: Image, rotation_deg: f32, intensity: f32) -> Self {
        let equirect = Equirect::new(image);
        let cube = CubeMap::from_equirect(&equirect, cube_size_for(equirect.width()));
        let sampler = EnvSampler::new(&equirect);
        Environment {
            equirect,
            cube,
            sampler,
            intensity,
            rotation_deg,
            rotation: YRotation::from_degrees(rotation_deg),
        }
    }

    pub fn rotation_deg(&self) -> f32 {
        self.rotation_deg
    }

    /// World direction → environment direction: R_y(−rotation)·d.
    #[inline]
    pub fn to_env(&self, d: Vec3) -> Vec3 {
        self.rotation.to_env(d)
    }

    /// Environment direction → world direction: R_y(rotation)·d.
    #[inline]
    pub fn to_world(&self, d: Vec3) -> Vec3 {
        self.rotation.to_world(d)
    }

    /// Ground-truth radiance arriving from world direction `d` (pointing away
    /// from the scene): bilinear equirect lookup × intensity.
    #[inline]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        self.equirect.lookup(self.to_env(d)) * self.intensity
    }

    /// Pre-filtered radiance at cube level of detail `lod` (trilinear,
    /// seamless); `lod <= 0` returns the ground truth [`Self::radiance`].
    #[inline]
    pub fn radiance_lod(&self, d: Vec3, lod: f32) -> Vec3 {
        if lod <= 0.0 {
            self.radiance(d)
        } else {
            self.cube.trilinear(self.to_env(d), lod) * self.intensity
        }
    }

    /// Draw a world direction by luminance importance sampling; returns the
    /// direction and its solid-angle pdf.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec3, f32) {
        let s = self.sampler.sample(u);
        (self.to_world(s.dir), s.pdf)
    }

    /// Solid-angle pdf of [`Self::sample`] for world direction `d`.
    #[inline]
    pub fn pdf(&self, d: Vec3) -> f32 {
        self.sampler.pdf(self.to_env(d))
    }

    /// Level of detail for a sample of solid-angle density `pdf` among `n`
    /// (Křivánek & Colbert 2008, GPU Gems 3 ch. 20, eq. 13, with their +1
    /// bias): lod = ½ log₂(Ω_s / Ω_p), Ω_s = 1/(n·pdf), Ω_p the level-0
    /// texel's solid angle.
    #[inline]
    pub fn filtered_lod(&self, pdf: f32, n: u32) -> f32 {
        if pdf <= 0.0 || n == 0 {
            return 0.0;
        }
        // ½ log₂(Ω_s/Ω_p) + 1 = 1 − ½ log₂(n · pdf · Ω_p): no division.
        let omega_p = self.cube.texel_solid_angle();
        (1.0 - 0.5 * crate::math::log2_fast(n as f32 * pdf * omega_p)).max(0.0)
    }
}
