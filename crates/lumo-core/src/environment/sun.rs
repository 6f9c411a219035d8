//! Estimating a map's sun: the compact brightest region and the irradiance
//! it delivers, so an HDRI's sun can be matched by (or replaced with) a
//! directional light.
//!
//! The region is grown from the brightest texel over 8-connected neighbours
//! (wrapping in u) whose luminance exceeds `max(L_max / 100, 20 · L_mean)`:
//! a sun is orders of magnitude above the sky around it. Its irradiance on
//! a plane facing its centroid direction d_s is E = Σ L Ω (d·d_s) over the
//! region's texels; its solid angle Ω = Σ Ω_texel.

use super::equirect::{uv_to_dir, Equirect};
use crate::color::luminance;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunEstimate {
    /// Unit direction towards the sun (environment space).
    pub direction: Vec3,
    /// Irradiance (W/m² per channel, in the map's units) at normal incidence.
    pub irradiance: Vec3,
    /// Solid angle of the region (sr).
    pub solid_angle: f32,
    /// Number of texels in the region.
    pub texels: usize,
}

impl SunEstimate {
    /// Angular radius of a disc with the region's solid angle (radians).
    pub fn angular_radius(&self) -> f32 {
        (1.0 - self.solid_angle / std::f32::consts::TAU).clamp(-1.0, 1.0).acos()
    }
}

/// The sun of `eq`, or `None` for a map without a compact bright region
/// (largest region more than 2 % of the sphere, or a black map).
pub fn estimate_sun(eq: &Equirect) -> Option<SunEstimate> {
    let img = eq.image();
    let (w, h) = (img.width, img.height);
    let lum: Vec<f32> = img.pixels.iter().map(|&c| luminance(c)).collect();
    let (imax, &lmax) = lum.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    if lmax <= 0.0 {
        return None;
    }
    let mean = lum.iter().map(|&l| l as f64).sum::<f64>() / lum.len() as f64;
    let threshold = (lmax / 100.0).max(20.0 * mean as f32);
    if lmax <= threshold {
        return None; // nothing stands out of the sky
    }
    let mut inside = vec![false; w * h];
    let mut stack = vec![imax];
    inside[imax] = true;
    let mut region = Vec::new();
    while let Some(i) = stack.pop() {
        region.push(i);
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                let yy = y + dy;
                if yy < 0 || yy >= h as i64 {
                    continue;
                }
                let xx = (x + dx).rem_euclid(w as i64);
                let j = yy as usize * w + xx as usize;
                if !inside[j] && lum[j] > threshold {
                    inside[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    let texel_dir = |i: usize| {
        uv_to_dir(Vec2::new(
            ((i % w) as f32 + 0.5) / w as f32,
            ((i / w) as f32 + 0.5) / h as f32,
        ))
    };
    let mut centroid = Vec3::ZERO;
    let mut solid_angle = 0.0f32;
    for &i in &region {
        let omega = eq.texel_solid_angle(i / w);
        centroid += texel_dir(i) * lum[i] * omega;
        solid_angle += omega;
    }
    if solid_angle > 0.02 * 4.0 * std::f32::consts::PI || centroid.length() <= 0.0 {
        return None;
    }
    let direction = centroid.normalize();
    let mut irradiance = Vec3::ZERO;
    for &i in &region {
        irradiance += img.pixels[i] * eq.texel_solid_angle(i / w) * texel_dir(i).dot(direction).max(0.0);
    }
    Some(SunEstimate {
        direction,
        irradiance,
        solid_angle,
        texels: region.len(),
    })
}
