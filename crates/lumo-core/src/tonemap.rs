//! Sensor and display: exposure, tone mapping, then sRGB encoding — the last
//! steps, applied only when writing a display-referred PNG.
//!
//! Exposure is in stops (EV offset): the linear radiance is scaled by 2^EV
//! before the curve.

use crate::color::to_srgb8;
use crate::image::Image;
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tonemap {
    /// Clip to [0, 1].
    Clamp,
    /// x / (1 + x) per channel (Reinhard et al. 2002, eq. 3).
    Reinhard,
    /// Narkowicz 2015's fit of the ACES filmic curve.
    Aces,
    /// Khronos PBR Neutral (2024): hue-preserving, colour-accurate below 0.76.
    #[default]
    PbrNeutral,
}

impl std::str::FromStr for Tonemap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "clamp" | "none" => Ok(Tonemap::Clamp),
            "reinhard" => Ok(Tonemap::Reinhard),
            "aces" => Ok(Tonemap::Aces),
            "pbr-neutral" | "neutral" => Ok(Tonemap::PbrNeutral),
            _ => Err(format!(
                "unknown tone map '{s}' (expected clamp, reinhard, aces or pbr-neutral)"
            )),
        }
    }
}

/// Narkowicz 2015, "ACES Filmic Tone Mapping Curve":
/// (x(2.51x + 0.03)) / (x(2.43x + 0.59) + 0.14).
#[inline]
pub fn aces_fit(x: f32) -> f32 {
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024 specification).
pub fn pbr_neutral(c: Vec3) -> Vec3 {
    const START_COMPRESSION: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = c.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - Vec3::splat(offset);
    let peak = c.max_element();
    if peak < START_COMPRESSION {
        return c;
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c * (1.0 - g) + Vec3::splat(new_peak) * g
}

impl Tonemap {
    /// Map exposed linear radiance to display-linear [0, 1].
    #[inline]
    pub fn apply(self, c: Vec3) -> Vec3 {
        let c = c.max(Vec3::ZERO);
        match self {
            Tonemap::Clamp => c.min(Vec3::ONE),
            Tonemap::Reinhard => c / (Vec3::ONE + c),
            Tonemap::Aces => Vec3::new(aces_fit(c.x), aces_fit(c.y), aces_fit(c.z)),
            Tonemap::PbrNeutral => pbr_neutral(c).clamp(Vec3::ZERO, Vec3::ONE),
        }
    }
}

/// Exposure (EV stops), tone map and sRGB encode: 8-bit RGB, row-major.
pub fn to_display_srgb8(img: &Image, exposure_ev: f32, tonemap: Tonemap) -> Vec<u8> {
    let scale = exposure_ev.exp2();
    let mut out = Vec::with_capacity(img.pixels.len() * 3);
    for &p in &img.pixels {
        out.extend_from_slice(&to_srgb8(tonemap.apply(p * scale)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn curves_are_monotone_and_bounded() {
        for t in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces, Tonemap::PbrNeutral] {
            let mut prev = -1.0;
            for i in 0..2000 {
                let x = i as f32 * 0.01;
                let y = t.apply(Vec3::splat(x)).x;
                assert!((0.0..=1.0).contains(&y), "{t:?} {x} -> {y}");
                assert!(y >= prev - 1e-6, "{t:?} not monotone at {x}");
                prev = y;
            }
        }
        // PBR Neutral is the identity (minus the toe offset) for mid values.
        assert!((pbr_neutral(Vec3::new(0.5, 0.3, 0.2)) - Vec3::new(0.46, 0.26, 0.16)).length() < 1e-5);
    }
}
