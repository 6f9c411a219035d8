//! `lumo render --device gpu|auto`: the wgpu renderer behind the CLI.

use crate::render::{Device, RenderArgs};
use lumo_core::estimate::prefiltered::PrefilteredIbl;
use lumo_core::image::Image;
use lumo_core::scene::Scene;
use lumo_core::sensor::Exposure;
use lumo_cpu::RenderSettings;
use std::path::Path;

/// A GPU render: the linear image and, for a PNG output, its display
/// encoding (exposure, tone map, sRGB) done by the GPU's display pass.
pub type GpuRender = (Image, Option<Vec<u8>>);

/// Render on the GPU when `device` asks for it (or `auto` finds an adapter):
/// `Ok(None)` means "use the CPU renderer".
#[cfg(feature = "gpu")]
pub fn gpu_render(
    args: &RenderArgs,
    scene: &Scene,
    env: &lumo_core::environment::Environment,
    ibl: Option<&PrefilteredIbl>,
    settings: &RenderSettings,
    exposure: &Exposure,
    output: &Path,
) -> Result<Option<GpuRender>, String> {
    let (device, quiet) = (args.device, args.quiet);
    use lumo_core::estimate::Mode;
    use lumo_gpu::renderer::{RenderOptions, Renderer};
    use lumo_gpu::{DevicePreference, GpuContext};
    check_gpu_flags(args)?;
    if device == Device::Cpu {
        return Ok(None);
    }
    // What the GPU renderer cannot draw is known before opening a device.
    if let Some(why) = lumo_gpu::render::unsupported(scene) {
        if device == Device::Gpu {
            return Err(format!("--device gpu: {why}"));
        }
        if !quiet {
            eprintln!("lumo: {why}; rendering on the CPU");
        }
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
    let reference = settings.mode == Mode::Reference;
    // The reference mode's --spp is the total per pixel, as on the CPU: half
    // environment, half BRDF samples, in frames of at most 64 + 64 (each
    // frame a new set of rotations and sub-pixel positions) unless --frames
    // says how many.
    let (mc, frames) = if reference {
        let total = settings.reference_spp.max(2);
        let frames = if args.frames > 1 {
            args.frames
        } else {
            total.div_ceil(128)
        };
        let per_lobe = (total / (2 * frames)).max(1);
        let mut mc = settings.mc;
        mc.diffuse_samples = per_lobe;
        mc.specular_samples = per_lobe;
        (mc, frames)
    } else if settings.mode == Mode::Prefiltered {
        // No sampling in the shading: frames only move the sample inside the
        // pixel, as lumo-cpu's sub-pixel positions (16 by default).
        let frames = if args.frames > 1 {
            args.frames
        } else {
            settings.reference_spp.max(1)
        };
        (settings.mc, frames)
    } else {
        (settings.mc, args.frames)
    };
    let opts = RenderOptions {
        mc,
        progressive: frames > 1,
        prepass: !args.no_prepass,
        seed: settings.seed,
    };
    let rendered = Renderer::new(&ctx, scene, &genv, opts).and_then(|mut r| {
        if reference {
            r.set_reference(&ctx, Some(env))?;
        }
        if let Some(ibl) = ibl.filter(|_| settings.mode == Mode::Prefiltered) {
            r.set_prefiltered(&ctx, Some((ibl, scene.environment.rotation_deg)))?;
        }
        let mut gpu_ms = 0.0;
        for _ in 0..frames {
            r.render_frame(&ctx);
            gpu_ms += r.stats(&ctx).gpu_ms.unwrap_or(0.0);
        }
        if !quiet && frames > 1 {
            eprintln!(
                "lumo: {} progressive {} frames, {} {} per pixel, {:.1} ms GPU time per frame",
                r.frames(),
                match settings.mode {
                    Mode::Reference => "reference (MIS)",
                    Mode::Prefiltered => "prefiltered",
                    Mode::Mc => "mc (unfiltered lookups)",
                },
                r.samples_per_pixel(),
                if settings.mode == Mode::Prefiltered {
                    "sub-pixel positions"
                } else {
                    "samples"
                },
                gpu_ms / r.frames() as f64
            );
        }
        let img = r.read_image(&ctx)?;
        let display = match crate::render::output_kind(output) {
            Ok(crate::render::OutputKind::Png) => Some(lumo_gpu::display::display_srgb8(
                &ctx,
                &img,
                exposure.radiance_scale(),
                args.tonemap,
            )?),
            _ => None,
        };
        Ok((img, display))
    });
    match rendered {
        Ok(r) => Ok(Some(r)),
        Err(e) if device == Device::Gpu => Err(format!("--device gpu: {e}")),
        Err(e) => {
            if !quiet {
                eprintln!("lumo: {e}; rendering on the CPU");
            }
            Ok(None)
        }
    }
}

/// `--frames` and `--no-prepass` belong to the GPU renderer.
fn check_gpu_flags(args: &RenderArgs) -> Result<(), String> {
    if args.frames == 0 || args.frames > 1 << 16 {
        return Err(format!("--frames {} outside 1..65536", args.frames));
    }
    if args.device == Device::Cpu && (args.frames > 1 || args.no_prepass) {
        return Err("--frames and --no-prepass are options of the GPU renderer (add --device gpu)".into());
    }
    Ok(())
}

#[cfg(not(feature = "gpu"))]
pub fn gpu_render(
    args: &RenderArgs,
    _scene: &Scene,
    _env: &lumo_core::environment::Environment,
    _ibl: Option<&PrefilteredIbl>,
    _settings: &RenderSettings,
    _exposure: &Exposure,
    _output: &Path,
) -> Result<Option<GpuRender>, String> {
    let (device, quiet) = (args.device, args.quiet);
    check_gpu_flags(args)?;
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
