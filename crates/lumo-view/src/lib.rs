//! lumo-view: the interactive viewer behind `lumo view` — a winit window
//! with a wgpu surface and an egui panel over lumo-gpu's progressive
//! renderer. A front end on lumo-app: scenes, environments (one naming
//! rule, one loader), overrides, exposure and output kinds are lumo-app's
//! and lumo-io's, exactly as `lumo render` meets them; this crate holds
//! what only a window needs.
//!
//! - [`background`]: jobs off the window's thread (a thread, or at once
//!   in a browser page without threads).
//! - [`given`]: files handed over as bytes (a page's picker or drop):
//!   an environment or a glTF model.
//! - [`config`]: what a front end hands the viewer and gets back (the
//!   configuration, the scripted run, the report), and `INPUT` as a scene
//!   or an environment.
//! - [`settings`]: the estimator (lumo-core's `Mode`, accumulated or not),
//!   its per-frame sample counts, pre-pass, exposure, tone map.
//! - [`state`]: the state machine between the panel and the renderer
//!   (changes, refusals undone, background loads, the message log).
//! - [`shading`]: the estimators' data (reference tables, the baked
//!   prefiltered IBL) kept in step with the mode and the environment.
//! - [`orbit`]: the orbit / pan / zoom camera (pure maths).
//! - [`pick`]: clicking a sphere (lumo-core's camera ray against the scene).
//! - [`screenshot`]: the rendered image to PNG or EXR.
//! - [`export`]: the environment baked for an engine (`--target`): files
//!   beside the screenshots, or a page's zip download (a Web Worker bakes).
//! - [`ui`]: the egui panel and the image view.
//! - `worker` (wasm32): the page's Web Worker for both bakes (the
//!   prefiltered IBL's map, the bake for an engine).
//! - `app`: the winit application — window and device, frames, scripted
//!   runs and the benchmark, captures.

pub mod background;
pub mod config;
pub mod export;
pub mod given;
pub mod orbit;
pub mod pick;
pub mod screenshot;
pub mod settings;
pub mod shading;
pub mod state;
pub mod ui;

mod app;
mod fonts;
#[cfg(target_arch = "wasm32")]
mod worker;

#[cfg(not(target_arch = "wasm32"))]
pub use app::run;
#[cfg(target_arch = "wasm32")]
pub use app::{ask_export, give_file, run_web};
pub use config::{BenchResult, Report, Script, ViewConfig, SOFTWARE_SAMPLES_PER_FRAME};
