//! The GPU path of `lumo bake`: the GGX-prefiltered specular mip chain of
//! lumo-cpu's `bake::prefilter_cube_split` computed in a compute shader
//! (shaders/bake/prefilter.wgsl and [`PREFILTER_ENTRY`]), returned as the
//! same lumo-core [`CubeMap`].
//!
//! Same filter, same terms. Everything that decides *what* is summed is
//! computed on the host by lumo-core exactly as the CPU bake computes it —
//! the bright-texel split ([`BrightTexels::split`] and the box mips of the
//! rest, [`CubeMap::with_mips`]), each mip's [`PrefilterKernel`] (Hammersley
//! GGX half vectors, n = v = r of Karis 2013, lods of Křivánek & Colbert
//! 2008 eq. 13 with their +1 bias) and the lobe normaliser
//! [`lobe_normalization`] — and uploaded; the GPU only evaluates the sum
//! per output texel. The differences left are the lookups: the source cube
//! is an Rgba16Float texture (11 significant bits, 4.9e-4 relative per
//! texel; [`GpuEnvironment::upload_cube`]) read by the hardware's seamless
//! trilinear filter (fixed-point weights; across a face edge Vulkan blends
//! the neighbour's texels where lumo-core re-projects them), against the
//! CPU's f32 [`CubeMap::trilinear`]. The bright texels' exact term is
//! summed in f32 from f32 powers on both sides. tests/bake.rs measures the
//! agreement per mip.
//!
//! Output storage: one `array<vec4<f32>>` storage buffer per mip, read
//! back to f32 as is. f32 because the sum is formed in f32 registers and
//! the CPU chain is f32: rounding it to f16 here would add a second 2⁻¹¹
//! to the half-float source's and decide the file format for the caller,
//! whose KTX2 writer encodes (RGBA16F, B10G11R11 or RGB9E5) from f32 for
//! both devices. A buffer rather than a storage texture because nothing
//! samples it: it reads back in one copy with no 256-byte row padding.
//!
//! Each computed mip is one dispatch (8×8 texels per workgroup, z = face)
//! and one read-back, so its buffer (6 n² × 16 bytes) must fit the device's
//! storage-binding limit: 128 MiB by WebGPU's default, mips up to 1182²,
//! i.e. chains up to 2048² (whose mip 0 is a copy); larger is an error.
//!
//! Mip 0 holding roughness 0 at the source's size is a copy of the source
//! level 0 on the host, as on the CPU (bit-exact, never through f16).
//!
//! Measured on lavapipe (tests/bake.rs, 64² chains of `sky` and `axes`):
//! relative RMSE GPU vs CPU ≤ 7.9e-4 per mip, worst texel 7.4e-3 of its
//! value (face-edge taps at coarse lods); against the texel-quadrature
//! truth of the filter the GPU chain's error is 0.97–1.04× the CPU's.
//!
//! Called as lumo-cpu's `prefilter_cube_mapped` is, with the device first
//! and the split spelled out:
//!
//! ```text
//! lumo_gpu::bake::prefilter_cube_gpu(&ctx, &src_cube, size, mips, &mapping,
//!     Some((lumo_cpu::bake::BRIGHT_OVER_MEAN, lumo_cpu::bake::BRIGHT_MAX)),
//!     &|m| samples(m), &|n| bar.inc(n as u64))?
//! ```

use crate::environment::{GpuEnvironment, MipSource};
use crate::shaders::{self, Module};
use crate::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use lumo_core::bake::prefilter::{lobe_normalization, BrightTexels, PrefilterKernel, RoughnessMapping};
use lumo_core::environment::cube::{CubeLevel, CubeMap};
use lumo_core::glam::Vec3;
use wgpu::util::DeviceExt;

/// `PrefilterTap` of shaders/bake/prefilter.wgsl: one [`lumo_core::bake::prefilter::KernelTap`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPrefilterTap {
    /// Local-frame direction (z = R).
    pub dir: [f32; 3],
    /// n·l.
    pub weight: f32,
    pub lod: f32,
    pub _pad: [f32; 3],
}

