//! lumo's file formats. Formats know nothing of rendering: they turn files
//! into [`lumo_core::image::Image`]s (linear RGB) and scene descriptions, and
//! back. Every error names the file and the problem in one line.
//!
//! One module per format (`exr` with its DWA decoder `exr_dwa`, `hdr`,
//! `png`, `ktx1` (Filament), `ktx2`, `sh_json`, `scene`, `faces`, `gltf` models), plus what they share:
//! `error` (the one error type), `limits` (the bound on everything a file
//! declares, in one place), `atomic` (writing without partial files),
//! `image_file` (a linear image by extension) and `source` (what a name
//! means: the one rule for environment and scene names).

pub mod atomic;
pub mod error;
pub mod exr;
pub mod exr_dwa;
pub mod faces;
pub mod fuzzing;
pub mod gltf;
pub mod hdr;
pub mod image_file;
pub mod ktx1;
pub mod ktx2;
pub mod lights_json;
pub mod limits;
pub mod png;
pub mod scene;
pub mod sh_json;
pub mod source;
