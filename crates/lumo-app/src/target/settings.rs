//! A target's preset with a caller's overrides: what `lumo bake --target
//! T` and `lumo.bake(..., target=T)` resolve the same way (the flags or the
//! keywords become [`Overrides`], [`Settings::resolve`] checks them against
//! what the consumer can load and fills the rest from the preset).

use super::Target;
use crate::bake::{MipMapping, Request};
use crate::device::{Adapter, Device};
use lumo_core::brdf::BrdfModel;
use lumo_io::ktx2::{Ktx2Encoding, Ktx2Format};

/// What a caller may set instead of the target's preset (`None`: the
/// preset's). Errors name the CLI flag (`--format`), which is also the
/// Python keyword without its dashes.
#[derive(Clone, Debug)]
pub struct Overrides {
    pub size: Option<usize>,
    pub mips: Option<usize>,
    pub mapping: Option<MipMapping>,
    pub samples: Option<u32>,
    pub format: Option<Ktx2Format>,
    /// Zstandard level, 0 for none.
    pub zstd: Option<i32>,
    pub brdf: BrdfModel,
    pub lut_size: Option<usize>,
    /// Write an irradiance cube even where the target has none (lumo).
    pub irradiance_cube: bool,
    pub irradiance_size: Option<usize>,
    pub extract: Option<bool>,
    pub device: Device,
    pub adapter: Adapter,
    pub threads: Option<usize>,
}

impl Default for Overrides {
    /// Nothing overridden; the DFG's BRDF is `lumo bake`'s default,
    /// Frostbite (not `BrdfModel::default()`, the renderer's).
    fn default() -> Self {
        Overrides {
            size: None,
            mips: None,
            mapping: None,
            samples: None,
            format: None,
            zstd: None,
            brdf: BrdfModel::Frostbite,
            lut_size: None,
            irradiance_cube: false,
            irradiance_size: None,
            extract: None,
            device: Device::default(),
            adapter: Adapter::default(),
            threads: None,
        }
    }
}

/// The overrides resolved against the target's preset, checked once for
/// every input of a run.
pub struct Settings {
    pub target: Target,
    pub encoding: Ktx2Encoding,
    pub extract: bool,
    /// The request of every input, `source` replaced per input.
    pub template: Request,
}

impl Settings {
    pub fn resolve(t: Target, args: &Overrides) -> Result<Settings, String> {
        let preset = t.preset();
        let fixed = |flag: &str| format!("--target {}: {flag} is fixed by the consumer", t.name());
        if args.format.is_some() && preset.fixed_format {
            return Err(fixed("--format"));
        }
        let zstd_level = match args.zstd {
            None => preset.encoding.zstd_level,
            Some(0) => None,
            Some(l) if (1..=22).contains(&l) => {
                if preset.no_zstd {
                    return Err(format!(
                        "--target {}: its loader reads uncompressed KTX files only (no --zstd)",
                        t.name()
                    ));
                }
                Some(l)
            }
            Some(l) => return Err(format!("--zstd {l} outside 0..22")),
        };
        let encoding = Ktx2Encoding {
            format: args.format.unwrap_or(preset.encoding.format),
            zstd_level,
        };
        if args.mapping.is_some() && t == Target::Filament {
            return Err(fixed("--mapping"));
        }
        let lut_size = args.lut_size.unwrap_or(preset.lut_size);
        if lut_size == 0 && matches!(t, Target::Lumo | Target::Gltf) {
            return Err(format!("--lut-size 0: --target {} writes the DFG table", t.name()));
        }
        let size = args.size.unwrap_or(preset.size);
        let irradiance_size = match preset.irradiance_size {
            Some(n) => Some(args.irradiance_size.unwrap_or(n)),
            None => args.irradiance_cube.then_some(args.irradiance_size.unwrap_or(32)),
        };
        if let Some(n) = irradiance_size {
            if !(1..=256).contains(&n) {
                return Err(format!("--irradiance-size {n} outside 1..256"));
            }
        }
        let extract = args.extract.unwrap_or(preset.extract);
        let template = Request {
            source: lumo_core::scene::EnvSource::Builtin("sky".into()),
            size,
            mips: args.mips.or((preset.mips)(size)),
            mapping: args.mapping.unwrap_or(preset.mapping),
            max_samples: args.samples,
            brdf: args.brdf,
            lut_size,
            irradiance_size,
            device: args.device,
            adapter: args.adapter,
            threads: args.threads,
            extract,
        };
        template.validate()?;
        Ok(Settings {
            target: t,
            encoding,
            extract,
            template,
        })
    }

    /// What the run was asked (the manifest's `settings`).
    pub fn json(&self) -> serde_json::Value {
        let r = &self.template;
        serde_json::json!({
            "target": self.target.name(),
            "size": r.size,
            "mips": r.validate().ok(),
            "mapping": format!("{:?}", r.mapping).to_lowercase(),
            "format": self.encoding.format.name(),
            "zstd": self.encoding.zstd_level,
            "samples": r.max_samples,
            "brdf": format!("{:?}", r.brdf),
            "lut_size": r.lut_size,
            "irradiance_size": r.irradiance_size,
            "extract": self.extract,
        })
    }
}
