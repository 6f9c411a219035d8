//! `lumo render`: a scene to an image, on the renderer `--device` picks.
//! Wiring only: lumo-app resolves the scene, overrides, exposure, sample
//! plan and device, and runs the render; this file parses flags, shows
//! progress and prints the summary line.

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_app::args::{DeviceArgs, ExposureArgs, SamplingArgs, SceneArgs};
use lumo_app::output::{self, OutputKind};
use lumo_app::render::{self, Display, Request};
use lumo_app::Notes;
use lumo_core::estimate::Mode;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Built-in scene (spheres, layered, overlap), a TOML scene file or a glTF model (.gltf, .glb).
    #[arg(long, default_value = "spheres")]
    pub scene: String,
    #[command(flatten)]
    pub scene_args: SceneArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output: .png (exposed, tone mapped, sRGB) or .exr/.hdr (linear radiance).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub exposure: ExposureArgs,
    #[command(flatten)]
    pub device: DeviceArgs,
    /// GPU progressive frames: each frame draws new per-pixel sample rotations
    /// and a new sub-pixel position, and the image is their running mean
    /// (default: the CPU renderer's sample plan, so both draw one image).
    #[arg(long)]
    pub frames: Option<u32>,
    /// GPU: shade without the depth pre-pass (every rasterised fragment is shaded).
    #[arg(long)]
    pub no_prepass: bool,
    /// No progress bar or notes.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: RenderArgs) -> Result<(), String> {
    let lumo_app::scene::Loaded {
        mut scene,
        stem,
        warnings,
    } = lumo_app::scene::load(&args.scene)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.png")));
    let kind = output::check(&output, &output::IMAGE_KINDS)?;
    let exposure = args.exposure.exposure(scene.sensor)?;
    args.scene_args.overrides().apply(&mut scene)?;
    let settings = lumo_app::plan::settings(args.sampling.mode, &args.sampling.counts())?;
    let req = Request {
        scene,
        settings,
        multiscatter: args.sampling.multiscatter,
        extract: !args.sampling.no_extract,
        device: args.device.device,
        adapter: args.device.adapter.adapter,
        frames: args.frames,
        prepass: !args.no_prepass,
        threads: args.threads,
    };
    req.validate()?;
    let notes = Notes::stderr(args.quiet);
    for w in &warnings {
        notes.warn(w);
    }
    let total = (req.scene.width * req.scene.height) as u64;
    // The bar stays hidden for the first half second, so quick renders print
    // nothing but their summary line; longer ones show progress on stderr.
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let shown = AtomicBool::new(args.quiet);
    let start = Instant::now();
    let progress = |n: usize| {
        bar.inc(n as u64);
        if !shown.load(Ordering::Relaxed) && start.elapsed().as_millis() >= 500 && !shown.swap(true, Ordering::Relaxed)
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    };
    let display = (kind == OutputKind::Png).then(|| Display {
        radiance_scale: exposure.radiance_scale(),
        tonemap: args.exposure.tonemap,
    });
    let rendered = render::run(&req, display, &notes, &progress)?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    if let Some((frames, spp, gpu_ms)) = rendered.frames {
        let s = &req.settings;
        notes.note(format!(
            "{frames} progressive {} frames, {spp} {} per pixel, {gpu_ms:.1} ms GPU time per frame",
            match s.mode {
                Mode::Reference => "reference (MIS)",
                Mode::Prefiltered => "prefiltered",
                Mode::Mc => "mc (unfiltered lookups)",
            },
            if s.mode == Mode::Prefiltered {
                "sub-pixel positions"
            } else {
                "samples"
            },
        ));
    }
    output::write(&output, &rendered.image, rendered.srgb8.as_deref())?;
    let s = &req.settings;
    let spp = match s.mode {
        Mode::Mc => format!(
            "{}+{} spp (diffuse+specular)",
            s.mc.diffuse_samples, s.mc.specular_samples
        ),
        Mode::Reference => format!("{} spp", s.reference_spp),
        Mode::Prefiltered => format!("{} sub-pixel samples", s.subpixel_samples),
    };
    notes.note(format!(
        "wrote {} ({}x{}, {:?}, {}, {}, {:.2} s)",
        output.display(),
        req.scene.width,
        req.scene.height,
        s.mode,
        spp,
        req.scene.brdf,
        secs
    ));
    Ok(())
}
