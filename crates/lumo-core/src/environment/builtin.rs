//! Built-in procedural environments, needing no file.
//!
//! - `sky`: the default — a clear sky with a sun disc about 10⁴ times
//!   brighter than the sky (sun 3000 W/(m²·sr) over 1°: 2.9 W/m² of
//!   irradiance, against about 0.6 from the sky), and a ground: the hard, truly HDR case.
//! - `white`: uniform radiance 1 (the white furnace).
//! - `axes`: L(d) = ½ + ½ d per channel — every direction a distinct colour,
//!   for orientation tests (+X reddest, +Y greenest, +Z bluest).

use crate::image::Image;
use glam::Vec3;

use super::equirect::uv_to_dir;
use crate::sampling::texel_box_mean;
use glam::Vec2;

pub const BUILTIN_NAMES: [&str; 3] = ["sky", "white", "axes"];

/// Direction towards the built-in sun: elevation 35°, azimuth 30° left of
/// the camera's back (+Z), so it glints in the spheres of the default view.
pub fn sun_direction() -> Vec3 {
    let elev = 35f32.to_radians();
    let az = (-30f32).to_radians();
    Vec3::new(az.sin() * elev.cos(), elev.sin(), az.cos() * elev.cos()).normalize()
}

/// Sun disc angular radius (radians): 1°, a little larger than the real
/// sun's 0.27° so a 1024-wide map resolves it over a few texels.
pub const SUN_ANGULAR_RADIUS: f32 = 0.017_453_3;
/// Sun radiance per channel (W/(m²·sr)), slightly warm.
pub const SUN_RADIANCE: Vec3 = Vec3::new(3000.0, 2800.0, 2500.0);

/// The analytic radiance of the `sky` environment.
pub fn sky_radiance(d: Vec3) -> Vec3 {
    let sun = sun_direction();
    if d.dot(sun) >= SUN_ANGULAR_RADIUS.cos() {
        return SUN_RADIANCE;
    }
    let y = d.y;
    if y >= 0.0 {
        // Zenith blue to a bright hazy horizon.
        let zenith = Vec3::new(0.05, 0.11, 0.28);
        let horizon = Vec3::new(0.36, 0.40, 0.46);
        let t = (1.0 - y).powi(4);
        let glow = 0.2 * (d.dot(sun).max(0.0)).powi(8);
        zenith * (1.0 - t) + horizon * t + Vec3::new(1.0, 0.9, 0.7) * glow
    } else {
        // Ground: a warm grey, darker towards the nadir.
        let ground = Vec3::new(0.11, 0.095, 0.08);
        let t = (-y).min(1.0);
        ground * (1.0 - 0.5 * t)
    }
}

/// Rasterise an analytic radiance function to a `width`×`width/2` equirect,
/// each texel the mean of `ss`×`ss` stratified samples (anti-aliased sun).
pub fn rasterize(width: usize, ss: usize, f: impl Fn(Vec3) -> Vec3) -> Image {
    let height = (width / 2).max(1);
    let mut img = Image::filled(width, height, Vec3::ZERO);
    for y in 0..height {
        for x in 0..width {
            let mean = texel_box_mean(x, y, width, height, ss, |u, v| f(uv_to_dir(Vec2::new(u, v))));
            img.set(x, y, mean);
        }
    }
    img
}

/// The named built-in environment as an equirect image, or `None`.
pub fn builtin_image(name: &str) -> Option<Image> {
    match name {
        "sky" => Some(rasterize(1024, 4, sky_radiance)),
        "white" => Some(Image::filled(64, 32, Vec3::ONE)),
        "axes" => Some(rasterize(512, 2, |d| Vec3::splat(0.5) + 0.5 * d)),
        _ => None,
    }
}
