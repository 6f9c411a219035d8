//! lumo-app: the application layer every front end shares — the `lumo`
//! command line, the viewer, and (later) the Python module. A front end
//! parses, calls this crate, and prints; if two front ends would need the
//! same ten lines, they are here.
//!
//! - [`args`]: the clap argument groups the commands flatten in (scene
//!   overrides, sampling, exposure and display, device and adapter), so a
//!   flag is spelled, documented and validated once.
//! - [`scene`] and [`environment`]: naming (one rule, `lumo_io::source`),
//!   loading and overriding scenes and environments; a KTX2 chain read back
//!   as a baked IBL.
//! - [`exposure`]: manual EV or a physical camera, from flags and the scene.
//! - [`plan`]: sample counts and the GPU's frame plan, so the CPU and GPU
//!   render the same command with the same estimator and sample budget.
//! - [`device`]: `--device cpu|gpu|auto` (which renderer) with the one
//!   fallback rule; `--adapter` picks the GPU adapter.
//! - [`render`]: a render request run on the CPU or the GPU, display bytes
//!   included; [`bake`] and [`bundle`]: the precomputed-IBL pipeline and the
//!   files it writes; [`target`]: the files of each consumer (`--target`
//!   bevy, gltf, filament, three, cesium); [`batch`]: many maps in one run
//!   (inputs, shards, skips, the manifest).
//! - [`output`], [`notes`], [`pool`]: output kinds and writing, one-line
//!   messages for the front end, the worker-thread pool.
//! - [`info`]: statistics of an environment map.

pub mod args;
pub mod bake;
pub mod batch;
pub mod bundle;
pub mod device;
pub mod environment;
pub mod exposure;
pub mod info;
pub mod notes;
pub mod output;
pub mod plan;
pub mod pool;
pub mod render;
pub mod scene;
pub mod target;

pub use device::Device;
pub use notes::Notes;
