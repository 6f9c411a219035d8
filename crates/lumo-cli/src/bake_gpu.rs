//! `lumo bake --device gpu|auto`: the prefiltered chain by lumo-gpu's
//! compute shaders (lumo_gpu::bake::prefilter_cube_gpu) — the same taps,
//! bright-texel split and sample counts as the CPU bake, agreeing with it
//! within 2e-3 relative RMSE per mip (tests/bake.rs in lumo-gpu).

use crate::bake::BakeArgs;
use crate::render::Device;
use lumo_core::bake::prefilter::RoughnessMapping;
use lumo_core::environment::cube::CubeMap;

/// The chain on the GPU when `device` asks for it; `Ok(None)`: bake on the CPU.
#[cfg(feature = "gpu")]
pub fn prefilter(
    args: &BakeArgs,
    source: &CubeMap,
    mip_count: usize,
    mapping: &RoughnessMapping,
    samples: &dyn Fn(usize) -> u32,
    progress: &dyn Fn(usize),
) -> Result<Option<CubeMap>, String> {
    use lumo_gpu::{DevicePreference, GpuContext};
    let (device, quiet, size) = (args.device, args.quiet, args.size);
    if device == Device::Cpu {
        return Ok(None);
    }
    let ctx = match GpuContext::new(DevicePreference::Auto) {
        Ok(c) => c,
        Err(e) if device == Device::Gpu => return Err(format!("--device gpu: {e}")),
        Err(e) => {
            if !quiet {
                eprintln!("lumo: no GPU adapter ({e}); baking on the CPU");
            }
            return Ok(None);
        }
    };
    if !quiet {
        eprintln!("lumo: baking on {}", ctx.describe());
    }
    let split = Some((lumo_cpu::bake::BRIGHT_OVER_MEAN, lumo_cpu::bake::BRIGHT_MAX));
    lumo_gpu::bake::prefilter_cube_gpu(&ctx, source, size, mip_count, mapping, split, samples, progress)
        .map(Some)
        .map_err(|e| format!("--device gpu: {e}"))
}

#[cfg(not(feature = "gpu"))]
pub fn prefilter(
    args: &BakeArgs,
    _source: &CubeMap,
    _mip_count: usize,
    _mapping: &RoughnessMapping,
    _samples: &dyn Fn(usize) -> u32,
    _progress: &dyn Fn(usize),
) -> Result<Option<CubeMap>, String> {
    let (device, quiet) = (args.device, args.quiet);
    match device {
        Device::Cpu => Ok(None),
        Device::Gpu => Err("--device gpu: this lumo was built without the `gpu` feature".into()),
        Device::Auto => {
            if !quiet {
                eprintln!("lumo: built without the `gpu` feature; baking on the CPU");
            }
            Ok(None)
        }
    }
}
