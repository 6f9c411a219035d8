//! Headless GPU rendering of a lumo [`Scene`] with the lecture's mc
//! estimator: the CPU renderer's image, rasterised.
//!
//! One render pass into an Rgba32Float colour target with a Depth32Float
//! depth buffer: a full-screen background (each pixel's camera ray through
//! its centre, the environment cube at lod 0), then the spheres as instanced
//! UV-sphere meshes ([`crate::mesh`]) whose fragment shader runs the mc
//! estimator of shaders/estimate/mc.wgsl (see shaders/render/mc.wgsl). The
//! target is read back into an [`Image`], rows top first.
//!
//! Differences from lumo-cpu, by design of this first slice:
//! - one sample position per pixel (its centre); lumo-cpu averages
//!   stratified sub-pixel positions (box filter), so silhouettes alias here;
//! - lod-0 lookups (background, coat mirror, unfiltered samples) read the
//!   Rgba16Float cube's level 0, lumo-cpu the bilinear equirect;
//! - procedural masks (constant, stripes, checker, gradient) are evaluated
//!   per fragment at `Sphere::uv` of the renormalised normal (the same
//!   fast atan2/acos twins); image masks are not yet uploaded, and
//!   [`render_mc`] refuses them rather than render them wrongly;
//! - punctual lights and thin-lens depth of field are not drawn (refused).

use crate::environment::GpuEnvironment;
use crate::mesh::{self, SphereInstance, SphereMesh, SphereVertex};
use crate::shaders::{self, Module};
use crate::{GpuContext, GpuError, GpuSurfacePoint};
use bytemuck::{Pod, Zeroable};
use lumo_core::estimate::mc::McOptions;
use lumo_core::glam::{Mat4, Vec2, Vec3};
use lumo_core::image::Image;
use lumo_core::mask::Mask;
use lumo_core::material::Material;
use lumo_core::scene::Scene;
use wgpu::util::DeviceExt;

