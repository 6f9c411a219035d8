//! Host-side twins of the WGSL structs that cross the CPU/GPU boundary.
//! `#[repr(C)]` + bytemuck; field order and padding are chosen so that the
//! C layout equals WGSL's (16-byte `vec3` alignment filled by a scalar), and
//! tests/layout.rs compares every offset and the size with naga's layouter.

use bytemuck::{Pod, Zeroable};
use lumo_core::brdf::{BrdfModel, Diffuse, Distribution, Shadowing};
use lumo_core::material::SurfacePoint;

/// `SurfacePoint` of shaders/material.wgsl: lumo-core's
/// [`SurfacePoint`] with the enum choices as the prelude's u32 tags.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSurfacePoint {
    pub base_color: [f32; 3],
    pub metallic: f32,
    pub f0: [f32; 3],
    pub roughness: f32,
    pub alpha: f32,
    pub specular: f32,
    pub clearcoat: f32,
    pub clearcoat_f0: f32,
    pub white: f32,
    pub distribution: u32,
    pub shadowing: u32,
    pub diffuse: u32,
}

impl From<&SurfacePoint> for GpuSurfacePoint {
    fn from(sp: &SurfacePoint) -> Self {
        GpuSurfacePoint {
            base_color: sp.base_color.to_array(),
            metallic: sp.metallic,
            f0: sp.f0.to_array(),
            roughness: sp.roughness,
            alpha: sp.alpha,
            specular: sp.specular,
            clearcoat: sp.clearcoat,
            clearcoat_f0: sp.clearcoat_f0,
            white: sp.white,
            distribution: distribution_tag(sp.distribution),
            shadowing: shadowing_tag(sp.shadowing),
            diffuse: diffuse_tag(sp.diffuse),
        }
    }
}

/// The u32 tag of a [`Distribution`] in WGSL (`DISTRIBUTION_*`).
pub fn distribution_tag(d: Distribution) -> u32 {
    d as u32
}

/// The u32 tag of a [`Shadowing`] in WGSL (`SHADOWING_*`).
pub fn shadowing_tag(s: Shadowing) -> u32 {
    s as u32
}

/// The u32 tag of a [`Diffuse`] lobe in WGSL (`DIFFUSE_*`).
pub fn diffuse_tag(d: Diffuse) -> u32 {
    d as u32
}

/// The u32 tag of a [`BrdfModel`] in WGSL (`BRDF_MODEL_*`).
pub fn brdf_model_tag(m: BrdfModel) -> u32 {
    m as u32
}
