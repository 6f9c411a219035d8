//! Reflections and quarter turns of environment maps, exact texel
//! permutations: what engines whose cube maps or panoramas follow another
//! convention than lumo's (+Y up, right-handed, the texel at direction d
//! holds the radiance arriving from world direction d) need to see the
//! same world.
//!
//! - Bevy looks its cube maps up at (x, y, −z) ("cube maps are
//!   left-handed", bevy_pbr `environment_map.wgsl`), so its texel at c must
//!   hold lumo's radiance from (c.x, c.y, −c.z): [`AxisMap::NEGATE_Z`].
//! - three.js' panoramas put +X at the image centre (`equirectUv`:
//!   u = atan2(z, x)/2π + ½), lumo's put −Z there: a quarter turn of the
//!   columns, [`equirect_turned`].
//!
//! A signed permutation of the axes maps the centre of every cube texel
//! onto the centre of another texel of the same size (the face coordinates
//! (x + ½)/n · 2 − 1 are only permuted and negated), so [`remap_cube`] copies
//! texels: no filtering, no loss, and applying a map and its inverse gives
//! the cube back bit for bit.

use super::cube::{dir_to_face, face_dir, CubeLevel, CubeMap};
use crate::image::Image;
use glam::Vec3;

/// A signed permutation of the axes: d ↦ (s₀ d[p₀], s₁ d[p₁], s₂ d[p₂]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisMap {
    pub perm: [usize; 3],
    pub sign: [f32; 3],
}

impl AxisMap {
    pub const IDENTITY: AxisMap = AxisMap {
        perm: [0, 1, 2],
        sign: [1.0, 1.0, 1.0],
    };
    /// (x, y, z) ↦ (x, y, −z): the reflection between lumo's cubes and
    /// Bevy's.
    pub const NEGATE_Z: AxisMap = AxisMap {
        perm: [0, 1, 2],
        sign: [1.0, 1.0, -1.0],
    };
    /// (x, y, z) ↦ (−x, y, −z): half a turn about +Y.
    pub const HALF_TURN_Y: AxisMap = AxisMap {
        perm: [0, 1, 2],
        sign: [-1.0, 1.0, -1.0],
    };

    #[inline]
    pub fn apply(&self, d: Vec3) -> Vec3 {
        Vec3::new(
            self.sign[0] * d[self.perm[0]],
            self.sign[1] * d[self.perm[1]],
            self.sign[2] * d[self.perm[2]],
        )
    }
}

