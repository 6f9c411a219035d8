//! Cube maps: six square faces in Vulkan/KTX2 order (+X, −X, +Y, −Y, +Z, −Z)
//! with the Vulkan face coordinate table (spec §16.5.4 "Cube Map Face
//! Selection"): for the major axis ma and face coordinates (sc, tc),
//! s = ½(sc/|ma| + 1), t = ½(tc/|ma| + 1), t growing down the face image.
//!
//! | face | ma | sc | tc |
//! |------|----|----|----|
//! | +X   | +x | −z | −y |
//! | −X   | −x | +z | −y |
//! | +Y   | +y | +x | +z |
//! | −Y   | −y | +x | −z |
//! | +Z   | +z | +x | −y |
//! | −Z   | −z | −x | −y |
//!
//! Bilinear lookups are seamless: a tap that falls off a face is re-projected
//! onto the neighbouring face through its 3-D direction.
//!
//! Cube geometry lives here, once, for every user of a cube map (the bake's
//! prefilter, irradiance convolution and SH projection, the bake check, the
//! renderers): texel-centre directions ([`texel_dir`]), exact solid angles
//! of face rectangles and texels ([`face_rect_solid_angle`],
//! [`texel_solid_angle_f64`]; a face point (a, b) at distance 1 from the
//! centre subtends dω = da db / (1 + a² + b²)^{3/2}, whose antiderivative is
//! atan(ab / √(1 + a² + b²))), the mean texel solid angle
//! ([`mean_texel_solid_angle`]) and the nodes of the texel quadrature
//! ∫ f dω ≈ Σ_t f(d_t) Ω_t ([`texel_nodes`]).

use super::equirect::Equirect;
use glam::{Vec2, Vec3, Vec3A};

/// Face indices in Vulkan/KTX2 order.
pub const FACE_POS_X: usize = 0;
pub const FACE_NEG_X: usize = 1;
pub const FACE_POS_Y: usize = 2;
pub const FACE_NEG_Y: usize = 3;
pub const FACE_POS_Z: usize = 4;
pub const FACE_NEG_Z: usize = 5;

/// Unit-less direction through face coordinates (sc, tc) ∈ [−1, 1]² (values
/// beyond ±1 extend the face plane, used for seamless taps).
#[inline]
pub fn face_dir(face: usize, sc: f32, tc: f32) -> Vec3 {
    match face {
        FACE_POS_X => Vec3::new(1.0, -tc, -sc),
        FACE_NEG_X => Vec3::new(-1.0, -tc, sc),
        FACE_POS_Y => Vec3::new(sc, 1.0, tc),
        FACE_NEG_Y => Vec3::new(sc, -1.0, -tc),
        FACE_POS_Z => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
    }
}

/// Direction → (face, (s, t) ∈ [0, 1]²).
#[inline(always)]
pub fn dir_to_face(d: Vec3) -> (usize, Vec2) {
    let a = d.abs();
    let (face, ma, sc, tc) = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            (FACE_POS_X, a.x, -d.z, -d.y)
        } else {
            (FACE_NEG_X, a.x, d.z, -d.y)
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            (FACE_POS_Y, a.y, d.x, d.z)
        } else {
            (FACE_NEG_Y, a.y, d.x, -d.z)
        }
    } else if d.z >= 0.0 {
        (FACE_POS_Z, a.z, d.x, -d.y)
    } else {
        (FACE_NEG_Z, a.z, -d.x, -d.y)
    };
    let inv = 1.0 / ma.max(1e-30);
    (face, Vec2::new(0.5 * (sc * inv + 1.0), 0.5 * (tc * inv + 1.0)))
}

/// Centre direction (unit) of texel (x, y) of `face` in a `size`² face:
/// face coordinates ((x + ½)/n · 2 − 1, (y + ½)/n · 2 − 1).
#[inline]
pub fn texel_dir(face: usize, x: usize, y: usize, size: usize) -> Vec3 {
    let n = size as f32;
    face_dir(face, (x as f32 + 0.5) / n * 2.0 - 1.0, (y as f32 + 0.5) / n * 2.0 - 1.0).normalize()
}

