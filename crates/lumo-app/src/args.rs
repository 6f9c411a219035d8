//! The command-line argument groups the commands share (`#[command(flatten)]`):
//! each flag spelled, documented, parsed and checked once, so `lumo render`,
//! `lumo view`, `lumo bench` and `lumo bake` cannot drift apart. Every
//! enumerated flag is a clap `ValueEnum` (lumo-core's `Mode`, `BrdfModel`,
//! `Tonemap`, lumo-io's `Ktx2Format`, lumo-gpu's `Adapter`, this crate's
//! `Device` and `MipMapping`).

use crate::device::{Adapter, Device};
use crate::plan::Counts;
use crate::scene::Overrides;
use clap::Args;
use lumo_core::brdf::BrdfModel;
use lumo_core::estimate::Mode;
use lumo_core::sensor::{Exposure, PhysicalCamera};
use lumo_core::tonemap::Tonemap;

/// What the command line changes of a scene.
#[derive(Args, Clone, Debug, Default)]
pub struct SceneArgs {
    /// Environment: an .hdr/.exr/.ktx2 file or a built-in (sky, white, axes); overrides the scene's.
    #[arg(long)]
    pub env: Option<String>,
    /// Environment rotation about +Y in degrees (overrides the scene's).
    #[arg(long, allow_hyphen_values = true)]
    pub rotation: Option<f32>,
    /// Environment intensity multiplier (overrides the scene's).
    #[arg(long)]
    pub intensity: Option<f32>,
    /// BRDF model (overrides the scene's).
    #[arg(long, value_enum)]
    pub brdf: Option<BrdfModel>,
    /// Image width (default: the scene's).
    #[arg(long)]
    pub width: Option<usize>,
    /// Image height (default: the scene's).
    #[arg(long)]
    pub height: Option<usize>,
}

impl SceneArgs {
    pub fn overrides(&self) -> Overrides {
        Overrides {
            env: self.env.clone(),
            rotation_deg: self.rotation,
            intensity: self.intensity,
            brdf: self.brdf,
            width: self.width,
            height: self.height,
        }
    }
}

/// The estimator and its sample counts.
#[derive(Args, Clone, Debug, Default)]
pub struct SamplingArgs {
    /// mc (the lecture's estimator), reference (converged MIS ground truth) or
    /// prefiltered (split sum from baked mips, SH irradiance and DFG table).
    #[arg(long, value_enum, default_value_t = Mode::Mc)]
    pub mode: Mode,
    /// Samples per pixel: each lobe's count in mc, the total in reference, the
    /// sub-pixel positions in prefiltered (default 16).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Diffuse samples per pixel (mc).
    #[arg(long)]
    pub diffuse_spp: Option<u32>,
    /// Specular samples per pixel (mc).
    #[arg(long)]
    pub specular_spp: Option<u32>,
    /// Cosine-weighted diffuse sampling instead of the lecture's uniform hemisphere (mc).
    #[arg(long)]
    pub cosine: bool,
    /// Turn off filtered importance sampling (mc reads only the full-resolution map).
    #[arg(long)]
    pub no_filter: bool,
    /// Multiple-scattering energy compensation in the prefiltered mode.
    #[arg(long)]
    pub multiscatter: bool,
    /// Prefiltered mode: keep the map's bright sources (a sun, softboxes) in
    /// the prefiltered cube and SH instead of shading them as extracted cap
    /// lights (the split sum of the whole map, as other engines bake).
    #[arg(long)]
    pub no_extract: bool,
    /// Seed of the per-pixel sample rotations (the image is a pure function of it).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Reference: scattering events per path (1: direct lighting, as a path
    /// tracer's max depth 2; more adds interreflection between objects).
    #[arg(long, default_value_t = 1)]
    pub bounces: u32,
}

impl SamplingArgs {
    pub fn counts(&self) -> Counts {
        Counts {
            spp: self.spp,
            diffuse_spp: self.diffuse_spp,
            specular_spp: self.specular_spp,
            cosine: self.cosine,
            no_filter: self.no_filter,
            seed: self.seed,
            bounces: self.bounces,
        }
    }

    /// Whether any sample count was given (the viewer picks its own otherwise).
    pub fn any_count(&self) -> bool {
        self.spp.is_some() || self.diffuse_spp.is_some() || self.specular_spp.is_some()
    }
}

