//! The viewer's state machine, apart from any GPU or window: the scene as
//! edited, the orbit camera, the settings, the environment being loaded,
//! the messages shown — and which of them changed since the renderer last
//! saw them. The app ([`crate::app`]) applies the changes to the renderer
//! once per frame; when the renderer refuses one (a material it cannot
//! draw), the state goes back to the last accepted scene or settings, so
//! an error never leaves the view in a state nothing draws.
//!
//! Environments are named by the one rule of every front end
//! (`lumo_io::source::environment`, as `lumo render --env`: an existing
//! file beats a built-in) and loaded by lumo-app
//! (`lumo_app::environment::load`), whether typed in the panel, dropped on
//! the window or given by `--load`. Files load on a worker thread (a large
//! EXR and its importance CDF take a second or more) while the old
//! environment keeps rendering; a name or load that fails leaves it in
//! place and says why in one line.

use crate::orbit::Orbit;
use crate::settings::ViewSettings;
use lumo_app::environment::{self, Loaded};
use lumo_core::environment::Environment;
use lumo_core::scene::{EnvSource, EnvironmentSpec, Scene};
use lumo_io::source;
use std::sync::mpsc::{self, Receiver, TryRecvError};

/// How serious a message is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Info,
    Warning,
    Error,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Message {
    pub level: Level,
    pub text: String,
}

/// Messages kept for the panel's log (older ones drop off).
const LOG_LINES: usize = 200;

/// What changed since the renderer last saw the state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Changes {
    /// Camera, size, materials or BRDF model: `Renderer::set_scene`.
    pub scene: bool,
    /// Environment rotation or intensity: `Renderer::set_environment`.
    pub env_params: bool,
    /// Estimator, sample counts, pre-pass: `Renderer::set_options`.
    pub options: bool,
}

impl Changes {
    pub fn any(&self) -> bool {
        self.scene || self.env_params || self.options
    }
}

/// A load in flight on the worker thread.
struct PendingLoad {
    spec: EnvironmentSpec,
    rx: Receiver<Result<Loaded, String>>,
}

/// A newly loaded environment for the renderer.
pub struct LoadedEnvironment {
    pub environment: Environment,
    pub label: String,
}

pub struct ViewerState {
    /// The scene as edited (camera from [`Self::orbit`]).
    pub scene: Scene,
    /// The last scene the renderer accepted.
    accepted_scene: Scene,
    pub orbit: Orbit,
    /// Where `R` returns the camera.
    pub home: Orbit,
    pub settings: ViewSettings,
    accepted_settings: ViewSettings,
    /// The sphere whose material the panel edits.
    pub selected: Option<usize>,
    /// The environment on screen, as the panel names it.
    pub env_label: String,
    /// The panel's environment text field.
    pub env_text: String,
    pub changes: Changes,
    pending: Option<PendingLoad>,
    log: Vec<Message>,
    /// The latest error, shown above the panel until dismissed.
    pub banner: Option<String>,
    /// Render at the viewport's size (else the scene's fixed size).
    pub follow_viewport: bool,
    /// Echo messages to stderr (the log the issue asks for).
    pub echo: bool,
}

impl ViewerState {
    /// `scene`'s camera must be valid; its environment is the one on screen.
    pub fn new(scene: Scene, settings: ViewSettings) -> ViewerState {
        let orbit = Orbit::from_camera(&scene.camera);
        let env_label = source::label(&scene.environment.source);
        let env_text = match &scene.environment.source {
            EnvSource::Builtin(n) => n.clone(),
            EnvSource::File(p) => p.display().to_string(),
            EnvSource::Image { name, .. } => name.clone(),
        };
        ViewerState {
            accepted_scene: scene.clone(),
            scene,
            orbit,
            home: orbit,
            settings,
            accepted_settings: settings,
            selected: None,
            env_label,
            env_text,
            changes: Changes::default(),
            pending: None,
            log: Vec::new(),
            banner: None,
            follow_viewport: false,
            echo: true,
        }
    }

    pub fn messages(&self) -> &[Message] {
        &self.log
    }

    pub fn push(&mut self, level: Level, text: impl Into<String>) {
        let text = text.into();
        if self.echo {
            let tag = match level {
                Level::Info => "",
                Level::Warning => "warning: ",
                Level::Error => "error: ",
            };
            eprintln!("lumo view: {tag}{text}");
        }
        if level == Level::Error {
            self.banner = Some(text.clone());
        }
        self.log.push(Message { level, text });
        if self.log.len() > LOG_LINES {
            self.log.remove(0);
        }
    }

    pub fn info(&mut self, text: impl Into<String>) {
        self.push(Level::Info, text);
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.push(Level::Error, text);
    }

