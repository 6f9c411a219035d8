//! How many samples a render draws, in every renderer the same: the
//! command line's counts turned into lumo-cpu's settings, and those into
//! the GPU renderer's frames — so `--device cpu` and `--device gpu` run the
//! same estimator with the same budget per pixel.
//!
//! - **mc**: `--diffuse-spp`/`--specular-spp` (or `--spp` for both) per
//!   pixel; on the GPU one frame at the pixel centre, or `--frames N`
//!   progressive frames of those counts (new rotations and sub-pixel
//!   positions, unfiltered lookups: the mean converges to the reference).
//! - **reference**: `--spp` is the total per pixel, half from the
//!   environment, half from the BRDF; the GPU runs lumo-cpu's plan — ⌈N/2⌉
//!   frames, frame j the CPU's environment and BRDF sample j at sub-pixel
//!   position j — unless `--frames` splits the total into that many frames
//!   of whole sets (each a new set of rotations and sub-pixel positions).
//! - **prefiltered**: the shading samples nothing; `--spp` (default 16) is
//!   the number of sub-pixel positions that box-filter the pixel — lumo-cpu
//!   averages them per pixel, the GPU draws one frame each.

use lumo_core::estimate::Mode;
use lumo_cpu::RenderSettings;

/// The largest per-pixel count a flag accepts.
pub const MAX_SAMPLES: u32 = 1 << 20;
/// The most `--bounces`.
pub const MAX_BOUNCES: u32 = 64;
/// The largest `--frames`.
pub const MAX_FRAMES: u32 = 1 << 16;
/// Sub-pixel positions of the prefiltered mode by default.
pub const PREFILTERED_SUBPIXELS: u32 = 16;

/// The sample-count flags of a render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counts {
    pub spp: Option<u32>,
    pub diffuse_spp: Option<u32>,
    pub specular_spp: Option<u32>,
    pub cosine: bool,
    pub no_filter: bool,
    pub seed: u32,
    /// Reference: scattering events per path (0 is taken as 1).
    pub bounces: u32,
}

/// lumo-cpu's settings for `mode` with these counts, checked.
pub fn settings(mode: Mode, c: &Counts) -> Result<RenderSettings, String> {
    let mut s = RenderSettings {
        mode,
        seed: c.seed,
        ..RenderSettings::default()
    };
    if let Some(n) = c.spp {
        s.mc.diffuse_samples = n;
        s.mc.specular_samples = n;
        s.reference_spp = n;
        s.subpixel_samples = n;
    }
    if let Some(n) = c.diffuse_spp {
        s.mc.diffuse_samples = n;
    }
    if let Some(n) = c.specular_spp {
        s.mc.specular_samples = n;
    }
    for (what, n) in [
        ("--spp", c.spp.unwrap_or(0)),
        ("--diffuse-spp", s.mc.diffuse_samples),
        ("--specular-spp", s.mc.specular_samples),
    ] {
        if n > MAX_SAMPLES {
            return Err(format!("{what} {n} is too large (at most {MAX_SAMPLES})"));
        }
    }
    if mode == Mode::Reference && s.reference_spp == 0 {
        return Err("--spp must be at least 1 in reference mode".into());
    }
    if mode == Mode::Mc && s.mc.diffuse_samples == 0 && s.mc.specular_samples == 0 {
        return Err("mc needs at least one diffuse or specular sample".into());
    }
    if mode == Mode::Prefiltered && c.spp.is_none() {
        s.subpixel_samples = PREFILTERED_SUBPIXELS;
    }
    if c.bounces > MAX_BOUNCES {
        return Err(format!("--bounces {} is too many (at most {MAX_BOUNCES})", c.bounces));
    }
    if c.bounces > 1 && mode != Mode::Reference {
        return Err(
            "--bounces is an option of the reference mode (mc and prefiltered shade without visibility)".into(),
        );
    }
    s.bounces = c.bounces.max(1);
    s.mc.cosine_diffuse = c.cosine;
    s.mc.filtered = !c.no_filter;
    Ok(s)
}

/// Check `--frames` (1 when absent).
pub fn check_frames(frames: u32) -> Result<u32, String> {
    if frames == 0 || frames > MAX_FRAMES {
        return Err(format!("--frames {frames} outside 1..{MAX_FRAMES}"));
    }
    Ok(frames)
}

/// The GPU renderer's plan for a render of `s`: per-frame counts and frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frames {
    /// mc: per-frame diffuse and specular samples (as the CPU's).
    pub mc: lumo_core::estimate::mc::McOptions,
    /// reference: per-frame environment and BRDF samples.
    pub env_samples: u32,
    pub brdf_samples: u32,
    pub frames: u32,
    /// mc: lumo-cpu's sample plan, one sample of its sets per frame at its
    /// own sub-pixel position (`RenderOptions::subpixel_plan`).
    pub subpixel_plan: bool,
}

