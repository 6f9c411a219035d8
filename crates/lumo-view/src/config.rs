//! What a front end hands the viewer ([`ViewConfig`], with an optional
//! [`Script`]) and what it gets back ([`Report`]) — the whole interface of
//! `lumo view`'s wiring. The scene and its overrides, the exposure and the
//! output checks are lumo-app's; this module adds only what is the
//! viewer's own: an input that may be a scene *or* an environment, and the
//! scripted run.

use crate::settings::{Estimator, ViewSettings};
use lumo_app::device::Adapter;
use lumo_core::scene::Scene;
use lumo_io::source;
use std::path::PathBuf;

/// Samples per lobe per frame on a software adapter when none were asked
/// for: lavapipe draws 1280×720 at 64 + 64 in seconds, which no window can
/// be driven at; 8 + 8 keeps a frame near a second there (a hardware GPU
/// keeps the settings', 64 + 64). It applies to mc's and the reference's
/// counts alike.
pub const SOFTWARE_SAMPLES_PER_FRAME: u32 = 8;

/// What to run.
pub struct ViewConfig {
    /// The scene (its environment spec names the initial environment).
    pub scene: Scene,
    pub settings: ViewSettings,
    /// Render at the window's image-area size instead of the scene's.
    pub follow_viewport: bool,
    /// Which kind of GPU adapter draws (`--adapter`).
    pub adapter: Adapter,
    /// A sphere selected from the start (its material in the panel).
    pub select: Option<usize>,
    /// The sample counts were not given: on a software adapter, start at
    /// [`SOFTWARE_SAMPLES_PER_FRAME`] per lobe instead of the settings'.
    pub auto_samples: bool,
    pub script: Option<Script>,
}

/// A scripted run: the real window, driven without input, then closed.
#[derive(Clone, Debug, Default)]
pub struct Script {
    /// Renderer frames to draw (per estimator when benchmarking).
    pub frames: u32,
    /// The rendered image after the run (.png tone mapped, .exr linear).
    pub screenshot: Option<PathBuf>,
    /// The whole window (panel included) as a PNG.
    pub capture_window: Option<PathBuf>,
    /// After this many frames, load the environment this name names,
    /// through the panel's own path (naming rule and loader alike).
    pub load: Option<(u32, String)>,
    /// Time `frames` frames with every estimator the panel offers.
    pub bench: bool,
}

/// One estimator's benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchResult {
    pub estimator: Estimator,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub seconds: f64,
    /// Both lobes of one frame (0 for the split sum, which samples nothing).
    pub samples_per_frame: u32,
    /// GPU time of the last frame, where timestamp queries exist.
    pub gpu_ms: Option<f64>,
    pub overdraw: Option<f64>,
}

impl BenchResult {
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.seconds.max(1e-9)
    }
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub adapter: String,
    pub present_mode: String,
    /// Errors shown in the panel (a failed load among them).
    pub errors: Vec<String>,
    /// Errors the GPU reported outside any request (validation errors).
    pub gpu_errors: Vec<String>,
    pub frames: u32,
    pub samples_per_pixel: u64,
    pub bench: Vec<BenchResult>,
}

/// The scene `lumo view INPUT` shows: a scene (a built-in, a TOML file:
/// `lumo_app::scene::load`), or an environment (a file by its extension or
/// a built-in environment name, by `lumo_io::source::environment`'s rule)
/// to show the built-in spheres under. Also the scene's warnings (a
/// model's ignored extensions), one line each.
pub fn input_scene(input: &str) -> Result<(Scene, Vec<String>), String> {
    let t = input.trim();
    let builtin_env = lumo_core::environment::builtin::BUILTIN_NAMES.contains(&t);
    if builtin_env || source::is_environment_file(std::path::Path::new(t)) {
        let mut scene = Scene::spheres();
        scene.environment.source = source::environment(t, None)?;
        return Ok((scene, Vec::new()));
    }
    lumo_app::scene::load(t).map(|l| (l.scene, l.warnings))
}

/// The scene and the settings the viewer's flags (lumo-app's
/// `ViewerArgs`, `lumo view`'s and the browser page's) ask for: the input
/// ([`input_scene`], default the spheres) with `overrides` (the scene
/// flags', possibly adjusted by the front end), its camera checked, and the
/// estimator, pre-pass, target and exposure. Also the scene's warnings.
pub fn scene_and_settings(
    args: &lumo_app::args::ViewerArgs,
    overrides: lumo_app::scene::Overrides,
) -> Result<(Scene, ViewSettings, Vec<String>), String> {
    let (mut scene, warnings) = input_scene(args.input.as_deref().unwrap_or("spheres"))?;
    overrides.apply(&mut scene)?;
    scene.camera.validate()?;
    let mut settings = ViewSettings::from_args(&args.sampling, args.progressive, &args.exposure, scene.sensor)?;
    settings.prepass = !args.no_prepass;
    settings.target_spp = args.target_spp;
    if let Some(i) = args.select {
        if i >= scene.spheres.len() {
            return Err(format!("--select {i}: the scene has {} spheres", scene.spheres.len()));
        }
    }
    Ok((scene, settings, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::scene::EnvSource;

    #[test]
    fn an_input_is_a_scene_or_an_environment() {
        assert_eq!(input_scene("layered").unwrap().0, Scene::layered());
        let white = input_scene("white").unwrap().0;
        assert_eq!(white.environment.source, EnvSource::Builtin("white".into()));
        assert_eq!(white.spheres, Scene::spheres().spheres);
        for (bad, needle) in [
            ("missing.hdr", "missing.hdr"),
            ("notes.txt", "notes.txt"),
            ("gone.toml", "gone.toml"),
        ] {
            let e = input_scene(bad).err().unwrap();
            assert!(e.contains(needle) && !e.contains('\n'), "{e}");
        }
    }
}
