//! What the panel controls, apart from the scene itself: the estimator and
//! its sample counts, the depth pre-pass, and the display (exposure, tone
//! map). Pure data with the conversions to the renderer's
//! [`RenderOptions`] and lumo-core's [`Exposure`].

use lumo_core::estimate::mc::McOptions;
use lumo_core::sensor::{Exposure, PhysicalCamera};
use lumo_core::tonemap::Tonemap;
use lumo_gpu::renderer::{RenderOptions, Shading};

/// The estimator the viewer draws with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ViewMode {
    /// The lecture's mc estimator: every frame the same image (filtered
    /// importance sampling if on), so the viewer draws it once per change.
    #[default]
    Mc,
    /// mc frames with new sample rotations and sub-pixel positions,
    /// unfiltered lookups, averaged: converges to the reference integral.
    Progressive,
    /// The progressive reference: lumo-core's MIS estimator (environment
    /// importance sampling + BRDF sampling) accumulated frame by frame —
    /// `lumo render --mode reference`.
    Reference,
    /// The split sum from a prefiltered IBL baked from the environment
    /// (GGX mips, SH9 irradiance, DFG tables); frames only move the sample
    /// inside the pixel.
    Prefiltered,
}

/// Frames (sub-pixel positions) the prefiltered mode accumulates, as
/// lumo-cpu's 16 sub-pixel samples.
pub const PREFILTERED_FRAMES: u32 = 16;

impl ViewMode {
    pub const ALL: [ViewMode; 4] = [
        ViewMode::Mc,
        ViewMode::Progressive,
        ViewMode::Reference,
        ViewMode::Prefiltered,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            ViewMode::Mc => "mc",
            ViewMode::Progressive => "progressive",
            ViewMode::Reference => "reference",
            ViewMode::Prefiltered => "prefiltered",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            ViewMode::Mc => "mc (lecture estimator)",
            ViewMode::Progressive => "mc, accumulated (unfiltered)",
            ViewMode::Reference => "progressive reference (MIS)",
            ViewMode::Prefiltered => "prefiltered (split sum)",
        }
    }

    /// The renderer's shading for this mode.
    pub fn shading(self) -> Shading {
        match self {
            ViewMode::Mc | ViewMode::Progressive => Shading::Mc,
            ViewMode::Reference => Shading::Reference,
            ViewMode::Prefiltered => Shading::Prefiltered,
        }
    }

    /// What the two per-frame sample counts are in this mode.
    pub fn sample_labels(self) -> Option<(&'static str, &'static str)> {
        match self {
            ViewMode::Mc | ViewMode::Progressive => Some(("diffuse / frame", "specular / frame")),
            ViewMode::Reference => Some(("environment / frame", "BRDF / frame")),
            ViewMode::Prefiltered => None,
        }
    }
}

impl std::str::FromStr for ViewMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ViewMode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown view mode '{s}' (expected mc, progressive, reference or prefiltered)"))
    }
}

/// Exposure as the panel edits it: a manual EV, or a physical camera with
/// `ev` as compensation (the same two modes as `lumo render`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureControl {
    pub physical: bool,
    /// Manual stops, or the physical camera's compensation.
    pub ev: f32,
    pub camera: PhysicalCamera,
}

impl Default for ExposureControl {
    fn default() -> Self {
        ExposureControl {
            physical: false,
            ev: 0.0,
            camera: PhysicalCamera::default(),
        }
    }
}

impl ExposureControl {
    /// From a lumo-core exposure (the command line's or the scene's).
    pub fn from_exposure(e: Exposure) -> Self {
        match e {
            Exposure::Manual { ev } => ExposureControl {
                physical: false,
                ev,
                camera: PhysicalCamera::default(),
            },
            Exposure::Physical { camera, compensation } => ExposureControl {
                physical: true,
                ev: compensation,
                camera,
            },
        }
    }

    /// The checked exposure (slider values are finite and positive, but a
    /// typed value may not be).
    pub fn exposure(&self) -> Result<Exposure, String> {
        if self.physical {
            Exposure::physical(self.camera, self.ev)
        } else {
            Exposure::manual(self.ev)
        }
    }

    /// Factor on rendered radiance before the tone map; 1 if the settings
    /// are invalid (the panel shows why).
    pub fn radiance_scale(&self) -> f32 {
        self.exposure().map(|e| e.radiance_scale()).unwrap_or(1.0)
    }
}

/// Largest per-frame sample count per lobe the panel accepts (a frame of
/// 1024 + 1024 samples per pixel takes seconds on a software adapter).
pub const MAX_SAMPLES_PER_FRAME: u32 = 1024;