    /// The errors logged so far.
    pub fn errors(&self) -> impl Iterator<Item = &str> {
        self.log
            .iter()
            .filter(|m| m.level == Level::Error)
            .map(|m| m.text.as_str())
    }

    // ------------------------------------------------------------ camera

    /// The orbit moved: the scene's camera follows.
    pub fn camera_moved(&mut self) {
        self.scene.camera = self.orbit.camera();
        self.changes.scene = true;
    }

    pub fn reset_camera(&mut self) {
        self.orbit = self.home;
        self.camera_moved();
    }

    /// Render size (the viewport's, when following it): restarts only if
    /// it differs.
    pub fn set_size(&mut self, width: usize, height: usize) {
        let (w, h) = (width.clamp(1, 16384), height.clamp(1, 16384));
        if (w, h) != (self.scene.width, self.scene.height) {
            self.scene.width = w;
            self.scene.height = h;
            self.changes.scene = true;
        }
    }

    // ------------------------------------------------------- environment

    /// Start loading `source` (keeping the current rotation and
    /// intensity); the current environment stays until it arrives. A load
    /// already in flight is abandoned (its thread finishes unheard).
    pub fn request_environment(&mut self, source: EnvSource) {
        let spec = EnvironmentSpec {
            source,
            ..self.scene.environment.clone()
        };
        let (tx, rx) = mpsc::channel();
        let job = spec.clone();
        let spawned = crate::background::spawn("lumo-env-load", move || {
            // The receiver may be gone (a newer load replaced it):
            // nothing to tell then.
            let _ = tx.send(environment::load(&job));
        });
        match spawned {
            Ok(()) => {
                self.info(format!("loading {}", source::label(&spec.source)));
                self.pending = Some(PendingLoad { spec, rx });
            }
            Err(e) => self.error(e),
        }
    }

    /// Load the environment `name` names (a file, else a built-in; relative
    /// paths against the working directory). A name that names nothing is
    /// one error line, the current environment kept.
    pub fn request_environment_named(&mut self, name: &str) {
        match source::environment(name, None) {
            Ok(s) => self.request_environment(s),
            Err(e) => self.error(format!("{e} (keeping {})", self.env_label)),
        }
    }

    /// The panel's text field.
    pub fn request_environment_text(&mut self) {
        let name = self.env_text.clone();
        self.request_environment_named(&name);
    }

    /// A file dropped on the window: an environment map or a glTF model by
    /// its extension, named like a typed path.
    pub fn dropped_file(&mut self, path: std::path::PathBuf) {
        if source::is_environment_file(&path) {
            self.env_text = path.display().to_string();
            self.request_environment_text();
        } else if lumo_io::gltf::is_model_file(&path) {
            self.open_model(&path.display().to_string());
        } else {
            self.error(format!(
                "{}: neither an environment map (.{}) nor a glTF model (.gltf, .glb)",
                path.display(),
                source::ENVIRONMENT_EXTENSIONS.join(", .")
            ));
        }
    }

    /// Replace the scene by the model (or scene file) `name` names, under
    /// the environment on screen at the current size; the camera becomes
    /// the model's (or its framing camera) and `R` returns there. A file
    /// that fails to load is one error line, the current scene kept.
    pub fn open_model(&mut self, name: &str) {
        match lumo_app::scene::load(name) {
            Ok(loaded) => {
                let mut scene = loaded.scene;
                scene.environment = self.scene.environment.clone();
                scene.width = self.scene.width;
                scene.height = self.scene.height;
                for w in loaded.warnings {
                    self.push(Level::Warning, w);
                }
                let triangles: usize = scene.meshes.iter().map(|m| m.triangle_count()).sum();
                self.info(format!(
                    "opened {name}: {} meshes, {triangles} triangles",
                    scene.meshes.len()
                ));
                self.orbit = Orbit::from_camera(&scene.camera);
                self.home = self.orbit;
                self.selected = None;
                self.scene = scene;
                self.changes.scene = true;
            }
            Err(e) => self.error(format!("{e} (keeping the current scene)")),
        }
    }

    pub fn loading(&self) -> Option<String> {
        self.pending.as_ref().map(|p| source::label(&p.spec.source))
    }

