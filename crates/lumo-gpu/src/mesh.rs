//! Sphere meshes for the rasteriser: one UV-sphere tessellation of the unit
//! sphere (positions = normals) drawn instanced, one instance per scene
//! sphere (centre, radius, material index).
//!
//! Facets: a ring of `segments` chords around a silhouette of radius R
//! pixels deviates from the circle by at most R (1 − cos(π/segments)); with
//! 256 segments that is 7.5·10⁻⁵ R, 0.04 px for a sphere filling a 1080p
//! frame (R = 540 px). Normals are interpolated and renormalised per
//! fragment, so the shading has no facets either. The cost is 2·256·127
//! triangles per sphere (65k; 4.2M for the 64-sphere test scene) — cheap on
//! a GPU, the dominant vertex cost on lavapipe, where 128×64 would do below
//! 512² (0.15 px at R = 256 px).
//!
//! UVs follow lumo-core's `Sphere::uv`: u = 0.5 + atan2(n.x, n.z)/(2π),
//! v = acos(n.y)/π. The seam (u = 0 = 1, at −Z) has duplicated vertices so
//! that u does not wrap inside a triangle.

use bytemuck::{Pod, Zeroable};
use lumo_core::scene::Scene;
use std::f32::consts::{PI, TAU};

/// Default longitudinal segments (around +Y).
pub const SEGMENTS: u32 = 256;
/// Default latitudinal rings (pole to pole).
pub const RINGS: u32 = 128;

/// A vertex of the unit sphere: position (= normal) and UV.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SphereVertex {
    pub position: [f32; 3],
    pub uv: [f32; 2],
}

/// One sphere instance: centre, radius, material index.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SphereInstance {
    pub center: [f32; 3],
    pub radius: f32,
    pub material: u32,
}

/// A tessellated unit sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereMesh {
    pub vertices: Vec<SphereVertex>,
    pub indices: Vec<u32>,
}

impl SphereMesh {
    /// `segments` ≥ 3 around +Y, `rings` ≥ 2 from +Y (v = 0) to −Y (v = 1).
    /// Triangles are counter-clockwise seen from outside.
    pub fn uv_sphere(segments: u32, rings: u32) -> SphereMesh {
        let (segments, rings) = (segments.max(3), rings.max(2));
        let mut vertices = Vec::with_capacity(((segments + 1) * (rings + 1)) as usize);
        for j in 0..=rings {
            let v = j as f32 / rings as f32;
            let theta = v * PI;
            let (st, ct) = theta.sin_cos();
            for i in 0..=segments {
                let u = i as f32 / segments as f32;
                // u = 0.5 + atan2(x, z)/(2π) ⇔ φ = atan2(x, z) = 2π(u − ½).
                let phi = TAU * (u - 0.5);
                let (sp, cp) = phi.sin_cos();
                let (x, y, z) = if j == 0 {
                    (0.0, 1.0, 0.0)
                } else if j == rings {
                    (0.0, -1.0, 0.0)
                } else {
                    (st * sp, ct, st * cp)
                };
                vertices.push(SphereVertex {
                    position: [x, y, z],
                    uv: [u, v],
                });
            }
        }
        let row = segments + 1;
        let mut indices = Vec::with_capacity((6 * segments * rings) as usize);
        for j in 0..rings {
            for i in 0..segments {
                let a = j * row + i; // (u, v)
                let b = a + 1; // (u + du, v)
                let c = a + row; // (u, v + dv)
                let d = c + 1;
                // Seen from outside, u grows to the right and v downwards, so
                // a, c, b and b, c, d are counter-clockwise (front faces).
                // The pole rows keep one triangle per quad.
                if j != 0 {
                    indices.extend_from_slice(&[a, c, b]);
                }
                if j != rings - 1 {
                    indices.extend_from_slice(&[b, c, d]);
                }
            }
        }
        SphereMesh { vertices, indices }
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// One instance per scene sphere, in scene order.
pub fn instances(scene: &Scene) -> Vec<SphereInstance> {
    scene
        .spheres
        .iter()
        .map(|s| SphereInstance {
            center: s.center.to_array(),
            radius: s.radius,
            material: s.material as u32,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::glam::Vec3;

    #[test]
    fn uv_sphere_is_a_unit_sphere_with_lumos_uvs_and_outward_winding() {
        let m = SphereMesh::uv_sphere(16, 8);
        assert_eq!(m.triangle_count(), 2 * 16 * 7);
        for v in &m.vertices {
            let p = Vec3::from_array(v.position);
            assert!((p.length() - 1.0).abs() < 1e-6);
            let uv = lumo_core::scene::Sphere::uv(p);
            // Away from the poles and the seam, the vertex UV is Sphere::uv.
            if p.y.abs() < 0.999 && v.uv[0] > 1e-3 && v.uv[0] < 1.0 - 1e-3 {
                assert!((uv.x - v.uv[0]).abs() < 1e-3, "{p} {uv} {:?}", v.uv);
                assert!((uv.y - v.uv[1]).abs() < 1e-3, "{p} {uv} {:?}", v.uv);
            }
        }
        for t in m.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(m.vertices[t[k] as usize].position));
            let n = (b - a).cross(c - a);
            assert!(n.length() > 0.0, "degenerate triangle");
            assert!(n.dot(a + b + c) > 0.0, "inward-facing triangle");
        }
    }
}
