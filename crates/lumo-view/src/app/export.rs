//! The app's side of [`crate::export`]: the panel's (or the page's) ask
//! starts a bake of the environment on screen, each frame shows its
//! progress, and the outcome goes to the log and the panel.

use super::App;
use crate::export::Export;
use lumo_app::target::Target;

impl App {
    /// Start baking the environment on screen for `t` (one at a time).
    pub(super) fn start_export(&mut self, t: Target) {
        if self.export.is_some() {
            return;
        }
        match Export::start(t, &self.state.scene.environment.source, &self.screenshot_dir) {
            Ok(x) => {
                self.state
                    .info(format!("baking {} for {}…", self.state.env_label, t.name()));
                self.info.last_export = None;
                self.export = Some(x);
            }
            Err(e) => self.export_failed(t, e),
        }
        self.poll_export();
    }

    fn export_failed(&mut self, t: Target, e: String) {
        self.info.last_export = Some(format!("failed: {e}"));
        self.state.error(format!("bake for {}: {e}", t.name()));
    }

    /// Take a finished bake's outcome; the panel's progress.
    pub(super) fn poll_export(&mut self) {
        if let Some((t, r)) = self.export.as_ref().and_then(|x| x.poll().map(|r| (x.target, r))) {
            self.export = None;
            match r {
                Ok(m) => {
                    self.state.info(m.clone());
                    self.info.last_export = Some(m);
                }
                Err(e) => self.export_failed(t, e),
            }
        }
        self.info.export = self.export.as_ref().map(|x| (x.target, x.fraction()));
    }
}
