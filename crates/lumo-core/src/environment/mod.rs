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
pub mod cdf;
pub mod cube;
pub mod equirect;
pub mod extract;
pub mod importance;
pub mod reorient;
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
    /// Which view holds the ground-truth radiance: the equirect source, or
    /// (an environment read from a cube map) the cube's level 0.
    truth: Truth,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Truth {
    Equirect,
    CubeLevel0,
}

/// Sub-samples per axis per equirect texel when resampling a cube level
/// onto an equirect of 4n × 2n ([`Environment::from_cube`]): the equirect's
/// texels are as wide as the cube's at the equator and narrower towards the
/// poles, but up to ~2× wider per axis than the cube's near the cube's
/// corners (a corner texel subtends 3^(−3/2) of a centre one), so 2 × 2
/// bilinear taps per texel keep every cube texel sampled.
pub const CUBE_TO_EQUIRECT_SUBSAMPLES: usize = 2;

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
        Self::assemble(equirect, cube, Truth::Equirect, rotation_deg, intensity)
    }

    /// The views around a ground truth: the importance sampler is built
    /// from the equirect in both cases.
    fn assemble(equirect: Equirect, cube: CubeMap, truth: Truth, rotation_deg: f32, intensity: f32) -> Self {
        let sampler = EnvSampler::new(&equirect);
        Environment {
            equirect,
            cube,
            sampler,
            intensity,
            rotation_deg,
            rotation: YRotation::from_degrees(rotation_deg),
            truth,
        }
    }

    /// Build from a cube map's finest level (a baked KTX2's mip 0, for
    /// instance): the cube is that level as it is, with a box-filtered chain
    /// below ([`CubeMap::with_mips`]), and the ground truth
    /// [`Self::radiance`] is its seamless bilinear lookup — no resampling
    /// of the radiance the renderer shades with. The importance sampler and
    /// [`Self::equirect`] see an equirect of 4n × 2n resampled from the
    /// level ([`CUBE_TO_EQUIRECT_SUBSAMPLES`]² bilinear taps per texel):
    /// any density that is positive where the radiance is keeps MIS unbiased.
    pub fn from_cube(level0: cube::CubeLevel, rotation_deg: f32, intensity: f32) -> Self {
        let n = level0.size.max(1);
        let image = level0.to_equirect(4 * n, 2 * n, CUBE_TO_EQUIRECT_SUBSAMPLES);
        let equirect = Equirect::new(image);
        let cube = CubeMap::with_mips(level0);
        Self::assemble(equirect, cube, Truth::CubeLevel0, rotation_deg, intensity)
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
    /// from the scene): bilinear equirect lookup × intensity (for an
    /// environment built [`Self::from_cube`], the cube level 0's).
    #[inline]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let e = self.to_env(d);
        match self.truth {
            Truth::Equirect => self.equirect.lookup(e) * self.intensity,
            Truth::CubeLevel0 => self.cube.levels[0].bilinear(e) * self.intensity,
        }
    }

    /// Whether the ground truth is the equirect (a map read from .hdr/.exr
    /// or a built-in), not the cube's level 0 (a KTX2 cube).
    pub fn truth_is_equirect(&self) -> bool {
        self.truth == Truth::Equirect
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_cube_shades_with_the_cube_level_itself() {
        // A smooth map onto an 8² cube, then back through from_cube.
        let eq = Equirect::new(builtin::builtin_image("axes").expect("built-in"));
        let cube = CubeMap::from_equirect(&eq, 8);
        let level0 = cube.levels[0].clone();
        let env = Environment::from_cube(level0.clone(), 30.0, 2.0);
        assert_eq!((env.equirect.width(), env.equirect.height()), (32, 16));
        assert_eq!(env.cube.mip_count(), 4);
        let rot = YRotation::from_degrees(30.0);
        for d in [Vec3::X, Vec3::new(0.3, -0.8, 0.52), Vec3::new(-0.6, 0.1, -0.79)] {
            let d = d.normalize();
            // The ground truth is the cube's own bilinear lookup, exactly.
            assert_eq!(env.radiance(rot.to_world(d)), level0.bilinear(d) * 2.0);
            // The resampled equirect (the sampler's view) is close to it
            // on this smooth map: 0.5 + 0.5 d varies by < 1/8 per texel.
            let e = env.equirect.lookup(d);
            assert!((e - level0.bilinear(d)).abs().max_element() < 0.03, "{d}: {e}");
        }
        // The sampler's density integrates to one and is positive wherever
        // the radiance is (the map is ≥ 0 and only 0 at a point).
        let n = 20000;
        let mut sum = 0.0f64;
        for i in 0..n {
            let u = crate::sampling::hammersley(i, n);
            let d = crate::sampling::uniform_sphere(u).dir;
            sum += env.pdf(d) as f64 * 4.0 * std::f64::consts::PI;
        }
        assert!((sum / n as f64 - 1.0).abs() < 0.01, "{}", sum / n as f64);
    }
}