/// Exact solid angle of the face rectangle [x0, x1]×[y0, y1] in face
/// coordinates ∈ [−1, 1]²: Σ ± atan2(xy, √(x² + y² + 1)) over its corners.
#[inline]
pub fn face_rect_solid_angle(x0: f32, y0: f32, x1: f32, y1: f32) -> f32 {
    let a = |x: f32, y: f32| (x * y).atan2((x * x + y * y + 1.0).sqrt());
    a(x0, y0) - a(x0, y1) - a(x1, y0) + a(x1, y1)
}

/// ∫∫ da db / (1 + a² + b²)^{3/2} from the face centre to (a, b): the
/// solid angle's antiderivative on a cube face, atan(ab / √(a² + b² + 1)).
#[inline]
fn face_area_f64(a: f64, b: f64) -> f64 {
    (a * b / (a * a + b * b + 1.0).sqrt()).atan()
}

/// Exact solid angle of texel (x, y) of a `size`² face in f64 (the four
/// corners' signed areas): [`face_rect_solid_angle`] for sums over many
/// texels that must keep their digits (the SH projection).
pub fn texel_solid_angle_f64(x: usize, y: usize, size: usize) -> f64 {
    let inv = 2.0 / size as f64;
    let (a0, a1) = (x as f64 * inv - 1.0, (x + 1) as f64 * inv - 1.0);
    let (b0, b1) = (y as f64 * inv - 1.0, (y + 1) as f64 * inv - 1.0);
    face_area_f64(a1, b1) - face_area_f64(a0, b1) - face_area_f64(a1, b0) + face_area_f64(a0, b0)
}

/// Solid angle of a texel of a `size`² cube averaged over the sphere:
/// 4π/(6 n²) (the Ω_p of filtered importance sampling).
#[inline]
pub fn mean_texel_solid_angle(size: usize) -> f32 {
    let n = size as f32;
    4.0 * std::f32::consts::PI / (6.0 * n * n)
}

/// One texel of a cube level as a node of the texel quadrature
/// ∫ f dω ≈ Σ_t f(d_t) Ω_t.
#[derive(Clone, Copy, Debug)]
pub struct TexelNode {
    pub face: usize,
    /// y · size + x: the texel's index in its face.
    pub index: usize,
    /// Unit direction through the texel's centre.
    pub dir: Vec3,
    /// The texel's exact solid angle Ω_t.
    pub solid_angle: f32,
}

/// The quadrature nodes of every texel of a `size`² cube, face by face, row
/// by row: the centre direction and exact solid angle of texel
/// [s0, s1]×[t0, t1], s0 = x·(2/n) − 1, s1 = (x + 1)·(2/n) − 1 (and t for
/// y). The centre is the rectangle's midpoint ½(s0 + s1), the point of
/// [`texel_dir`] computed from the corners (equal in f32 for sizes that are
/// powers of two, within a few ulps otherwise).
pub fn texel_nodes(size: usize) -> impl Iterator<Item = TexelNode> {
    let n = size;
    let inv = 2.0 / n as f32;
    (0..6).flat_map(move |face| {
        (0..n).flat_map(move |y| {
            let (t0, t1) = (y as f32 * inv - 1.0, (y + 1) as f32 * inv - 1.0);
            (0..n).map(move |x| {
                let (s0, s1) = (x as f32 * inv - 1.0, (x + 1) as f32 * inv - 1.0);
                TexelNode {
                    face,
                    index: y * n + x,
                    dir: face_dir(face, 0.5 * (s0 + s1), 0.5 * (t0 + t1)).normalize(),
                    solid_angle: face_rect_solid_angle(s0, t0, s1, t1),
                }
            })
        })
    })
}