/// How linear radiance becomes a display image (PNG, the viewer's window).
#[derive(Args, Clone, Debug, Default)]
pub struct ExposureArgs {
    /// Exposure in stops: manual EV, or the compensation of a physical camera.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    /// Physical camera f-number (with --shutter and --iso, or the scene's camera).
    #[arg(long)]
    pub aperture: Option<f32>,
    /// Physical camera shutter time in seconds.
    #[arg(long)]
    pub shutter: Option<f32>,
    /// Physical camera ISO sensitivity.
    #[arg(long)]
    pub iso: Option<f32>,
    /// Tone map.
    #[arg(long, value_enum, default_value_t = Tonemap::PbrNeutral)]
    pub tonemap: Tonemap,
}

impl ExposureArgs {
    /// The exposure, with the scene's physical camera as the base.
    pub fn exposure(&self, scene_camera: Option<PhysicalCamera>) -> Result<Exposure, String> {
        crate::exposure::resolve(self.exposure, self.aperture, self.shutter, self.iso, scene_camera)
    }
}

/// Which renderer, and which GPU adapter.
#[derive(Args, Clone, Debug, Default)]
pub struct DeviceArgs {
    /// cpu (lumo's CPU renderer), gpu (the wgpu renderer) or auto (gpu where
    /// an adapter opens and the request is one it draws, else cpu).
    #[arg(long, value_enum, default_value_t = Device::Cpu)]
    pub device: Device,
    #[command(flatten)]
    pub adapter: AdapterArgs,
}

/// Which GPU adapter the GPU renderer runs on.
#[derive(Args, Clone, Debug, Default)]
pub struct AdapterArgs {
    /// hardware (a GPU), software (a CPU rasteriser such as Mesa's lavapipe)
    /// or auto (hardware if there is one).
    #[arg(long, value_enum, default_value_t = Adapter::Auto)]
    pub adapter: Adapter,
}

/// The viewer's interactive flags, one group for every front end that
/// opens it: `lumo view` flattens it beside its scripted-run and adapter
/// flags, and the browser page (crates/lumo-web) parses the same words from
/// its `?args=`, so a page and a command given the same words show the same
/// image. lumo-view turns it into a scene and settings
/// (`lumo_view::config::scene_and_settings`).
// The viewer's sample counts are per frame (a frame is redrawn, then
// accumulated): the shared flags' help says so here.
#[derive(Args, Debug)]
#[command(
    mut_arg("spp", |a| a.help(
        "Samples per pixel per frame, each lobe of both estimators: N diffuse + N specular (mc), \
         N environment + N BRDF (reference). Default 64; 8 on a software adapter"
    )),
    mut_arg("diffuse_spp", |a| a.help("Diffuse samples per pixel per frame (mc)")),
    mut_arg("specular_spp", |a| a.help("Specular samples per pixel per frame (mc)")),
    mut_arg("width", |a| a.help(
        "Image width (default: the window's image area; scripted runs: the scene's; --bench: 1280)"
    )),
    mut_arg("height", |a| a.help("Image height (default: as --width; --bench: 720)")),
)]
pub struct ViewerArgs {
    /// A built-in scene (spheres, layered, overlap), a TOML scene file, or an
    /// environment (.hdr, .exr, .ktx2, or sky, white, axes) to show the
    /// spheres scene under. Default: spheres on the built-in sky.
    pub input: Option<String>,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// mc: accumulate frames (new sample rotations and sub-pixel positions,
    /// unfiltered lookups: converges to the reference). The reference and
    /// prefiltered modes always accumulate.
    #[arg(long)]
    pub progressive: bool,
    /// Shade without the depth pre-pass.
    #[arg(long)]
    pub no_prepass: bool,
    /// Accumulating estimators stop at this many samples per pixel (0: never).
    #[arg(long, default_value_t = 1 << 16)]
    pub target_spp: u64,
    #[command(flatten)]
    pub exposure: ExposureArgs,
    /// Select this sphere (index in the scene's list) from the start.
    #[arg(long)]
    pub select: Option<usize>,
}

impl ViewerArgs {
    /// Whether an image size was given (else the image follows the window).
    pub fn sized(&self) -> bool {
        self.scene.width.is_some() || self.scene.height.is_some()
    }
}