/// `PrefilterBright` of shaders/bake/prefilter.wgsl: one texel of [`BrightTexels`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPrefilterBright {
    /// Unit texel-centre direction.
    pub dir: [f32; 3],
    pub _pad0: f32,
    /// L_t Ω_t.
    pub power: [f32; 3],
    pub _pad1: f32,
}

/// `PrefilterParams` of [`PREFILTER_ENTRY`]: one output mip.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPrefilterParams {
    /// Output face size n.
    pub size: u32,
    pub tap_count: u32,
    pub bright_count: u32,
    /// 1: roughness 0, the source read at `mirror_lod` (no taps).
    pub mirror: u32,
    /// Σ weights of the kernel (PrefilterKernel::weight_sum).
    pub weight_sum: f32,
    /// α² of the mip's GGX lobe (for the bright texels).
    pub a2: f32,
    /// 1/W(α) ([`lobe_normalization`]), 0 without bright texels.
    pub inv_w: f32,
    /// log₂(source size / n), clamped at 0.
    pub mirror_lod: f32,
}

/// The entry point of the prefilter pipeline, composed after
/// [`Module::BakePrefilter`] and its dependencies ([`prefilter_shader_source`]).
/// Kept apart from the module because it declares bindings: the module
/// library (and the parity harness that composes all of it) must stay free
/// of them. Per texel (face, x, y) of one output mip it evaluates
/// PrefilterKernel::apply on the tap cube plus, when the mip has them,
/// BrightTexels::integrate / W — lumo-cpu's per-texel expression, term by
/// term, in the same order.
pub const PREFILTER_ENTRY: &str = r#"
struct PrefilterParams {
    size: u32,
    tap_count: u32,
    bright_count: u32,
    mirror: u32,
    weight_sum: f32,
    a2: f32,
    inv_w: f32,
    mirror_lod: f32,
}

// The cube the taps read (the source without its bright texels, box mips),
// or for a mirror mip the whole source.
@group(0) @binding(0) var prefilter_src: texture_cube<f32>;
@group(0) @binding(1) var prefilter_sampler: sampler;
@group(0) @binding(2) var<uniform> prefilter_params: PrefilterParams;
@group(0) @binding(3) var<storage, read> prefilter_taps: array<PrefilterTap>;
@group(0) @binding(4) var<storage, read> prefilter_bright: array<PrefilterBright>;
// Texel (face, x, y) at (face · n + y) · n + x, rgb used, w = 1.
@group(0) @binding(5) var<storage, read_write> prefilter_out: array<vec4<f32>>;

@compute @workgroup_size(8, 8, 1)
fn prefilter_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = prefilter_params;
    let n = p.size;
    if gid.x >= n || gid.y >= n || gid.z >= 6u {
        return;
    }
    let r = prefilter_texel_dir(gid.z, gid.x, gid.y, n);
    var c: vec3<f32>;
    if p.mirror != 0u {
        c = textureSampleLevel(prefilter_src, prefilter_sampler, r, p.mirror_lod).rgb;
    } else {
        let frame = sampling_frame_new(r);
        var acc = vec3<f32>(0.0);
        for (var k = 0u; k < p.tap_count; k++) {
            acc += prefilter_tap(prefilter_src, prefilter_sampler, frame, prefilter_taps[k]);
        }
        c = acc / p.weight_sum;
        if p.inv_w > 0.0 {
            var b = vec3<f32>(0.0);
            for (var t = 0u; t < p.bright_count; t++) {
                let bt = prefilter_bright[t];
                b += bt.power * prefilter_bright_weight(dot(bt.dir, r), p.a2);
            }
            c += b * p.inv_w;
        }
    }
    prefilter_out[(gid.z * n + gid.y) * n + gid.x] = vec4<f32>(c, 1.0);
}
"#;

