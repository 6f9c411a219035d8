//! Diffuse irradiance as nine spherical-harmonic coefficients (Ramamoorthi &
//! Hanrahan 2001, "An Efficient Representation for Irradiance Environment
//! Maps").
//!
//! Basis: real SH of bands 0–2 with the paper's constants (its eq. 3),
//! evaluated on the components (x, y, z) of a unit direction **in lumo's
//! environment frame as they are** (+Y up; the paper's z axis is lumo's z,
//! not the up axis — irradiance convolution acts per band, so any
//! orthonormal frame gives the same E(n)). Coefficient order is the usual
//! index l(l+1)+m, i.e. the paper's Y00; Y1−1, Y10, Y11; Y2−2, Y2−1, Y20,
//! Y21, Y22:
//!
//! ```text
//!   [0] Y00  = 0.282095
//!   [1] Y1−1 = 0.488603 y     [2] Y10 = 0.488603 z     [3] Y11 = 0.488603 x
//!   [4] Y2−2 = 1.092548 xy    [5] Y2−1 = 1.092548 yz   [6] Y20 = 0.315392 (3z² − 1)
//!   [7] Y21  = 1.092548 xz    [8] Y22  = 0.546274 (x² − y²)
//! ```
//!
//! Projection: L_lm = ∫ L(ω) Y_lm(ω) dω, by the exact solid angle of every
//! texel and the radiance and Y at its centre (sums in f64). Irradiance
//! (the paper's eq. 7 with Â0 = π, Â1 = 2π/3, Â2 = π/4, the clamped-cosine
//! kernel's band coefficients): E(n) = Σ Â_l L_lm Y_lm(n). The nine-term E
//! is exact for radiance of bands ≤ 2; for a general map the paper bounds
//! the truncation error by 9 % at worst and ~1–3 % on average.

use crate::environment::cube::{texel_dir, texel_solid_angle_f64, CubeLevel};
use crate::environment::equirect::{uv_to_dir, Equirect};
use glam::{DVec3, Vec2, Vec3};
use std::f32::consts::PI;

// Moved to the cube geometry (issue 10); the old path compiles on.

/// The paper's normalisation constants.
pub const Y00: f32 = 0.282_095;
pub const Y1: f32 = 0.488_603;
pub const Y2_OFF: f32 = 1.092_548;
pub const Y20: f32 = 0.315_392;
pub const Y22: f32 = 0.546_274;

/// Clamped-cosine band coefficients Â_l for l = 0, 1, 2.
pub const A_HAT: [f32; 3] = [PI, 2.0 * PI / 3.0, PI / 4.0];

/// Band of coefficient index i.
const BAND: [usize; 9] = [0, 1, 1, 1, 2, 2, 2, 2, 2];

/// Nine RGB SH coefficients of radiance (order: see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sh9 {
    pub coeffs: [Vec3; 9],
}

/// The nine basis functions at unit direction `d`.
#[inline]
pub fn basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        Y00,
        Y1 * y,
        Y1 * z,
        Y1 * x,
        Y2_OFF * x * y,
        Y2_OFF * y * z,
        Y20 * (3.0 * z * z - 1.0),
        Y2_OFF * x * z,
        Y22 * (x * x - y * y),
    ]
}

/// Accumulator of Σ L Y Ω in f64.
struct Acc([DVec3; 9]);

impl Acc {
    fn new() -> Self {
        Acc([DVec3::ZERO; 9])
    }

    #[inline]
    fn add(&mut self, d: Vec3, radiance: Vec3, omega: f64) {
        let l = radiance.as_dvec3() * omega;
        for (c, y) in self.0.iter_mut().zip(basis(d)) {
            *c += l * y as f64;
        }
    }

    fn finish(self) -> Sh9 {
        Sh9 {
            coeffs: self.0.map(|c| c.as_vec3()),
        }
    }
}

