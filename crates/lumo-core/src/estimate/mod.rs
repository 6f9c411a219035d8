//! Estimators of the radiance reflected towards the viewer at one surface
//! point lit by the environment (no occlusion between objects, as in the
//! real-time modes):
//!
//! ```text
//!   L_o(v) = c F_c(n·v) L(r)  +  ∫_Ω f(v, l) L(l) (n·l) dl
//! ```
//!
//! (the first term the clear coat's mirror, r = reflect(v, n)).
//!
//! - [`mc`]: the lecture's algorithm — separate diffuse and specular sample
//!   sets, optionally with filtered (mip) lookups.
//! - [`reference`](mod@reference): the converged ground truth — multiple
//!   importance sampling of the BRDF and the environment (Veach 1997).
//! - [`prefiltered`]: the split-sum approximation from baked data, beside
//!   the map's extracted bright sources shaded as cap lights ([`caps`]).

pub mod caps;
pub mod mc;
pub mod prefiltered;
pub mod reference;

use crate::environment::Environment;
use crate::material::SurfacePoint;
use crate::sampling::{reflect, Frame};
use glam::Vec3;

/// Which estimator a render uses — the one estimator-mode type of every
/// renderer (lumo-cpu, lumo-gpu's shading pass, the viewer) and front end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Mode {
    /// The lecture's estimator ([`mc`]): separate diffuse and specular sample sets.
    #[default]
    Mc,
    /// The converged ground truth ([`reference`]): MIS of BRDF and environment sampling.
    Reference,
    /// The split sum from precomputed data ([`prefiltered`]).
    Prefiltered,
}

impl Mode {
    pub const ALL: [Mode; 3] = [Mode::Mc, Mode::Reference, Mode::Prefiltered];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Mc => "mc",
            Mode::Reference => "reference",
            Mode::Prefiltered => "prefiltered",
        }
    }
}

impl std::str::FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "mc" => Ok(Mode::Mc),
            "reference" => Ok(Mode::Reference),
            "prefiltered" => Ok(Mode::Prefiltered),
            _ => Err(format!("unknown mode '{s}' (expected mc, reference or prefiltered)")),
        }
    }
}

/// The shading frame at a hit: normal frame and the view direction in it.
#[derive(Clone, Copy, Debug)]
pub struct ShadingFrame {
    pub frame: Frame,
    /// Unit direction towards the viewer, local (z = n).
    pub v: Vec3,
}

impl ShadingFrame {
    /// `n` unit normal, `wo` unit direction towards the viewer (world).
    /// A view below the horizon (possible only through interpolation) is
    /// pulled up to n·v = MIN_DOT so estimators stay finite.
    pub fn new(n: Vec3, wo: Vec3) -> Self {
        let frame = Frame::new(n);
        let mut v = frame.to_local(wo);
        if v.z < crate::brdf::MIN_DOT {
            v.z = crate::brdf::MIN_DOT;
            v = v.normalize();
        }
        ShadingFrame { frame, v }
    }
}

/// The coat's mirror term c F_c(n·v) L(reflect(v, n)): a delta lobe, so one
/// exact lookup is its exact integral.
#[inline]
pub fn coat_mirror(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame) -> Vec3 {
    // A rough (glTF) coat is a GGX lobe of `eval`, sampled with the rest.
    if !sp.coat_is_mirror() {
        return Vec3::ZERO;
    }
    // About the coat's own normal (the base's unless a glTF coat normal map bends it).
    let r = reflect(sf.v, sp.coat_normal);
    env.radiance(sf.frame.to_world(r)) * sp.coat_reflectance(sp.coat_n_dot_v(sf.v))
}

/// Radiance reflected towards the viewer from punctual lights at surface
/// point `p`: Σ f(v, l) E_L (n·l), the lecture's non-area-light relation
/// (see [`crate::light`]). The coat's mirror is a delta lobe, which a
/// punctual light never meets; its Fresnel attenuation of the layers below
/// is part of `sp.eval`.
pub fn punctual(lights: &[crate::light::Light], sp: &SurfacePoint, sf: &ShadingFrame, p: Vec3) -> Vec3 {
    let mut sum = Vec3::ZERO;
    for light in lights {
        if let Some(s) = light.illuminate(p) {
            let l = sf.frame.to_local(s.l);
            if l.z > 0.0 {
                sum += sp.eval(sf.v, l) * s.irradiance * l.z;
            }
        }
    }
    sum
}