/// The whole prefilter program: prelude, [`Module::BakePrefilter`] with its
/// dependencies, then [`PREFILTER_ENTRY`].
pub fn prefilter_shader_source() -> String {
    let mut s = shaders::compose(&[Module::BakePrefilter]);
    s.push_str("\n// ---- lumo_gpu::bake::PREFILTER_ENTRY ----\n");
    s.push_str(PREFILTER_ENTRY);
    s
}

/// Prefilter `source` into a GGX specular chain on the GPU: the twin of
/// lumo-cpu's `bake::prefilter_cube_split`, argument for argument after
/// `ctx` — `mip_count` levels of `size`, `size/2`, … (at least 1²), mip m
/// holding perceptual roughness `mapping.roughness(m, mip_count)` filtered
/// with `samples(m)` taps, `split` the bright-texel split
/// (`Some((over_mean, max))` as [`BrightTexels::split`]; lumo-cpu's
/// `prefilter_cube_mapped` passes `Some((BRIGHT_OVER_MEAN, BRIGHT_MAX))`),
/// `progress` called with the number of texels of each mip as it is read
/// back. Mip 0 of roughness 0 at the source's size is a copy of the
/// source level 0; another roughness-0 mip is the source read at the
/// matching level.
///
/// Errors (never panics) when the source is empty, when a level exceeds
/// the device's texture or storage-buffer limits, or when wgpu reports a
/// validation, memory or read-back failure.
#[allow(clippy::too_many_arguments)] // lumo-cpu's seven, plus the device.
pub fn prefilter_cube_gpu(
    ctx: &GpuContext,
    source: &CubeMap,
    size: usize,
    mip_count: usize,
    mapping: &RoughnessMapping,
    split: Option<(f32, usize)>,
    samples: &dyn Fn(usize) -> u32,
    progress: &dyn Fn(usize),
) -> Result<CubeMap, GpuError> {
    let err = |s: String| GpuError::Render(format!("prefilter: {s}"));
    if source.levels.is_empty() || source.size() == 0 {
        return Err(err("the source cube has no texels".into()));
    }
    let size = size.max(1);
    let mip_count = mip_count.max(1);
    let limits = ctx.device.limits();
    if source.size() as u64 > limits.max_texture_dimension_2d as u64 {
        return Err(err(format!(
            "source faces of {}² exceed the device's {} texels",
            source.size(),
            limits.max_texture_dimension_2d
        )));
    }
    let omega_p = source.texel_solid_angle();
    // As the CPU bake: the taps read `rest` (the source without its bright
    // texels, with its own box mips); the bright texels are added exactly.
    let (bright, rest) = match split {
        Some((over_mean, max)) if mip_count > 1 => {
            let (b, level) = BrightTexels::split(&source.levels[0], over_mean, max);
            if b.is_empty() {
                (b, None)
            } else {
                (b, Some(CubeMap::with_mips(level)))
            }
        }
        _ => (BrightTexels::default(), None),
    };
    let device = &ctx.device;
    let scope = ErrorScopes::push(device);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("lumo bake prefilter"),
        source: wgpu::ShaderSource::Wgsl(prefilter_shader_source().into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("lumo bake prefilter"),
        layout: None,
        module: &module,
        entry_point: Some("prefilter_main"),
        compilation_options: Default::default(),
        cache: None,
    });
    // The mips copied from lumo-core (MipSource::Cpu), not rebuilt on the
    // GPU: the CPU's taps read exactly these box-filtered levels, and a GPU
    // chain from f16 level 0 would round once more per level.
    let taps_cube = GpuEnvironment::upload_cube(ctx, rest.as_ref().unwrap_or(source), MipSource::Cpu);
    let needs_mirror =
        (0..mip_count).any(|m| mapping.roughness(m, mip_count) == 0.0 && !(m == 0 && size == source.size()));
    let mirror_cube = match (&rest, needs_mirror) {
        (Some(_), true) => Some(GpuEnvironment::upload_cube(ctx, source, MipSource::Cpu)),
        _ => None,
    };
    let mut bright_data: Vec<GpuPrefilterBright> = bright
        .dirs
        .iter()
        .zip(&bright.power)
        .map(|(d, p)| GpuPrefilterBright {
            dir: d.to_array(),
            power: p.to_array(),
            ..Default::default()
        })
        .collect();
    let bright_count = bright_data.len() as u32;
    if bright_data.is_empty() {
        // A binding cannot be empty; the count says no texel is read.
        bright_data.push(GpuPrefilterBright::default());
    }
    let bright_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lumo bake bright texels"),
        contents: bytemuck::cast_slice(&bright_data),
        usage: wgpu::BufferUsages::STORAGE,
    });
    scope.pop("upload")?;

    let mut levels = Vec::with_capacity(mip_count);
    for m in 0..mip_count {
        // size/2^m, at least 1 (also past the shift's width).
        let n = size.checked_shr(m as u32).unwrap_or(0).max(1);
        let roughness = mapping.roughness(m, mip_count);
        if m == 0 && roughness == 0.0 && n == source.size() {
            levels.push(CubeLevel::new(n, source.levels[0].faces.clone()));
            progress(6 * n * n);
            continue;
        }
        let out_bytes = 6 * (n as u64).pow(2) * 16;
        let max_bytes = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        if out_bytes > max_bytes {
            return Err(err(format!(
                "mip {m} ({n}²) needs a {} MiB buffer; the device binds at most {} MiB",
                out_bytes >> 20,
                max_bytes >> 20
            )));
        }
        let scope = ErrorScopes::push(device);
        let (params, taps, cube) = if roughness == 0.0 {
            let params = GpuPrefilterParams {
                size: n as u32,
                mirror: 1,
                weight_sum: 1.0,
                mirror_lod: (source.size() as f32 / n as f32).log2().max(0.0),
                ..Default::default()
            };
            let cube = mirror_cube.as_ref().unwrap_or(&taps_cube);
            (params, vec![GpuPrefilterTap::default()], cube)
        } else {
            let kernel = PrefilterKernel::new(roughness, samples(m), omega_p);
            let alpha = roughness * roughness;
            let inv_w = if bright.is_empty() {
                0.0
            } else {
                1.0 / lobe_normalization(alpha)
            };
            let taps: Vec<GpuPrefilterTap> = kernel
                .taps
                .iter()
                .map(|t| GpuPrefilterTap {
                    dir: t.dir.to_array(),
                    weight: t.weight,
                    lod: t.lod,
                    ..Default::default()
                })
                .collect();
            let params = GpuPrefilterParams {
                size: n as u32,
                tap_count: taps.len() as u32,
                bright_count,
                mirror: 0,
                weight_sum: kernel.weight_sum,
                a2: alpha * alpha,
                inv_w,
                mirror_lod: 0.0,
            };
            (params, taps, &taps_cube)
        };
        let params_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo bake prefilter params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let taps_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo bake prefilter taps"),
            contents: bytemuck::cast_slice(&taps),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let out = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo bake prefilter mip"),
            size: out_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo bake prefilter readback"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lumo bake prefilter"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&cube.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&cube.sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: params_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: taps_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: bright_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: out.as_entire_binding(),
                },
            ],
        });
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("lumo bake prefilter"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("lumo bake prefilter mip"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            let groups = (n as u32).div_ceil(8);
            pass.dispatch_workgroups(groups, groups, 6);
        }
        enc.copy_buffer_to_buffer(&out, 0, &readback, 0, out_bytes);
        ctx.queue.submit([enc.finish()]);
        scope.pop(&format!("mip {m}"))?;
        let bytes = read_buffer(ctx, &readback)?;
        let texels: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
        let faces: [Vec<Vec3>; 6] = std::array::from_fn(|f| {
            texels[f * n * n..(f + 1) * n * n]
                .iter()
                .map(|t| Vec3::new(t[0], t[1], t[2]))
                .collect()
        });
        levels.push(CubeLevel::new(n, faces));
        progress(6 * n * n);
    }
    Ok(CubeMap { levels })
}