/// Radiance projection of an equirect: Σ L(texel) Y(d_centre) Ω_row, with
/// the exact row solid angle (2π/W)(cos θ₀ − cos θ₁).
pub fn project_equirect(eq: &Equirect) -> Sh9 {
    let (w, h) = (eq.width(), eq.height());
    let img = eq.image();
    let mut acc = Acc::new();
    for y in 0..h {
        // Exact in f64 (the f32 row solid angle loses digits near the poles).
        let t0 = y as f64 / h as f64 * std::f64::consts::PI;
        let t1 = (y + 1) as f64 / h as f64 * std::f64::consts::PI;
        let omega = std::f64::consts::TAU / w as f64 * (t0.cos() - t1.cos());
        let v = (y as f32 + 0.5) / h as f32;
        for x in 0..w {
            let d = uv_to_dir(Vec2::new((x as f32 + 0.5) / w as f32, v));
            acc.add(d, img.get(x, y), omega);
        }
    }
    acc.finish()
}

/// Radiance projection of one cube level, with exact texel solid angles and
/// texel-centre directions.
pub fn project_cube(level: &CubeLevel) -> Sh9 {
    let n = level.size;
    let mut acc = Acc::new();
    for y in 0..n {
        for x in 0..n {
            let omega = texel_solid_angle_f64(x, y, n);
            for (f, face) in level.faces.iter().enumerate() {
                acc.add(texel_dir(f, x, y, n), face[y * n + x], omega);
            }
        }
    }
    acc.finish()
}

impl Sh9 {
    pub const ZERO: Sh9 = Sh9 {
        coeffs: [Vec3::ZERO; 9],
    };

    /// Band-limited radiance in unit direction `d`: Σ L_lm Y_lm(d).
    #[inline]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        self.coeffs
            .iter()
            .zip(basis(d))
            .fold(Vec3::ZERO, |s, (&c, y)| s + c * y)
    }

    /// Irradiance at unit normal `n`: Σ Â_l L_lm Y_lm(n).
    #[inline]
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let y = basis(n);
        (0..9).fold(Vec3::ZERO, |s, i| s + self.coeffs[i] * (A_HAT[BAND[i]] * y[i]))
    }

    /// Outgoing radiance of a Lambertian surface: albedo/π · E(n).
    #[inline]
    pub fn lambert_radiance(&self, n: Vec3, albedo: Vec3) -> Vec3 {
        albedo * std::f32::consts::FRAC_1_PI * self.irradiance(n)
    }

    /// The exact projection of a cap of uniform radiance L (half-angle θ,
    /// t = 1 − cos θ) around unit `d`: zonal about d, so L_lm = 2π L
    /// (∫_{cos θ}^1 P_l(x) dx) Y_lm(d), with ∫P₀ = t, ∫P₁ = t(2 − t)/2,
    /// ∫P₂ = c(1 − c²)/2 (c = 1 − t) — the terms an extracting bake took
    /// out of its SH, for adding back or taking out (`Sh9::add`).
    pub fn cap(d: Vec3, one_minus_cos: f32, radiance: Vec3) -> Sh9 {
        let t = one_minus_cos as f64;
        let c = 1.0 - t;
        let band = [t, t * (2.0 - t) / 2.0, c * (1.0 - c * c) / 2.0];
        let y = basis(d.normalize());
        Sh9 {
            coeffs: std::array::from_fn(|i| radiance * (2.0 * std::f64::consts::PI * band[BAND[i]]) as f32 * y[i]),
        }
    }

    /// `self` + `k` × `other`, coefficient by coefficient.
    pub fn add(&self, other: &Sh9, k: f32) -> Sh9 {
        Sh9 {
            coeffs: std::array::from_fn(|i| self.coeffs[i] + other.coeffs[i] * k),
        }
    }

    /// The coefficients pre-multiplied by Â_l/π, so that a shader's
    /// Σ c'_lm Y_lm(n) is the Lambertian radiance for white albedo (the form
    /// Filament's cmgen writes).
    pub fn irradiance_over_pi(&self) -> Sh9 {
        Sh9 {
            coeffs: std::array::from_fn(|i| self.coeffs[i] * (A_HAT[BAND[i]] * std::f32::consts::FRAC_1_PI)),
        }
    }

    /// The nine "pre-scaled" numbers Filament (`IndirectLight::irradiance`,
    /// cmgen's `sh.txt`) and Cesium (`sphericalHarmonicCoefficients`) take:
    /// the coefficients c of the polynomial
    /// E(n)/π = c0 + c1 y + c2 z + c3 x + c4 xy + c5 yz + c6 (3z² − 1) +
    /// c7 xz + c8 (x² − y²), i.e. c_i = (Â_l/π) L_lm · Y-constant_i — the
    /// constants 0.282095, 0.325735 (×3), 0.273137 (×2), 0.078848,
    /// 0.273137, 0.136569 of Filament's IndirectLight.h table. Filament's
    /// signed (Condon–Shortley) basis and its signed A cancel, so these are
    /// lumo's unsigned-basis coefficients times positive factors.
    pub fn prescaled_irradiance_over_pi(&self) -> [Vec3; 9] {
        let e = self.irradiance_over_pi();
        let k = basis_constants();
        std::array::from_fn(|i| e.coeffs[i] * k[i])
    }
}