    /// The finished load, if any: on success the new environment (the
    /// scene's spec now names it); on failure the error is logged and the
    /// current environment stays.
    pub fn poll_environment(&mut self) -> Option<LoadedEnvironment> {
        let p = self.pending.as_ref()?;
        let result = match p.rx.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => Err("the loader thread stopped without an answer".into()),
        };
        self.finish_load(result)
    }

    /// [`Self::poll_environment`], waiting for the load to finish (scripted
    /// runs and tests).
    pub fn wait_environment(&mut self) -> Option<LoadedEnvironment> {
        let p = self.pending.as_ref()?;
        let result =
            p.rx.recv()
                .unwrap_or_else(|_| Err("the loader thread stopped without an answer".into()));
        self.finish_load(result)
    }

    fn finish_load(&mut self, result: Result<Loaded, String>) -> Option<LoadedEnvironment> {
        let p = self.pending.take()?;
        let label = source::label(&p.spec.source);
        match result {
            Ok(Loaded { env, bad_texels }) => {
                if bad_texels > 0 {
                    self.push(
                        Level::Warning,
                        environment::bad_texels_message(&p.spec.source, bad_texels),
                    );
                }
                self.info(format!(
                    "environment {label} ({}x{})",
                    env.equirect.width(),
                    env.equirect.height()
                ));
                self.scene.environment.source = p.spec.source.clone();
                self.accepted_scene.environment.source = p.spec.source;
                self.env_label = label.clone();
                // Rotation or intensity may have moved during the load.
                self.changes.env_params = true;
                Some(LoadedEnvironment {
                    environment: env,
                    label,
                })
            }
            Err(e) => {
                self.error(format!("{e} (keeping {})", self.env_label));
                None
            }
        }
    }

    /// Rotation or intensity edited.
    pub fn environment_params_changed(&mut self) {
        let env = &mut self.scene.environment;
        if !env.rotation_deg.is_finite() {
            env.rotation_deg = 0.0;
        }
        if !(env.intensity.is_finite() && env.intensity >= 0.0) {
            env.intensity = 1.0;
        }
        self.changes.env_params = true;
    }

    // ------------------------------------------------ renderer handshake

    /// The renderer took the scene.
    pub fn scene_accepted(&mut self) {
        self.accepted_scene = self.scene.clone();
        self.changes.scene = false;
    }

    /// The renderer refused the scene: log why, go back to the last one it
    /// took (materials and model; the camera and size stay as moved, since
    /// they cannot be what it refused).
    pub fn scene_refused(&mut self, why: &str) {
        self.error(format!("{why}; change undone"));
        let (camera, w, h) = (self.scene.camera, self.scene.width, self.scene.height);
        self.scene = self.accepted_scene.clone();
        self.scene.camera = camera;
        self.scene.width = w;
        self.scene.height = h;
        // The kept camera and size still need to reach the renderer.
        self.changes.scene = (camera, w, h)
            != (
                self.accepted_scene.camera,
                self.accepted_scene.width,
                self.accepted_scene.height,
            );
    }

    /// Settings edited: checked now, so a bad value is reported and undone
    /// before it reaches the renderer.
    pub fn settings_changed(&mut self) {
        match self.settings.validate() {
            Ok(()) => self.changes.options = true,
            Err(e) => {
                self.error(format!("{e}; change undone"));
                self.settings = self.accepted_settings;
            }
        }
    }

    /// Settings chosen before the renderer exists (they are its first).
    pub fn set_initial_settings(&mut self, settings: ViewSettings) {
        self.settings = settings;
        self.accepted_settings = settings;
    }

    pub fn settings_accepted(&mut self) {
        self.accepted_settings = self.settings;
        self.changes.options = false;
    }

    pub fn settings_refused(&mut self, why: &str) {
        self.error(format!("{why}; change undone"));
        self.settings = self.accepted_settings;
        self.changes.options = false;
    }

    /// Display-only settings (exposure, tone map, target) need no new
    /// frame: keep them without restarting.
    pub fn display_changed(&mut self) {
        match self.settings.exposure.exposure() {
            Ok(_) => {
                self.accepted_settings.exposure = self.settings.exposure;
                self.accepted_settings.tonemap = self.settings.tonemap;
                self.accepted_settings.target_spp = self.settings.target_spp;
            }
            Err(e) => {
                self.error(format!("{e}; change undone"));
                self.settings.exposure = self.accepted_settings.exposure;
            }
        }
    }

    /// The selected sphere's material index and how many spheres share it.
    pub fn selected_material(&self) -> Option<(usize, usize)> {
        let s = self.scene.spheres.get(self.selected?)?;
        let shared = self.scene.spheres.iter().filter(|o| o.material == s.material).count();
        (s.material < self.scene.materials.len()).then_some((s.material, shared))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> ViewerState {
        let mut s = ViewerState::new(Scene::spheres(), ViewSettings::default());
        s.echo = false;
        s
    }

    fn temp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("lumo-view-state-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn a_bad_name_or_file_is_reported_and_the_environment_stays() {
        let mut s = state();
        let before = s.scene.environment.clone();
        // A name that names nothing: one line at once, no load.
        s.env_text = "/nonexistent/studio.hdr".into();
        s.request_environment_text();
        assert!(s.loading().is_none());
        // A file that exists but does not read: the load fails.
        let corrupt = temp("corrupt.hdr");
        std::fs::write(&corrupt, b"#?RADIANCE\nthis is not a picture").unwrap();
        s.env_text = corrupt.display().to_string();
        s.request_environment_text();
        assert!(s.loading().is_some());
        assert!(s.wait_environment().is_none());
        assert!(s.loading().is_none());
        assert_eq!(s.scene.environment, before);
        assert_eq!(s.env_label, "built-in sky");
        let errors: Vec<&str> = s.errors().collect();
        assert_eq!(errors.len(), 2);
        for (e, file) in errors.iter().zip(["studio.hdr", "corrupt.hdr"]) {
            assert!(
                e.contains(file) && e.contains("keeping built-in sky") && !e.contains('\n'),
                "{e}"
            );
        }
        assert!(s.banner.is_some());
        assert!(!s.changes.any());
    }

    #[test]
    fn a_good_load_replaces_the_environment_and_keeps_rotation() {
        let mut s = state();
        s.scene.environment.rotation_deg = 90.0;
        s.request_environment(EnvSource::Builtin("white".into()));
        let env = s.wait_environment().expect("white loads");
        assert_eq!(env.label, "built-in white");
        assert_eq!(env.environment.rotation_deg(), 90.0);
        assert_eq!(s.scene.environment.source, EnvSource::Builtin("white".into()));
        assert!(s.changes.env_params);
        assert_eq!(s.errors().count(), 0);
    }

    #[test]
    fn dropping_a_non_map_or_a_missing_file_is_an_error_without_a_load() {
        let mut s = state();
        s.dropped_file("notes.txt".into());
        assert!(s.loading().is_none());
        assert_eq!(s.errors().count(), 1);
        s.dropped_file("/nonexistent/x.EXR".into());
        assert!(s.loading().is_none());
        assert_eq!(s.errors().count(), 2);
        let map = temp("dropped.EXR");
        std::fs::write(&map, b"x").unwrap();
        s.dropped_file(map);
        assert!(s.loading().is_some());
        // A model replaces the scene (its own camera, R returns there); a
        // broken one is one error and the scene stays.
        let broken = temp("broken.gltf");
        std::fs::write(&broken, b"{").unwrap();
        let before = s.scene.clone();
        s.dropped_file(broken);
        assert_eq!(s.errors().count(), 3);
        assert_eq!(s.scene, before);
        let model = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../lumo-io/tests/data/ClearCoatTest/ClearCoatTest.gltf"
        );
        s.dropped_file(model.into());
        assert_eq!(s.errors().count(), 3, "{:?}", s.messages());
        assert!(!s.scene.meshes.is_empty() && s.changes.scene);
        assert_eq!(s.scene.environment, before.environment);
        assert_eq!(s.home, s.orbit);
    }

    #[test]
    fn a_refused_scene_is_undone_but_the_camera_move_survives() {
        let mut s = state();
        let m = s.scene.spheres[0].material;
        let old_roughness = s.scene.materials[m].1.roughness;
        s.scene.materials[m].1.roughness = 0.9;
        s.orbit.orbit(100.0, 0.0);
        s.camera_moved();
        s.scene_refused("material has an image mask");
        assert_eq!(s.scene.materials[m].1.roughness, old_roughness);
        assert_eq!(s.scene.camera, s.orbit.camera());
        assert!(s.changes.scene, "the moved camera is still to be sent");
        s.scene_accepted();
        assert!(!s.changes.scene);
    }

    #[test]
    fn invalid_settings_never_reach_the_renderer() {
        let mut s = state();
        s.settings.mc.diffuse_samples = 0;
        s.settings.mc.specular_samples = 0;
        s.settings_changed();
        assert!(!s.changes.options);
        assert_eq!(s.settings, ViewSettings::default());
        s.settings.mc.diffuse_samples = crate::settings::MAX_SAMPLES_PER_FRAME + 1;
        s.settings_changed();
        assert_eq!(s.settings, ViewSettings::default());
        s.settings.exposure.physical = true;
        s.settings.exposure.camera.shutter_s = -1.0;
        s.display_changed();
        assert!(!s.settings.exposure.physical);
        assert_eq!(s.errors().count(), 3);
    }

    #[test]
    fn selection_reports_shared_materials() {
        let mut s = state();
        assert_eq!(s.selected_material(), None);
        s.selected = Some(9);
        assert_eq!(s.selected_material(), Some((9, 1)));
        s.scene.spheres[10].material = 9;
        assert_eq!(s.selected_material(), Some((9, 2)));
        s.selected = Some(1000);
        assert_eq!(s.selected_material(), None);
    }

    #[test]
    fn the_log_is_bounded() {
        let mut s = state();
        for i in 0..(LOG_LINES + 10) {
            s.info(format!("{i}"));
        }
        assert_eq!(s.messages().len(), LOG_LINES);
        assert_eq!(s.messages()[0].text, "10");
    }
}
