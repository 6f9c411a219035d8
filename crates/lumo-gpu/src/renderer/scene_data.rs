//! What the shading pass reads of the scene, packed for the GPU: the
//! `Globals` uniform (camera, environment rotation, sample counts, the
//! estimator), the materials and their masks, the lights, the reference
//! mode's environment tables, and what the GPU renderer cannot draw.
//!
//! Differences from lumo-cpu, by design:
//! - one frame samples each pixel at its centre (lumo-cpu averages
//!   stratified sub-pixel positions, a box filter); progressive frames
//!   move the sample inside the pixel and converge to the same box filter;
//! - lod-0 lookups (background, coat mirror, unfiltered samples) read the
//!   Rgba16Float cube's level 0, lumo-cpu the bilinear equirect;
//! - masks (constant, stripes, checker, gradient and images) are evaluated
//!   per fragment at `Sphere::uv` of the renormalised normal (the same
//!   fast atan2/acos twins; image masks bilinear as `MaskImage::bilinear`);
//! - punctual lights are shaded at the exact sphere point under each
//!   fragment, as lumo-cpu (estimate::punctual: unoccluded in the
//!   real-time modes, like their IBL; through shadow rays in the
//!   reference, whose samples and coat mirror are shadowed too — one
//!   bounce, `--bounces` > 1 is the CPU's);
//! - thin-lens depth of field is a CPU feature (refused here).

use crate::types::{self, GpuLight};
use crate::GpuSurfacePoint;
use bytemuck::{Pod, Zeroable};
use lumo_core::camera::CameraBasis;
use lumo_core::environment::cube::mean_texel_solid_angle;
use lumo_core::glam::{Mat4, Vec2, Vec3};
use lumo_core::mask::Mask;
use lumo_core::material::Material;
use lumo_core::scene::Scene;

/// `CameraRays` of shaders/camera.wgsl: lumo-core's
/// [`CameraRays`](lumo_core::camera::CameraRays) for one image size.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCameraRays {
    pub forward: [f32; 3],
    pub width: f32,
    pub right: [f32; 3],
    pub height: f32,
    pub up: [f32; 3],
    pub tan_half_v: f32,
    pub aspect: f32,
    pub _pad: [f32; 3],
}

impl GpuCameraRays {
    /// The scene camera's rays at the scene's image size.
    pub fn of(scene: &Scene) -> GpuCameraRays {
        let CameraBasis { forward, right, up } = scene.camera.basis();
        GpuCameraRays {
            forward: forward.to_array(),
            width: scene.width as f32,
            right: right.to_array(),
            height: scene.height as f32,
            up: up.to_array(),
            tan_half_v: scene.camera.tan_half_vfov(),
            aspect: scene.width as f32 / scene.height as f32,
            _pad: [0.0; 3],
        }
    }
}

/// `EnvTables` of shaders/environment/importance.wgsl: where the reference
/// mode's tables lie in `env_tables` (all zero when the mode is off).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuEnvTables {
    pub width: u32,
    pub height: u32,
    /// 1 / ∫∫ N du dv of the bilinear node values (0: a black map).
    pub uv_scale: f32,
    pub texels_offset: u32,
    pub nodes_offset: u32,
    pub conditional_offset: u32,
    pub marginal_offset: u32,
    /// 1: the equirect is the ground truth (lod-0 lookups read it); 0: the
    /// cube's level 0 is (a KTX2 environment).
    pub equirect_truth: u32,
}

/// `Globals` of shaders/render/shade.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RenderGlobals {
    pub view_proj: [[f32; 4]; 4],
    pub camera: GpuCameraRays,
    pub cam_pos: [f32; 3],
    pub cos_rot: f32,
    pub sin_rot: f32,
    pub intensity: f32,
    pub omega_p: f32,
    /// `ESTIMATOR_*` ([`types::estimator_tag`]).
    pub estimator: u32,
    pub diffuse_samples: u32,
    pub specular_samples: u32,
    pub env_samples: u32,
    pub brdf_samples: u32,
    pub cosine: u32,
    pub filtered: u32,
    pub seed: u32,
    pub light_count: u32,
    /// Sub-pixel offset of this frame's sample from the pixel centre.
    pub jitter: [f32; 2],
    pub acc_weight: f32,
    pub mesh_scale: f32,
    /// Spheres in the `spheres` buffer ([`sphere_data`]).
    pub sphere_count: u32,
    /// lumo-cpu's mc sample plan (`RenderOptions::subpixel_plan`): this
    /// frame's sample index k and the plan's N; N = 0 shades whole sets.
    pub plan_index: u32,
    pub plan_count: u32,
    pub _pad: u32,
    pub env: GpuEnvTables,
}