/// The constant of each basis function of [`basis`] (its value without the
/// monomial).
fn basis_constants() -> [f32; 9] {
    [Y00, Y1, Y1, Y1, Y2_OFF, Y2_OFF, Y20, Y2_OFF, Y22]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prescaled_coefficients_are_the_irradiance_polynomial() {
        // Any Sh9: the polynomial in the pre-scaled numbers is E/π.
        let sh = Sh9 {
            coeffs: std::array::from_fn(|i| Vec3::new(1.0 + i as f32, 0.5 - 0.1 * i as f32, (i as f32).sin())),
        };
        let c = sh.prescaled_irradiance_over_pi();
        assert!((c[1].x / sh.coeffs[1].x - 0.325_735).abs() < 1e-5);
        assert!((c[6].x / sh.coeffs[6].x - 0.078_848).abs() < 1e-5);
        for i in 0..50 {
            let t = i as f32 * 0.7;
            let n = Vec3::new(t.sin() * t.cos(), t.cos(), (1.3 * t).sin()).normalize();
            let (x, y, z) = (n.x, n.y, n.z);
            let poly = c[0]
                + c[1] * y
                + c[2] * z
                + c[3] * x
                + c[4] * x * y
                + c[5] * y * z
                + c[6] * (3.0 * z * z - 1.0)
                + c[7] * x * z
                + c[8] * (x * x - y * y);
            let e = sh.irradiance(n) / PI;
            assert!((poly - e).abs().max_element() < 1e-4, "{n}: {poly} vs {e}");
        }
    }

    #[test]
    fn a_cap_projects_as_its_texels() {
        // A 10° cap painted into a fine equirect against the zonal formula.
        let d = Vec3::new(0.3, 0.8, -0.52).normalize();
        let half = 10f32.to_radians();
        let (w, h) = (1024, 512);
        let mut img = crate::image::Image::filled(w, h, Vec3::ZERO);
        for y in 0..h {
            for x in 0..w {
                let u = glam::Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                if crate::environment::equirect::uv_to_dir(u).dot(d) >= half.cos() {
                    img.pixels[y * w + x] = Vec3::new(2.0, 1.0, 0.5);
                }
            }
        }
        let texels = project_equirect(&Equirect::new(img));
        let exact = Sh9::cap(d, 1.0 - half.cos(), Vec3::new(2.0, 1.0, 0.5));
        let scale = exact.coeffs[0].x;
        for i in 0..9 {
            let e = (texels.coeffs[i] - exact.coeffs[i]).abs().max_element();
            assert!(
                e < 0.01 * scale,
                "coefficient {i}: {} vs {}",
                texels.coeffs[i],
                exact.coeffs[i]
            );
        }
        let back = texels.add(&exact, -1.0);
        assert!(back.coeffs.iter().all(|c| c.abs().max_element() < 0.01 * scale));
    }
}
