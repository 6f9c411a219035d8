//! The renderer's pipelines and bind-group layouts, built once per
//! [`super::Renderer`]: background, depth pre-pass, shading with and
//! without the pre-pass, accumulation.

use super::resources::COLOR_FORMAT;
use super::resources::DEPTH_FORMAT;
use crate::bindings::index::{accumulate, shade};
use crate::bindings::{cube_texture_entry, sampler_entry, storage_entry, texture_2d_entry, uniform_entry};
use crate::mesh::{SphereInstance, SphereVertex};
use crate::prefiltered::GpuPrefiltered;
use crate::shaders::{replace_once, Program};
use crate::{GpuContext, GpuError};

/// The shading program ([`Program::Shade`]) with the optional forced early
/// depth test on `sphere_fs` and `mesh_fs` and the optional per-pixel invocation counter
/// (group 1); each replacement is asserted to have happened.
pub fn shading_shader_source(early_depth_test: bool, count_invocations: bool) -> Result<String, GpuError> {
    let mut s = Program::Shade.source();
    let variant = |e: String| GpuError::Render(e);
    if early_depth_test {
        for entry in ["sphere_fs", "mesh_fs"] {
            s = replace_once(
                &s,
                &format!("@fragment\nfn {entry}("),
                &format!("@fragment @early_depth_test(force)\nfn {entry}("),
            )
            .map_err(variant)?;
        }
    }
    if count_invocations {
        s = replace_once(
            &s,
            "    // @count-invocation\n",
            "    atomicAdd(&invocation_counts[u32(in.clip.y) * u32(globals.camera.width) + u32(in.clip.x)], 1u);\n",
        )
        .map_err(variant)?;
        s.push_str(
            "\n@group(1) @binding(SHADE_BINDING_INVOCATION_COUNTS) var<storage, read_write> invocation_counts: array<atomic<u32>>;\n",
        );
    }
    Ok(s)
}

pub(super) struct Pipelines {
    pub(super) globals_layout: wgpu::BindGroupLayout,
    pub(super) accumulate_layout: wgpu::BindGroupLayout,
    pub(super) background: wgpu::RenderPipeline,
    pub(super) depth_only: wgpu::RenderPipeline,
    pub(super) shade_less: wgpu::RenderPipeline,
    pub(super) shade_equal: wgpu::RenderPipeline,
    /// The same three for triangle meshes (shaders/render/shade_mesh.wgsl).
    pub(super) mesh_depth_only: wgpu::RenderPipeline,
    pub(super) mesh_shade_less: wgpu::RenderPipeline,
    pub(super) mesh_shade_equal: wgpu::RenderPipeline,
    pub(super) accumulate: wgpu::RenderPipeline,
    pub(super) counts_layout: Option<wgpu::BindGroupLayout>,
}

