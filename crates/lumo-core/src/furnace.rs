//! White-furnace measurements: how much of a uniform white environment
//! (L = 1 everywhere) a material reflects. Energy conservation demands ≤ 1.
//!
//! Directional albedo E(μ) = c F_c(μ) + ∫ f(v, l) (n·l) dl at n·v = μ, by
//! BRDF importance sampling (the reference estimator's sampler). The
//! disk average Ē = ∫₀¹ E(μ) 2μ dμ is what a sphere's image averages to
//! (projected-area weighting), computed with 8-point Gauss-Legendre in μ.

use crate::estimate::reference::{brdf_pdf, brdf_sample};
use crate::material::SurfacePoint;
use crate::sampling::Rng;
use glam::Vec3;

/// Mean and standard error of a directional-albedo estimate.
#[derive(Clone, Copy, Debug)]
pub struct Albedo {
    pub mean: Vec3,
    pub std_error: Vec3,
}

/// E(μ) with `n` BRDF samples.
pub fn directional_albedo(sp: &SurfacePoint, mu: f32, n: u32, seed: u64) -> Albedo {
    let mu = mu.clamp(1e-3, 1.0);
    let v = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let mut rng = Rng::new(seed, 0x5eed);
    let mut sum = Vec3::ZERO;
    let mut sum2 = Vec3::ZERO;
    let n = n.max(2);
    for _ in 0..n {
        let x = match brdf_sample(sp, v, &mut rng) {
            Some(l) => {
                let pdf = brdf_pdf(sp, v, l);
                if pdf > 0.0 {
                    sp.eval(v, l) * (l.z / pdf)
                } else {
                    Vec3::ZERO
                }
            }
            None => Vec3::ZERO,
        };
        sum += x;
        sum2 += x * x;
    }
    let nf = n as f32;
    let mean = sum / nf;
    let var = (sum2 / nf - mean * mean).max(Vec3::ZERO) / (nf - 1.0);
    Albedo {
        mean: mean + Vec3::splat(sp.coat_reflectance(mu)),
        std_error: Vec3::new(var.x.sqrt(), var.y.sqrt(), var.z.sqrt()),
    }
}

/// 8-point Gauss-Legendre nodes and weights on [0, 1].
pub const GAUSS_LEGENDRE_8: [(f32, f32); 8] = [
    (0.019_855_07, 0.050_614_27),
    (0.101_666_76, 0.111_190_52),
    (0.237_233_8, 0.156_853_32),
    (0.408_282_68, 0.181_341_89),
    (0.591_717_3, 0.181_341_89),
    (0.762_766_2, 0.156_853_32),
    (0.898_333_24, 0.111_190_52),
    (0.980_144_9, 0.050_614_27),
];

/// Disk-averaged albedo Ē = ∫₀¹ E(μ) 2μ dμ.
pub fn disk_albedo(sp: &SurfacePoint, n_per_mu: u32, seed: u64) -> Albedo {
    let mut mean = Vec3::ZERO;
    let mut var = Vec3::ZERO;
    for (i, &(mu, w)) in GAUSS_LEGENDRE_8.iter().enumerate() {
        let a = directional_albedo(sp, mu, n_per_mu, seed.wrapping_add(i as u64));
        let k = w * 2.0 * mu;
        mean += a.mean * k;
        var += a.std_error * a.std_error * k * k;
    }
    Albedo {
        mean,
        std_error: Vec3::new(var.x.sqrt(), var.y.sqrt(), var.z.sqrt()),
    }
}
