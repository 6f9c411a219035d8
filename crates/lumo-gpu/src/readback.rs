//! Reading GPU results back to the host: one implementation for the
//! renderer (its running mean, query results, invocation counters), the
//! display pass, the bake and the viewer's window capture.
//!
//! wgpu copies a texture into a buffer in rows padded to
//! [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`] (256) bytes; [`read_texture`]
//! encodes that copy and strips the padding. Mapping waits for the GPU
//! (`poll(wait_indefinitely)`), and every failure — a lost device, a map
//! refused, a buffer of the wrong usage — is a [`GpuError`], never a panic:
//! a front end shows the line and keeps running.

use crate::{GpuContext, GpuError};

/// A 2-D colour target of `format` (one mip, one sample) with
/// `RENDER_ATTACHMENT` and `usage`, and its default view: what the display
/// pass draws into and a read-back copies from.
pub fn render_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

/// Map a `MAP_READ` buffer and copy its whole contents out (waits for the
/// GPU to finish everything submitted before).
pub fn read_buffer(ctx: &GpuContext, buf: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    // A browser maps buffers when its event loop runs, never inside a
    // call: there is nothing to wait on, so say so instead of hanging.
    if cfg!(target_arch = "wasm32") {
        return Err(GpuError::Render(
            "reading GPU results back is not available in a browser page (mapping is asynchronous there)".into(),
        ));
    }
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        // The receiver lives until the poll below returns.
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Render(format!("wait for the GPU: {e}")))?;
    rx.recv()
        .map_err(|e| GpuError::Render(format!("read-back: {e}")))?
        .map_err(|e| GpuError::Render(format!("map a read-back buffer: {e}")))?;
    let out = buf
        .get_mapped_range(..)
        .map(|d| d.to_vec())
        .map_err(|e| GpuError::Render(format!("read a mapped buffer: {e:?}")));
    buf.unmap();
    out
}

/// Copy `size` bytes of a `COPY_SRC` buffer (a storage buffer, say) into a
/// new `MAP_READ` buffer and read them.
pub fn read_storage(ctx: &GpuContext, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
    let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("lumo read-back copy"),
    });
    enc.copy_buffer_to_buffer(src, 0, &read, 0, size);
    ctx.queue.submit([enc.finish()]);
    read_buffer(ctx, &read)
}

/// Bytes per row of a copy of `width` texels of `bytes_per_texel` bytes:
/// the row rounded up to wgpu's 256-byte copy alignment.
pub fn padded_row_bytes(width: u32, bytes_per_texel: u32) -> u32 {
    (width * bytes_per_texel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Mip 0 of a 2-D `COPY_SRC` texture, rows top first, padding removed:
/// `width × height × texel size` bytes. `before` may encode work to run in
/// the same submission ahead of the copy (a render pass into the texture),
/// and `extra` are command buffers to submit first (egui's buffer uploads).
pub fn read_texture_with(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    extra: Vec<wgpu::CommandBuffer>,
    before: impl FnOnce(&mut wgpu::CommandEncoder),
) -> Result<Vec<u8>, GpuError> {
    let (width, height) = (texture.width(), texture.height());
    let format = texture.format();
    let texel = format
        .block_copy_size(None)
        .ok_or_else(|| GpuError::Render(format!("cannot read back a {format:?} texture")))?;
    let row = width * texel;
    let padded = padded_row_bytes(width, texel);
    let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("lumo texture read-back"),
        size: padded as u64 * height as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("lumo texture read-back"),
    });
    before(&mut enc);
    enc.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &read,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit(extra.into_iter().chain(std::iter::once(enc.finish())));
    let data = read_buffer(ctx, &read)?;
    let mut out = Vec::with_capacity(row as usize * height as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        out.extend_from_slice(&data[start..start + row as usize]);
    }
    Ok(out)
}

/// [`read_texture_with`] with nothing before the copy.
pub fn read_texture(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<u8>, GpuError> {
    read_texture_with(ctx, texture, Vec::new(), |_| {})
}

/// An Rgba32Float texture's texels, rows top first.
pub fn read_rgba32f(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<[f32; 4]>, GpuError> {
    if texture.format() != wgpu::TextureFormat::Rgba32Float {
        return Err(GpuError::Render(format!(
            "read_rgba32f reads Rgba32Float, not {:?}",
            texture.format()
        )));
    }
    let bytes = read_texture(ctx, texture)?;
    let values: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
    Ok(values.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect())
}
