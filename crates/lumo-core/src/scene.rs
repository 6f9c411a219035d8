//! Scenes: analytic spheres and triangle meshes (glTF models, flattened to
//! world space) with materials under an environment, seen by a camera.
//! Pure data — the TOML and glTF formats live in lumo-io, rendering in
//! lumo-cpu and lumo-gpu.

use crate::brdf::BrdfModel;
use crate::camera::Camera;
use crate::geometry::mesh::TriangleMesh;
use crate::mask::Mask;
use crate::material::{Material, Preset};
use glam::{Vec2, Vec3};
use std::path::PathBuf;

/// The lecture's roughness columns.
pub const SPHERES_ROUGHNESS: [f32; 8] = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5];

/// Built-in scene names.
pub const BUILTIN_SCENES: [&str; 3] = ["spheres", "layered", "overlap"];

/// Where the environment comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvSource {
    Builtin(String),
    File(PathBuf),
    /// An equirect already in memory (a Python array, a dropped file's
    /// bytes decoded), named for messages.
    Image {
        name: String,
        image: std::sync::Arc<crate::image::Image>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentSpec {
    pub source: EnvSource,
    /// Degrees about +Y.
    pub rotation_deg: f32,
    pub intensity: f32,
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        EnvironmentSpec {
            source: EnvSource::Builtin("sky".into()),
            rotation_deg: 0.0,
            intensity: 1.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

/// What a ray hit: a sphere of [`Scene::spheres`] or a triangle of a mesh
/// of [`Scene::meshes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HitObject {
    Sphere(usize),
    Triangle { mesh: usize, triangle: usize },
}

/// A ray-surface hit.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    pub position: Vec3,
    /// The outward normal: a sphere's, or a triangle's interpolated vertex
    /// normal (before any normal map).
    pub normal: Vec3,
    /// Index into [`Scene::materials`].
    pub material: usize,
    pub object: HitObject,
    /// A triangle hit's barycentric weights of its second and third
    /// vertices; zero for a sphere.
    pub bary: Vec2,
}

/// The surface at a hit, everything shading needs of the geometry.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub position: Vec3,
    /// The true surface normal (a sphere's; a triangle's face normal), unit.
    pub geometric_normal: Vec3,
    /// The interpolated shading normal (before normal maps), unit.
    pub normal: Vec3,
    /// The tangent (w: the bitangent's sign) where the mesh has one.
    pub tangent: Option<glam::Vec4>,
    pub uv0: Vec2,
    pub uv1: Vec2,
    /// Texture area per unit world area of uv set 0 (0: unknown), for the
    /// pixel footprint in texture space.
    pub uv0_area_ratio: f32,
}

/// Hits nearer than this along a ray are ignored ([`Sphere::intersect`]'s
/// `t_min` for every scene query): a ray leaving a surface must not hit it
/// again at t ≈ 0 by roundoff.
pub const RAY_T_MIN: f32 = 1e-4;

/// A ray's origin leaving a surface at `p` with geometric normal `ng` (on
/// the side the ray leaves to) towards `d`: moved off the surface by a
/// distance that scales with |p| (floats are relative), so the ray does not
/// hit the surface it starts on. Twin: shaders/scene.wgsl.
#[inline]
pub fn offset_origin(p: Vec3, ng: Vec3, d: Vec3) -> Vec3 {
    let eps = 1e-4 * p.abs().max_element().max(1.0);
    let side = if ng.dot(d) >= 0.0 { ng } else { -ng };
    p + side * eps
}

impl Hit {
    /// The sphere hit, if the hit is on one (what the viewer's picker reports).
    pub fn sphere(&self) -> Option<usize> {
        match self.object {
            HitObject::Sphere(i) => Some(i),
            HitObject::Triangle { .. } => None,
        }
    }

    /// A sphere hit's surface UV (computed on demand: two inverse
    /// trigonometric functions that most materials, having no mask, never
    /// need); a triangle's comes with [`Scene::surface`].
    #[inline]
    pub fn uv(&self) -> Vec2 {
        Sphere::uv(self.normal)
    }
}

