//! The real-time renderer: pipelines built once, then frames.
//!
//! A frame is up to three passes (the lecture's "things we used"):
//! 1. **Depth pre-pass** (`RenderOptions::prepass`): the spheres, sorted
//!    front to back, into the depth buffer only — the fragment stage is
//!    just the ray-sphere coverage test (`sphere_depth_fs`), and sorting
//!    makes the depth test reject most occluded fragments early.
//!
//! The sphere meshes circumscribe the spheres (mesh::circumscribe_scale);
//! each fragment intersects its pixel's camera ray with the true sphere and
//! discards a miss, so coverage, hit points and normals are lumo-cpu's
//! ray-traced ones and the tessellation only bounds the depth error at
//! sphere-sphere intersections.
//! 2. **Shading**: the spheres with the mc estimator of
//!    shaders/render/mc.wgsl. After a pre-pass the depth compare is Equal
//!    with no depth writes, and `sphere_fs` carries
//!    `@early_depth_test(force)` where the adapter has
//!    `Features::SHADER_EARLY_DEPTH_TEST`: the test runs before the shader,
//!    so each covered pixel is shaded exactly once (tests/prepass.rs counts
//!    it with per-pixel atomic counters). Without a pre-pass the compare is
//!    Less with depth writes, spheres in scene order: every fragment that
//!    is nearer than what was drawn before it is shaded (overdraw).
//!    The background is drawn last at depth 1 with compare Equal, so it
//!    too shades only the pixels no sphere covers.
//! 3. **Accumulation**: the running mean of the frames so far into one of
//!    two Rgba32Float textures (ping-pong), shaders/render/accumulate.wgsl.
//!
//! Progressive mode gives every frame new per-pixel Cranley-Patterson
//! rotations (a new seed) and a new sub-pixel position (a shifted Halton
//! (2, 3) point: frame 0 is the pixel centre), and reads the environment
//! unfiltered (lod 0): the mc estimator is then unbiased and the mean
//! converges to the reference integral, box-filtered over the pixel as
//! lumo-cpu's. Filtered importance sampling is biased (Křivánek & Colbert
//! 2008 trade bias for noise), so averaging filtered frames would converge
//! to the filtered image, not the reference. Without progressive mode every
//! frame is the same image (the lecture's per-frame estimator).
//!
//! Per-frame values (seed, jitter, mean weight) travel in small staging
//! buffers copied into the uniform buffers inside the command encoder, so
//! several frames may be encoded before one submit.

use crate::environment::GpuEnvironment;
use crate::mesh::{self, SphereInstance, SphereMesh, SphereVertex};
use crate::render::{self, RenderGlobals};
use crate::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use lumo_core::estimate::mc::McOptions;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_core::sampling::{radical_inverse, radical_inverse_base2};
use lumo_core::scene::Scene;
use wgpu::util::DeviceExt;

/// How frames are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Sample counts, cosine/uniform diffuse, filtered lookups (ignored in
    /// progressive mode, which reads lod 0).
    pub mc: McOptions,
    /// Accumulate frames with new rotations and sub-pixel positions.
    pub progressive: bool,
    /// Depth pre-pass + Equal test + forced early depth test.
    pub prepass: bool,
    /// Seed of the per-pixel rotations (frame 0's; lumo-cpu's `seed`).
    pub seed: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            mc: McOptions::default(),
            progressive: false,
            prepass: true,
            seed: 0,
        }
    }
}

/// Measurements of the last frame; `None` where the adapter lacks the query.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// GPU time from the first pass's start to the accumulation's end.
    pub gpu_ms: Option<f64>,
    /// Fragment-shader invocations of the sphere shading draw: counted
    /// exactly by a [`Renderer::new_counting`] renderer, else the
    /// pipeline-statistics query (which may include helper invocations;
    /// llvmpipe counts rasterised fragments before the depth test, the same
    /// with and without the pre-pass).
    pub fragment_invocations: Option<u64>,
    /// Pixels covered by a sphere: all pixels less those the background
    /// shaded (occlusion query of the background draw).
    pub covered_pixels: Option<u64>,
    /// fragment_invocations / covered_pixels: 1 means no overdraw.
    pub overdraw: Option<f64>,
}

