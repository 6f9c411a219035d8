//! The bright-texel split of the prefilter: the brightest texels of the
//! source (a sun, a studio's softboxes) integrated exactly, the rest by the
//! filtered taps — one setup ([`split_source`]) for the CPU and GPU bakes.

use crate::environment::cube::{face_rect_solid_angle, texel_dir, CubeLevel, CubeMap};
use glam::Vec3;

/// Texels brighter than this many times the source's mean luminance are
/// integrated exactly ([`BrightTexels`]) rather than by the taps: a sun
/// (sunrise: 168 texels above 16× the mean hold 60 % of the energy at 256²)
/// or a studio's softboxes, which the taps would alias on; a map without
/// such texels splits nothing.
pub const BRIGHT_OVER_MEAN: f32 = 16.0;
/// At most this many texels are split off (the brightest): each costs one
/// dot product and a division per output texel (~2 ns), so 512 of them cost
/// about as much as 40 taps. Measured at 256² (relative RMSE, mips 1–8):
/// `studio` (2502 texels above 16×) worst 5.3 % with 512 against 8.1 % with
/// 128 and 0.5 % with 2048 (at 2.5× the prefilter's time); `sunrise` is
/// unchanged (its 168 fit).
pub const BRIGHT_MAX: usize = 512;

/// The bright-texel split of a map's remainder after extraction
/// (`environment::extract` took `energy_fraction` of its energy out): the
/// threshold kept in the whole map's terms, [`BRIGHT_OVER_MEAN`] × the
/// whole map's mean = that over (1 − f) × the rest's mean, so that the few
/// moderately bright texels the extraction left are split as before and
/// the rest's lowered mean does not pull [`BRIGHT_MAX`] ordinary texels
/// into the exact sum (each costs a dot product per output texel).
pub fn rest_split(energy_fraction: f32) -> (f32, usize) {
    (BRIGHT_OVER_MEAN / (1.0 - energy_fraction).max(1e-3), BRIGHT_MAX)
}

/// The brightest texels of a source level, split off so that the filter
/// integrates them exactly while the taps see only the smoother rest.
///
/// The filter is linear in L: with L = L_rest + L_bright,
///
/// ```text
///   L_pref(R) = ∫ L_rest D (n·l) dl / W  +  Σ_t L_t D(h_t) (n·l_t) Ω_t / W
/// ```
///
/// The first term is what the filtered taps estimate on a cube without the
/// bright texels (Σ L_rest(l_k)(n·l_k) / Σ (n·l_k)); the second is the texel
/// quadrature over the bright texels only — deterministic, so a sun of 10⁴×
/// the sky leaves neither fireflies nor the tap pattern's aliasing, and cheap
/// (a few dozen texels hold most of a sun map's energy: 53 texels above 64×
/// the mean luminance hold 60 % of `sunrise`'s at 256²). With n = v = R,
/// D(h) needs only μ = l·R: cos²θ_h = (1 + μ)/2, sin²θ_h = (1 − μ)/2.
#[derive(Clone, Debug, Default)]
pub struct BrightTexels {
    /// Unit texel-centre directions.
    pub dirs: Vec<Vec3>,
    /// L_t · Ω_t (radiance × exact texel solid angle).
    pub power: Vec<Vec3>,
}