impl Pipelines {
    pub(super) fn new(ctx: &GpuContext, count_invocations: bool) -> Result<Pipelines, GpuError> {
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let early = ctx.features.early_depth_test;
        let shade_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lumo shading"),
            source: wgpu::ShaderSource::Wgsl(shading_shader_source(early, count_invocations)?.into()),
        });
        // The pre-pass and the no-pre-pass pipeline use the plain module:
        // forcing the early test there would change nothing (no side
        // effects) or, with the counter, hide the overdraw being measured.
        let plain_module = if early || count_invocations {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("lumo shading (plain)"),
                source: wgpu::ShaderSource::Wgsl(shading_shader_source(false, count_invocations)?.into()),
            })
        } else {
            shade_module.clone()
        };
        let acc_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lumo accumulate"),
            source: wgpu::ShaderSource::Wgsl(Program::Accumulate.source().into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lumo render"),
            entries: &[
                uniform_entry(shade::GLOBALS, wgpu::ShaderStages::VERTEX_FRAGMENT),
                cube_texture_entry(shade::ENV_CUBE, wgpu::ShaderStages::FRAGMENT),
                sampler_entry(shade::ENV_SAMPLER, wgpu::ShaderStages::FRAGMENT),
                storage_entry(shade::MATERIALS, true),
                storage_entry(shade::MASKS, true),
                storage_entry(shade::MASK_TEXELS, true),
                storage_entry(shade::LIGHTS, true),
                storage_entry(shade::SPHERES, true),
                storage_entry(shade::MATERIAL_TEXELS, true),
                storage_entry(shade::MATERIAL_TEXTURES, true),
                storage_entry(shade::ENV_TABLES, true),
            ]
            .into_iter()
            .chain(GpuPrefiltered::layout_entries(
                shade::PREFILTERED_PARAMS,
                wgpu::ShaderStages::FRAGMENT,
            ))
            .collect::<Vec<_>>(),
        });
        let counts_layout = count_invocations.then(|| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("lumo invocation counts"),
                entries: &[storage_entry(shade::INVOCATION_COUNTS, false)],
            })
        });
        let accumulate_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lumo accumulate"),
            entries: &[
                uniform_entry(accumulate::UNIFORM, wgpu::ShaderStages::FRAGMENT),
                texture_2d_entry(accumulate::FRAME),
                texture_2d_entry(accumulate::MEAN),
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
        let mesh_layouts = crate::renderer::models::vertex_layouts();
        // One pipeline of a geometry kind: its entry points are `{kind}_vs`,
        // `{kind}_fs` and, for the pre-pass, `{kind}_depth_fs`, whose
        // fragment stage writes no colour (only the coverage test: the
        // ray-sphere hit, or a mesh's alpha and facing).
        let pipeline = |kind: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout>],
                        primitive: wgpu::PrimitiveState,
                        label: &str,
                        module: &wgpu::ShaderModule,
                        depth_state: Option<wgpu::DepthStencilState>,
                        shaded: bool| {
            let vs = format!("{kind}_vs");
            let fs = if shaded {
                format!("{kind}_fs")
            } else {
                format!("{kind}_depth_fs")
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(&vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive,
                depth_stencil: depth_state,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(&fs),
                    compilation_options: Default::default(),
                    targets: if shaded { &color_target } else { &[] },
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // The three pipelines of a kind: pre-pass, shading without it
        // (Less + depth writes), shading after it (Equal, forced early test).
        let three = |kind: &str, buffers: &[Option<wgpu::VertexBufferLayout>], primitive: wgpu::PrimitiveState| {
            let name = if kind == "sphere" { "" } else { "mesh " };
            (
                pipeline(
                    kind,
                    buffers,
                    primitive,
                    &format!("lumo {name}depth pre-pass"),
                    &plain_module,
                    depth(true, wgpu::CompareFunction::Less),
                    false,
                ),
                pipeline(
                    kind,
                    buffers,
                    primitive,
                    &format!("lumo {name}shading (no pre-pass)"),
                    &plain_module,
                    depth(true, wgpu::CompareFunction::Less),
                    true,
                ),
                pipeline(
                    kind,
                    buffers,
                    primitive,
                    &format!("lumo {name}shading (after the pre-pass)"),
                    &shade_module,
                    depth(false, wgpu::CompareFunction::Equal),
                    true,
                ),
            )
        };
        let (depth_only, shade_less, shade_equal) = three("sphere", &vertex_layouts, sphere_primitive);
        // No culling for meshes: single-sided surfaces are culled in the
        // fragment stage by their winding (front_facing), as lumo-cpu's
        // tracer does.
        let (mesh_depth_only, mesh_shade_less, mesh_shade_equal) =
            three("mesh", &mesh_layouts, wgpu::PrimitiveState::default());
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
        if let Some(e) = crate::context::scope_error(scope) {
            return Err(GpuError::Render(format!("render pipelines: {e}")));
        }
        Ok(Pipelines {
            globals_layout,
            accumulate_layout,
            background,
            depth_only,
            shade_less,
            shade_equal,
            mesh_depth_only,
            mesh_shade_less,
            mesh_shade_equal,
            accumulate,
            counts_layout,
        })
    }
}
