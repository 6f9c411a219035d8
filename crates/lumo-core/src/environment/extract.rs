//! Bright-source extraction (issue 12): the map's compact bright sources —
//! a sun, a studio's softboxes, a window's lamps — split off as analytic
//! cap lights ([`CapLight`]), and the rest of the map without them.
//!
//! The split is exact in energy: the extracted texels are set to 0 in the
//! remainder and each cap holds its texels' Σ L Ω (per channel) over their
//! Σ Ω, so remainder + caps integrate to the map. What a cap approximates
//! is the shape: the region becomes a disc of the same solid angle around
//! its luminance centroid. A region much longer than that disc is bisected
//! (about its two farthest-apart texels) until each piece is round enough
//! or the light budget is spent, so a softbox becomes a few caps along it.
//!
//! Regions: 8-connected texels (wrapping in u) whose Rec. 709 luminance
//! exceeds [`ExtractOptions::over_mean`] × the map's solid-angle-weighted
//! mean luminance. Measured on the eight CC0 maps (1024 × 512): at 64× the
//! mean, a sun's 22 texels hold 59 % of `sunrise`'s energy, the softboxes'
//! 1091 texels 72 % of `studio`'s; `courtyard` (brightest texel 69× the
//! mean) gives up one texel, `sunset` 7 texels (2 %).

use super::equirect::{uv_to_dir, Equirect};
use crate::color::luminance;
use crate::estimate::caps::CapLight;
use crate::image::Image;
use glam::{Vec2, Vec3};

/// How the extraction chooses its regions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtractOptions {
    /// A texel is part of a bright source above this many times the map's
    /// mean luminance.
    pub over_mean: f32,
    /// At most this many caps (the most powerful regions first; each costs
    /// two BRDF evaluations per sample).
    pub max_lights: usize,
    /// A region (or piece) is kept whole while its farthest texel is within
    /// this many times the cap's radius of its centroid (plus a texel).
    pub roundness: f32,
    /// Regions larger than this (sr) stay in the map: a bright sky is not a
    /// source.
    pub max_solid_angle: f32,
}

impl Default for ExtractOptions {
    fn default() -> Self {
        ExtractOptions {
            over_mean: 64.0,
            max_lights: 16,
            roundness: 1.5,
            max_solid_angle: 0.25,
        }
    }
}

/// What [`extract`] returns.
#[derive(Clone, Debug)]
pub struct Extracted {
    /// The caps, most powerful first (environment space, the map's units).
    pub lights: Vec<CapLight>,
    /// The map without the extracted texels (0 there).
    pub remainder: Image,
    /// Share of the map's luminous energy the caps hold (0‥1).
    pub energy_fraction: f32,
}

/// A texel of a region: index, direction, solid angle.
#[derive(Clone, Copy)]
struct Texel {
    index: usize,
    dir: Vec3,
    omega: f32,
    lum: f32,
}