impl BrightTexels {
    /// Split `level`: texels whose Rec. 709 luminance exceeds
    /// `over_mean` × the level's solid-angle-weighted mean luminance, at most
    /// `max` of them (the brightest), move to the returned set; the returned
    /// level holds the rest (those texels set to 0).
    pub fn split(level: &CubeLevel, over_mean: f32, max: usize) -> (BrightTexels, CubeLevel) {
        let n = level.size;
        let lum = |c: Vec3| crate::color::luminance(c);
        // The texel [s0, s0 + 2/n]: the same rectangle as `texel_nodes`'
        // [s0, (x + 1)·2/n − 1] for sizes that are powers of two, within an
        // ulp of it otherwise (kept as it is: the bakes stay bit-identical).
        let omega = |x: usize, y: usize| {
            let inv = 2.0 / n as f32;
            let (s0, t0) = (x as f32 * inv - 1.0, y as f32 * inv - 1.0);
            face_rect_solid_angle(s0, t0, s0 + inv, t0 + inv)
        };
        let mut total = 0.0f64;
        for face in &level.faces {
            for y in 0..n {
                for x in 0..n {
                    total += (lum(face[y * n + x]) * omega(x, y)) as f64;
                }
            }
        }
        let mean = (total / (4.0 * std::f64::consts::PI)) as f32;
        let threshold = over_mean * mean;
        let mut picked: Vec<(f32, usize, usize)> = Vec::new();
        for (f, face) in level.faces.iter().enumerate() {
            for (i, &c) in face.iter().enumerate() {
                let l = lum(c);
                if l > threshold && l.is_finite() {
                    picked.push((l, f, i));
                }
            }
        }
        picked.sort_by(|a, b| b.0.total_cmp(&a.0));
        picked.truncate(max);
        let mut faces = level.faces.clone();
        let mut bright = BrightTexels::default();
        for &(_, f, i) in &picked {
            let (x, y) = (i % n, i / n);
            bright.dirs.push(texel_dir(f, x, y, n));
            bright.power.push(faces[f][i] * omega(x, y));
            faces[f][i] = Vec3::ZERO;
        }
        (bright, CubeLevel::new(n, faces))
    }

    /// Extracted cap lights (`estimate::caps`) as point sets: each cap's
    /// `per_side`² stratified points uniform in its solid angle, each
    /// carrying L Ω / per_side². [`Self::integrate`] of the set is then
    /// the caps' share of a prefiltered mip (the texel quadrature of a cap
    /// as fine as its points), for checking a chain baked without them.
    pub fn from_caps(caps: &[crate::estimate::caps::CapLight], per_side: usize) -> BrightTexels {
        let k = per_side.max(1);
        let mut out = BrightTexels::default();
        for cap in caps {
            let power = cap.power() / (k * k) as f32;
            for j in 0..k {
                for i in 0..k {
                    let u = glam::Vec2::new((i as f32 + 0.5) / k as f32, (j as f32 + 0.5) / k as f32);
                    out.dirs.push(cap.sample(u));
                    out.power.push(power);
                }
            }
        }
        out
    }

    /// Whether no texel was split off.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// Σ_t L_t Ω_t D(h_t)(n·l_t) for output direction `r` (unit), GGX `alpha`:
    /// the bright texels' share of the filter's numerator (divide by W).
    #[inline]
    pub fn integrate(&self, r: Vec3, alpha: f32) -> Vec3 {
        let a2 = alpha * alpha;
        let mut acc = Vec3::ZERO;
        for (d, p) in self.dirs.iter().zip(&self.power) {
            let mu = d.dot(r);
            if mu <= 0.0 {
                continue;
            }
            // D = α²/(π (cos²θ_h α² + sin²θ_h)²), cos²θ_h = (1 + μ)/2.
            let q = 0.5 * ((1.0 + mu) * a2 + (1.0 - mu));
            acc += *p * (mu * a2 / (std::f32::consts::PI * q * q));
        }
        acc
    }
}

