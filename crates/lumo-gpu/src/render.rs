//! Headless GPU rendering of a lumo [`Scene`] with the lecture's mc
//! estimator: the CPU renderer's image, rasterised. The passes live in
//! [`crate::renderer`]; this module holds what they share with the host:
//! the shader composition, the `Globals` uniform, the material and mask
//! buffers, the view-projection, and one-shot helpers ([`render_mc`],
//! [`render_progressive`]).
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
//!   fragment, as lumo-cpu (estimate::punctual, unoccluded like the IBL);
//! - thin-lens depth of field is a CPU feature (refused here).

use crate::environment::GpuEnvironment;
use crate::mesh;
use crate::renderer::{RenderOptions, Renderer};
use crate::shaders::{self, Module};
use crate::types::GpuLight;
use crate::{GpuContext, GpuError, GpuSurfacePoint};
use bytemuck::{Pod, Zeroable};
use lumo_core::estimate::mc::McOptions;
use lumo_core::glam::{Mat4, Vec2};
use lumo_core::image::Image;
use lumo_core::mask::Mask;
use lumo_core::material::Material;
use lumo_core::scene::Scene;

/// The render pass's shader: the library modules it needs, then
/// shaders/render/mc.wgsl.
pub fn mc_shader_source() -> String {
    let mut s = shaders::compose(&[
        Module::Mc,
        Module::Environment,
        Module::EnvironmentEquirect,
        Module::Prefiltered,
    ]);
    s.push_str("\n// ---- shaders/render/mc.wgsl ----\n");
    s.push_str(include_str!("../shaders/render/mc.wgsl"));
    s.push_str("\n// ---- shaders/render/reference.wgsl ----\n");
    s.push_str(include_str!("../shaders/render/reference.wgsl"));
    s
}

/// `Globals` of shaders/render/mc.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RenderGlobals {
    pub view_proj: [[f32; 4]; 4],
    pub cam_pos: [f32; 3],
    pub width: f32,
    pub cam_forward: [f32; 3],
    pub height: f32,
    pub cam_right: [f32; 3],
    pub tan_half_v: f32,
    pub cam_up: [f32; 3],
    pub aspect: f32,
    pub cos_rot: f32,
    pub sin_rot: f32,
    pub intensity: f32,
    pub omega_p: f32,
    pub diffuse_samples: u32,
    pub specular_samples: u32,
    pub cosine: u32,
    pub filtered: u32,
    pub seed: u32,
    pub _pad0: u32,
    /// Sub-pixel offset of this frame's sample from the pixel centre.
    pub jitter: [f32; 2],
    pub acc_weight: f32,
    pub light_count: u32,
    pub mesh_scale: f32,
    /// 0 mc, 1 reference, 2 prefiltered (`renderer::Shading`).
    pub shading: u32,
    pub env_width: u32,
    pub env_height: u32,
    pub env_uv_scale: f32,
    pub env_texels_offset: u32,
    pub env_weights_offset: u32,
    pub env_conditional_offset: u32,
    pub env_marginal_offset: u32,
    pub _pad1: u32,
}

/// The pinhole camera's view-projection (wgpu clip space, depth in [0, 1]):
/// vertical field of view `vfov`, aspect W/H, right = cross(forward, up) —
/// the frame of `Camera::rays`. Near and far planes bracket the spheres.
pub fn view_projection(scene: &Scene) -> Mat4 {
    let cam = &scene.camera;
    let view = Mat4::look_at_rh(cam.position, cam.target, cam.up);
    let forward = (cam.target - cam.position).normalize();
    let (mut near, mut far) = (f32::INFINITY, 0.0f32);
    for s in &scene.spheres {
        let z = (s.center - cam.position).dot(forward);
        near = near.min(z - s.radius);
        far = far.max(z + s.radius);
    }
    let far = if far > 0.0 { far * 1.01 } else { 1.0 };
    let near = near.clamp(far * 1e-4, far * 0.5).max(1e-4);
    let aspect = scene.width as f32 / scene.height as f32;
    Mat4::perspective_rh(cam.vfov_deg.to_radians(), aspect, near * 0.99, far) * view
}

/// The uniforms of a frame at the pixel centre (jitter 0) for an
/// environment cube of `env_size`² texels per face.
pub fn globals(
    scene: &Scene,
    env_size: u32,
    rotation_deg: f32,
    intensity: f32,
    opts: &McOptions,
    seed: u32,
) -> RenderGlobals {
    let cam = &scene.camera;
    let forward = (cam.target - cam.position).normalize();
    let right = forward.cross(cam.up).normalize();
    let up = right.cross(forward);
    let r = rotation_deg.to_radians();
    let n = env_size as f32;
    RenderGlobals {
        view_proj: view_projection(scene).to_cols_array_2d(),
        cam_pos: cam.position.to_array(),
        width: scene.width as f32,
        cam_forward: forward.to_array(),
        height: scene.height as f32,
        cam_right: right.to_array(),
        tan_half_v: (cam.vfov_deg.to_radians() * 0.5).tan(),
        cam_up: up.to_array(),
        aspect: scene.width as f32 / scene.height as f32,
        cos_rot: r.cos(),
        sin_rot: r.sin(),
        intensity,
        // CubeMap::texel_solid_angle.
        omega_p: 4.0 * std::f32::consts::PI / (6.0 * n * n),
        diffuse_samples: opts.diffuse_samples,
        specular_samples: opts.specular_samples,
        cosine: opts.cosine_diffuse as u32,
        filtered: opts.filtered as u32,
        seed,
        _pad0: 0,
        jitter: [0.0; 2],
        acc_weight: 1.0,
        light_count: scene.lights.len() as u32,
        mesh_scale: 1.0,
        shading: 0,
        env_width: 0,
        env_height: 0,
        env_uv_scale: 0.0,
        env_texels_offset: 0,
        env_weights_offset: 0,
        env_conditional_offset: 0,
        env_marginal_offset: 0,
        _pad1: 0,
    }
}