/// The cube whose texel at direction c holds `cube`'s texel at direction
/// `m.apply(c)`, every level; exact (see the module docs).
pub fn remap_cube(cube: &CubeMap, m: AxisMap) -> CubeMap {
    let levels = cube
        .levels
        .iter()
        .map(|level| {
            let n = level.size;
            let faces = std::array::from_fn(|f| {
                let mut out = Vec::with_capacity(n * n);
                for y in 0..n {
                    for x in 0..n {
                        let sc = (x as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                        let tc = (y as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                        let (f2, st) = dir_to_face(m.apply(face_dir(f, sc, tc)));
                        // st·n lies within rounding of a texel centre.
                        let x2 = ((st.x * n as f32) as usize).min(n - 1);
                        let y2 = ((st.y * n as f32) as usize).min(n - 1);
                        out.push(level.faces[f2][y2 * n + x2]);
                    }
                }
                out
            });
            CubeLevel::new(n, faces)
        })
        .collect();
    CubeMap { levels }
}

/// `image` (an equirect in lumo's convention) with its columns turned by
/// `quarter_turns` quarters of the width to the left: output column x holds
/// input column x + k·w/4 (mod w). Exact when the width is a multiple of 4;
/// otherwise the fractional column is interpolated linearly (around the
/// seam too). One quarter turn gives three.js' panorama: its column at
/// u holds lumo's at u + ¼ (u_lumo = ½ + atan2(x, −z)/2π = u_three + ¼
/// for d = (cos φ, ·, sin φ), φ = 2π(u_three − ½)).
pub fn equirect_turned(image: &Image, quarter_turns: i32) -> Image {
    let (w, h) = (image.width, image.height);
    if w == 0 {
        return image.clone();
    }
    let shift = quarter_turns.rem_euclid(4) as f64 * w as f64 / 4.0;
    let whole = shift.floor() as usize;
    let frac = (shift - shift.floor()) as f32;
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let a = image.get((x + whole) % w, y);
            if frac == 0.0 {
                out.push(a);
            } else {
                let b = image.get((x + whole + 1) % w, y);
                out.push(a * (1.0 - frac) + b * frac);
            }
        }
    }
    Image::from_pixels(w, h, out).unwrap_or_else(|| image.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::cube::texel_dir;

    fn marked_cube(n: usize) -> CubeMap {
        // Every texel holds its own centre direction (+2 to stay positive).
        let faces = std::array::from_fn(|f| {
            (0..n * n)
                .map(|i| texel_dir(f, i % n, i / n, n) + Vec3::splat(2.0))
                .collect::<Vec<_>>()
        });
        CubeMap::with_mips(CubeLevel::new(n, faces))
    }

    #[test]
    fn remapped_texels_hold_the_mapped_direction() {
        let cube = marked_cube(8);
        for m in [AxisMap::NEGATE_Z, AxisMap::HALF_TURN_Y] {
            let r = remap_cube(&cube, m);
            let level = &r.levels[0];
            for f in 0..6 {
                for i in 0..64 {
                    let c = texel_dir(f, i % 8, i / 8, 8);
                    let held = level.faces[f][i] - Vec3::splat(2.0);
                    assert!((held - m.apply(c)).length() < 1e-5, "{m:?} face {f} texel {i}");
                }
            }
            // Both maps are their own inverse: twice gives the cube back.
            let back = remap_cube(&r, m);
            for (a, b) in back.levels.iter().zip(&cube.levels) {
                assert_eq!(a.faces, b.faces);
            }
        }
    }

    #[test]
    fn a_quarter_turn_moves_columns_exactly() {
        let w = 16;
        let img = Image::from_pixels(w, 2, (0..2 * w).map(|i| Vec3::splat((i % w) as f32)).collect()).unwrap();
        let t = equirect_turned(&img, 1);
        assert_eq!(t.get(0, 0).x, 4.0);
        assert_eq!(t.get(15, 1).x, 3.0);
        let back = equirect_turned(&t, 3);
        assert_eq!(back.pixels, img.pixels);
        // A width not divisible by 4 interpolates: column 0 of a 6-wide
        // image turned by ¼ (1.5 columns) is the mean of columns 1 and 2.
        let img6 = Image::from_pixels(6, 1, (0..6).map(|i| Vec3::splat(i as f32)).collect()).unwrap();
        assert!((equirect_turned(&img6, 1).get(0, 0).x - 1.5).abs() < 1e-6);
    }

    /// The quarter turn is three.js' panorama: for any direction, three's
    /// u (`equirectUv`: atan2(z, x)/2π + ½, its v the same as lumo's) is
    /// lumo's u − ¼, and the turned image's column at three's u holds lumo's
    /// column at lumo's u.
    #[test]
    fn the_quarter_turn_is_three_js_panorama() {
        use crate::environment::equirect::dir_to_uv;
        for i in 0..200 {
            let phi = i as f32 * 0.0314;
            let d = Vec3::new(phi.cos() * 0.8, 0.6 * (i as f32 * 0.1).sin(), phi.sin() * 0.8).normalize();
            let u_three = d.z.atan2(d.x) / std::f32::consts::TAU + 0.5;
            let u_lumo = dir_to_uv(d).x;
            let diff = (u_lumo - u_three).rem_euclid(1.0);
            assert!((diff - 0.25).abs() < 1e-4, "{d}: lumo {u_lumo}, three {u_three}");
        }
    }
}