/// The pinhole camera's view-projection (wgpu clip space, depth in [0, 1]):
/// vertical field of view `vfov`, aspect W/H, right = cross(forward, up) —
/// the frame of `Camera::rays`. Near and far planes bracket the spheres and
/// the meshes' bounding boxes.
pub fn view_projection(scene: &Scene) -> Mat4 {
    let cam = &scene.camera;
    let view = lumo_core::glam::camera::rh::view::look_at_mat4(cam.position, cam.target, cam.up);
    let (mut near, mut far) = (f32::INFINITY, 0.0f32);
    for s in &scene.spheres {
        let z = cam.depth(s.center);
        near = near.min(z - s.radius);
        far = far.max(z + s.radius);
    }
    for m in &scene.meshes {
        let (lo, hi) = m.bounds();
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let z = cam.depth(corner);
            near = near.min(z);
            far = far.max(z);
        }
    }
    let far = if far > 0.0 { far * 1.01 } else { 1.0 };
    let near = near.clamp(far * 1e-4, far * 0.5).max(1e-4);
    let aspect = scene.width as f32 / scene.height as f32;
    // wgpu clip space: right-handed view, depth in [0, 1], y up (DirectX's).
    lumo_core::glam::camera::rh::proj::directx::perspective(cam.vfov_deg.to_radians(), aspect, near * 0.99, far) * view
}

/// The uniforms of a frame at the pixel centre (jitter 0) for an
/// environment cube of `env_size`² texels per face; the estimator's tag,
/// sample counts and tables are the caller's to fill in.
pub fn globals(scene: &Scene, env_size: u32, rotation_deg: f32, intensity: f32, seed: u32) -> RenderGlobals {
    let r = rotation_deg.to_radians();
    RenderGlobals {
        view_proj: view_projection(scene).to_cols_array_2d(),
        camera: GpuCameraRays::of(scene),
        cam_pos: scene.camera.position.to_array(),
        cos_rot: r.cos(),
        sin_rot: r.sin(),
        intensity,
        omega_p: mean_texel_solid_angle(env_size as usize),
        seed,
        acc_weight: 1.0,
        light_count: scene.lights.len() as u32,
        sphere_count: scene.spheres.len() as u32,
        mesh_scale: 1.0,
        ..RenderGlobals::default()
    }
}

/// `MaterialMasks` of shaders/render/shade.wgsl: a material's masks (kind
/// tags `MASK_*` of [`types`]) and the unmasked values they scale.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterialMasks {
    pub roughness: f32,
    pub clearcoat_white: f32,
    pub roughness_kind: u32,
    pub roughness_param: f32,
    pub coat_kind: u32,
    pub coat_param: f32,
    pub _pad: [u32; 2],
}

/// (kind tag, parameter) of a mask; image masks are appended to `texels`
/// (header: width and height as u32 bits, then the values) and the
/// parameter is the header's index as f32 bits.
fn mask_tag(mask: &Option<Mask>, texels: &mut Vec<f32>) -> (u32, f32) {
    let kind = types::mask_kind_tag(mask.as_ref());
    let param = match mask {
        None | Some(Mask::Gradient) => 0.0,
        Some(Mask::Constant(c)) => *c,
        Some(Mask::Stripes { count }) | Some(Mask::Checker { count }) => *count as f32,
        Some(Mask::Image(img)) => {
            let base = texels.len() as u32;
            texels.push(f32::from_bits(img.width as u32));
            texels.push(f32::from_bits(img.height as u32));
            texels.extend_from_slice(&img.values);
            f32::from_bits(base)
        }
    };
    (kind, param)
}

