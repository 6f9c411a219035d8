//! A render request, run on the renderer `--device` picks: the one path
//! from a scene, settings and a device to a linear image (and its display
//! bytes), for every front end.
//!
//! 1. The environment: a KTX2 environment in the prefiltered mode is a
//!    baked chain, used as it is ([`environment::load_baked`]); otherwise
//!    the scene's environment is loaded ([`environment::load`]).
//! 2. The prefiltered mode's IBL: from that chain, or baked in memory
//!    (`lumo_cpu::bake::bake_ibl`, the bake `lumo bake` writes).
//! 3. The renderer: the GPU's where `--device` asks for it and it can draw
//!    the scene (else the CPU, by [`device`]'s rule), with the frame plan
//!    of [`plan::frames`]; lumo-cpu on the worker pool otherwise.
//! 4. For a display-referred output, exposure, tone map and sRGB encode:
//!    the GPU's display pass after a GPU render (the same WGSL tone mappers,
//!    byte-equal to lumo-core's), lumo-core's otherwise.

use crate::device::{self, Adapter, Device};
use crate::environment;
use crate::notes::Notes;
use crate::plan;
use lumo_core::environment::extract::ExtractOptions;
use lumo_core::environment::Environment;
use lumo_core::estimate::prefiltered::PrefilteredIbl;
use lumo_core::estimate::Mode;
use lumo_core::image::Image;
use lumo_core::scene::Scene;
use lumo_core::tonemap::Tonemap;
use lumo_cpu::RenderSettings;
use web_time::Instant;

/// What to render and where.
#[derive(Clone, Debug)]
pub struct Request {
    pub scene: Scene,
    pub settings: RenderSettings,
    /// Multiple-scattering energy compensation in the prefiltered mode.
    pub multiscatter: bool,
    /// Prefiltered mode: extract the map's bright sources as cap lights
    /// (`--no-extract` clears it; a baked bundle brings its own lights).
    pub extract: bool,
    pub device: Device,
    pub adapter: Adapter,
    /// GPU: `--frames` (`None`: the mode's default plan, the CPU's).
    pub frames: Option<u32>,
    /// GPU: the depth pre-pass.
    pub prepass: bool,
    /// CPU worker threads (default: all cores).
    pub threads: Option<usize>,
}

/// A display encoding to produce along with the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Display {
    /// Factor on radiance before the tone map (the exposure's).
    pub radiance_scale: f32,
    pub tonemap: Tonemap,
}

/// A finished render.
pub struct Rendered {
    /// Linear radiance.
    pub image: Image,
    /// 8-bit sRGB RGB, rows top first, when a [`Display`] was asked for.
    pub srgb8: Option<Vec<u8>>,
    /// The GPU adapter that drew it, `None` for the CPU renderer.
    pub gpu: Option<String>,
    /// What the GPU renderer accumulated (frames, samples per pixel, GPU
    /// time per frame), for the front end's summary.
    pub frames: Option<(u32, u64, f64)>,
}

impl Request {
    /// Check what can be checked before loading anything.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(n) = self.frames {
            plan::check_frames(n)?;
        }
        if self.device == Device::Cpu && (self.frames.is_some() || !self.prepass) {
            return Err("--frames and --no-prepass are options of the GPU renderer (add --device gpu)".into());
        }
        Ok(())
    }
}

