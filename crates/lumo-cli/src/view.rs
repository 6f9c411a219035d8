//! `lumo view`: the interactive viewer (crates/lumo-view), and its scripted
//! mode for tests, docs and the benchmark. Wiring only: the flags are
//! lumo-app's argument groups (the ones `lumo render` flattens, so a flag
//! means the same in both), the scene, overrides, exposure and output
//! checks are lumo-app's, the configuration is lumo-view's; this file adds
//! the viewer's own flags and prints the summary.

use clap::Args;
use lumo_app::args::{AdapterArgs, ViewerArgs};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The interactive flags (lumo-view's group, the browser page's too).
    #[command(flatten)]
    pub viewer: ViewerArgs,
    /// Count fragment-shader invocations per pixel for an exact overdraw
    /// ratio (slower; otherwise the adapter's pipeline statistics).
    #[arg(long)]
    pub count_overdraw: bool,
    #[command(flatten)]
    pub adapter: AdapterArgs,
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
    /// Scripted run: time --frames frames (default 30) with every estimator
    /// and print frames per second (default size 1280×720).
    #[arg(long)]
    pub bench: bool,
}

#[cfg(feature = "view")]
pub fn run(args: ViewArgs) -> Result<(), String> {
    use lumo_app::output::{self, OutputKind};
    use lumo_core::estimate::Mode;

    let v = &args.viewer;
    let mut overrides = v.scene.overrides();
    if args.bench {
        // The benchmark's size (docs/benchmarks.md) unless one was given.
        overrides.width = overrides.width.or(Some(1280));
        overrides.height = overrides.height.or(Some(720));
    }
    let (scene, mut settings, warnings) = lumo_view::config::scene_and_settings(v, overrides)?;
    for w in &warnings {
        eprintln!("lumo: warning: {w}");
    }
    settings.count_overdraw = args.count_overdraw;
    if let Some(p) = &args.screenshot {
        output::check(p, &lumo_view::screenshot::SHOT_KINDS)?;
    }
    if let Some(p) = &args.capture_window {
        output::check(p, &[OutputKind::Png])?;
    }
    let scripted = args.frames.is_some() || args.bench || args.screenshot.is_some() || args.capture_window.is_some();
    if !scripted && args.load.is_some() {
        return Err("--load needs a scripted run (--frames N)".into());
    }
    let frames = match args.frames {
        Some(n) => lumo_app::plan::check_frames(n)?,
        None if args.bench => 30,
        None => 1,
    };
    let script = scripted.then(|| lumo_view::Script {
        frames,
        screenshot: args.screenshot.clone(),
        capture_window: args.capture_window.clone(),
        load: args.load.clone().map(|name| (args.load_at_frame, name)),
        bench: args.bench,
    });
    let report = lumo_view::run(lumo_view::ViewConfig {
        scene,
        settings,
        follow_viewport: !scripted && !v.sized(),
        adapter: args.adapter.adapter,
        select: v.select,
        auto_samples: !v.sampling.any_count(),
        script,
    })?;
    if let Some(e) = report.gpu_errors.first() {
        return Err(format!("GPU error during the run: {e}"));
    }
    if scripted {
        for b in &report.bench {
            crate::outln!(
                "view bench {:<16} {}x{} {:>14}  {:>7.2} fps  {:>8.1} ms/frame  gpu {}  overdraw {}  ({} frames, {})",
                b.estimator.name(),
                b.width,
                b.height,
                // The split sum samples nothing; its frames move the sub-pixel position.
                if b.estimator.mode == Mode::Prefiltered {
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
