//! Precomputed image-based lighting (Karis 2013's split sum; Filament's
//! cmgen; glTF-IBL-Sampler): prefiltered specular mips, SH irradiance and
//! the DFG lookup table. Free, stateless functions over environment views;
//! parallelism and progress are the caller's (lumo-cpu drives them with rayon).
//!
//! The specular prefilter, one concept a module: [`prefilter`] (the GGX
//! kernel of filtered importance sampling), [`roughness`] (which perceptual
//! roughness each mip holds), [`samples`] (taps per mip), [`bright`] (the
//! brightest texels integrated exactly, the setup the CPU and GPU bakes
//! share), [`truth`] (the ground truths it is measured against). Diffuse:
//! [`sh`] (nine coefficients) and [`irradiance`] (a cosine-convolved cube).
//! [`dfg`]: the split sum's second factor.

pub mod bright;
pub mod dfg;
pub mod irradiance;
pub mod prefilter;
pub mod roughness;
pub mod samples;
pub mod sh;
pub mod sheen;
pub mod truth;