/// Run `req`. `progress` is called with the number of finished pixels of
/// a CPU render (from worker threads).
pub fn run(
    req: &Request,
    display: Option<Display>,
    notes: &Notes,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Rendered, String> {
    req.validate()?;
    let scene = &req.scene;
    let mode = req.settings.mode;
    // A KTX2 environment in the prefiltered mode is a baked chain, used as
    // it is; in the other modes (or with a single level) its level 0 is the
    // environment.
    let baked = match lumo_io::source::ktx2_path(&scene.environment.source) {
        Some(path) if mode == Mode::Prefiltered => {
            let b = environment::load_baked(path)?;
            if b.cube.mip_count() > 1 {
                Some((path.to_path_buf(), b))
            } else {
                notes.note(format!(
                    "{} has a single level, not a prefiltered chain: baking it in memory",
                    path.display()
                ));
                None
            }
        }
        _ => None,
    };
    let env = match &baked {
        Some((_, b)) => environment::from_cube(b.cube.clone(), &scene.environment),
        None => {
            let l = environment::load(&scene.environment)?;
            if l.bad_texels > 0 {
                notes.warn(environment::bad_texels_message(&scene.environment.source, l.bad_texels));
            }
            l.env
        }
    };
    let pool = crate::pool::build(req.threads)?;
    let ibl = (mode == Mode::Prefiltered).then(|| {
        let mut ibl = match baked {
            Some((path, b)) => {
                notes.note(b.describe(&path));
                let (rot, k) = (scene.environment.rotation_deg, scene.environment.intensity);
                pool.install(|| lumo_cpu::bake::ibl_from_baked(scene, b.cube, b.mapping, b.irradiance, rot, k))
                    .with_lights(&b.lights)
            }
            None => {
                let t = Instant::now();
                let extract = req.extract.then(ExtractOptions::default);
                let ibl = pool.install(|| lumo_cpu::bake::bake_ibl_with(scene, &env, extract.as_ref(), &|_| {}));
                notes.note(format!(
                    "baked the prefiltered IBL in {:.2} s",
                    t.elapsed().as_secs_f64()
                ));
                ibl
            }
        };
        ibl.multiscatter = req.multiscatter;
        ibl
    });
    if let Some(r) = gpu(req, &env, ibl.as_ref(), display, notes)? {
        return Ok(r);
    }
    let image = pool.install(|| lumo_cpu::render_with(scene, &env, ibl.as_ref(), &req.settings, progress));
    let srgb8 = display.map(|d| lumo_core::tonemap::to_display_srgb8_scaled(&image, d.radiance_scale, d.tonemap));
    Ok(Rendered {
        image,
        srgb8,
        gpu: None,
        frames: None,
    })
}

/// The GPU render of `req`, or `Ok(None)`: render on the CPU.
#[cfg(feature = "gpu")]
fn gpu(
    req: &Request,
    env: &Environment,
    ibl: Option<&PrefilteredIbl>,
    display: Option<Display>,
    notes: &Notes,
) -> Result<Option<Rendered>, String> {
    use lumo_gpu::renderer::{ReferenceSamples, RenderOptions, Renderer};
    if req.device == Device::Cpu {
        return Ok(None);
    }
    let scene = &req.scene;
    // What the GPU renderer cannot draw is known before opening a device.
    let why = lumo_gpu::renderer::unsupported(scene).or_else(|| {
        (req.settings.mode == Mode::Reference && req.settings.bounces > 1)
            .then(|| "the GPU reference traces one bounce (use --device cpu for --bounces)".to_string())
    });
    if let Some(why) = why {
        return device::fall_back(req.device, &why, "rendering", notes).map(|_| None);
    }
    // The GPU reference traces visibility against spheres only: `auto`
    // takes the CPU's ground truth for a scene with meshes; `gpu` renders
    // and says what is missing.
    if req.settings.mode == Mode::Reference && !scene.meshes.is_empty() {
        const WHY: &str = "the GPU reference has no visibility against meshes (no shadows from or on models)";
        if req.device == Device::Auto {
            return device::fall_back(req.device, WHY, "rendering", notes).map(|_| None);
        }
        notes.note(format!("{WHY}; --device cpu traces them"));
    }
    let Some(ctx) = device::open(req.device, req.adapter, "rendering", notes)? else {
        return Ok(None);
    };
    let plan = plan::frames(&req.settings, req.frames);
    let opts = RenderOptions {
        mc: plan.mc,
        reference: ReferenceSamples {
            env_samples: plan.env_samples,
            brdf_samples: plan.brdf_samples,
        },
        progressive: plan.progressive(),
        prepass: req.prepass,
        seed: req.settings.seed,
        subpixel_plan: plan.subpixel_plan,
    };
    let mode = req.settings.mode;
    let genv = lumo_gpu::environment::GpuEnvironment::upload(&ctx, env);
    let rendered = Renderer::new(&ctx, scene, &genv, opts).and_then(|mut r| {
        match (mode, ibl) {
            (Mode::Reference, _) => r.set_reference(&ctx, true)?,
            (Mode::Prefiltered, Some(ibl)) => r.set_prefiltered(&ctx, Some((ibl, scene.environment.rotation_deg)))?,
            _ => {}
        }
        let mut gpu_ms = 0.0;
        for _ in 0..plan.frames {
            r.render_frame(&ctx);
            gpu_ms += r.stats(&ctx).gpu_ms.unwrap_or(0.0);
        }
        let image = r.read_image(&ctx)?;
        let srgb8 = match display {
            Some(d) => Some(lumo_gpu::display::display_srgb8(
                &ctx,
                &image,
                d.radiance_scale,
                d.tonemap,
            )?),
            None => None,
        };
        let frames = (r.frames(), r.samples_per_pixel(), gpu_ms / r.frames().max(1) as f64);
        Ok((image, srgb8, frames))
    });
    match rendered {
        Ok((image, srgb8, frames)) => Ok(Some(Rendered {
            image,
            srgb8,
            gpu: Some(ctx.describe()),
            frames: (plan.frames > 1 && !plan.subpixel_plan).then_some(frames),
        })),
        Err(e) => device::fall_back(req.device, &e.to_string(), "rendering", notes).map(|_| None),
    }
}

#[cfg(not(feature = "gpu"))]
fn gpu(
    req: &Request,
    _env: &Environment,
    _ibl: Option<&PrefilteredIbl>,
    _display: Option<Display>,
    notes: &Notes,
) -> Result<Option<Rendered>, String> {
    device::check(req.device, "rendering", notes).map(|_| None)
}