/// `MaterialMasks` of shaders/render/mc.wgsl: a material's procedural
/// masks (kind tags `MASK_*`: 0 none, 1 constant, 2 stripes, 3 checker,
/// 4 gradient) and the unmasked values they scale.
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

/// `MASK_IMAGE` of shaders/render/mc.wgsl.
pub const MASK_IMAGE: u32 = 5;

/// (kind tag, parameter) of a mask; image masks are appended to `texels`
/// (header: width and height as u32 bits, then the values) and the
/// parameter is the header's index as f32 bits.
fn mask_tag(mask: &Option<Mask>, texels: &mut Vec<f32>) -> (u32, f32) {
    match mask {
        None => (0, 0.0),
        Some(Mask::Constant(c)) => (1, *c),
        Some(Mask::Stripes { count }) => (2, *count as f32),
        Some(Mask::Checker { count }) => (3, *count as f32),
        Some(Mask::Gradient) => (4, 0.0),
        Some(Mask::Image(img)) => {
            let base = texels.len() as u32;
            texels.push(f32::from_bits(img.width as u32));
            texels.push(f32::from_bits(img.height as u32));
            texels.extend_from_slice(&img.values);
            (MASK_IMAGE, f32::from_bits(base))
        }
    }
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

/// The reference mode's `env_tables` (render/reference.wgsl): the
/// equirect's RGB texels, then the importance sampler's weights,
/// conditional CDFs and marginal CDF, and the Globals fields that locate
/// them. `None` when the tables exceed `max_bytes` (a storage binding's limit).
pub fn reference_tables(
    env: &lumo_core::environment::Environment,
    max_bytes: u64,
) -> Option<(Vec<f32>, [u32; 7], f32)> {
    let (w, h, weights, conditional, marginal, uv_scale) = env.sampler.tables();
    let img = env.equirect.image();
    if (img.width, img.height) != (w, h) {
        return None;
    }
    let total = 3 * w * h + weights.len() + conditional.len() + marginal.len();
    if (total as u64) * 4 > max_bytes || total >= u32::MAX as usize {
        return None;
    }
    let mut data = Vec::with_capacity(total);
    for p in &img.pixels {
        data.extend_from_slice(&p.to_array());
    }
    let weights_offset = data.len() as u32;
    data.extend_from_slice(weights);
    let conditional_offset = data.len() as u32;
    data.extend_from_slice(conditional);
    let marginal_offset = data.len() as u32;
    data.extend_from_slice(marginal);
    Some((
        data,
        [
            w as u32,
            h as u32,
            0,
            weights_offset,
            conditional_offset,
            marginal_offset,
            0,
        ],
        uv_scale,
    ))
}

/// The lights' storage buffer contents (at least one element).
pub fn light_data(scene: &Scene) -> Vec<GpuLight> {
    let mut v: Vec<GpuLight> = scene.lights.iter().map(GpuLight::from).collect();
    if v.is_empty() {
        v.push(GpuLight::zeroed());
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

/// Render `scene` lit by `env` with the mc estimator, one sample position
/// (the pixel centre) per pixel; `seed` picks the per-pixel rotations as
/// lumo-cpu's `RenderSettings::seed`. Depth pre-pass on.
pub fn render_mc(
    ctx: &GpuContext,
    scene: &Scene,
    env: &GpuEnvironment,
    opts: &McOptions,
    seed: u32,
) -> Result<Image, GpuError> {
    let (segments, rings) = mesh::tessellation_for(scene);
    render_mc_with_mesh(ctx, scene, env, opts, seed, segments, rings)
}

/// [`render_mc`] with a chosen tessellation (`segments` around, `rings` pole to pole).
pub fn render_mc_with_mesh(
    ctx: &GpuContext,
    scene: &Scene,
    env: &GpuEnvironment,
    opts: &McOptions,
    seed: u32,
    segments: u32,
    rings: u32,
) -> Result<Image, GpuError> {
    let options = RenderOptions {
        mc: *opts,
        progressive: false,
        prepass: true,
        seed,
    };
    let mut r = Renderer::with_mesh(ctx, scene, env, options, segments, rings)?;
    r.render_frame(ctx);
    r.read_image(ctx)
}

/// `frames` progressive frames (new rotations and sub-pixel positions each,
/// unfiltered lookups) averaged: converges to the reference as frames grow.
pub fn render_progressive(
    ctx: &GpuContext,
    scene: &Scene,
    env: &GpuEnvironment,
    opts: &McOptions,
    seed: u32,
    frames: u32,
    prepass: bool,
) -> Result<Image, GpuError> {
    let options = RenderOptions {
        mc: *opts,
        progressive: true,
        prepass,
        seed,
    };
    let mut r = Renderer::new(ctx, scene, env, options)?;
    for _ in 0..frames.max(1) {
        r.render_frame(ctx);
    }
    r.read_image(ctx)
}
