//! Files handed over as bytes rather than paths — a browser page's file
//! picker or drop (crates/lumo-web) — decoded by the same rules as files on
//! disk: an environment (`.hdr`, `.exr`, `.ktx2`: lumo-app's
//! `decode_file_bytes`) or a glTF model (`.glb`, or a `.gltf` with data
//! URIs: lumo-io's `model_scene_from_bytes`, the scene `lumo view
//! MODEL.glb` opens). A bad file is one error line naming it; what is on
//! screen stays.

use crate::orbit::Orbit;
use crate::state::{Level, ViewerState};
use lumo_app::environment;
use lumo_io::source;
use std::path::Path;

impl ViewerState {
    /// A file's bytes named `name`: a model opens as the scene, anything
    /// else loads as the environment.
    pub fn open_bytes(&mut self, name: &str, bytes: &[u8]) {
        if source::has_extension(Path::new(name), &["gltf", "glb"]) {
            self.open_model_bytes(name, bytes);
        } else {
            self.request_environment_bytes(name, bytes);
        }
    }

    /// Load an environment file's bytes: decoded, then loaded as any other
    /// source.
    pub fn request_environment_bytes(&mut self, name: &str, bytes: &[u8]) {
        match environment::decode_file_bytes(name, bytes) {
            Ok((source, bad)) => {
                if bad > 0 {
                    self.push(Level::Warning, environment::bad_texels_message(&source, bad));
                }
                self.request_environment(source);
            }
            Err(e) => self.error(format!("{e} (keeping {})", self.env_label)),
        }
    }

    /// Open a glTF model's bytes as the scene — the model alone, its own
    /// camera or one framing it, as `lumo view MODEL.glb` shows it — under
    /// the environment on screen. The camera's home becomes the model's.
    pub fn open_model_bytes(&mut self, name: &str, bytes: &[u8]) {
        match lumo_io::scene::model_scene_from_bytes(bytes, Path::new(name)) {
            Ok((mut scene, warnings)) => {
                for w in warnings {
                    self.push(Level::Warning, format!("{name}: {w}"));
                }
                scene.environment = self.scene.environment.clone();
                scene.brdf = self.scene.brdf;
                if self.follow_viewport {
                    (scene.width, scene.height) = (self.scene.width, self.scene.height);
                }
                self.orbit = Orbit::from_camera(&scene.camera);
                self.home = self.orbit;
                self.selected = None;
                self.scene = scene;
                self.changes.scene = true;
                self.info(format!("opened {name}"));
            }
            Err(e) => self.error(format!("{e} (keeping the scene)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::settings::ViewSettings;
    use crate::state::ViewerState;
    use lumo_core::scene::{EnvSource, Scene};

    fn state() -> ViewerState {
        let mut s = ViewerState::new(Scene::spheres(), ViewSettings::default());
        s.echo = false;
        s
    }

    #[test]
    fn bad_bytes_are_one_line_naming_the_file_and_keep_what_is_shown() {
        let mut s = state();
        let spheres = s.scene.spheres.len();
        s.open_bytes(
            "broken.hdr",
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n",
        );
        s.open_bytes("model.glb", b"glTF\x02\x00\x00\x00");
        s.open_bytes("notes.txt", b"hello");
        let errors: Vec<&str> = s.errors().collect();
        assert_eq!(errors.len(), 3, "{errors:?}");
        for (e, name) in errors.iter().zip(["broken.hdr", "model.glb", "notes.txt"]) {
            assert!(e.contains(name) && !e.contains('\n'), "{e}");
        }
        assert_eq!(s.scene.spheres.len(), spheres);
        assert_eq!(s.scene.environment.source, EnvSource::Builtin("sky".into()));
        assert!(s.loading().is_none());
    }

    #[test]
    fn a_good_map_loads_and_a_model_becomes_the_scene() {
        let mut s = state();
        // A 2 × 1 Radiance map, flat scanlines.
        let mut hdr = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n".to_vec();
        hdr.extend_from_slice(&[128, 128, 128, 129, 64, 64, 64, 129]);
        s.open_bytes("tiny.hdr", &hdr);
        assert!(s.errors().next().is_none(), "{:?}", s.errors().collect::<Vec<_>>());
        assert!(s.loading().is_some());
        // A one-triangle glTF with its buffer as a data URI.
        let gltf = include_bytes!("../tests/data/triangle.gltf");
        s.open_bytes("triangle.gltf", gltf);
        assert!(s.errors().next().is_none(), "{:?}", s.errors().collect::<Vec<_>>());
        assert!(s.scene.spheres.is_empty() && !s.scene.meshes.is_empty());
        assert!(s.changes.scene);
        assert_eq!(s.scene.environment.source, EnvSource::Builtin("sky".into()));
    }
}
