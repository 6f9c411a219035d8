//! Resolving and loading environments (files or built-ins).

use lumo_core::environment::builtin::{builtin_image, BUILTIN_NAMES};
use lumo_core::environment::Environment;
use lumo_core::scene::{EnvSource, EnvironmentSpec};
use std::path::Path;

/// `--env VALUE`: an existing file, else a built-in name.
pub fn parse_env_arg(value: &str) -> Result<EnvSource, String> {
    if Path::new(value).exists() {
        Ok(EnvSource::File(value.into()))
    } else if BUILTIN_NAMES.contains(&value) {
        Ok(EnvSource::Builtin(value.into()))
    } else {
        Err(format!(
            "{value}: no such file (nor a built-in environment: {})",
            BUILTIN_NAMES.join(", ")
        ))
    }
}

/// Load the environment image a spec names, warning about replaced texels.
pub fn load_image(source: &EnvSource) -> Result<lumo_core::image::Image, String> {
    match source {
        EnvSource::Builtin(name) => builtin_image(name).ok_or_else(|| {
            format!(
                "unknown built-in environment '{name}' (expected {})",
                BUILTIN_NAMES.join(", ")
            )
        }),
        EnvSource::File(path) => {
            let (img, bad) = lumo_io::output::read_environment_file(path).map_err(|e| e.to_string())?;
            if bad > 0 {
                eprintln!(
                    "lumo: warning: {}: {bad} texel(s) with NaN, Inf or negative values set to 0",
                    path.display()
                );
            }
            Ok(img)
        }
    }
}

pub fn load(spec: &EnvironmentSpec) -> Result<Environment, String> {
    let img = load_image(&spec.source)?;
    Ok(Environment::from_equirect(img, spec.rotation_deg, spec.intensity))
}
