//! One frame of the renderer: its per-frame uniforms (rotation seed,
//! sub-pixel jitter, weight in the running mean) and the three passes —
//! depth pre-pass, shading, accumulation — with the queries around them.
//! See the module docs of [`super`] for what each pass does and why.

use super::resources::{
    AccumulateUniform, RESOLVE_BYTES, RESOLVE_OCCLUSION, RESOLVE_STATS, RESOLVE_TS, TS_BEGIN, TS_END,
};
use super::scene_data::RenderGlobals;
use super::Renderer;
use crate::mesh;
use crate::GpuContext;
use lumo_core::estimate::Mode;
use wgpu::util::DeviceExt;

/// The background draw counts the uncovered pixels with an occlusion query
/// (the overdraw statistics). Not in a browser: wgpu 30's WebGPU backend
/// drops the pass descriptor's `occlusion_query_set`, so the browser
/// refuses the pass, and a page cannot read the answer back synchronously
/// anyway (lumo-gpu's readback).
const OCCLUSION_QUERY: bool = !cfg!(target_arch = "wasm32");

/// The frame's sub-pixel offset from the pixel centre: lumo-core's
/// `subpixel_offset(k, seed)` (the one sub-pixel plan, lumo-cpu's sample
/// k's position) − ½, so frame 0 of seed 0 samples the centre as render_mc
/// does.
pub fn frame_jitter(k: u32, seed: u32) -> [f32; 2] {
    let s = lumo_core::sampling::subpixel_offset(k, seed);
    [s.x - 0.5, s.y - 0.5]
}

/// Frame k's rotation seed: frame 0 uses `seed` itself (so one frame equals
/// lumo-cpu's pattern at the pixel centre); later frames a Weyl step of the
/// golden ratio, decorrelated by `pixel_rotation`'s PCG hashes.
pub fn frame_seed(seed: u32, k: u32) -> u32 {
    seed.wrapping_add(k.wrapping_mul(0x9E37_79B9))
}

impl Renderer {
    /// Encode one frame: it joins the running mean when the encoder is
    /// submitted. Any number of frames may be encoded before a submit.
    pub fn encode_frame(&mut self, ctx: &GpuContext, enc: &mut wgpu::CommandEncoder) {
        let device = &ctx.device;
        let k = if self.opts.progressive { self.frames } else { 0 };
        let mut g = self.data.base;
        g.mesh_scale = mesh::circumscribe_scale(self.tessellation.0, self.tessellation.1);
        if let Some(count) = self.plan_count() {
            // lumo-cpu's plan: one rotation per pixel, sample k per frame.
            g.seed = self.opts.seed;
            g.plan_index = k;
            g.plan_count = count;
        } else if self.res.mode == Mode::Prefiltered && self.opts.subpixel_plan && self.opts.progressive {
            // The CPU's plan too: frame k is sub-pixel sample k, whose
            // extracted caps take point k of the seed's per-pixel rotations
            // (estimate/caps.wgsl), as lumo-cpu's sample k does.
            g.seed = self.opts.seed;
            g.plan_index = k;
        } else {
            g.seed = frame_seed(self.opts.seed, k);
        }
        g.jitter = if self.opts.progressive {
            frame_jitter(k, self.opts.seed)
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
            if !self.models.draws.is_empty() {
                pass.set_pipeline(&self.pipelines.mesh_depth_only);
                pass.set_bind_group(0, &d.bind, &[]);
                if let Some((_, b)) = &t.counts {
                    pass.set_bind_group(1, b, &[]);
                }
                self.models.draw(&mut pass);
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
                occlusion_query_set: OCCLUSION_QUERY.then_some(&q.occlusion),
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
            if !self.models.draws.is_empty() {
                pass.set_pipeline(if prepass {
                    &self.pipelines.mesh_shade_equal
                } else {
                    &self.pipelines.mesh_shade_less
                });
                self.models.draw(&mut pass);
            }
            if q.statistics.is_some() {
                pass.end_pipeline_statistics_query();
            }
            if OCCLUSION_QUERY {
                pass.begin_occlusion_query(0);
            }
            pass.set_pipeline(&self.pipelines.background);
            pass.draw(0..3, 0..1);
            if OCCLUSION_QUERY {
                pass.end_occlusion_query();
            }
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
        if OCCLUSION_QUERY {
            enc.resolve_query_set(&q.occlusion, 0..1, &q.resolve, RESOLVE_OCCLUSION);
        }
        enc.copy_buffer_to_buffer(&q.resolve, 0, &q.readback, 0, RESOLVE_BYTES);
        self.queries.pending = true;
        self.current = 1 - self.current;
        self.frames += 1;
    }
}