/// The bake's bright-texel split of `source` for a chain of `mip_count`
/// mips: with `split = Some((over_mean, max))` ([`BrightTexels::split`] of
/// level 0; the bake's defaults are [`BRIGHT_OVER_MEAN`] and
/// [`BRIGHT_MAX`]) and more than one mip, the bright texels and the rest of
/// the source as a cube with its own box mips ([`CubeMap::with_mips`]),
/// which the filtered taps read while the bright texels are added by exact
/// quadrature ([`BrightTexels::integrate`]). The rest is `None` (the taps
/// read `source` itself) when `split` is `None`, when the chain is the
/// mirror alone, or when no texel is bright enough.
pub fn split_source(
    source: &CubeMap,
    mip_count: usize,
    split: Option<(f32, usize)>,
) -> (BrightTexels, Option<CubeMap>) {
    match split {
        Some((over_mean, max)) if mip_count > 1 => {
            let (b, level) = BrightTexels::split(&source.levels[0], over_mean, max);
            if b.is_empty() {
                (b, None)
            } else {
                (b, Some(CubeMap::with_mips(level)))
            }
        }
        _ => (BrightTexels::default(), None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::prefilter::lobe_normalization;
    use crate::bake::truth::TexelQuadrature;
    use crate::environment::cube::texel_nodes;

    /// A 32² cube: a smooth background and a few very bright texels.
    fn sun_cube() -> CubeLevel {
        let n = 32;
        let faces = std::array::from_fn(|f| {
            (0..n * n)
                .map(|i| {
                    let d = texel_dir(f, i % n, i / n, n);
                    let mut c = Vec3::new(0.5 + 0.3 * d.x, 0.6 + 0.2 * d.y, 0.4);
                    if f == 2 && (i == 5 * n + 7 || i == 5 * n + 8) || (f == 4 && i == 100) {
                        c = Vec3::new(3000.0, 2500.0, 2000.0);
                    }
                    c
                })
                .collect()
        });
        CubeLevel::new(n, faces)
    }

    /// Σ_t L_t Ω_t over a level (f32 texel quadrature of its power).
    fn energy(l: &CubeLevel) -> Vec3 {
        texel_nodes(l.size).fold(Vec3::ZERO, |s, t| s + l.faces[t.face][t.index] * t.solid_angle)
    }

    #[test]
    fn bright_split_keeps_the_energy_and_caps_the_count() {
        let level = sun_cube();
        let (bright, rest) = BrightTexels::split(&level, 16.0, 8);
        assert_eq!(bright.dirs.len(), 3, "exactly the three suns");
        let (b2, _) = BrightTexels::split(&level, 16.0, 2);
        assert_eq!(b2.dirs.len(), 2, "capped at the brightest two");
        let split_energy = energy(&rest) + bright.power.iter().fold(Vec3::ZERO, |s, p| s + *p);
        let e = energy(&level);
        assert!(((split_energy - e) / e).abs().max_element() < 1e-5);
        let (none, same) = BrightTexels::split(&level, 1e9, 8);
        assert!(none.is_empty() && same.faces == level.faces);
    }

    #[test]
    fn bright_texels_integrate_as_the_quadrature() {
        // Only the suns: the split's exact part over W must be the texel
        // quadrature of the same texels (whose normaliser is the discrete
        // Σ D (n·l) Ω, within a fraction of a percent of W for lobes this
        // wide).
        let level = sun_cube();
        let (bright, _) = BrightTexels::split(&level, 16.0, 8);
        let mut only = level.faces.clone();
        for face in only.iter_mut() {
            for c in face.iter_mut() {
                if c.x < 1000.0 {
                    *c = Vec3::ZERO;
                }
            }
        }
        let q = TexelQuadrature::new(&CubeLevel::new(32, only));
        for roughness in [0.5f32, 0.8] {
            let alpha = roughness * roughness;
            let w = lobe_normalization(alpha);
            for r in [
                Vec3::Y,
                Vec3::new(0.3, 0.9, 0.2).normalize(),
                Vec3::new(0.1, 0.3, 1.0).normalize(),
            ] {
                let (a, b) = (bright.integrate(r, alpha) / w, q.apply(r, roughness));
                assert!(
                    ((a - b) / b).abs().max_element() < 0.01,
                    "r {roughness} {r}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn split_source_is_the_split_with_the_rest_mipped() {
        let source = CubeMap::with_mips(sun_cube());
        let (bright, rest) = split_source(&source, 6, Some((16.0, 8)));
        let (want, level) = BrightTexels::split(&source.levels[0], 16.0, 8);
        assert_eq!((bright.dirs, bright.power), (want.dirs, want.power));
        let rest = rest.expect("three suns split off");
        assert_eq!(rest.levels[0].faces, level.faces);
        // Its own box chain: the rest's mips, not the source's (which
        // still hold the suns' energy).
        assert_eq!(rest.mip_count(), source.mip_count());
        assert_eq!(rest.levels[1].faces, CubeMap::with_mips(level).levels[1].faces);
        assert!(rest.levels[1].faces[2].iter().all(|c| c.x < 100.0));
        // Nothing split: no split asked, the mirror alone, or no bright texel.
        for (mips, split) in [(6, None), (1, Some((16.0, 8))), (6, Some((1e9, 8)))] {
            let (b, r) = split_source(&source, mips, split);
            assert!(b.is_empty() && r.is_none(), "{mips} {split:?}");
        }
    }
}