/// `Accumulate` of shaders/render/accumulate.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct AccumulateUniform {
    weight: f32,
    _pad: [f32; 3],
}

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Query slots.
const TS_BEGIN: u32 = 0;
const TS_END: u32 = 1;

/// The shading shader: render/mc.wgsl with the optional forced early depth
/// test and the optional per-pixel invocation counter (group 1).
pub fn shading_shader_source(early_depth_test: bool, count_invocations: bool) -> String {
    let mut s = render::mc_shader_source();
    if early_depth_test {
        s = s.replace(
            "@fragment\nfn sphere_fs(",
            "@fragment @early_depth_test(force)\nfn sphere_fs(",
        );
    }
    if count_invocations {
        s = s.replace(
            "    // @count-invocation\n",
            "    atomicAdd(&invocation_counts[u32(in.clip.y) * u32(globals.width) + u32(in.clip.x)], 1u);\n",
        );
        s.push_str("\n@group(1) @binding(0) var<storage, read_write> invocation_counts: array<atomic<u32>>;\n");
    }
    s
}

fn accumulate_source() -> &'static str {
    include_str!("../shaders/render/accumulate.wgsl")
}

/// The frame's sub-pixel offset from the pixel centre: Halton (2, 3) point k
/// shifted by ½ (a Cranley-Patterson rotation that keeps its
/// stratification), so that frame 0 samples the centre as render_mc does.
pub fn frame_jitter(k: u32) -> [f32; 2] {
    let shift = |x: f32| (x + 0.5).fract() - 0.5;
    [shift(radical_inverse_base2(k)), shift(radical_inverse::<3>(k))]
}

/// Frame k's rotation seed: frame 0 uses `seed` itself (so one frame equals
/// lumo-cpu's pattern at the pixel centre); later frames a Weyl step of the
/// golden ratio, decorrelated by `pixel_rotation`'s PCG hashes.
pub fn frame_seed(seed: u32, k: u32) -> u32 {
    seed.wrapping_add(k.wrapping_mul(0x9E37_79B9))
}