/// One mip level: six `size`×`size` faces, row-major, row 0 at t = 0.
///
/// Each face is also kept with a one-texel border copied from its
/// neighbours (the seamless re-projection below), so that every bilinear
/// lookup reads four texels of one array — at coarse levels, where faces
/// are a few texels wide, nearly every lookup touches an edge.
#[derive(Clone, Debug)]
pub struct CubeLevel {
    pub size: usize,
    pub faces: [Vec<Vec3>; 6],
    /// 16-byte texels: one aligned SIMD load each on the hot path.
    padded: [Vec<Vec3A>; 6],
}

impl CubeLevel {
    /// A level from its six faces (each `size`²).
    pub fn new(size: usize, faces: [Vec<Vec3>; 6]) -> Self {
        let mut level = CubeLevel {
            size,
            faces,
            padded: Default::default(),
        };
        let p = size + 2;
        level.padded = std::array::from_fn(|f| {
            let mut out = Vec::with_capacity(p * p);
            for y in -1..=size as i32 {
                for x in -1..=size as i32 {
                    out.push(Vec3A::from(level.texel_seamless(f, x, y)));
                }
            }
            out
        });
        level
    }

    #[inline]
    fn texel(&self, face: usize, x: usize, y: usize) -> Vec3 {
        self.faces[face][y * self.size + x]
    }

    /// Texel at integer coordinates that may lie one texel off the face:
    /// the neighbouring face's bilinear value at the 3-D direction of the
    /// texel's centre on the extended face plane (seamless filtering). The
    /// re-projected point lies within a texel of the neighbour's edge, so a
    /// bilinear clamped inside that face is exact to first order.
    fn texel_seamless(&self, face: usize, x: i32, y: i32) -> Vec3 {
        let n = self.size as i32;
        if x >= 0 && x < n && y >= 0 && y < n {
            return self.texel(face, x as usize, y as usize);
        }
        let sc = (x as f32 + 0.5) / n as f32 * 2.0 - 1.0;
        let tc = (y as f32 + 0.5) / n as f32 * 2.0 - 1.0;
        let (f2, st) = dir_to_face(face_dir(face, sc, tc));
        self.bilinear_clamped(f2, st)
    }

    /// Bilinear within one face, clamping taps to the face (no neighbours).
    fn bilinear_clamped(&self, face: usize, st: Vec2) -> Vec3 {
        let n = self.size;
        let fx = (st.x * n as f32 - 0.5).clamp(0.0, (n - 1) as f32);
        let fy = (st.y * n as f32 - 0.5).clamp(0.0, (n - 1) as f32);
        let (x0, y0) = (fx as usize, fy as usize);
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let (x1, y1) = ((x0 + 1).min(n - 1), (y0 + 1).min(n - 1));
        let top = self.texel(face, x0, y0) * (1.0 - tx) + self.texel(face, x1, y0) * tx;
        let bottom = self.texel(face, x0, y1) * (1.0 - tx) + self.texel(face, x1, y1) * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// Resample this level onto a `width` × `height` equirect (the
    /// convention of [`super::equirect`]): each texel the mean of `k` × `k`
    /// stratified seamless bilinear lookups over its (u, v) footprint.
    pub fn to_equirect(&self, width: usize, height: usize, k: usize) -> crate::image::Image {
        let (w, h) = (width.max(1), height.max(1));
        let mut pixels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                pixels.push(crate::sampling::texel_box_mean(x, y, w, h, k, |s, t| {
                    self.bilinear(super::equirect::uv_to_dir(Vec2::new(s, t)))
                }));
            }
        }
        crate::image::Image {
            width: w,
            height: h,
            pixels,
        }
    }

    /// Seamless bilinear lookup in direction `d`.
    #[inline]
    pub fn bilinear(&self, d: Vec3) -> Vec3 {
        let (face, st) = dir_to_face(d);
        self.bilinear_face(face, st)
    }

    /// Seamless bilinear lookup at face coordinates (s, t) ∈ [0, 1]²;
    /// texel (x, y) sits at ((x + ½)/n, (y + ½)/n).
    #[inline(always)]
    pub fn bilinear_face(&self, face: usize, st: Vec2) -> Vec3 {
        let n = self.size as f32;
        // s ∈ [0, 1] gives fx ∈ [−½, n − ½]: the taps reach one border
        // texel on either side, never further.
        let fx = (st.x * n - 0.5).clamp(-0.5, n - 0.5);
        let fy = (st.y * n - 0.5).clamp(-0.5, n - 0.5);
        let x0 = crate::math::floor_fast(fx);
        let y0 = crate::math::floor_fast(fy);
        let tx = fx - x0;
        let ty = fy - y0;
        // Padded index of texel (x0, y0) is (x0 + 1, y0 + 1); x0 ∈ [−1, n−1].
        let p = self.size + 2;
        let (x, y) = ((x0 as i32 + 1) as usize, (y0 as i32 + 1) as usize);
        let img = &self.padded[face];
        let i = y * p + x;
        let (a, b, c, e) = (img[i], img[i + 1], img[i + p], img[i + p + 1]);
        let top = a + (b - a) * tx;
        let bottom = c + (e - c) * tx;
        Vec3::from(top + (bottom - top) * ty)
    }
}

