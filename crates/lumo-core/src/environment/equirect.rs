//! Equirectangular (latitude-longitude) maps and the direction convention.
//!
//! Convention (held by tests): +Y up, right-handed. A unit direction d maps to
//!
//! ```text
//!   u = 0.5 + atan2(d.x, −d.z) / (2π),   v = acos(d.y) / π
//! ```
//!
//! v = 0 is the top row (zenith) and the image centre (u, v) = (½, ½) is −Z;
//! u grows towards +X. Texel (x, y) sits at ((x + ½)/W, (y + ½)/H), exactly
//! where a GPU sampler puts it; lookups are bilinear, wrapping in u and
//! clamped in v.

use crate::image::Image;
use crate::math::{acos_fast, atan2_fast, BilinearTaps};
use glam::{Vec2, Vec3, Vec3A};
use std::f32::consts::{PI, TAU};

/// Direction → (u, v) in [0, 1]².
#[inline]
pub fn dir_to_uv(d: Vec3) -> Vec2 {
    // Fast atan2/acos (1e-5 rad, `math`): this runs for every lookup.
    let u = 0.5 + atan2_fast(d.x, -d.z) / TAU;
    let v = acos_fast(d.y) / PI;
    Vec2::new(u, v)
}

/// (u, v) → unit direction, the inverse of [`dir_to_uv`].
#[inline]
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let phi = (uv.x - 0.5) * TAU;
    let theta = uv.y * PI;
    let s = theta.sin();
    Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
}

/// An equirectangular radiance map.
#[derive(Clone, Debug)]
pub struct Equirect {
    image: Image,
    /// The same texels, 16 bytes each: one aligned SIMD load per tap.
    texels: Vec<Vec3A>,
}

impl Equirect {
    /// An equirect over `image` (width and height at least 1).
    pub fn new(image: Image) -> Self {
        let texels = image.pixels.iter().map(|&p| Vec3A::from(p)).collect();
        Equirect { image, texels }
    }

    /// The radiance image.
    pub fn image(&self) -> &Image {
        &self.image
    }

    pub fn width(&self) -> usize {
        self.image.width
    }

    pub fn height(&self) -> usize {
        self.image.height
    }

    /// Bilinear lookup at (u, v), wrapping in u, clamped in v.
    #[inline]
    pub fn bilinear(&self, uv: Vec2) -> Vec3 {
        let t = BilinearTaps::wrap_u(uv.x, uv.y, self.image.width, self.image.height);
        let [a, b, c, d] = t.index.map(|i| self.texels[i]);
        Vec3::from(t.blend(a, b, c, d))
    }

    /// Bilinear radiance in direction `d` (environment space).
    #[inline]
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        self.bilinear(dir_to_uv(d))
    }

    /// Solid angle of texel row `y`: (2π/W)·(cos θ₀ − cos θ₁).
    pub fn texel_solid_angle(&self, y: usize) -> f32 {
        let h = self.image.height as f32;
        let t0 = y as f32 / h * PI;
        let t1 = (y + 1) as f32 / h * PI;
        TAU / self.image.width as f32 * (t0.cos() - t1.cos())
    }
}