struct Pipelines {
    globals_layout: wgpu::BindGroupLayout,
    accumulate_layout: wgpu::BindGroupLayout,
    background: wgpu::RenderPipeline,
    depth_only: wgpu::RenderPipeline,
    shade_less: wgpu::RenderPipeline,
    shade_equal: wgpu::RenderPipeline,
    accumulate: wgpu::RenderPipeline,
    counts_layout: Option<wgpu::BindGroupLayout>,
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_2d_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

impl Pipelines {
    fn new(ctx: &GpuContext, count_invocations: bool) -> Result<Pipelines, GpuError> {
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let early = ctx.features.early_depth_test;
        let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lumo shading"),
            source: wgpu::ShaderSource::Wgsl(shading_shader_source(early, count_invocations).into()),
        });
        // The pre-pass and the no-pre-pass pipeline use the plain module:
        // forcing the early test there would change nothing (no side
        // effects) or, with the counter, hide the overdraw being measured.
        let plain_module = if early || count_invocations {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("lumo shading (plain)"),
                source: wgpu::ShaderSource::Wgsl(shading_shader_source(false, count_invocations).into()),
            })
        } else {
            shade_module.clone()
        };
        let acc_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lumo accumulate"),
            source: wgpu::ShaderSource::Wgsl(accumulate_source().into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lumo render"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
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
                storage_entry(3, true),
                storage_entry(4, true),
                storage_entry(5, true),
                storage_entry(6, true),
            ],
        });
        let counts_layout = count_invocations.then(|| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("lumo invocation counts"),
                entries: &[storage_entry(0, false)],
            })
        });
        let accumulate_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lumo accumulate"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_2d_entry(1),
                texture_2d_entry(2),
            ],
        });
        let layouts: Vec<Option<&wgpu::BindGroupLayout>> = match &counts_layout {
            Some(c) => vec![Some(&globals_layout), Some(c)],
            None => vec![Some(&globals_layout)],
        };
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lumo render"),
            bind_group_layouts: &layouts,
            immediate_size: 0,
        });
        let acc_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lumo accumulate"),
            bind_group_layouts: &[Some(&accumulate_layout)],
            immediate_size: 0,
        });
        let color_target = [Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let depth = |write: bool, compare: wgpu::CompareFunction| {
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: Default::default(),
                bias: Default::default(),
            })
        };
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
        let sphere_primitive = wgpu::PrimitiveState {
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        };
        let sphere =
            |label: &str, module: &wgpu::ShaderModule, depth_state: Option<wgpu::DepthStencilState>, shaded: bool| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some("sphere_vs"),
                        compilation_options: Default::default(),
                        buffers: &vertex_layouts,
                    },
                    primitive: sphere_primitive,
                    depth_stencil: depth_state,
                    multisample: Default::default(),
                    // The pre-pass's fragment stage writes no colour: only
                    // the ray-sphere coverage test (sphere_depth_fs).
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(if shaded { "sphere_fs" } else { "sphere_depth_fs" }),
                        compilation_options: Default::default(),
                        targets: if shaded { &color_target } else { &[] },
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
        let depth_only = sphere(
            "lumo depth pre-pass",
            &plain_module,
            depth(true, wgpu::CompareFunction::Less),
            false,
        );
        let shade_less = sphere(
            "lumo shading (no pre-pass)",
            &plain_module,
            depth(true, wgpu::CompareFunction::Less),
            true,
        );
        let shade_equal = sphere(
            "lumo shading (after the pre-pass)",
            &shade_module,
            depth(false, wgpu::CompareFunction::Equal),
            true,
        );
        let background = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lumo background"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &plain_module,
                entry_point: Some("background_vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: depth(false, wgpu::CompareFunction::Equal),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &plain_module,
                entry_point: Some("background_fs"),
                compilation_options: Default::default(),
                targets: &color_target,
            }),
            multiview_mask: None,
            cache: None,
        });
        let accumulate = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lumo accumulate"),
            layout: Some(&acc_layout),
            vertex: wgpu::VertexState {
                module: &acc_module,
                entry_point: Some("accumulate_vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &acc_module,
                entry_point: Some("accumulate_fs"),
                compilation_options: Default::default(),
                targets: &color_target,
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Render(format!("render pipelines: {e}")));
        }
        Ok(Pipelines {
            globals_layout,
            accumulate_layout,
            background,
            depth_only,
            shade_less,
            shade_equal,
            accumulate,
            counts_layout,
        })
    }
}

/// What the renderer keeps of the environment (the texture stays alive
/// through the view).
#[derive(Clone)]
struct EnvParts {
    view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    size: u32,
    rotation_deg: f32,
    intensity: f32,
}

impl EnvParts {
    fn of(env: &GpuEnvironment) -> EnvParts {
        EnvParts {
            view: env.view.clone(),
            sampler: env.sampler.clone(),
            size: env.size,
            rotation_deg: env.rotation_deg,
            intensity: env.intensity,
        }
    }
}

/// The scene's GPU data.
struct SceneData {
    base: RenderGlobals,
    globals: wgpu::Buffer,
    /// Instances in scene order (no pre-pass) and front to back (pre-pass).
    scene_order: wgpu::Buffer,
    front_to_back: wgpu::Buffer,
    count: u32,
    bind: wgpu::BindGroup,
}

