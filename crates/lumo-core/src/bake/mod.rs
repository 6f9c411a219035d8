//! Precomputed image-based lighting (Karis 2013's split sum; Filament's
//! cmgen; glTF-IBL-Sampler): prefiltered specular mips, SH irradiance and
//! the DFG lookup table. Free, stateless functions over environment views;
//! parallelism and progress are the caller's (lumo-cpu drives them with rayon).

pub mod dfg;
pub mod irradiance;
pub mod prefilter;
pub mod sh;