/// A cube map with a full mip chain (level 0 the finest, down to 1×1).
#[derive(Clone, Debug)]
pub struct CubeMap {
    pub levels: Vec<CubeLevel>,
}

/// Sub-samples per axis per cube texel when resampling an equirect: 4×4
/// stratified bilinear taps box-filter the texel's footprint, enough because
/// a face of W/4 matches the equirect's texel density at the equator and the
/// equirect is denser (never sparser) everywhere else.
pub const EQUIRECT_TO_CUBE_SUBSAMPLES: usize = 4;

/// `[f(0), …, f(jobs − 1)]` computed on scoped threads, about one per
/// available core (std only: lumo-core stays free of rayon), or in turn
/// where threads are unavailable (wasm32) — the same values either way,
/// each job being one deterministic computation. Resampling a 1024 × 512
/// map to 256² faces (the two faces' tap coordinates, then six faces of
/// 2 × 2 bilinear taps) is what it is for: the bake's extraction resamples
/// twice (the whole map and its rest).
pub fn in_parallel<T: Send>(jobs: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(jobs);
    if threads > 1 {
        let per = jobs.div_ceil(threads);
        let done: Option<Vec<T>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..jobs)
                .step_by(per)
                .map(|start| {
                    std::thread::Builder::new()
                        .spawn_scoped(s, move || (start..(start + per).min(jobs)).map(f).collect::<Vec<T>>())
                })
                .collect();
            let mut out = Vec::with_capacity(jobs);
            for h in handles {
                out.extend(h.ok()?.join().ok()?);
            }
            Some(out)
        });
        if let Some(v) = done.filter(|v| v.len() == jobs) {
            return v;
        }
    }
    (0..jobs).map(f).collect()
}