fn scene_data(
    ctx: &GpuContext,
    pipelines: &Pipelines,
    scene: &Scene,
    env: &EnvParts,
    opts: &RenderOptions,
) -> SceneData {
    let device = &ctx.device;
    let mut mc = opts.mc;
    if opts.progressive {
        mc.filtered = false;
    }
    let base = render::globals(scene, env.size, env.rotation_deg, env.intensity, &mc, opts.seed);
    let globals = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo render globals"),
        contents: bytemuck::bytes_of(&base),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let (mats, masks, texels) = render::material_data(scene);
    let storage = |label: &str, bytes: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let materials = storage("lumo render materials", bytemuck::cast_slice(&mats));
    let masks = storage("lumo render masks", bytemuck::cast_slice(&masks));
    let texels = storage("lumo render mask texels", bytemuck::cast_slice(&texels));
    let lights = storage("lumo render lights", bytemuck::cast_slice(&render::light_data(scene)));
    let inst = mesh::instances(scene);
    let sorted = front_to_back(scene, &inst);
    let vertex = |label: &str, inst: &[SphereInstance]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: if inst.is_empty() {
                &[0u8; std::mem::size_of::<SphereInstance>()]
            } else {
                bytemuck::cast_slice(inst)
            },
            usage: wgpu::BufferUsages::VERTEX,
        })
    };
    let scene_order = vertex("lumo instances (scene order)", &inst);
    let front_to_back = vertex("lumo instances (front to back)", &sorted);
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("lumo render"),
        layout: &pipelines.globals_layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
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
                resource: materials.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: masks.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: texels.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: lights.as_entire_binding(),
            },
        ],
    });
    SceneData {
        base,
        globals,
        scene_order,
        front_to_back,
        count: inst.len() as u32,
        bind,
    }
}

/// Instances sorted by the view depth of their nearest point (z − r), the
/// pre-pass's front-to-back order.
pub fn front_to_back(scene: &Scene, inst: &[SphereInstance]) -> Vec<SphereInstance> {
    let cam = &scene.camera;
    let forward = (cam.target - cam.position).normalize_or_zero();
    let key = |i: &SphereInstance| (Vec3::from_array(i.center) - cam.position).dot(forward) - i.radius;
    let mut sorted = inst.to_vec();
    sorted.sort_by(|a, b| key(a).total_cmp(&key(b)));
    sorted
}

struct Targets {
    width: u32,
    height: u32,
    frame_view: wgpu::TextureView,
    means: [wgpu::Texture; 2],
    mean_views: [wgpu::TextureView; 2],
    depth_view: wgpu::TextureView,
    /// accumulate_binds[i] reads frame + means[i] (and writes means[1 − i]).
    accumulate_binds: [wgpu::BindGroup; 2],
    accumulate_uniform: wgpu::Buffer,
    counts: Option<(wgpu::Buffer, wgpu::BindGroup)>,
}

fn targets(ctx: &GpuContext, pipelines: &Pipelines, width: u32, height: u32) -> Targets {
    let device = &ctx.device;
    let extent = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let texture = |label: &str, format: wgpu::TextureFormat, usage: wgpu::TextureUsages| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let colour = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
    let frame = texture("lumo frame", COLOR_FORMAT, colour);
    let means = [
        texture("lumo mean 0", COLOR_FORMAT, colour | wgpu::TextureUsages::COPY_SRC),
        texture("lumo mean 1", COLOR_FORMAT, colour | wgpu::TextureUsages::COPY_SRC),
    ];
    let depth = texture("lumo depth", DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let frame_view = frame.create_view(&Default::default());
    let mean_views = [
        means[0].create_view(&Default::default()),
        means[1].create_view(&Default::default()),
    ];
    let accumulate_uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo accumulate uniform"),
        size: std::mem::size_of::<AccumulateUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = |mean: &wgpu::TextureView| {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lumo accumulate"),
            layout: &pipelines.accumulate_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: accumulate_uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&frame_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(mean),
                },
            ],
        })
    };
    let accumulate_binds = [bind(&mean_views[0]), bind(&mean_views[1])];
    let counts = pipelines.counts_layout.as_ref().map(|layout| {
        let buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo invocation counts"),
            size: (width as u64 * height as u64 * 4).max(4),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lumo invocation counts"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buf.as_entire_binding(),
            }],
        });
        (buf, bind)
    });
    Targets {
        width,
        height,
        frame_view,
        means,
        mean_views,
        depth_view: depth.create_view(&Default::default()),
        accumulate_binds,
        accumulate_uniform,
        counts,
    }
}

struct Queries {
    timestamps: Option<wgpu::QuerySet>,
    statistics: Option<wgpu::QuerySet>,
    occlusion: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// A frame has written the readback buffer since the last `stats`.
    pending: bool,
}

/// Offsets (bytes) in the resolve buffer: resolves need 256-byte alignment.
const RESOLVE_TS: u64 = 0;
const RESOLVE_STATS: u64 = 256;
const RESOLVE_OCCLUSION: u64 = 512;
const RESOLVE_BYTES: u64 = 768;