impl Frames {
    /// Frames accumulate (new rotations and sub-pixel positions each, or
    /// the CPU's samples one by one).
    pub fn progressive(&self) -> bool {
        self.frames > 1 || self.subpixel_plan
    }
}

/// The frames of `s` on the GPU; `frames` is `--frames` (`None`: the
/// mode's default plan — for mc the CPU's own: max(N_d, N_s) frames of one
/// diffuse and one specular sample each, at the CPU's sub-pixel count, so
/// that `--device gpu` renders the image `--device cpu` does; `Some(n)`
/// frames of the whole sample sets, the real-time estimator).
pub fn frames(s: &RenderSettings, frames: Option<u32>) -> Frames {
    let unset = frames.is_none();
    let given = frames.is_some_and(|n| n > 1);
    let frames = frames.unwrap_or(1);
    match s.mode {
        Mode::Mc if unset && s.mc.diffuse_samples.max(s.mc.specular_samples) > 0 => Frames {
            mc: s.mc,
            env_samples: 0,
            brdf_samples: 0,
            frames: s.mc.diffuse_samples.max(s.mc.specular_samples),
            subpixel_plan: true,
        },
        Mode::Reference if unset => {
            // lumo-cpu's split: ⌈N/2⌉ environment samples, the rest from
            // the BRDF, pair j at sub-pixel position j.
            let total = s.reference_spp.max(1);
            let env = total.div_ceil(2);
            Frames {
                mc: s.mc,
                env_samples: env,
                brdf_samples: total - env,
                frames: env,
                subpixel_plan: true,
            }
        }
        Mode::Reference => {
            let total = s.reference_spp.max(2);
            let per_lobe = (total / (2 * frames)).max(1);
            Frames {
                mc: s.mc,
                env_samples: per_lobe,
                brdf_samples: per_lobe,
                frames,
                subpixel_plan: false,
            }
        }
        // One frame per sub-pixel position; unset, on the CPU's plan (the
        // extracted caps' sample k rides on position k, as lumo-cpu's).
        Mode::Prefiltered => Frames {
            mc: s.mc,
            env_samples: 0,
            brdf_samples: 0,
            frames: if given { frames } else { s.subpixel_samples.max(1) },
            subpixel_plan: unset,
        },
        Mode::Mc => Frames {
            mc: s.mc,
            env_samples: 0,
            brdf_samples: 0,
            frames,
            subpixel_plan: false,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_become_settings_and_frames() {
        let c = Counts {
            spp: Some(300),
            ..Default::default()
        };
        let r = settings(Mode::Reference, &c).unwrap();
        assert_eq!(r.reference_spp, 300);
        // 300 = the CPU's 150 + 150, one pair per frame.
        let f = frames(&r, None);
        assert_eq!((f.frames, f.env_samples, f.brdf_samples), (150, 150, 150));
        assert!(f.subpixel_plan);
        let odd = settings(
            Mode::Reference,
            &Counts {
                spp: Some(5),
                ..Default::default()
            },
        )
        .unwrap();
        let f = frames(&odd, None);
        assert_eq!((f.frames, f.env_samples, f.brdf_samples), (3, 3, 2));
        // --frames 10: 10 frames of 15 + 15.
        let f = frames(&r, Some(10));
        assert_eq!((f.frames, f.env_samples, f.subpixel_plan), (10, 15, false));
        let p = settings(Mode::Prefiltered, &Counts::default()).unwrap();
        assert_eq!((p.subpixel_samples, frames(&p, None).frames), (16, 16));
        let m = settings(
            Mode::Mc,
            &Counts {
                diffuse_spp: Some(3),
                specular_spp: Some(0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!((m.mc.diffuse_samples, m.mc.specular_samples), (3, 0));
        assert!(!frames(&m, Some(1)).progressive() && frames(&m, Some(4)).progressive());
        // Without --frames, mc runs the CPU's plan: max(N_d, N_s) frames.
        let plan = frames(&m, None);
        assert!(plan.subpixel_plan && plan.progressive() && plan.frames == 3);
        let zero = Counts {
            spp: Some(0),
            ..Default::default()
        };
        assert!(settings(Mode::Reference, &zero).is_err());
        assert!(settings(Mode::Mc, &zero).is_err());
        assert!(settings(
            Mode::Mc,
            &Counts {
                spp: Some(MAX_SAMPLES + 1),
                ..Default::default()
            }
        )
        .is_err());
        assert!(check_frames(0).is_err() && check_frames(MAX_FRAMES + 1).is_err());
    }
}