/// Extract the bright sources of `eq` (see the module).
pub fn extract(eq: &Equirect, opts: &ExtractOptions) -> Extracted {
    let img = eq.image();
    let (w, h) = (img.width, img.height);
    let lum: Vec<f32> = img.pixels.iter().map(|&c| luminance(c)).collect();
    let omega_row: Vec<f32> = (0..h).map(|y| eq.texel_solid_angle(y)).collect();
    let total: f64 = lum
        .iter()
        .enumerate()
        .map(|(i, &l)| l as f64 * omega_row[i / w] as f64)
        .sum();
    let none = || Extracted {
        lights: Vec::new(),
        remainder: img.clone(),
        energy_fraction: 0.0,
    };
    if total.is_nan() || total <= 0.0 || opts.max_lights == 0 {
        return none();
    }
    let threshold = opts.over_mean * (total / (4.0 * std::f64::consts::PI)) as f32;
    let texel = |i: usize| Texel {
        index: i,
        dir: uv_to_dir(Vec2::new(
            ((i % w) as f32 + 0.5) / w as f32,
            ((i / w) as f32 + 0.5) / h as f32,
        )),
        omega: omega_row[i / w],
        lum: lum[i],
    };
    // Connected regions above the threshold (iterative flood fill).
    let mut seen = vec![false; w * h];
    let mut regions: Vec<Vec<Texel>> = Vec::new();
    for start in 0..w * h {
        if seen[start] || lum[start].is_nan() || lum[start] <= threshold {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut region = Vec::new();
        while let Some(i) = stack.pop() {
            region.push(texel(i));
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            for dy in -1..=1i64 {
                let yy = y + dy;
                if yy < 0 || yy >= h as i64 {
                    continue;
                }
                for dx in -1..=1i64 {
                    let j = yy as usize * w + (x + dx).rem_euclid(w as i64) as usize;
                    if !seen[j] && lum[j] > threshold {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        if region.iter().map(|t| t.omega).sum::<f32>() <= opts.max_solid_angle {
            regions.push(region);
        }
    }
    // The most powerful regions first; the light budget split among them.
    let power = |r: &[Texel]| r.iter().map(|t| t.lum * t.omega).sum::<f32>();
    regions.sort_by(|a, b| power(b).total_cmp(&power(a)));
    let texel_angle = std::f32::consts::PI / h as f32;
    let mut pieces: Vec<Vec<Texel>> = Vec::new();
    for region in regions {
        if pieces.len() >= opts.max_lights {
            break;
        }
        let budget = opts.max_lights - pieces.len();
        pieces.extend(bisect(region, budget, opts.roundness, texel_angle));
    }
    let mut remainder = img.clone();
    let mut lights = Vec::with_capacity(pieces.len());
    let mut extracted = 0.0f64;
    for piece in &pieces {
        let mut p = Vec3::ZERO;
        let mut omega = 0.0f32;
        for t in piece {
            p += img.pixels[t.index] * t.omega;
            omega += t.omega;
            extracted += (t.lum * t.omega) as f64;
            remainder.pixels[t.index] = Vec3::ZERO;
        }
        lights.push(CapLight::new(centroid(piece), omega, p / omega));
    }
    lights.sort_by(|a, b| luminance(b.power()).total_cmp(&luminance(a.power())));
    Extracted {
        lights,
        remainder,
        energy_fraction: (extracted / total) as f32,
    }
}

/// Luminance-weighted mean direction of a region (its texel directions if
/// it is black).
fn centroid(r: &[Texel]) -> Vec3 {
    let c = r.iter().map(|t| t.dir * (t.lum * t.omega)).sum::<Vec3>();
    if c.length_squared() > 0.0 {
        c.normalize()
    } else {
        r.iter().map(|t| t.dir).sum::<Vec3>().normalize_or(Vec3::Y)
    }
}

/// Split `region` into at most `budget` pieces, each round enough: its
/// farthest texel within `roundness` × its cap radius (+ one texel) of its
/// centroid. A piece too long is split by which of its two farthest-apart
/// texels (approximately: the farthest from the centroid, then the farthest
/// from that one) each texel is nearer to; recursion depth is bounded by
/// the budget.
fn bisect(region: Vec<Texel>, budget: usize, roundness: f32, texel_angle: f32) -> Vec<Vec<Texel>> {
    let mut done = Vec::new();
    let mut todo = vec![region];
    while let Some(r) = todo.pop() {
        let c = centroid(&r);
        let omega: f32 = r.iter().map(|t| t.omega).sum();
        let radius = (1.0 - omega / std::f32::consts::TAU).clamp(-1.0, 1.0).acos();
        let far = r
            .iter()
            .copied()
            .min_by(|a, b| a.dir.dot(c).total_cmp(&b.dir.dot(c)))
            .map_or(c, |t| t.dir);
        let spread = far.dot(c).clamp(-1.0, 1.0).acos();
        let room = done.len() + todo.len() + 2 <= budget;
        if r.len() < 2 || spread <= roundness * radius + texel_angle || !room {
            done.push(r);
            continue;
        }
        let other = r
            .iter()
            .copied()
            .min_by(|a, b| a.dir.dot(far).total_cmp(&b.dir.dot(far)))
            .map_or(c, |t| t.dir);
        let (a, b): (Vec<Texel>, Vec<Texel>) = r.into_iter().partition(|t| t.dir.dot(far) >= t.dir.dot(other));
        if a.is_empty() || b.is_empty() {
            done.push(if a.is_empty() { b } else { a });
            continue;
        }
        todo.push(a);
        todo.push(b);
    }
    done
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::equirect::dir_to_uv;

    /// A 256 × 128 sky of 0.5 with a sun of `sun` over `radius_deg` at
    /// `dir`, and optionally a long bright bar on the horizon.
    fn sky(sun: f32, radius_deg: f32, dir: Vec3, bar: bool) -> Equirect {
        let (w, h) = (256, 128);
        let mut img = Image::filled(w, h, Vec3::splat(0.5));
        for y in 0..h {
            for x in 0..w {
                let d = uv_to_dir(Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32));
                if d.dot(dir).clamp(-1.0, 1.0).acos() < radius_deg.to_radians() {
                    img.pixels[y * w + x] = Vec3::new(sun, 0.9 * sun, 0.8 * sun);
                }
                if bar && (y == 64 || y == 65) && (100..160).contains(&x) {
                    img.pixels[y * w + x] = Vec3::splat(400.0);
                }
            }
        }
        Equirect::new(img)
    }

    fn energy(eq: &Equirect, img: &Image) -> Vec3 {
        img.pixels
            .iter()
            .enumerate()
            .map(|(i, &c)| c * eq.texel_solid_angle(i / img.width))
            .sum()
    }

    #[test]
    fn a_sun_becomes_one_cap_and_the_energy_is_kept() {
        let dir = Vec3::new(0.4, 0.6, -0.5).normalize();
        let eq = sky(5000.0, 3.0, dir, false);
        let x = extract(&eq, &ExtractOptions::default());
        assert_eq!(x.lights.len(), 1);
        let cap = x.lights[0];
        assert!(cap.direction.dot(dir) > 0.9995, "{}", cap.direction);
        // The disc's solid angle, within the texels' staircase.
        let want = std::f32::consts::TAU * (1.0 - 3f32.to_radians().cos());
        assert!((cap.solid_angle() / want - 1.0).abs() < 0.1, "{}", cap.solid_angle());
        assert!((cap.radiance.x / 5000.0 - 1.0).abs() < 1e-4);
        // Remainder + caps = the map, per channel.
        let total = energy(&eq, eq.image());
        let split = energy(&eq, &x.remainder) + cap.power();
        assert!(((split - total) / total).abs().max_element() < 1e-4);
        assert!(x.energy_fraction > 0.5 && x.energy_fraction < 1.0);
        // The sun's texels are gone from the remainder.
        let uv = dir_to_uv(dir);
        let (px, py) = ((uv.x * 256.0) as usize, (uv.y * 128.0) as usize);
        assert_eq!(x.remainder.pixels[py * 256 + px], Vec3::ZERO);
    }

    #[test]
    fn a_long_source_is_bisected_and_a_dim_map_gives_nothing() {
        let eq = sky(5000.0, 3.0, Vec3::Y, true);
        let x = extract(&eq, &ExtractOptions::default());
        // The sun and several pieces of the bar, each round enough.
        assert!(x.lights.len() >= 4, "{}", x.lights.len());
        assert!(x.lights.len() <= ExtractOptions::default().max_lights);
        let bar: Vec<&CapLight> = x.lights.iter().filter(|c| c.direction.y.abs() < 0.1).collect();
        assert!(bar.len() >= 3);
        let limited = extract(
            &eq,
            &ExtractOptions {
                max_lights: 2,
                ..Default::default()
            },
        );
        assert_eq!(limited.lights.len(), 2);
        // A map without a source: nothing extracted, the map unchanged.
        let flat = sky(0.5, 3.0, Vec3::Y, false);
        let none = extract(&flat, &ExtractOptions::default());
        assert!(none.lights.is_empty() && none.remainder.pixels == flat.image().pixels);
        let black = Equirect::new(Image::filled(8, 4, Vec3::ZERO));
        assert!(extract(&black, &ExtractOptions::default()).lights.is_empty());
    }
}