impl Sphere {
    /// Nearest hit with t > `t_min` of the ray o + t d (d unit), exact
    /// quadratic in the numerically stable form (PBR 4th ed. §6.8.1).
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_min: f32) -> Option<f32> {
        let oc = o - self.center;
        let b = oc.dot(d);
        // Discriminant via the closest-approach distance, robust for far spheres.
        let perp = oc - b * d;
        let disc = self.radius * self.radius - perp.length_squared();
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        let q = if b > 0.0 { -b - sq } else { -b + sq };
        let c = oc.length_squared() - self.radius * self.radius;
        let (mut t0, mut t1) = (q, if q != 0.0 { c / q } else { 0.0 });
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        if t0 > t_min {
            Some(t0)
        } else if t1 > t_min {
            Some(t1)
        } else {
            None
        }
    }

    /// Surface UV of an object-space unit normal: u = 0.5 + atan2(n.x, n.z)/(2π),
    /// v = acos(n.y)/π — a latitude-longitude map whose centre (u = ½) faces
    /// +Z, the default camera, so the seam (u = 0 = 1) is at the back.
    #[inline]
    pub fn uv(n: Vec3) -> Vec2 {
        Vec2::new(
            0.5 + crate::math::atan2_fast(n.x, n.z) / std::f32::consts::TAU,
            crate::math::acos_fast(n.y) / std::f32::consts::PI,
        )
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: Camera,
    pub width: usize,
    pub height: usize,
    pub environment: EnvironmentSpec,
    pub spheres: Vec<Sphere>,
    /// Named materials; spheres index into this list.
    pub materials: Vec<(String, Material)>,
    pub brdf: BrdfModel,
    /// Punctual lights, beside the environment.
    pub lights: Vec<crate::light::Light>,
    /// A physical camera's exposure settings (f-number, shutter, ISO) for
    /// display output; `None`: manual exposure.
    pub sensor: Option<crate::sensor::PhysicalCamera>,
    /// Depth of field (CPU renderer); `None`: a pinhole.
    pub lens: Option<crate::camera::ThinLens>,
    /// Triangle meshes in world space; each indexes [`Scene::materials`].
    pub meshes: Vec<TriangleMesh>,
}

