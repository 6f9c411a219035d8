//! lumo-view: the interactive viewer behind `lumo view` — a winit window
//! with a wgpu surface and an egui panel over lumo-gpu's progressive
//! renderer.
//!
//! - [`orbit`]: the orbit / pan / zoom camera (pure maths).
//! - [`pick`]: clicking a sphere (CPU camera ray against the spheres).
//! - [`settings`]: estimator, sample counts, pre-pass, exposure, tone map.
//! - [`envload`]: loading an environment (built-in, .hdr, .exr, .ktx2).
//! - [`shading`]: the estimators' data (reference tables, the baked
//!   prefiltered IBL) kept in step with the mode and the environment.
//! - [`state`]: the state machine between the panel and the renderer
//!   (changes, refusals undone, background loads, the message log).
//! - `ui`: the egui panel and the image view.
//! - `app`: the winit application — surface, frames, screenshots,
//!   scripted runs and the benchmark.

pub mod envload;
pub mod orbit;
pub mod pick;
pub mod screenshot;
pub mod settings;
pub mod shading;
pub mod state;
pub mod ui;

mod app;
mod fonts;

pub use app::{run, BenchResult, Report, Script, ViewConfig, SOFTWARE_SAMPLES_PER_FRAME};
