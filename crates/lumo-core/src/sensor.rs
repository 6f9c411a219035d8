//! The physical camera: aperture, shutter and ISO turned into one linear
//! exposure scale, after Lagarde & de Rousiers 2014, *Moving Frostbite to
//! Physically Based Rendering 3.0* (SIGGRAPH 2014 course notes), §4.2: the
//! EV100 of a camera, the saturation-based sensitivity of ISO 12232 and the
//! reflected-light meter calibration of ISO 2720 that it builds on.
//!
//! # Units
//!
//! lumo renders **radiance** in W/(m²·sr) per RGB channel (linear Rec.709 /
//! sRGB primaries). The camera model below is photometric: its scale
//! multiplies **luminance** in cd/m² (= lm/(m²·sr), nits). lumo's luminous
//! efficacy convention is
//!
//! ```text
//! L_v [cd/m²] = 683 lm/W × (0.2126 R + 0.7152 G + 0.0722 B) [W/(m²·sr)]
//! ```
//!
//! i.e. [`LUMINOUS_EFFICACY`] (683 lm/W, the peak of the photopic curve
//! V(λ) at 555 nm, which defines the candela) times the Rec.709 luminance
//! weights of [`crate::color::luminance`] — [`crate::units::to_photometric`].
//! Applying it per channel gives a
//! "photometric RGB" whose luminance is L_v. It treats every channel as if
//! it were 555 nm light — a convention, not a spectral integral — so a white of 1 W/(m²·sr) per channel is 683 nits.
//!
//! So for lumo's pixels the camera's factor is `683 × exposure()`;
//! [`Exposure::radiance_scale`] returns exactly that, and
//! [`Exposure::scale`] the factor on luminance.

/// lumo's luminous efficacy, 683 lm/W, from [`crate::units`] (shared with the
/// lights, so one convention holds for the whole renderer).
pub use crate::units::LUMINOUS_EFFICACY;

/// Reflected-light meter calibration constant K (cd·s/m² per ISO), 12.5 as
/// used by Canon, Nikon and Sekonic (ISO 2720 allows 10.6–13.4).
pub const METER_CALIBRATION_K: f32 = 12.5;

/// Saturation-based speed constant: the sensor saturates at 78/S lx·s
/// (ISO 12232), so L_max = 78 / (S·q) · N²/t.
pub const SATURATION_SPEED_CONSTANT: f32 = 78.0;

/// Lens and vignetting attenuation q = 0.65 (π/4 × transmission 0.9 ×
/// vignetting 0.98 × cos⁴ of 10° off-axis 0.94).
pub const LENS_ATTENUATION_Q: f32 = 0.65;

/// 78 / (100 · 0.65) = 1.2: L_max at ISO 100 divided by N²/t.
pub const SATURATION_FACTOR: f32 = SATURATION_SPEED_CONSTANT / (100.0 * LENS_ATTENUATION_Q);

fn positive(name: &str, v: f32) -> Result<f32, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{name} must be a finite number > 0, got {v}"))
    }
}

fn finite(name: &str, v: f32) -> Result<f32, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{name} must be a finite number, got {v}"))
    }
}

/// A camera's exposure settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicalCamera {
    /// Relative aperture: the f-number N (f/2.8 → 2.8).
    pub aperture: f32,
    /// Shutter (exposure) time t in seconds (1/60 s → 0.016667).
    pub shutter_s: f32,
    /// Arithmetic ISO film speed S (ISO 100 → 100).
    pub iso: f32,
}

impl Default for PhysicalCamera {
    /// The "sunny 16" camera: f/16, 1/100 s, ISO 100 (EV100 = log2 25600 ≈ 14.64).
    fn default() -> Self {
        PhysicalCamera {
            aperture: 16.0,
            shutter_s: 0.01,
            iso: 100.0,
        }
    }
}

impl PhysicalCamera {
    /// A checked camera: every setting finite and > 0.
    pub fn new(aperture: f32, shutter_s: f32, iso: f32) -> Result<Self, String> {
        let c = PhysicalCamera {
            aperture,
            shutter_s,
            iso,
        };
        c.validate()?;
        Ok(c)
    }

    /// Err naming the first setting that is not finite and > 0.
    pub fn validate(&self) -> Result<(), String> {
        positive("aperture (f-number N)", self.aperture)?;
        positive("shutter time (s)", self.shutter_s)?;
        positive("ISO sensitivity", self.iso)?;
        Ok(())
    }

    /// Exposure value at ISO 100 (Lagarde & de Rousiers 2014, §4.2):
    /// EV100 = log2(N²/t · 100/S). Computed in
    /// f64, so f/1, 1 s, ISO 100 is exactly 0.
    pub fn ev100(&self) -> f32 {
        let (n, t, s) = (self.aperture as f64, self.shutter_s as f64, self.iso as f64);
        ((n * n / t) * (100.0 / s)).log2() as f32
    }