/// Validation and out-of-memory scopes around a group of wgpu calls, so
/// that their errors come back as [`GpuError`]s instead of reaching the
/// device's uncaptured-error handler (which panics).
struct ErrorScopes {
    oom: wgpu::ErrorScopeGuard,
    validation: wgpu::ErrorScopeGuard,
}

impl ErrorScopes {
    fn push(device: &wgpu::Device) -> Self {
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        ErrorScopes { oom, validation }
    }

    /// Pop both (innermost first); the first error found, named by `what`.
    fn pop(self, what: &str) -> Result<(), GpuError> {
        let validation = pollster::block_on(self.validation.pop());
        let oom = pollster::block_on(self.oom.pop());
        match validation.or(oom) {
            Some(e) => Err(GpuError::Render(format!("prefilter {what}: {e}"))),
            None => Ok(()),
        }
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
        .map_err(|e| GpuError::Render(format!("prefilter: wait for the GPU: {e}")))?;
    rx.recv()
        .map_err(|e| GpuError::Render(format!("prefilter: {e}")))?
        .map_err(|e| GpuError::Render(format!("prefilter: map the read-back buffer: {e}")))?;
    let out = buf
        .get_mapped_range(..)
        .map(|d| d.to_vec())
        .map_err(|e| GpuError::Render(format!("prefilter: read the mapped buffer: {e:?}")));
    buf.unmap();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// (member name, offset) of WGSL struct `name`, and its size.
    fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
                *span,
            ),
            other => panic!("{name} is not a struct: {other:?}"),
        }
    }

    #[test]
    fn program_validates_and_host_layouts_match_naga() {
        let src = prefilter_shader_source();
        let (module, _) = shaders::validate(&src).unwrap_or_else(|e| panic!("prefilter program:\n{e}"));
        // (WGSL struct, Rust (member, offset) list, Rust size).
        type Layout = (&'static str, Vec<(&'static str, usize)>, usize);
        let cases: [Layout; 3] = [
            (
                "PrefilterTap",
                vec![
                    ("dir", offset_of!(GpuPrefilterTap, dir)),
                    ("weight", offset_of!(GpuPrefilterTap, weight)),
                    ("lod", offset_of!(GpuPrefilterTap, lod)),
                ],
                size_of::<GpuPrefilterTap>(),
            ),
            (
                "PrefilterBright",
                vec![
                    ("dir", offset_of!(GpuPrefilterBright, dir)),
                    ("power", offset_of!(GpuPrefilterBright, power)),
                ],
                size_of::<GpuPrefilterBright>(),
            ),
            (
                "PrefilterParams",
                vec![
                    ("size", offset_of!(GpuPrefilterParams, size)),
                    ("tap_count", offset_of!(GpuPrefilterParams, tap_count)),
                    ("bright_count", offset_of!(GpuPrefilterParams, bright_count)),
                    ("mirror", offset_of!(GpuPrefilterParams, mirror)),
                    ("weight_sum", offset_of!(GpuPrefilterParams, weight_sum)),
                    ("a2", offset_of!(GpuPrefilterParams, a2)),
                    ("inv_w", offset_of!(GpuPrefilterParams, inv_w)),
                    ("mirror_lod", offset_of!(GpuPrefilterParams, mirror_lod)),
                ],
                size_of::<GpuPrefilterParams>(),
            ),
        ];
        for (name, rust, rust_size) in cases {
            let (members, size) = wgsl_layout(&module, name);
            let wgsl: Vec<(&str, usize)> = members.iter().map(|(n, o)| (n.as_str(), *o as usize)).collect();
            assert_eq!(wgsl, rust, "{name}: members and offsets");
            assert_eq!(size as usize, rust_size, "{name}: size");
        }
    }
}