impl GpuMaterialMasks {
    /// The material's masks; image texels are appended to `texels`.
    pub fn new(m: &Material, texels: &mut Vec<f32>) -> GpuMaterialMasks {
        let (roughness_kind, roughness_param) = mask_tag(&m.roughness_mask, texels);
        let (coat_kind, coat_param) = mask_tag(&m.clearcoat_mask, texels);
        GpuMaterialMasks {
            roughness: m.roughness,
            clearcoat_white: m.clearcoat_white,
            roughness_kind,
            roughness_param,
            coat_kind,
            coat_param,
            _pad: [0; 2],
        }
    }
}

/// The storage buffers of the shading pass: unmasked surface points, masks
/// and image-mask texels (each at least one element: WebGPU has no empty
/// bindings).
pub fn material_data(scene: &Scene) -> (Vec<GpuSurfacePoint>, Vec<GpuMaterialMasks>, Vec<f32>) {
    let mut texels = Vec::new();
    let mut mats = Vec::new();
    let mut masks = Vec::new();
    for (_, m) in &scene.materials {
        mats.push(GpuSurfacePoint::from(&m.at(Vec2::ZERO, scene.brdf)));
        masks.push(GpuMaterialMasks::new(m, &mut texels));
    }
    if mats.is_empty() {
        mats.push(GpuSurfacePoint::default());
        masks.push(GpuMaterialMasks::default());
    }
    if texels.is_empty() {
        texels.push(0.0);
    }
    (mats, masks, texels)
}

/// The reference mode's `env_tables` (environment/importance.wgsl): the
/// equirect's RGB texels, then the importance sampler's bilinear nodes,
/// conditional CDFs and marginal CDF, and the record that locates them.
/// `None` when the tables exceed `max_bytes` (a storage binding's limit).
pub fn reference_tables(env: &lumo_core::environment::Environment, max_bytes: u64) -> Option<(Vec<f32>, GpuEnvTables)> {
    let t = env.sampler.tables();
    let (w, h) = (t.width, t.height);
    let img = env.equirect.image();
    if (img.width, img.height) != (w, h) {
        return None;
    }
    let total = 3 * w * h + t.nodes.len() + t.conditional_cdf.len() + t.marginal_cdf.len();
    if (total as u64) * 4 > max_bytes || total >= u32::MAX as usize {
        return None;
    }
    let mut data = Vec::with_capacity(total);
    for p in &img.pixels {
        data.extend_from_slice(&p.to_array());
    }
    let nodes_offset = data.len() as u32;
    data.extend_from_slice(t.nodes);
    let conditional_offset = data.len() as u32;
    data.extend_from_slice(t.conditional_cdf);
    let marginal_offset = data.len() as u32;
    data.extend_from_slice(t.marginal_cdf);
    let tables = GpuEnvTables {
        width: w as u32,
        height: h as u32,
        uv_scale: t.uv_scale,
        texels_offset: 0,
        nodes_offset,
        conditional_offset,
        marginal_offset,
        equirect_truth: 1,
    };
    Some((data, tables))
}

/// The lights' storage buffer contents (at least one element).
pub fn light_data(scene: &Scene) -> Vec<GpuLight> {
    let mut v: Vec<GpuLight> = scene.lights.iter().map(GpuLight::from).collect();
    if v.is_empty() {
        v.push(GpuLight::zeroed());
    }
    v
}

/// The spheres' storage buffer contents: (centre, radius) in scene order,
/// at least one element (a zero one when there are none, never read:
/// `Globals::sphere_count` bounds the loop).
pub fn sphere_data(scene: &Scene) -> Vec<[f32; 4]> {
    let mut v: Vec<[f32; 4]> = scene
        .spheres
        .iter()
        .map(|s| [s.center.x, s.center.y, s.center.z, s.radius])
        .collect();
    if v.is_empty() {
        v.push([0.0; 4]);
    }
    v
}

/// Why the GPU renderer cannot draw a scene, if it cannot.
pub fn unsupported(scene: &Scene) -> Option<String> {
    if scene.lens.is_some() {
        return Some("depth of field is a CPU renderer feature (use --device cpu)".into());
    }
    let texels: usize = scene
        .materials
        .iter()
        .flat_map(|(_, m)| [&m.roughness_mask, &m.clearcoat_mask])
        .map(|mask| match mask {
            Some(Mask::Image(img)) => img.values.len() + 2,
            _ => 0,
        })
        .sum();
    if texels >= u32::MAX as usize / 4 {
        return Some("the mask images are too large for a GPU buffer".into());
    }
    None
}