fn queries(ctx: &GpuContext) -> Queries {
    let device = &ctx.device;
    let timestamps = ctx.features.timestamp_query.then(|| {
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("lumo frame timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        })
    });
    let statistics = ctx.features.pipeline_statistics.then(|| {
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("lumo fragment invocations"),
            ty: wgpu::QueryType::PipelineStatistics(wgpu::PipelineStatisticsTypes::FRAGMENT_SHADER_INVOCATIONS),
            count: 1,
        })
    });
    let occlusion = device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("lumo background coverage"),
        ty: wgpu::QueryType::Occlusion,
        count: 1,
    });
    let resolve = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo query resolve"),
        size: RESOLVE_BYTES,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo query readback"),
        size: RESOLVE_BYTES,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    Queries {
        timestamps,
        statistics,
        occlusion,
        resolve,
        readback,
        pending: false,
    }
}

/// The real-time renderer of a scene under an environment.
pub struct Renderer {
    opts: RenderOptions,
    pipelines: Pipelines,
    scene: Scene,
    data: SceneData,
    env: EnvParts,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    targets: Targets,
    queries: Queries,
    frames: u32,
    /// Which of `targets.means` holds the latest mean.
    current: usize,
    tessellation: (u32, u32),
    /// Built by [`Renderer::with_mesh`]: keep its tessellation.
    fixed_mesh: bool,
}

