//! lumo's file formats. Formats know nothing of rendering: they turn files
//! into [`lumo_core::image::Image`]s (linear RGB) and scene descriptions, and
//! back. Every error names the file and the problem in one line.

pub mod error;
pub mod exr;
pub mod exr_dwa;
pub mod faces;
pub mod hdr;
pub mod ktx2;
pub mod output;
pub mod png;
pub mod scene;
pub mod sh_json;