impl CubeMap {
    /// Resample an equirect onto a `size`² cube (box filter over each cube
    /// texel's footprint, EQUIRECT_TO_CUBE_SUBSAMPLES² stratified bilinear
    /// taps) and build the mip chain.
    ///
    /// The taps' equirect coordinates are computed for two faces only: the
    /// four side faces are the −Z face turned by multiples of 90° about +Y
    /// (u shifts by ¼, v is the same: face_dir's side faces all have
    /// y = −t and a rotated (s, 1) in x, z), and −Y is +Y mirrored (rows
    /// reversed, v → 1 − v). The direction → (u, v) step (a normalisation,
    /// an atan2 and an acos per tap) was most of the resampling's time; the
    /// shared coordinates agree with per-face ones to a few ulps
    /// (tests/cube_resampling.rs).
    pub fn from_equirect(eq: &Equirect, size: usize) -> Self {
        let size = size.max(1);
        let k = EQUIRECT_TO_CUBE_SUBSAMPLES;
        let n = size * k;
        // Tap p of an axis: texel p / k, sub-sample p % k — texel_box_mean's positions.
        let coord = |p: usize| {
            let (x, i) = (p / k, p % k);
            2.0 * ((x as f32 + (i as f32 + 0.5) / k as f32) / size as f32) - 1.0
        };
        let grid = |f: usize| -> Vec<Vec2> {
            (0..n * n)
                .map(|q| super::equirect::dir_to_uv(face_dir(f, coord(q % n), coord(q / n)).normalize()))
                .collect()
        };
        let mut grids = in_parallel(2, &|i| grid([FACE_NEG_Z, FACE_POS_Y][i])).into_iter();
        let (side, top) = (grids.next().unwrap_or_default(), grids.next().unwrap_or_default());
        let wrap = |u: f32| {
            if u >= 1.0 {
                u - 1.0
            } else if u < 0.0 {
                u + 1.0
            } else {
                u
            }
        };
        let face = |f: usize| -> Vec<Vec3> {
            // u of side face f = u of −Z + this (see above).
            let shift = match f {
                FACE_POS_X => 0.25,
                FACE_POS_Z => 0.5,
                FACE_NEG_X => -0.25,
                _ => 0.0,
            };
            let mut out = Vec::with_capacity(size * size);
            for y in 0..size {
                for x in 0..size {
                    let mut acc = Vec3::ZERO;
                    for j in 0..k {
                        for i in 0..k {
                            let (px, py) = (x * k + i, y * k + j);
                            let uv = match f {
                                FACE_POS_Y => top[py * n + px],
                                FACE_NEG_Y => {
                                    let t = top[(n - 1 - py) * n + px];
                                    Vec2::new(t.x, 1.0 - t.y)
                                }
                                _ => {
                                    let t = side[py * n + px];
                                    Vec2::new(wrap(t.x + shift), t.y)
                                }
                            };
                            acc += eq.bilinear(uv);
                        }
                    }
                    out.push(acc / (k * k) as f32);
                }
            }
            out
        };
        let mut faces = in_parallel(6, &face).into_iter();
        let level0 = CubeLevel::new(size, std::array::from_fn(|_| faces.next().unwrap_or_default()));
        Self::with_mips(level0)
    }

    /// Build the box-filtered mip chain below `level0`: each texel is the
    /// mean of the 2×2 texels it covers (odd sizes round down, as GPUs do).
    pub fn with_mips(level0: CubeLevel) -> Self {
        let mut levels = vec![level0];
        while levels.last().is_some_and(|l| l.size > 1) {
            let prev = levels.last().expect("non-empty");
            let n = (prev.size / 2).max(1);
            let faces = std::array::from_fn(|f| {
                let mut out = Vec::with_capacity(n * n);
                for y in 0..n {
                    for x in 0..n {
                        let x0 = (2 * x).min(prev.size - 1);
                        let y0 = (2 * y).min(prev.size - 1);
                        let x1 = (2 * x + 1).min(prev.size - 1);
                        let y1 = (2 * y + 1).min(prev.size - 1);
                        out.push(
                            (prev.texel(f, x0, y0)
                                + prev.texel(f, x1, y0)
                                + prev.texel(f, x0, y1)
                                + prev.texel(f, x1, y1))
                                * 0.25,
                        );
                    }
                }
                out
            });
            levels.push(CubeLevel::new(n, faces));
        }
        CubeMap { levels }
    }

    pub fn size(&self) -> usize {
        self.levels[0].size
    }

    pub fn mip_count(&self) -> usize {
        self.levels.len()
    }

    /// Solid angle of a level-0 texel, averaged over the sphere: 4π/(6 n²)
    /// ([`mean_texel_solid_angle`]).
    pub fn texel_solid_angle(&self) -> f32 {
        mean_texel_solid_angle(self.size())
    }

