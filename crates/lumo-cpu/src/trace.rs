//! Tracing rays through a scene as a path tracer sees it: the nearest
//! surface along a ray, and whether a segment is clear — with glTF's
//! visibility rules applied to every candidate hit (lumo-core's materials):
//!
//! - a single-sided surface seen from behind is not there (glTF's back-face
//!   culling), so the ray goes on to what lies behind it;
//! - `alphaMode: MASK` is a hole where alpha < cutoff;
//! - `alphaMode: BLEND` intercepts a ray with probability alpha, an
//!   independent coin for each surface a ray meets (stochastic
//!   transparency: the expected transmittance through layers of alphas
//!   α_i is Π(1 − α_i), as alpha blending composites them).
//!
//! Alpha is read at full texture resolution (lod 0).

use crate::accel::{Accel, BuildQuality, Candidate};
use lumo_core::glam::Vec3;
use lumo_core::material::textures::TexCoords;
use lumo_core::material::AlphaMode;
use lumo_core::sampling::{pcg_hash, u32_to_unit};
use lumo_core::scene::{Hit, HitObject, Scene, RAY_T_MIN};

/// A scene with its BVH.
pub struct Tracer<'a> {
    pub scene: &'a Scene,
    accel: Accel,
    /// Spheres only, and few: rays test each sphere, not the BVH (the same
    /// exact sphere test, so the same hits; a BVH traversal costs more than
    /// a handful of sphere tests — 7 % of a one-sphere reference render).
    direct: bool,
}

/// The most spheres a scene without meshes traces directly.
const DIRECT_SPHERES: usize = 8;

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene) -> Tracer<'a> {
        Tracer::with_quality(scene, BuildQuality::default())
    }

    /// A tracer whose BVH is built at `quality` (benchmarks compare them).
    pub fn with_quality(scene: &'a Scene, quality: BuildQuality) -> Tracer<'a> {
        Tracer {
            scene,
            accel: Accel::build_with(scene, quality),
            direct: scene.meshes.is_empty() && scene.spheres.len() <= DIRECT_SPHERES,
        }
    }

    /// Whether candidate `c` counts; `seed` decides blended surfaces (one
    /// coin per surface).
    fn accept(&self, c: &Candidate, seed: u32) -> bool {
        let HitObject::Triangle { mesh, triangle } = c.object else {
            return true;
        };
        let m = &self.scene.meshes[mesh];
        let mat = &self.scene.materials[m.material].1;
        if !mat.double_sided && c.back {
            return false;
        }
        if mat.alpha_mode == AlphaMode::Opaque {
            return true;
        }
        let s = m.surface(triangle, c.bary.x, c.bary.y);
        let tc = TexCoords {
            uv: [s.uv0, s.uv1],
            footprint: [0.0; 2],
        };
        let mut alpha = mat.alpha;
        if let Some(slot) = mat.textures.as_ref().and_then(|t| t.base_color.as_ref()) {
            alpha *= slot.sample(&tc).w;
        }
        match mat.alpha_mode {
            AlphaMode::Mask { cutoff } => alpha >= cutoff,
            _ => {
                let coin = u32_to_unit(pcg_hash(seed ^ pcg_hash(((mesh as u32) << 24) ^ triangle as u32)));
                coin < alpha
            }
        }
    }

    /// The nearest surface along o + t d (d unit), t > [`RAY_T_MIN`].
    pub fn hit(&self, o: Vec3, d: Vec3, seed: u32) -> Option<Hit> {
        if self.direct {
            return self.scene.intersect(o, d);
        }
        self.accel
            .closest(self.scene, o, d, RAY_T_MIN, f32::INFINITY, &mut |c| {
                self.accept(c, seed)
            })
    }

    /// Whether nothing lies along o + t d for t in (RAY_T_MIN, dist).
    pub fn clear(&self, o: Vec3, d: Vec3, dist: f32, seed: u32) -> bool {
        if self.direct {
            return !self
                .scene
                .spheres
                .iter()
                .any(|s| s.intersect(o, d, RAY_T_MIN).is_some_and(|t| t < dist));
        }
        !self
            .accel
            .occluded(self.scene, o, d, RAY_T_MIN, dist, &mut |c| self.accept(c, seed))
    }
}
