//! What the renderer's estimators need beyond the scene: the lumo-core
//! environment on screen (the reference mode uploads its equirect and
//! importance tables) and the prefiltered IBL baked from it (GGX mips, SH9
//! irradiance, DFG tables — `lumo_cpu::bake::bake_ibl`, the bake `lumo
//! render --mode prefiltered` runs). The bake takes a second or more, so it
//! runs on a worker thread while the view keeps drawing; [`ShadingData::sync`]
//! brings the renderer's estimator in line with the chosen mode whenever the
//! mode, the environment, its rotation or intensity, or the BRDF model change.

use crate::settings::ViewSettings;
use lumo_core::brdf::BrdfModel;
use lumo_core::environment::Environment;
use lumo_core::estimate::prefiltered::PrefilteredIbl;
use lumo_core::estimate::Mode;
use lumo_core::scene::Scene;
use lumo_gpu::renderer::Renderer;
use lumo_gpu::GpuContext;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::Arc;

/// Whether the renderer now runs the estimator asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SyncState {
    Ready,
    /// The prefiltered IBL is being baked; the renderer shades with mc meanwhile.
    Baking,
}

pub struct ShadingData {
    env: Arc<Environment>,
    /// Counts environments, so that a bake or an upload of an older one is known.
    generation: u64,
    reference_for: Option<u64>,
    ibl: Option<(u64, PrefilteredIbl)>,
    /// The BRDF model the IBL's DFG tables were computed for.
    ibl_brdf: Option<BrdfModel>,
    bake: Option<(u64, BrdfModel, Receiver<PrefilteredIbl>)>,
}

impl ShadingData {
    pub fn new(env: Environment) -> ShadingData {
        ShadingData {
            env: Arc::new(env),
            generation: 0,
            reference_for: None,
            ibl: None,
            ibl_brdf: None,
            bake: None,
        }
    }

    pub fn environment(&self) -> &Environment {
        &self.env
    }

    /// A new environment: the reference tables and the IBL are stale.
    pub fn set_environment(&mut self, env: Environment) {
        self.env = Arc::new(env);
        self.generation += 1;
        self.reference_for = None;
        self.ibl = None;
        self.bake = None;
    }

    /// A new renderer holds none of the uploads.
    pub fn renderer_replaced(&mut self) {
        self.reference_for = None;
    }

    pub fn baking(&self) -> bool {
        self.bake.is_some()
    }

    /// Collect a finished bake (waiting for it if `wait`); true when one
    /// arrived for the current environment.
    pub fn poll_bake(&mut self, wait: bool) -> bool {
        let Some((generation, brdf, rx)) = &self.bake else {
            return false;
        };
        let got = if wait {
            rx.recv().ok()
        } else {
            match rx.try_recv() {
                Ok(ibl) => Some(ibl),
                Err(TryRecvError::Empty) => return false,
                Err(TryRecvError::Disconnected) => None,
            }
        };
        let (generation, brdf) = (*generation, *brdf);
        self.bake = None;
        match got {
            Some(ibl) if generation == self.generation => {
                self.ibl = Some((generation, ibl));
                // bake_ibl computed the DFG tables for the scene it was given.
                self.ibl_brdf = Some(brdf);
                true
            }
            _ => false,
        }
    }

    fn start_bake(&mut self, scene: &Scene) -> Result<(), String> {
        let (tx, rx) = mpsc::channel();
        let brdf = scene.brdf;
        let (env, scene) = (self.env.clone(), scene.clone());
        crate::background::spawn("lumo-ibl-bake", move || {
            // A newer environment may have made this bake moot.
            let _ = tx.send(lumo_cpu::bake::bake_ibl(&scene, &env, &|_| {}));
        })?;
        self.bake = Some((self.generation, brdf, rx));
        Ok(())
    }

    /// Make the renderer shade as `settings.mode` asks, for `scene` (its
    /// BRDF model and environment rotation and intensity). Uploads only
    /// what is stale. `wait`: block on a bake (scripted runs) instead of
    /// shading with mc until it is done. Err: why the mode cannot be drawn
    /// (the caller undoes the change).
    pub fn sync(
        &mut self,
        ctx: &GpuContext,
        renderer: &mut Renderer,
        scene: &Scene,
        settings: &ViewSettings,
        wait: bool,
    ) -> Result<SyncState, String> {
        match settings.mode {
            Mode::Mc => {
                if renderer.mode() != Mode::Mc {
                    renderer.set_reference(ctx, false).map_err(|e| e.to_string())?;
                }
                Ok(SyncState::Ready)
            }
            Mode::Reference => {
                if renderer.mode() != Mode::Reference || self.reference_for != Some(self.generation) {
                    renderer.set_reference(ctx, true).map_err(|e| e.to_string())?;
                    self.reference_for = Some(self.generation);
                }
                Ok(SyncState::Ready)
            }
            Mode::Prefiltered => {
                if self.ibl.is_none() {
                    if self.bake.is_none() {
                        self.start_bake(scene)?;
                    }
                    if !(wait && self.poll_bake(true)) {
                        if renderer.mode() != Mode::Mc {
                            renderer.set_reference(ctx, false).map_err(|e| e.to_string())?;
                        }
                        return Ok(SyncState::Baking);
                    }
                }
                let Some((_, ibl)) = self.ibl.as_mut() else {
                    return Ok(SyncState::Baking);
                };
                if self.ibl_brdf != Some(scene.brdf) {
                    // Cheap (~10 ms a table): one per (distribution, shadowing) pair.
                    ibl.dfg = lumo_cpu::bake::dfg_tables(scene);
                    self.ibl_brdf = Some(scene.brdf);
                }
                ibl.intensity = scene.environment.intensity;
                ibl.multiscatter = settings.multiscatter;
                renderer
                    .set_prefiltered(ctx, Some((ibl, scene.environment.rotation_deg)))
                    .map_err(|e| e.to_string())?;
                Ok(SyncState::Ready)
            }
        }
    }
}