/// The render pass's shader: the library modules it needs, then
/// shaders/render/mc.wgsl.
pub fn mc_shader_source() -> String {
    let mut s = shaders::compose(&[Module::Mc, Module::Environment]);
    s.push_str("\n// ---- shaders/render/mc.wgsl ----\n");
    s.push_str(include_str!("../shaders/render/mc.wgsl"));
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
    pub _pad: [u32; 3],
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

fn globals(scene: &Scene, env: &GpuEnvironment, opts: &McOptions, seed: u32) -> RenderGlobals {
    let cam = &scene.camera;
    let forward = (cam.target - cam.position).normalize();
    let right = forward.cross(cam.up).normalize();
    let up = right.cross(forward);
    let r = env.rotation_deg.to_radians();
    let n = env.size as f32;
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
        intensity: env.intensity,
        // CubeMap::texel_solid_angle.
        omega_p: 4.0 * std::f32::consts::PI / (6.0 * n * n),
        diffuse_samples: opts.diffuse_samples,
        specular_samples: opts.specular_samples,
        cosine: opts.cosine_diffuse as u32,
        filtered: opts.filtered as u32,
        seed,
        _pad: [0; 3],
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

/// (kind tag, parameter) of a mask; `None` for image masks (not on the GPU yet).
fn mask_tag(mask: &Option<Mask>) -> Option<(u32, f32)> {
    Some(match mask {
        None => (0, 0.0),
        Some(Mask::Constant(c)) => (1, *c),
        Some(Mask::Stripes { count }) => (2, *count as f32),
        Some(Mask::Checker { count }) => (3, *count as f32),
        Some(Mask::Gradient) => (4, 0.0),
        Some(Mask::Image(_)) => return None,
    })
}

impl GpuMaterialMasks {
    /// `None` when the material has an image mask.
    pub fn new(m: &Material) -> Option<GpuMaterialMasks> {
        let (roughness_kind, roughness_param) = mask_tag(&m.roughness_mask)?;
        let (coat_kind, coat_param) = mask_tag(&m.clearcoat_mask)?;
        Some(GpuMaterialMasks {
            roughness: m.roughness,
            clearcoat_white: m.clearcoat_white,
            roughness_kind,
            roughness_param,
            coat_kind,
            coat_param,
            _pad: [0; 2],
        })
    }
}

/// Why a scene cannot be rendered by this slice (image masks, lights, lens).
fn unsupported(scene: &Scene) -> Option<String> {
    if let Some((name, _)) = scene.materials.iter().find(|(_, m)| GpuMaterialMasks::new(m).is_none()) {
        return Some(format!(
            "material '{name}' has an image mask (not yet supported by the GPU renderer)"
        ));
    }
    if !scene.lights.is_empty() {
        return Some("punctual lights are not yet supported by the GPU renderer".into());
    }
    if scene.lens.is_some() {
        return Some("depth of field is not supported by the GPU renderer".into());
    }
    None
}

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Render `scene` lit by `env` with the mc estimator, one sample position
/// (the pixel centre) per pixel; `seed` picks the per-pixel rotations as
/// lumo-cpu's `RenderSettings::seed`.
pub fn render_mc(
    ctx: &GpuContext,
    scene: &Scene,
    env: &GpuEnvironment,
    opts: &McOptions,
    seed: u32,
) -> Result<Image, GpuError> {
    render_mc_with_mesh(ctx, scene, env, opts, seed, mesh::SEGMENTS, mesh::RINGS)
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
    if let Some(why) = unsupported(scene) {
        // GpuError has no variant for this yet (context.rs is not this
        // slice's to change): the message carries the reason.
        return Err(GpuError::Render(why));
    }
    let (w, h) = (scene.width as u32, scene.height as u32);
    let device = &ctx.device;
    let source = mc_shader_source();
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("lumo render mc"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });

    // Bindings.
    let uniforms = globals(scene, env, opts, seed);
    let globals_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo render globals"),
        contents: bytemuck::bytes_of(&uniforms),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let mut mats: Vec<GpuSurfacePoint> = scene
        .materials
        .iter()
        .map(|(_, m)| GpuSurfacePoint::from(&m.at(Vec2::ZERO, scene.brdf)))
        .collect();
    if mats.is_empty() {
        mats.push(GpuSurfacePoint::default());
    }
    let mats_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo render materials"),
        contents: bytemuck::cast_slice(&mats),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let mut masks: Vec<GpuMaterialMasks> = scene
        .materials
        .iter()
        .map(|(_, m)| GpuMaterialMasks::new(m).expect("image masks refused above"))
        .collect();
    if masks.is_empty() {
        masks.push(GpuMaterialMasks::default());
    }
    let masks_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo render masks"),
        contents: bytemuck::cast_slice(&masks),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("lumo render"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::Cube,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 4,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("lumo render"),
        layout: &bgl,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: globals_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&env.view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(&env.sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: mats_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: masks_buf.as_entire_binding(),
            },
        ],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("lumo render"),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });

    let color_target = [Some(wgpu::ColorTargetState {
        format: COLOR_FORMAT,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })];
    let background = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("lumo background"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("background_vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("background_fs"),
            compilation_options: Default::default(),
            targets: &color_target,
        }),
        multiview_mask: None,
        cache: None,
    });
    let vertex_layouts = [
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SphereVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SphereInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![2 => Float32x4, 3 => Uint32],
        }),
    ];
    let spheres = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("lumo spheres mc"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("sphere_vs"),
            compilation_options: Default::default(),
            buffers: &vertex_layouts,
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("sphere_fs"),
            compilation_options: Default::default(),
            targets: &color_target,
        }),
        multiview_mask: None,
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Render(format!("render pipeline: {e}")));
    }

    // Geometry.
    let sphere = SphereMesh::uv_sphere(segments, rings);
    let vbuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo sphere vertices"),
        contents: bytemuck::cast_slice(&sphere.vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let ibuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo sphere indices"),
        contents: bytemuck::cast_slice(&sphere.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    let inst = mesh::instances(scene);
    let inst_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo sphere instances"),
        contents: if inst.is_empty() {
            &[0u8; std::mem::size_of::<SphereInstance>()]
        } else {
            bytemuck::cast_slice(&inst)
        },
        usage: wgpu::BufferUsages::VERTEX,
    });

    // Targets.
    let extent = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let color = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("lumo colour"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("lumo depth"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let color_view = color.create_view(&Default::default());
    let depth_view = depth.create_view(&Default::default());
    let row_bytes = w * 16;
    let padded = row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo readback"),
        size: padded as u64 * h as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });

    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("lumo render mc"),
    });
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lumo render mc"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &bind, &[]);
        pass.set_pipeline(&background);
        pass.draw(0..3, 0..1);
        if !inst.is_empty() {
            pass.set_pipeline(&spheres);
            pass.set_vertex_buffer(0, vbuf.slice(..));
            pass.set_vertex_buffer(1, inst_buf.slice(..));
            pass.set_index_buffer(ibuf.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..sphere.indices.len() as u32, 0, 0..inst.len() as u32);
        }
    }
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &color,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &read,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        extent,
    );
    ctx.queue.submit([enc.finish()]);
    read.map_async(wgpu::MapMode::Read, .., |r| r.expect("map the readback buffer"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Render(e.to_string()))?;
    let data = read.get_mapped_range(..).expect("mapped readback");
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for y in 0..h as usize {
        let row: &[f32] = bytemuck::cast_slice(&data[y * padded as usize..y * padded as usize + row_bytes as usize]);
        for x in 0..w as usize {
            pixels.push(Vec3::new(row[4 * x], row[4 * x + 1], row[4 * x + 2]));
        }
    }
    drop(data);
    read.unmap();
    Ok(Image::from_pixels(w as usize, h as usize, pixels).expect("w·h pixels"))
}