    /// Luminance (cd/m²) that saturates the sensor, ISO 12232's
    /// saturation-based sensitivity: L_max = 78/(S·q) · N²/t = 1.2 · 2^EV100.
    pub fn saturation_luminance(&self) -> f32 {
        saturation_luminance_from_ev100(self.ev100())
    }

    /// Scale from luminance (cd/m²) to the normalised sensor signal:
    /// 1 / L_max = 1 / (1.2 · 2^EV100). A luminance of L_max maps to 1.
    ///
    /// Where 1.2 comes from: ISO 12232's saturation-based speed puts sensor
    /// saturation at an image-plane exposure H_sat = 78/S lx·s. A scene
    /// luminance L gives H = q · L · t / N², with q = 0.65 = π/4 × lens
    /// transmission 0.9 × vignetting 0.98 × cos⁴(10°) 0.94. Solving
    /// H = H_sat: L_max = 78/(S·q) · N²/t, and with N²/t = 2^EV100 · S/100
    /// that is 78/(100 · 0.65) · 2^EV100 = 1.2 · 2^EV100 for every ISO.
    pub fn exposure(&self) -> f32 {
        exposure_from_ev100(self.ev100())
    }
}

/// L_max = 1.2 · 2^EV100 (cd/m²); see [`PhysicalCamera::saturation_luminance`].
#[inline]
pub fn saturation_luminance_from_ev100(ev100: f32) -> f32 {
    SATURATION_FACTOR * ev100.exp2()
}

/// The exposure scale of an EV100, on luminance (cd/m²):
/// 1 / (1.2 · 2^EV100), with 1.2 = 78/(100 · 0.65) (S = 100, q = 0.65).
#[inline]
pub fn exposure_from_ev100(ev100: f32) -> f32 {
    1.0 / saturation_luminance_from_ev100(ev100)
}

/// The EV100 a reflected-light meter picks for a scene of average luminance
/// `l_avg` (cd/m²): EV = log2(L_avg · S / K) at S = 100, K = 12.5
/// (Lagarde & de Rousiers 2014, §4.2). With this EV100,
/// `exposure_from_ev100(ev) · l_avg = K / (1.2 · 100) = 0.1042`: the meter
/// maps the average to about 10 % of saturation.
pub fn ev100_from_average_luminance(l_avg: f32) -> Result<f32, String> {
    let l = positive("average luminance (cd/m²)", l_avg)? as f64;
    Ok((l * 100.0 / METER_CALIBRATION_K as f64).log2() as f32)
}

/// How a render's linear values become the tone mapper's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exposure {
    /// Plain manual exposure: the pixel values as stored (whatever unit the
    /// environment map gives them) times 2^ev. `Manual { ev: 0.0 }` is the
    /// identity; this is lumo's `--exposure EV`.
    Manual { ev: f32 },
    /// A physical camera plus exposure compensation in stops: luminance
    /// (cd/m²) times `camera.exposure() · 2^compensation`. +1 stop doubles
    /// the image, as opening the aperture by one stop would.
    Physical { camera: PhysicalCamera, compensation: f32 },
}

impl Default for Exposure {
    fn default() -> Self {
        Exposure::Manual { ev: 0.0 }
    }
}

impl Exposure {
    /// A checked manual exposure (EV finite).
    pub fn manual(ev: f32) -> Result<Self, String> {
        Ok(Exposure::Manual {
            ev: finite("exposure (EV)", ev)?,
        })
    }

    /// A checked physical exposure (camera settings finite and > 0,
    /// compensation finite).
    pub fn physical(camera: PhysicalCamera, compensation: f32) -> Result<Self, String> {
        camera.validate()?;
        Ok(Exposure::Physical {
            camera,
            compensation: finite("exposure compensation (stops)", compensation)?,
        })
    }

    /// Err naming the first bad field.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Exposure::Manual { ev } => finite("exposure (EV)", ev).map(|_| ()),
            Exposure::Physical { camera, compensation } => {
                camera.validate()?;
                finite("exposure compensation (stops)", compensation).map(|_| ())
            }
        }
    }

    /// The factor in the mode's own unit: 2^ev on stored values (manual),
    /// `exposure() · 2^compensation` on luminance in cd/m² (physical).
    pub fn scale(&self) -> f32 {
        match *self {
            Exposure::Manual { ev } => ev.exp2(),
            Exposure::Physical { camera, compensation } => camera.exposure() * compensation.exp2(),
        }
    }

    /// The factor on lumo's rendered values (radiance, W/(m²·sr) per
    /// channel): 2^ev (manual), 683 lm/W · exposure() · 2^compensation
    /// (physical). Multiply the image by this before the tone map.
    pub fn radiance_scale(&self) -> f32 {
        match *self {
            Exposure::Manual { .. } => self.scale(),
            Exposure::Physical { .. } => LUMINOUS_EFFICACY * self.scale(),
        }
    }
}
