//! `lumo view`: the interactive viewer (crates/lumo-view), and its scripted
//! mode for tests, docs and the benchmark.

use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A built-in scene (spheres, layered), a TOML scene file, or an
    /// environment (.hdr, .exr, .ktx2, or sky, white, axes) to show the
    /// spheres scene under. Default: spheres on the built-in sky.
    pub input: Option<String>,
    /// Environment (file or built-in), overriding the scene's.
    #[arg(long)]
    pub env: Option<String>,
    /// Environment rotation about +Y in degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub rotation: Option<f32>,
    /// Environment intensity multiplier.
    #[arg(long)]
    pub intensity: Option<f32>,
    /// mc (the lecture's estimator, one image per change), progressive (mc
    /// frames accumulated, unfiltered: converges to the reference), reference
    /// (the MIS reference estimator, accumulated) or prefiltered (split sum
    /// of an IBL baked from the environment, 16 sub-pixel frames).
    #[arg(long, default_value = "mc")]
    pub mode: String,
    /// Samples per pixel per frame, each lobe — diffuse and specular (mc),
    /// environment and BRDF (reference). Default 64; 8 on a software adapter.
    #[arg(long)]
    pub spp: Option<u32>,
    #[arg(long)]
    pub diffuse_spp: Option<u32>,
    #[arg(long)]
    pub specular_spp: Option<u32>,
    /// Cosine-weighted diffuse sampling.
    #[arg(long)]
    pub cosine: bool,
    /// Turn off filtered importance sampling.
    #[arg(long)]
    pub no_filter: bool,
    /// Multiple-scattering energy compensation (prefiltered).
    #[arg(long)]
    pub multiscatter: bool,
    /// Count fragment-shader invocations per pixel for an exact overdraw
    /// ratio (slower; otherwise the adapter's pipeline statistics).
    #[arg(long)]
    pub count_overdraw: bool,
    /// Shade without the depth pre-pass.
    #[arg(long)]
    pub no_prepass: bool,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// BRDF model: cook-torrance, ue4, frostbite, tri-ace.
    #[arg(long)]
    pub brdf: Option<lumo_core::brdf::BrdfModel>,
    /// Image width (default: the window's image area; scripted runs: the scene's).
    #[arg(long)]
    pub width: Option<usize>,
    #[arg(long)]
    pub height: Option<usize>,
    /// Exposure in stops (manual EV, or a physical camera's compensation).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    #[arg(long)]
    pub aperture: Option<f32>,
    #[arg(long)]
    pub shutter: Option<f32>,
    #[arg(long)]
    pub iso: Option<f32>,
    /// clamp, reinhard, aces, agx or pbr-neutral.
    #[arg(long, default_value = "pbr-neutral")]
    pub tonemap: lumo_core::tonemap::Tonemap,
    /// Progressive mode stops at this many samples per pixel (0: never).
    #[arg(long, default_value_t = 1 << 16)]
    pub target_spp: u64,
    /// Adapter: gpu (hardware), cpu (software, e.g. lavapipe) or auto.
    #[arg(long, default_value = "auto")]
    pub device: String,
    /// Select this sphere (index in the scene's list) from the start.
    #[arg(long)]
    pub select: Option<usize>,
    /// Scripted run: draw N renderer frames, write --screenshot, close.
    #[arg(long)]
    pub frames: Option<u32>,
    /// Scripted run: the image after the run (.png tone mapped, .exr linear).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Scripted run: the whole window (panel included) as a PNG.
    #[arg(long)]
    pub capture_window: Option<PathBuf>,
    /// Scripted run: load this environment through the panel's path ...
    #[arg(long)]
    pub load: Option<String>,
    /// ... after this many frames (default 1).
    #[arg(long, default_value_t = 1)]
    pub load_at_frame: u32,
    /// Scripted run: time --frames frames (default 30) in every mode and
    /// print frames per second (default size 1280×720).
    #[arg(long)]
    pub bench: bool,
}

