//! Light quantities and their photometric twins.
//!
//! | quantity | radiometric | photometric |
//! |---|---|---|
//! | energy Q | J | lm·s |
//! | flux Φ = dQ/dt | W | lm |
//! | irradiance E = dΦ/dA | W/m² | lux = lm/m² |
//! | intensity I = dΦ/dω | W/sr | cd = lm/sr |
//! | radiance L = d²Φ/(dA cosθ dω) | W/(m²·sr) | nit = cd/m² |
//!
//! lumo renders linear Rec.709 RGB radiometric values. Its luminous efficacy
//! convention: a radiometric RGB triple `c` has the photometric value
//! K_m · Y(c), with K_m = 683 lm/W (the efficacy at 555 nm, which defines
//! the candela) and Y the Rec.709 luminance weights — i.e. each RGB "watt"
//! is counted as if it were at the eye's peak sensitivity, weighted by its
//! share of luminance.

use crate::color::luminance;
use glam::Vec3;

/// K_m, lm/W at 555 nm.
pub const LUMINOUS_EFFICACY: f32 = 683.0;

/// Photometric value (lm, lux, cd or nit) of a radiometric RGB value (W,
/// W/m², W/sr or W/(m²·sr)).
#[inline]
pub fn to_photometric(radiometric: Vec3) -> f32 {
    LUMINOUS_EFFICACY * luminance(radiometric)
}

/// The radiometric RGB value of colour `color` whose photometric value is
/// `photometric`: color · photometric / (683 · Y(color)). `None` for a
/// colour without luminance.
#[inline]
pub fn from_photometric(photometric: f32, color: Vec3) -> Option<Vec3> {
    let y = luminance(color);
    (y > 0.0).then(|| color * (photometric / (LUMINOUS_EFFICACY * y)))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn photometric_round_trip() {
        for lux in [0.25f32, 1.0, 120_000.0] {
            for c in [Vec3::ONE, Vec3::new(1.0, 0.9, 0.7), Vec3::new(0.0, 0.0, 1.0)] {
                let e = from_photometric(lux, c).unwrap();
                assert!((to_photometric(e) - lux).abs() <= lux * 1e-5);
                // The colour's chromaticity is kept.
                assert!((e / e.max_element() - c / c.max_element()).abs().max_element() < 1e-5);
            }
        }
        // 1 W/m² of white is 683 lux.
        assert!((to_photometric(Vec3::ONE) - 683.0).abs() < 1e-3);
        assert!(from_photometric(1.0, Vec3::ZERO).is_none());
    }
}