impl Scene {
    /// Nearest hit of the ray o + t d (d unit, t > [`RAY_T_MIN`]) among all
    /// spheres; [`Hit::sphere`] says which.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<Hit> {
        self.intersect_among(0..self.spheres.len(), o, d)
    }

    /// Nearest hit of a ray among the spheres with the given indices (the
    /// first of them on a tie).
    #[inline]
    pub fn intersect_among(&self, indices: impl Iterator<Item = usize>, o: Vec3, d: Vec3) -> Option<Hit> {
        let mut best: Option<(f32, usize)> = None;
        for i in indices {
            let s = &self.spheres[i];
            if let Some(t) = s.intersect(o, d, RAY_T_MIN) {
                if best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, i));
                }
            }
        }
        best.map(|(t, i)| {
            let s = &self.spheres[i];
            let position = o + d * t;
            let normal = ((position - s.center) / s.radius).normalize();
            Hit {
                t,
                position,
                normal,
                material: s.material,
                object: HitObject::Sphere(i),
                bary: Vec2::ZERO,
            }
        })
    }

    /// The surface at `hit` (a hit on this scene).
    pub fn surface(&self, hit: &Hit) -> Surface {
        match hit.object {
            HitObject::Sphere(_) => Surface {
                position: hit.position,
                geometric_normal: hit.normal,
                normal: hit.normal,
                tangent: None,
                uv0: hit.uv(),
                uv1: Vec2::ZERO,
                uv0_area_ratio: 0.0,
            },
            HitObject::Triangle { mesh, triangle } => {
                let s = self.meshes[mesh].surface(triangle, hit.bary.x, hit.bary.y);
                Surface {
                    position: hit.position,
                    geometric_normal: s.geometric_normal,
                    normal: s.normal,
                    tangent: s.tangent,
                    uv0: s.uv0,
                    uv1: s.uv1,
                    uv0_area_ratio: s.uv0_area_ratio,
                }
            }
        }
    }

    /// Bounds of everything in the scene (spheres and meshes), if anything.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for s in &self.spheres {
            lo = lo.min(s.center - s.radius);
            hi = hi.max(s.center + s.radius);
        }
        for m in &self.meshes {
            let (a, b) = m.bounds();
            lo = lo.min(a);
            hi = hi.max(b);
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// A built-in scene by name.
    pub fn builtin(name: &str) -> Option<Scene> {
        match name {
            "spheres" => Some(Self::spheres()),
            "layered" => Some(Self::layered()),
            "overlap" => Some(Self::overlap()),
            _ => None,
        }
    }

    /// One unit sphere of `material` at the origin, seen from 4 units away
    /// on +Z with a 35° field of view (it fills most of the frame), in a
    /// `size`² image, Cook-Torrance, under the default environment: the
    /// single-sphere scene of the accuracy measurements (docs/accuracy.md).
    pub fn single_sphere(material: Material, size: usize) -> Scene {
        Scene {
            camera: Camera {
                position: Vec3::new(0.0, 0.0, 4.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                vfov_deg: 35.0,
            },
            width: size,
            height: size,
            environment: EnvironmentSpec::default(),
            spheres: vec![Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
                material: 0,
            }],
            materials: vec![("m".into(), material)],
            brdf: BrdfModel::CookTorrance,
            lights: Vec::new(),
            sensor: None,
            lens: None,
            meshes: Vec::new(),
        }
    }

    /// The pixels `(x, y)` whose centre ray hits an object at
    /// `n·v > min_cos`: the interior of the objects, away from the
    /// silhouette where a pixel mixes surface and background (the
    /// accuracy measurements compare there).
    pub fn pixels_facing(&self, min_cos: f32) -> Vec<(usize, usize)> {
        let rays = self.camera.rays(self.width, self.height);
        let mut out = Vec::new();
        for y in 0..self.height {
            for x in 0..self.width {
                let d = rays.direction(x as f32 + 0.5, y as f32 + 0.5);
                if let Some(h) = self.intersect(self.camera.position, d) {
                    if h.normal.dot(-d) > min_cos {
                        out.push((x, y));
                    }
                }
            }
        }
        out
    }

    /// The lecture's test scene: rows = red/green/blue plastic, iron, copper,
    /// gold, aluminium, silver (top to bottom); columns = roughness 0.0 …
    /// 0.5 (left to right); the environment as background.
    pub fn spheres() -> Scene {
        let mut materials = Vec::new();
        let mut spheres = Vec::new();
        for (row, preset) in Preset::ALL.into_iter().enumerate() {
            for (col, &r) in SPHERES_ROUGHNESS.iter().enumerate() {
                materials.push((format!("{}-{r}", preset.name()), preset.material(r)));
                spheres.push(Sphere {
                    center: Vec3::new(col as f32 - 3.5, 3.5 - row as f32, 0.0),
                    radius: 0.42,
                    material: materials.len() - 1,
                });
            }
        }
        let camera = Camera {
            position: Vec3::new(0.0, 0.0, 16.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 30.0,
        };
        Self::builtin_scene(camera, (1024, 1024), spheres, materials)
    }

    /// A built-in scene's common part: the default environment (the
    /// built-in sky), Cook-Torrance, no lights, manual exposure, a pinhole.
    fn builtin_scene(
        camera: Camera,
        (width, height): (usize, usize),
        spheres: Vec<Sphere>,
        materials: Vec<(String, Material)>,
    ) -> Scene {
        Scene {
            camera,
            width,
            height,
            environment: EnvironmentSpec::default(),
            spheres,
            materials,
            brdf: BrdfModel::CookTorrance,
            lights: Vec::new(),
            sensor: None,
            lens: None,
            meshes: Vec::new(),
        }
    }

    /// The test scene's 64 materials as overlapping spheres (radius 0.7 on
    /// the unit grid, four depth layers 0.6 apart), listed back to front:
    /// the worst order for a renderer without a depth pre-pass, so the GPU
    /// benchmark's overdraw ratio shows what the pre-pass saves.
    pub fn overlap() -> Scene {
        let mut s = Self::spheres();
        for (i, sp) in s.spheres.iter_mut().enumerate() {
            let (row, col) = (i / 8, i % 8);
            sp.radius = 0.7;
            sp.center.z = ((row + col) % 4) as f32 * 0.6;
        }
        s.spheres.sort_by(|a, b| a.center.z.total_cmp(&b.center.z));
        s
    }

    /// The lecture's masks and layers: top row roughness from masks (stripes,
    /// checker, gradient) on copper and blue plastic; bottom row the layered
    /// material — clear coat F0 0.04 over red plastic and gold, without and
    /// with a striped semi-transparent white layer.
    pub fn layered() -> Scene {
        let mut materials = Vec::new();
        let mut m = Preset::Copper.material(0.5);
        m.roughness_mask = Some(Mask::Stripes { count: 8 });
        materials.push(("copper-stripes".to_string(), m));
        let mut m = Preset::BluePlastic.material(0.5);
        m.roughness_mask = Some(Mask::Checker { count: 8 });
        materials.push(("blue-checker".to_string(), m));
        let mut m = Preset::Aluminium.material(0.6);
        m.roughness_mask = Some(Mask::Gradient);
        materials.push(("aluminium-gradient".to_string(), m));
        let mut m = Preset::RedPlastic.material(0.4);
        m.clearcoat = 1.0;
        materials.push(("red-coated".to_string(), m));
        let mut m = Preset::RedPlastic.material(0.4);
        m.clearcoat = 1.0;
        m.clearcoat_mask = Some(Mask::Stripes { count: 8 });
        m.clearcoat_white = 0.5;
        materials.push(("red-coated-white".to_string(), m));
        let mut m = Preset::Gold.material(0.3);
        m.clearcoat = 1.0;
        m.clearcoat_mask = Some(Mask::Checker { count: 8 });
        m.clearcoat_white = 0.5;
        materials.push(("gold-coated-white".to_string(), m));
        let spheres = (0..6)
            .map(|i| Sphere {
                center: Vec3::new((i % 3) as f32 * 1.1 - 1.1, if i < 3 { 0.55 } else { -0.55 }, 0.0),
                radius: 0.5,
                material: i,
            })
            .collect();
        let camera = Camera {
            position: Vec3::new(0.0, 0.0, 8.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 20.0,
        };
        Self::builtin_scene(camera, (960, 640), spheres, materials)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_name_the_nearest_sphere() {
        // The overlap scene: 64 spheres of radius 0.7 on a unit grid, so rays
        // cross several. Through each centre (from the camera) the hit is the
        // sphere with the smallest t of all spheres' own intersections, and
        // its record names that sphere and its material.
        let scene = Scene::overlap();
        let o = scene.camera.position;
        for s in &scene.spheres {
            let d = (s.center - o).normalize();
            let hit = scene.intersect(o, d).expect("a centre is on a sphere");
            let (t, i) = scene
                .spheres
                .iter()
                .enumerate()
                .filter_map(|(i, s)| s.intersect(o, d, RAY_T_MIN).map(|t| (t, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap();
            assert_eq!((hit.t, hit.sphere()), (t, Some(i)));
            assert_eq!(hit.material, scene.spheres[i].material);
            assert!(((hit.position - scene.spheres[i].center).length() - 0.7).abs() < 1e-5);
            // Among the others only, another sphere (or none) is hit.
            let others = scene.intersect_among((0..scene.spheres.len()).filter(|&j| j != i), o, d);
            assert!(others.is_none_or(|h| h.sphere() != Some(i) && h.t >= t));
        }
        assert!(scene.intersect(o, -scene.camera.basis().forward).is_none());
    }
}