/// Everything the panel sets besides the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSettings {
    pub mode: ViewMode,
    /// Per-frame sample counts, cosine diffuse, filtered lookups.
    pub mc: McOptions,
    pub prepass: bool,
    pub seed: u32,
    pub exposure: ExposureControl,
    pub tonemap: Tonemap,
    /// The progressive modes stop accumulating at this many samples per
    /// pixel (0: never), so a converged view leaves the machine idle.
    pub target_spp: u64,
    /// Multiple-scattering energy compensation in the prefiltered mode.
    pub multiscatter: bool,
    /// Count fragment-shader invocations per pixel (atomic counters, slower)
    /// for an exact overdraw ratio; otherwise the adapter's pipeline
    /// statistics, which llvmpipe takes before the depth test.
    pub count_overdraw: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            mode: ViewMode::Mc,
            mc: McOptions::default(),
            prepass: true,
            seed: 0,
            exposure: ExposureControl::default(),
            tonemap: Tonemap::default(),
            target_spp: 1 << 16,
            multiscatter: false,
            count_overdraw: false,
        }
    }
}

impl ViewSettings {
    /// The renderer's options for these settings.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions {
            mc: self.mc,
            progressive: self.mode != ViewMode::Mc,
            prepass: self.prepass,
            seed: self.seed,
        }
    }

    /// Whether the renderer should draw another frame after `frames`
    /// frames of `spp` samples per pixel: mc frames are all the same image
    /// (one suffices), prefiltered ones [`PREFILTERED_FRAMES`] sub-pixel
    /// positions, progressive ones until the target.
    pub fn wants_frame(&self, frames: u32, spp: u64) -> bool {
        match self.mode {
            ViewMode::Mc => frames == 0,
            ViewMode::Prefiltered => frames < PREFILTERED_FRAMES,
            ViewMode::Progressive | ViewMode::Reference => frames == 0 || self.target_spp == 0 || spp < self.target_spp,
        }
    }

    /// Err when no sample would be drawn (both lobes at 0).
    pub fn validate(&self) -> Result<(), String> {
        if self.mc.diffuse_samples == 0 && self.mc.specular_samples == 0 {
            return Err("at least one diffuse or specular sample per frame is needed".into());
        }
        for (what, n) in [
            ("diffuse", self.mc.diffuse_samples),
            ("specular", self.mc.specular_samples),
        ] {
            if n > MAX_SAMPLES_PER_FRAME {
                return Err(format!(
                    "{n} {what} samples per frame is too many (at most {MAX_SAMPLES_PER_FRAME})"
                ));
            }
        }
        self.exposure.exposure().map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_parse_and_map_to_render_options() {
        for m in ViewMode::ALL {
            assert_eq!(m.name().parse::<ViewMode>(), Ok(m));
        }
        assert!("fast".parse::<ViewMode>().is_err());
        let mut s = ViewSettings::default();
        assert!(!s.render_options().progressive);
        s.mode = ViewMode::Progressive;
        s.prepass = false;
        let o = s.render_options();
        assert!(o.progressive && !o.prepass);
        for m in [ViewMode::Reference, ViewMode::Prefiltered] {
            s.mode = m;
            assert!(s.render_options().progressive);
            assert!(s.validate().is_ok());
        }
        assert_eq!(ViewMode::Progressive.shading(), Shading::Mc);
        assert_eq!(ViewMode::Reference.shading(), Shading::Reference);
    }

    #[test]
    fn mc_draws_once_progressive_until_the_target() {
        let mut s = ViewSettings::default();
        assert!(s.wants_frame(0, 0));
        assert!(!s.wants_frame(1, 128));
        s.mode = ViewMode::Progressive;
        s.target_spp = 256;
        assert!(s.wants_frame(1, 128));
        assert!(!s.wants_frame(2, 256));
        s.target_spp = 0;
        assert!(s.wants_frame(1_000_000, u64::MAX));
        s.mode = ViewMode::Prefiltered;
        assert!(s.wants_frame(PREFILTERED_FRAMES - 1, 0));
        assert!(!s.wants_frame(PREFILTERED_FRAMES, 0));
    }

    #[test]
    fn exposure_round_trips_and_bad_values_are_reported() {
        let cam = PhysicalCamera::new(2.8, 1.0 / 125.0, 200.0).unwrap();
        for e in [Exposure::manual(1.5).unwrap(), Exposure::physical(cam, -1.0).unwrap()] {
            let c = ExposureControl::from_exposure(e);
            assert_eq!(c.exposure(), Ok(e));
            assert_eq!(c.radiance_scale(), e.radiance_scale());
        }
        let mut c = ExposureControl::from_exposure(Exposure::physical(cam, 0.0).unwrap());
        c.camera.iso = 0.0;
        assert!(c.exposure().is_err());
        assert_eq!(c.radiance_scale(), 1.0);
        let mut s = ViewSettings::default();
        s.mc.diffuse_samples = 0;
        s.mc.specular_samples = 0;
        assert!(s.validate().is_err());
        s.mc.specular_samples = MAX_SAMPLES_PER_FRAME + 1;
        assert!(s.validate().is_err());
    }
}