impl Renderer {
    /// Pipelines, geometry and targets for `scene` (its size) under `env`.
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        env: &GpuEnvironment,
        opts: RenderOptions,
    ) -> Result<Renderer, GpuError> {
        let (segments, rings) = mesh::tessellation_for(scene);
        Self::build(ctx, scene, env, opts, false, segments, rings)
    }

    /// A renderer whose shading pass also counts fragment-shader invocations
    /// per pixel (an atomic add per invocation; helper invocations do not
    /// write). For the overdraw test and `lumo bench`, not for speed.
    pub fn new_counting(
        ctx: &GpuContext,
        scene: &Scene,
        env: &GpuEnvironment,
        opts: RenderOptions,
    ) -> Result<Renderer, GpuError> {
        let (segments, rings) = mesh::tessellation_for(scene);
        Self::build(ctx, scene, env, opts, true, segments, rings)
    }

    /// [`Renderer::new`] with a chosen tessellation (`segments` around, `rings` pole to pole).
    pub fn with_mesh(
        ctx: &GpuContext,
        scene: &Scene,
        env: &GpuEnvironment,
        opts: RenderOptions,
        segments: u32,
        rings: u32,
    ) -> Result<Renderer, GpuError> {
        let mut r = Self::build(ctx, scene, env, opts, false, segments, rings)?;
        r.fixed_mesh = true;
        Ok(r)
    }

    fn set_mesh(&mut self, ctx: &GpuContext, segments: u32, rings: u32) {
        let (v, i, n) = mesh_buffers(ctx, segments, rings);
        self.vertices = v;
        self.indices = i;
        self.index_count = n;
        self.tessellation = (segments, rings);
    }

    fn build(
        ctx: &GpuContext,
        scene: &Scene,
        env: &GpuEnvironment,
        opts: RenderOptions,
        count_invocations: bool,
        segments: u32,
        rings: u32,
    ) -> Result<Renderer, GpuError> {
        check(scene)?;
        let pipelines = Pipelines::new(ctx, count_invocations)?;
        let (vertices, indices, index_count) = mesh_buffers(ctx, segments, rings);
        let env = EnvParts::of(env);
        let data = scene_data(ctx, &pipelines, scene, &env, &opts);
        let targets = targets(ctx, &pipelines, scene.width as u32, scene.height as u32);
        let queries = queries(ctx);
        Ok(Renderer {
            opts,
            pipelines,
            scene: scene.clone(),
            data,
            env,
            vertices,
            indices,
            index_count,
            targets,
            queries,
            frames: 0,
            current: 0,
            tessellation: (segments, rings),
            fixed_mesh: false,
        })
    }

    /// A new scene (camera, materials, spheres, size): restarts accumulation.
    pub fn set_scene(&mut self, ctx: &GpuContext, scene: &Scene) -> Result<(), GpuError> {
        check(scene)?;
        self.scene = scene.clone();
        let (segments, rings) = mesh::tessellation_for(scene);
        if (segments, rings) != self.tessellation && !self.fixed_mesh {
            self.set_mesh(ctx, segments, rings);
        }
        let (w, h) = (scene.width as u32, scene.height as u32);
        if (w, h) != (self.targets.width, self.targets.height) {
            self.targets = targets(ctx, &self.pipelines, w, h);
        }
        self.rebuild(ctx);
        Ok(())
    }

    /// A new environment: restarts accumulation.
    pub fn set_environment(&mut self, ctx: &GpuContext, env: &GpuEnvironment) {
        self.env = EnvParts::of(env);
        self.rebuild(ctx);
    }

    /// New options: restarts accumulation.
    pub fn set_options(&mut self, ctx: &GpuContext, opts: RenderOptions) -> Result<(), GpuError> {
        self.opts = opts;
        self.rebuild(ctx);
        Ok(())
    }

    fn rebuild(&mut self, ctx: &GpuContext) {
        self.data = scene_data(ctx, &self.pipelines, &self.scene, &self.env, &self.opts);
        self.reset();
    }

    /// Forget the accumulated frames.
    pub fn reset(&mut self) {
        self.frames = 0;
    }

    pub fn options(&self) -> RenderOptions {
        self.opts
    }

    /// Frames accumulated so far.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Samples per pixel in the current mean: every progressive frame adds
    /// N_d + N_s; without progressive mode the frames are equal, so N_d + N_s.
    pub fn samples_per_pixel(&self) -> u64 {
        let per_frame = (self.opts.mc.diffuse_samples + self.opts.mc.specular_samples) as u64;
        if self.opts.progressive {
            per_frame * self.frames as u64
        } else if self.frames > 0 {
            per_frame
        } else {
            0
        }
    }

    /// The running mean (Rgba32Float, rows top first; alpha 1 where a
    /// sphere covers the pixel, 0 on the background).
    pub fn output_view(&self) -> &wgpu::TextureView {
        &self.targets.mean_views[self.current]
    }

    pub fn size(&self) -> (u32, u32) {
        (self.targets.width, self.targets.height)
    }

    /// Encode one frame: it joins the running mean when the encoder is
    /// submitted. Any number of frames may be encoded before a submit.
    pub fn encode_frame(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder) {
        let device = &ctx.device;
        let k = if self.opts.progressive { self.frames } else { 0 };
        let mut g = self.data.base;
        g.mesh_scale = mesh::circumscribe_scale(self.tessellation.0, self.tessellation.1);
        g.seed = frame_seed(self.opts.seed, k);
        g.jitter = if self.opts.progressive {
            frame_jitter(k)
        } else {
            [0.0; 2]
        };
        let staging = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo frame globals"),
            contents: bytemuck::bytes_of(&g),
            usage: wgpu::BufferUsages::COPY_SRC,
        });
        enc.copy_buffer_to_buffer(
            &staging,
            0,
            &self.data.globals,
            0,
            std::mem::size_of::<RenderGlobals>() as u64,
        );
        let acc = AccumulateUniform {
            weight: 1.0 / (self.frames as f32 + 1.0),
            _pad: [0.0; 3],
        };
        let staging = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo frame weight"),
            contents: bytemuck::bytes_of(&acc),
            usage: wgpu::BufferUsages::COPY_SRC,
        });
        enc.copy_buffer_to_buffer(
            &staging,
            0,
            &self.targets.accumulate_uniform,
            0,
            std::mem::size_of::<AccumulateUniform>() as u64,
        );
        if let Some((buf, _)) = &self.targets.counts {
            enc.clear_buffer(buf, 0, None);
        }

        let t = &self.targets;
        let q = &self.queries;
        let d = &self.data;
        let prepass = self.opts.prepass;
        let begin_ts = |first: bool| {
            q.timestamps
                .as_ref()
                .filter(|_| first)
                .map(|qs| wgpu::RenderPassTimestampWrites {
                    query_set: qs,
                    beginning_of_pass_write_index: Some(TS_BEGIN),
                    end_of_pass_write_index: None,
                })
        };
        if prepass {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lumo depth pre-pass"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: begin_ts(true),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if d.count > 0 {
                pass.set_pipeline(&self.pipelines.depth_only);
                pass.set_bind_group(0, &d.bind, &[]);
                if let Some((_, b)) = &t.counts {
                    pass.set_bind_group(1, b, &[]);
                }
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_vertex_buffer(1, d.front_to_back.slice(..));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.index_count, 0, 0..d.count);
            }
        }
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lumo shading"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &t.frame_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: if prepass {
                            wgpu::LoadOp::Load
                        } else {
                            wgpu::LoadOp::Clear(1.0)
                        },
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: begin_ts(!prepass),
                occlusion_query_set: Some(&q.occlusion),
                multiview_mask: None,
            });
            pass.set_bind_group(0, &d.bind, &[]);
            if let Some((_, b)) = &t.counts {
                pass.set_bind_group(1, b, &[]);
            }
            if let Some(qs) = &q.statistics {
                pass.begin_pipeline_statistics_query(qs, 0);
            }
            if d.count > 0 {
                pass.set_pipeline(if prepass {
                    &self.pipelines.shade_equal
                } else {
                    &self.pipelines.shade_less
                });
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_vertex_buffer(
                    1,
                    if prepass {
                        d.front_to_back.slice(..)
                    } else {
                        d.scene_order.slice(..)
                    },
                );
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.index_count, 0, 0..d.count);
            }
            if q.statistics.is_some() {
                pass.end_pipeline_statistics_query();
            }
            pass.begin_occlusion_query(0);
            pass.set_pipeline(&self.pipelines.background);
            pass.draw(0..3, 0..1);
            pass.end_occlusion_query();
        }
        {
            let next = 1 - self.current;
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lumo accumulate"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &t.mean_views[next],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: q.timestamps.as_ref().map(|qs| wgpu::RenderPassTimestampWrites {
                    query_set: qs,
                    beginning_of_pass_write_index: None,
                    end_of_pass_write_index: Some(TS_END),
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.accumulate);
            pass.set_bind_group(0, &t.accumulate_binds[self.current], &[]);
            pass.draw(0..3, 0..1);
        }
        if let Some(qs) = &q.timestamps {
            enc.resolve_query_set(qs, 0..2, &q.resolve, RESOLVE_TS);
        }
        if let Some(qs) = &q.statistics {
            enc.resolve_query_set(qs, 0..1, &q.resolve, RESOLVE_STATS);
        }
        enc.resolve_query_set(&q.occlusion, 0..1, &q.resolve, RESOLVE_OCCLUSION);
        enc.copy_buffer_to_buffer(&q.resolve, 0, &q.readback, 0, RESOLVE_BYTES);
        self.queries.pending = true;
        self.current = 1 - self.current;
        self.frames += 1;
    }

    /// Encode and submit one frame.
    pub fn render_frame(&mut self, ctx: &GpuContext) {
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("lumo frame"),
        });
        self.encode_frame(ctx, &mut enc);
        ctx.queue.submit([enc.finish()]);
    }

    /// The queries of the last frame (waits for the GPU).
    pub fn stats(&mut self, ctx: &GpuContext) -> FrameStats {
        if !self.queries.pending {
            return FrameStats::default();
        }
        let Ok(raw) = read_buffer(ctx, &self.queries.readback) else {
            return FrameStats::default();
        };
        self.queries.pending = false;
        let u64_at = |offset: u64| {
            let o = offset as usize;
            u64::from_le_bytes(raw[o..o + 8].try_into().unwrap_or([0; 8]))
        };
        let gpu_ms = self.queries.timestamps.as_ref().map(|_| {
            let ticks = u64_at(RESOLVE_TS + 8).saturating_sub(u64_at(RESOLVE_TS));
            ticks as f64 * ctx.queue.get_timestamp_period() as f64 * 1e-6
        });
        // A counting renderer knows the exact number; otherwise what the
        // adapter's pipeline statistics say.
        let counted = match self.invocation_counts(ctx) {
            Some(Ok(c)) => Some(c.iter().map(|&n| n as u64).sum()),
            _ => None,
        };
        let fragment_invocations = counted.or(self.queries.statistics.as_ref().map(|_| u64_at(RESOLVE_STATS)));
        let pixels = self.targets.width as u64 * self.targets.height as u64;
        let covered = pixels.saturating_sub(u64_at(RESOLVE_OCCLUSION));
        let overdraw = fragment_invocations
            .filter(|_| covered > 0)
            .map(|n| n as f64 / covered as f64);
        FrameStats {
            gpu_ms,
            fragment_invocations,
            covered_pixels: Some(covered),
            overdraw,
        }
    }

    /// Per-pixel fragment-shader invocations of the last frame's shading
    /// pass (rows top first); `None` unless built by [`Renderer::new_counting`].
    pub fn invocation_counts(&self, ctx: &GpuContext) -> Option<Result<Vec<u32>, GpuError>> {
        let (buf, _) = self.targets.counts.as_ref()?;
        let size = buf.size();
        let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo invocation counts readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buf, 0, &read, 0, size);
        ctx.queue.submit([enc.finish()]);
        Some(read_buffer(ctx, &read).map(|bytes| {
            let n = (self.targets.width * self.targets.height) as usize;
            bytemuck::pod_collect_to_vec::<u8, u32>(&bytes)[..n].to_vec()
        }))
    }

    /// The running mean as an image (waits for the GPU).
    pub fn read_image(&self, ctx: &GpuContext) -> Result<Image, GpuError> {
        let (w, h) = self.size();
        let pixels = self
            .read_rgba(ctx)?
            .into_iter()
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        Image::from_pixels(w as usize, h as usize, pixels)
            .ok_or_else(|| GpuError::Render("readback size mismatch".into()))
    }

    /// The running mean's alpha: the fraction of frames in which a sphere
    /// covered the pixel's sample (rows top first).
    pub fn read_alpha(&self, ctx: &GpuContext) -> Result<Vec<f32>, GpuError> {
        Ok(self.read_rgba(ctx)?.into_iter().map(|p| p[3]).collect())
    }

    /// The running mean, RGBA per pixel, rows top first (waits for the GPU).
    pub fn read_rgba(&self, ctx: &GpuContext) -> Result<Vec<[f32; 4]>, GpuError> {
        let (w, h) = self.size();
        let device = &ctx.device;
        let row_bytes = w * 16;
        let padded = row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo readback"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = device.create_command_encoder(&Default::default());
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.targets.means[self.current],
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
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([enc.finish()]);
        let data = read_buffer(ctx, &read)?;
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h as usize {
            let row: Vec<f32> =
                bytemuck::pod_collect_to_vec(&data[y * padded as usize..y * padded as usize + row_bytes as usize]);
            pixels.extend(row.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]));
        }
        Ok(pixels)
    }
}

/// Vertex and index buffers of a UV sphere, and its index count.
fn mesh_buffers(ctx: &GpuContext, segments: u32, rings: u32) -> (wgpu::Buffer, wgpu::Buffer, u32) {
    let sphere = SphereMesh::uv_sphere(segments, rings);
    let vertices = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo sphere vertices"),
        contents: bytemuck::cast_slice(&sphere.vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let indices = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo sphere indices"),
        contents: bytemuck::cast_slice(&sphere.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (vertices, indices, sphere.indices.len() as u32)
}

fn check(scene: &Scene) -> Result<(), GpuError> {
    match render::unsupported(scene) {
        Some(why) => Err(GpuError::Render(why)),
        None => Ok(()),
    }
}

/// Map a MAP_READ buffer and copy it out (waits for the GPU).
fn read_buffer(ctx: &GpuContext, buf: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Render(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Render(e.to_string()))?
        .map_err(|e| GpuError::Render(format!("map a readback buffer: {e}")))?;
    let out = buf
        .get_mapped_range(..)
        .map(|d| d.to_vec())
        .map_err(|e| GpuError::Render(format!("read a mapped buffer: {e:?}")));
    buf.unmap();
    out
}
