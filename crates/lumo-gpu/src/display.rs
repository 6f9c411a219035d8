//! The display pass: scene-referred linear radiance to display pixels on the
//! GPU, the twin of [`lumo_core::tonemap::to_display_srgb8_scaled`] (the
//! last steps of the flow: exposure ▶ tone map ▶ sRGB encode).
//!
//! A full-screen triangle (shaders/render/display.wgsl) reads an Rgba32Float
//! source texture — linear radiance, rows top first, as the renderer writes
//! it — with `textureLoad`, multiplies by the radiance scale
//! ([`lumo_core::sensor::Exposure::radiance_scale`]), tone maps with
//! shaders/tonemap.wgsl, and writes a colour target of the format chosen at
//! [`Display::new`]: for an `*Srgb` format a display-linear value (the
//! hardware encodes on store), for any other the shader's own
//! `color_srgb_encode`. The `*Srgb` formats are all 8 bits a channel and a
//! GPU's encode on store may be approximate (lavapipe's moves 6 % of bytes
//! by one step), so there the shader writes the linear value at the centre
//! of the byte [`lumo_core::color::to_srgb8`] would pick, which any encoder
//! within half a step stores exactly.
//! A source of another size than the target (the viewer letterboxes) is
//! sampled nearest at each target pixel's centre scaled to the source.
//!
//! [`display_srgb8`] runs the pass headless and reads back 8-bit sRGB bytes
//! laid out as `to_display_srgb8_scaled`'s; tests/display.rs holds the two
//! equal to within one step.

use crate::shaders;
use crate::types::tonemap_tag;
use crate::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use lumo_core::image::Image;
use lumo_core::tonemap::Tonemap;
use wgpu::util::DeviceExt;

/// `DisplayParams` of shaders/render/display.wgsl (a uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DisplayParams {
    /// Linear factor on radiance before the tone map.
    pub radiance_scale: f32,
    /// [`tonemap_tag`] of the curve.
    pub tonemap: u32,
    /// 1 when the shader encodes to sRGB (a non-`*Srgb` target); 0 when the
    /// target's `*Srgb` format does (the shader snaps to the 8-bit code's
    /// centre).
    pub encode_srgb: u32,
    pub _pad: u32,
    /// Target width and height in pixels.
    pub target_size: [u32; 2],
}

/// The display pipeline for one target format.
pub struct Display {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    target_format: wgpu::TextureFormat,
    encode_srgb: bool,
}

impl Display {
    /// The pipeline writing `target_format` (any renderable colour format;
    /// an `*Srgb` one gets display-linear values and encodes them itself).
    pub fn new(ctx: &GpuContext, target_format: wgpu::TextureFormat) -> Result<Display, GpuError> {
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lumo display"),
            source: wgpu::ShaderSource::Wgsl(shaders::Program::Display.source().into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lumo display"),
            entries: &[
                crate::bindings::texture_2d_entry(crate::bindings::index::display::SOURCE),
                crate::bindings::uniform_entry(crate::bindings::index::display::PARAMS, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lumo display"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lumo display"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("display_vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("display_fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = crate::context::scope_error(scope) {
            return Err(GpuError::Render(format!("display pipeline for {target_format:?}: {e}")));
        }
        Ok(Display {
            pipeline,
            layout,
            target_format,
            encode_srgb: !target_format.is_srgb(),
        })
    }

    /// The format this pipeline writes.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        self.target_format
    }

    /// Record the pass into `encoder`: `source` (an Rgba32Float view, linear
    /// radiance, rows top first) scaled by `radiance_scale`, tone mapped by
    /// `tonemap`, encoded to sRGB, over the whole of `target` (a view of mip
    /// level 0 of a texture of this pipeline's format with RENDER_ATTACHMENT
    /// usage, whose size scales the source; cleared, then every pixel
    /// written). The parameters travel in a small
    /// uniform buffer made for this call, so several passes may be recorded
    /// into one encoder with different parameters.
    pub fn encode(
        &self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        target: &wgpu::TextureView,
        radiance_scale: f32,
        tonemap: Tonemap,
    ) {
        let device = &ctx.device;
        let size = target.texture().size();
        let params = DisplayParams {
            radiance_scale,
            tonemap: tonemap_tag(tonemap),
            encode_srgb: self.encode_srgb as u32,
            _pad: 0,
            target_size: [size.width, size.height],
        };
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo display params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lumo display"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: crate::bindings::index::display::SOURCE,
                    resource: wgpu::BindingResource::TextureView(source),
                },
                wgpu::BindGroupEntry {
                    binding: crate::bindings::index::display::PARAMS,
                    resource: buffer.as_entire_binding(),
                },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lumo display"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// Upload `img` as the display pass's source: Rgba32Float, rows top first.
pub fn upload_source(ctx: &GpuContext, img: &Image) -> Result<wgpu::Texture, GpuError> {
    let max = ctx.device.limits().max_texture_dimension_2d as usize;
    if img.width == 0 || img.height == 0 || img.width > max || img.height > max {
        return Err(GpuError::Render(format!(
            "a {}×{} image cannot be a texture (1 to {max} pixels a side)",
            img.width, img.height
        )));
    }
    let texels: Vec<[f32; 4]> = img.pixels.iter().map(|p| [p.x, p.y, p.z, 1.0]).collect();
    Ok(ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some("lumo display source"),
            size: wgpu::Extent3d {
                width: img.width as u32,
                height: img.height as u32,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&texels),
    ))
}

/// The display pass run headless into a `width`×`height` target of an
/// 8-bit RGBA `format` (Rgba8Unorm: the shader encodes; Rgba8UnormSrgb: the
/// hardware does), read back as RGBA bytes, rows top first.
pub fn display_rgba8(
    ctx: &GpuContext,
    img: &Image,
    radiance_scale: f32,
    tonemap: Tonemap,
    format: wgpu::TextureFormat,
    (width, height): (u32, u32),
) -> Result<Vec<u8>, GpuError> {
    if !matches!(
        format,
        wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
    ) {
        return Err(GpuError::Render(format!(
            "display_rgba8 reads back Rgba8Unorm or Rgba8UnormSrgb, not {format:?}"
        )));
    }
    let max = ctx.device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::Render(format!(
            "a {width}×{height} display target (1 to {max} pixels a side)"
        )));
    }
    let device = &ctx.device;
    let display = Display::new(ctx, format)?;
    let source = upload_source(ctx, img)?;
    let (target, view) = crate::readback::render_target(
        device,
        "lumo display target",
        (width, height),
        format,
        wgpu::TextureUsages::COPY_SRC,
    );
    let source_view = source.create_view(&Default::default());
    crate::readback::read_texture_with(ctx, &target, Vec::new(), |enc| {
        display.encode(ctx, enc, &source_view, &view, radiance_scale, tonemap);
    })
}

/// The display pass run headless at the image's own size into an
/// Rgba8Unorm target (the shader's sRGB encode): 8-bit sRGB RGB, rows top
/// first, laid out as [`lumo_core::tonemap::to_display_srgb8_scaled`]'s.
pub fn display_srgb8(
    ctx: &GpuContext,
    img: &Image,
    radiance_scale: f32,
    tonemap: Tonemap,
) -> Result<Vec<u8>, GpuError> {
    let size = (img.width as u32, img.height as u32);
    let rgba = display_rgba8(ctx, img, radiance_scale, tonemap, wgpu::TextureFormat::Rgba8Unorm, size)?;
    Ok(rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect())
}