#[cfg(feature = "view")]
pub fn run(args: ViewArgs) -> Result<(), String> {
    use lumo_core::scene::{EnvSource, Scene};
    use lumo_core::sensor::{Exposure, PhysicalCamera};
    use lumo_view::envload;
    use lumo_view::settings::{ExposureControl, ViewMode, ViewSettings};

    let input = args.input.as_deref().unwrap_or("spheres");
    let (mut scene, env_from_input) = if Scene::builtin(input).is_some() || input.ends_with(".toml") {
        (crate::render::load_scene(input)?.0, None)
    } else if envload::is_environment_file(std::path::Path::new(input))
        || lumo_core::environment::builtin::BUILTIN_NAMES.contains(&input)
    {
        (Scene::spheres(), Some(envload::parse_source(input)?))
    } else {
        return Err(format!(
            "{input}: neither a scene (spheres, layered, FILE.toml) nor an environment (.hdr, .exr, .ktx2, sky, white, axes)"
        ));
    };
    if let Some(src) = env_from_input {
        scene.environment.source = src;
    }
    if let Some(e) = &args.env {
        scene.environment.source = envload::parse_source(e)?;
    }
    if let EnvSource::File(p) = &scene.environment.source {
        if !p.exists() {
            return Err(format!("{}: no such file", p.display()));
        }
    }
    if let Some(r) = args.rotation {
        if !r.is_finite() {
            return Err("--rotation must be finite".into());
        }
        scene.environment.rotation_deg = r;
    }
    if let Some(i) = args.intensity {
        if !(i.is_finite() && i >= 0.0) {
            return Err("--intensity must be finite and >= 0".into());
        }
        scene.environment.intensity = i;
    }
    if let Some(b) = args.brdf {
        scene.brdf = b;
    }
    let scripted = args.frames.is_some() || args.bench || args.screenshot.is_some() || args.capture_window.is_some();
    let (dw, dh) = if args.bench {
        (1280, 720)
    } else {
        (scene.width, scene.height)
    };
    scene.width = args.width.unwrap_or(dw);
    scene.height = args.height.unwrap_or(dh);
    lumo_io::scene::check_image_size(scene.width, scene.height)?;
    scene.camera.validate()?;

    let mode: ViewMode = args.mode.parse()?;
    let mut settings = ViewSettings {
        mode,
        seed: args.seed,
        prepass: !args.no_prepass,
        tonemap: args.tonemap,
        target_spp: args.target_spp,
        ..ViewSettings::default()
    };
    if let Some(n) = args.spp {
        settings.mc.diffuse_samples = n;
        settings.mc.specular_samples = n;
    }
    if let Some(n) = args.diffuse_spp {
        settings.mc.diffuse_samples = n;
    }
    if let Some(n) = args.specular_spp {
        settings.mc.specular_samples = n;
    }
    settings.mc.cosine_diffuse = args.cosine;
    settings.mc.filtered = !args.no_filter;
    settings.multiscatter = args.multiscatter;
    settings.count_overdraw = args.count_overdraw;
    // The physical camera: the scene's, any flag overriding its setting
    // (sunny-16 defaults for the rest), as `lumo render` does.
    let any = args.aperture.is_some() || args.shutter.is_some() || args.iso.is_some();
    let exposure = match (scene.sensor, any) {
        (None, false) => Exposure::manual(args.exposure),
        (base, _) => {
            let base = base.unwrap_or_default();
            let cam = PhysicalCamera::new(
                args.aperture.unwrap_or(base.aperture),
                args.shutter.unwrap_or(base.shutter_s),
                args.iso.unwrap_or(base.iso),
            )?;
            Exposure::physical(cam, args.exposure)
        }
    }
    .map_err(|e| format!("--exposure: {e}"))?;
    settings.exposure = ExposureControl::from_exposure(exposure);
    settings.validate()?;

    let device: lumo_gpu::DevicePreference = args.device.parse().map_err(|e| format!("--device: {e}"))?;
    if let Some(i) = args.select {
        if i >= scene.spheres.len() {
            return Err(format!("--select {i}: the scene has {} spheres", scene.spheres.len()));
        }
    }
    if let Some(p) = &args.screenshot {
        lumo_view::screenshot::ShotKind::of_path(p)?;
    }
    for p in args.screenshot.iter().chain(args.capture_window.iter()) {
        if let Some(parent) = p.parent().filter(|p| !p.as_os_str().is_empty()) {
            if !parent.is_dir() {
                return Err(format!("{}: output folder does not exist", parent.display()));
            }
        }
    }
    let load = args
        .load
        .as_deref()
        .map(|l| envload::parse_source(l).map(|s| (args.load_at_frame, s)))
        .transpose()?;
    let script = scripted.then(|| lumo_view::Script {
        frames: args.frames.unwrap_or(if args.bench { 30 } else { 1 }),
        screenshot: args.screenshot.clone(),
        capture_window: args.capture_window.clone(),
        load: load.clone(),
        bench: args.bench,
    });
    if script.is_none() && args.load.is_some() {
        return Err("--load needs a scripted run (--frames N)".into());
    }
    let follow_viewport = !scripted && args.width.is_none() && args.height.is_none();
    let report = lumo_view::run(lumo_view::ViewConfig {
        scene,
        settings,
        follow_viewport,
        device,
        select: args.select,
        auto_samples: args.spp.is_none() && args.diffuse_spp.is_none() && args.specular_spp.is_none(),
        script,
    })?;
    if let Some(e) = report.gpu_errors.first() {
        return Err(format!("GPU error during the run: {e}"));
    }
    if scripted {
        for b in &report.bench {
            crate::outln!(
                "view bench {:<12} {}x{} {:>14}  {:>7.2} fps  {:>8.1} ms/frame  gpu {}  overdraw {}  ({} frames, {})",
                b.mode.name(),
                b.width,
                b.height,
                // The split sum samples nothing; its frames move the sub-pixel position.
                if b.mode == ViewMode::Prefiltered {
                    "split sum".to_string()
                } else {
                    format!("{} spp/frame", b.samples_per_frame)
                },
                b.fps(),
                1e3 / b.fps().max(1e-9),
                b.gpu_ms.map_or("n/a".into(), |g| format!("{g:.1} ms")),
                b.overdraw.map_or("n/a".into(), |o| format!("{o:.3}")),
                b.frames,
                report.adapter
            );
        }
        eprintln!(
            "lumo view: {} frames, {} spp, {} error(s) reported, on {} ({})",
            report.frames,
            report.samples_per_pixel,
            report.errors.len(),
            report.adapter,
            report.present_mode
        );
    }
    Ok(())
}

#[cfg(not(feature = "view"))]
pub fn run(_args: ViewArgs) -> Result<(), String> {
    Err("this lumo was built without the `view` feature (the interactive viewer)".into())
}