    /// Seamless bilinear lookup at an integer level.
    #[inline]
    pub fn bilinear(&self, d: Vec3, level: usize) -> Vec3 {
        self.levels[level.min(self.levels.len() - 1)].bilinear(d)
    }

    /// Seamless trilinear lookup at a fractional level of detail.
    #[inline(always)]
    pub fn trilinear(&self, d: Vec3, lod: f32) -> Vec3 {
        let max = (self.levels.len() - 1) as f32;
        let lod = lod.clamp(0.0, max);
        let l0 = crate::math::floor_fast(lod);
        let t = lod - l0;
        let (face, st) = dir_to_face(d);
        let a = self.levels[l0 as usize].bilinear_face(face, st);
        if t <= 0.0 {
            return a;
        }
        let b = self.levels[l0 as usize + 1].bilinear_face(face, st);
        a * (1.0 - t) + b * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn solid_angles_sum_to_4pi() {
        // f32 face rectangles of an 8² face: six faces tile the sphere.
        let n = 8;
        let mut total = 0.0;
        for y in 0..n {
            for x in 0..n {
                let s = |i: usize| i as f32 / n as f32 * 2.0 - 1.0;
                total += face_rect_solid_angle(s(x), s(y), s(x + 1), s(y + 1));
            }
        }
        assert!((6.0 * total - 4.0 * std::f32::consts::PI).abs() < 1e-4, "{total}");
        // The same for the quadrature nodes and the f64 texels of a size that
        // is not a power of two (its texel edges round): 6·7² f32 terms of
        // ~0.04 sum within 1e-5 of 4π; the f64 sum within 1e-12. Each node's
        // f32 solid angle is its f64 one within 1e-6 absolute: four atan2
        // values of at most π/6, each within ~2 ulps (6e-8), cancel to a
        // texel's 0.01–0.1 sr.
        for n in [7usize, 8] {
            let nodes: Vec<TexelNode> = texel_nodes(n).collect();
            assert_eq!(nodes.len(), 6 * n * n);
            let f32_sum: f64 = nodes.iter().map(|t| t.solid_angle as f64).sum();
            assert!((f32_sum - 4.0 * PI).abs() < 1e-5, "{n}: {f32_sum}");
            let mut f64_sum = 0.0;
            for t in &nodes {
                let w = texel_solid_angle_f64(t.index % n, t.index / n, n);
                assert!((t.solid_angle as f64 - w).abs() < 1e-6, "{n} {t:?}: {w}");
                f64_sum += w;
            }
            assert!((f64_sum - 4.0 * PI).abs() < 1e-12, "{n}: {f64_sum}");
            let mean = mean_texel_solid_angle(n) as f64 * (6 * n * n) as f64;
            assert!((mean - 4.0 * PI).abs() < 1e-5, "{n}: {mean}");
        }
        assert_eq!(
            CubeMap::with_mips(CubeLevel::new(4, std::array::from_fn(|_| vec![Vec3::ZERO; 16]))).texel_solid_angle(),
            mean_texel_solid_angle(4)
        );
    }

    #[test]
    fn texel_nodes_are_the_texel_centres() {
        // Node t of a face is texel (index % n, index / n): its direction is
        // texel_dir's (the same point from the corners: equal for a size that
        // is a power of two, within a few ulps otherwise), and it looks up
        // into that very texel.
        for n in [1usize, 5, 8] {
            for t in texel_nodes(n) {
                let (x, y) = (t.index % n, t.index / n);
                let d = texel_dir(t.face, x, y, n);
                if n.is_power_of_two() {
                    assert_eq!(t.dir, d, "{n} {t:?}");
                } else {
                    assert!((t.dir - d).length() < 1e-6, "{n} {t:?}: {d}");
                }
                let (f, st) = dir_to_face(t.dir);
                let (xi, yi) = ((st.x * n as f32) as usize, (st.y * n as f32) as usize);
                assert_eq!((f, xi, yi), (t.face, x, y), "{n} {t:?}");
            }
        }
    }
}
