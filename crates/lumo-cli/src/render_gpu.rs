//! `lumo render --device gpu|auto`: the wgpu renderer behind the CLI.

use crate::render::{Device, RenderArgs};
use lumo_core::image::Image;
use lumo_core::scene::Scene;
use lumo_cpu::RenderSettings;

/// Render on the GPU when `device` asks for it (or `auto` finds an adapter):
/// `Ok(None)` means "use the CPU renderer".
#[cfg(feature = "gpu")]
pub fn gpu_render(
    args: &RenderArgs,
    scene: &Scene,
    env: &lumo_core::environment::Environment,
    settings: &RenderSettings,
) -> Result<Option<Image>, String> {
    let (device, quiet) = (args.device, args.quiet);
    use lumo_core::estimate::Mode;
    use lumo_gpu::{DevicePreference, GpuContext};
    if device == Device::Cpu || (device == Device::Auto && settings.mode != Mode::Mc) {
        return Ok(None);
    }
    let ctx = match GpuContext::new(DevicePreference::Auto) {
        Ok(c) => c,
        Err(e) if device == Device::Gpu => return Err(format!("--device gpu: {e}")),
        Err(e) => {
            if !quiet {
                eprintln!("lumo: no GPU adapter ({e}); rendering on the CPU");
            }
            return Ok(None);
        }
    };
    if !quiet {
        eprintln!("lumo: rendering on {}", ctx.describe());
    }
    let genv = lumo_gpu::environment::GpuEnvironment::upload(&ctx, env);
    match lumo_gpu::render::render_mc(&ctx, scene, &genv, &settings.mc, settings.seed) {
        Ok(img) => Ok(Some(img)),
        Err(e) if device == Device::Gpu => Err(format!("--device gpu: {e}")),
        Err(e) => {
            if !quiet {
                eprintln!("lumo: {e}; rendering on the CPU");
            }
            Ok(None)
        }
    }
}

#[cfg(not(feature = "gpu"))]
pub fn gpu_render(
    args: &RenderArgs,
    _scene: &Scene,
    _env: &lumo_core::environment::Environment,
    _settings: &RenderSettings,
) -> Result<Option<Image>, String> {
    let (device, quiet) = (args.device, args.quiet);
    match device {
        Device::Cpu => Ok(None),
        Device::Gpu => Err("--device gpu: this lumo was built without the `gpu` feature".into()),
        Device::Auto => {
            if !quiet {
                eprintln!("lumo: built without the `gpu` feature; rendering on the CPU");
            }
            Ok(None)
        }
    }
}
