//! What the renderer's estimators need beyond the scene: the lumo-core
//! environment on screen (the reference mode uploads its equirect and
//! importance tables) and the prefiltered IBL baked from it (GGX mips, SH9
//! irradiance, DFG tables — `lumo_cpu::bake::bake_ibl`, the bake `lumo
//! render --mode prefiltered` runs). The bake takes a second or more, so it
//! runs on a worker thread (a page: its Web Worker, `crate::worker`) while
//! the view keeps drawing; [`ShadingData::sync`]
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
    /// A page's bake worker (dropped with its bake: a stale one stops).
    #[cfg(target_arch = "wasm32")]
    worker: Option<crate::worker::Running>,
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
            #[cfg(target_arch = "wasm32")]
            worker: None,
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
        #[cfg(target_arch = "wasm32")]
        {
            self.worker = None;
        }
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
        #[cfg(target_arch = "wasm32")]
        {
            self.worker = None;
        }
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
        // A page bakes the map in its Web Worker (the page keeps drawing),
        // and makes the scene's IBL of the answer (crate::worker).
        #[cfg(target_arch = "wasm32")]
        {
            self.worker = crate::worker::bake_ibl(env, scene, tx);
        }
        #[cfg(not(target_arch = "wasm32"))]
        crate::background::spawn("lumo-ibl-bake", move || {
            // A newer environment may have made this bake moot.
            let _ = tx.send(lumo_cpu::bake::bake_ibl(&scene, &env, &|_| {}));
        })?;
        self.bake = Some((self.generation, brdf, rx));
        Ok(())
    }

    /// The worker's side of a page's map bake: `lumo_cpu::bake::bake_map`
    /// of the equirect `rgb` (`width` × `height`) as an environment of its
    /// own (the page's is made from the same texels by the same code), with
    /// `bake_ibl`'s extraction, as f32s ([`lumo_cpu::bake::BakedMap::to_f32s`]).
    pub fn bake_map_f32s(width: usize, height: usize, rgb: &[f32]) -> Result<Vec<f32>, String> {
        let pixels = rgb.chunks_exact(3).map(lumo_core::glam::Vec3::from_slice).collect();
        let image = lumo_core::image::Image::from_pixels(width, height, pixels)
            .filter(|_| rgb.len() == 3 * width * height)
            .ok_or_else(|| format!("a map bake of {width}×{height} texels was given {} values", rgb.len()))?;
        let env = Environment::from_equirect(image, 0.0, 1.0);
        let extract = lumo_core::environment::extract::ExtractOptions::default();
        Ok(lumo_cpu::bake::bake_map(&env, Some(&extract), &|_| {}).to_f32s())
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

#[cfg(test)]
mod tests {
    use super::ShadingData;
    use lumo_core::scene::{EnvSource, EnvironmentSpec};

    /// The page's worker bakes the map from the texels of the page's own
    /// environment (turned and scaled there): the same values, to the bit,
    /// as the map bake of that environment.
    #[test]
    fn the_workers_map_bake_is_the_pages() {
        let spec = EnvironmentSpec {
            source: EnvSource::Builtin("sky".into()),
            rotation_deg: 30.0,
            intensity: 2.0,
        };
        let env = lumo_app::environment::load(&spec).unwrap().env;
        let img = env.equirect.image();
        let rgb: Vec<f32> = img.pixels.iter().flat_map(|p| p.to_array()).collect();
        let worker = ShadingData::bake_map_f32s(img.width, img.height, &rgb).unwrap();
        let extract = lumo_core::environment::extract::ExtractOptions::default();
        let page = lumo_cpu::bake::bake_map(&env, Some(&extract), &|_| {}).to_f32s();
        assert!(worker.iter().map(|v| v.to_bits()).eq(page.iter().map(|v| v.to_bits())));
        assert!(ShadingData::bake_map_f32s(4, 2, &[0.0; 5]).is_err());
    }
}
