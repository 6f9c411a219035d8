//! Resolving and loading environments (files or built-ins).

use lumo_core::bake::prefilter::RoughnessMapping;
use lumo_core::bake::sh::{self, Sh9};
use lumo_core::environment::builtin::{builtin_image, BUILTIN_NAMES};
use lumo_core::environment::cube::CubeMap;
use lumo_core::environment::Environment;
use lumo_core::scene::{EnvSource, EnvironmentSpec};
use std::path::{Path, PathBuf};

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
        EnvSource::File(path) if ktx2_source(source).is_some() => {
            // A cube map: its level 0 resampled onto an equirect of 4n × 2n.
            let (cube, _) = lumo_io::ktx2::read_ktx2_cube(path).map_err(|e| e.to_string())?;
            let level0 = &cube.levels[0];
            Ok(level0.to_equirect(
                4 * level0.size,
                2 * level0.size,
                lumo_core::environment::CUBE_TO_EQUIRECT_SUBSAMPLES,
            ))
        }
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

/// The environment a spec names: an equirect (file or built-in), or the
/// level 0 of a KTX2 cube map ([`Environment::from_cube`]).
pub fn load(spec: &EnvironmentSpec) -> Result<Environment, String> {
    if let Some(path) = ktx2_source(&spec.source) {
        let (cube, _) = lumo_io::ktx2::read_ktx2_cube(path).map_err(|e| e.to_string())?;
        return Ok(environment_from_cube(cube, spec));
    }
    let img = load_image(&spec.source)?;
    Ok(Environment::from_equirect(img, spec.rotation_deg, spec.intensity))
}

/// The environment of a cube read from a KTX2: its level 0 (the mirror mip
/// of a prefiltered chain is the environment itself).
pub fn environment_from_cube(mut cube: CubeMap, spec: &EnvironmentSpec) -> Environment {
    cube.levels.truncate(1);
    let level0 = cube.levels.swap_remove(0);
    Environment::from_cube(level0, spec.rotation_deg, spec.intensity)
}

/// `NAME.ktx2` → `NAME{suffix}` beside it (`NAME.sh.json`, `NAME.dfg.exr`).
pub fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("ibl");
    out.with_file_name(format!("{stem}{suffix}"))
}

/// The path of a source that is a KTX2 file (by extension), if it is one.
pub fn ktx2_source(source: &EnvSource) -> Option<&Path> {
    match source {
        EnvSource::File(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ktx2")) => Some(p),
        _ => None,
    }
}

/// A baked chain read back from a KTX2 cube map.
pub struct Baked {
    pub cube: CubeMap,
    pub mapping: RoughnessMapping,
    /// Whether the file named its mapping (lumo's metadata) or the linear
    /// default of other tools applies.
    pub mapping_from_metadata: bool,
    pub irradiance: Sh9,
    /// Where the SH came from: the sibling `NAME.sh.json`, or `None` when
    /// it was projected from the chain's level 0.
    pub sh_file: Option<PathBuf>,
}

/// Read `path` (a KTX2 cube with its mips) as a prefiltered chain: the
/// roughness mapping from its metadata ([`lumo_io::ktx2::roughness_mapping`]),
/// the SH9 from `NAME.sh.json` beside it when that exists, else projected
/// from level 0 (the mirror mip, i.e. the environment at the chain's
/// resolution; with exact texel solid angles, `sh::project_cube`).
pub fn load_baked(path: &Path) -> Result<Baked, String> {
    let (cube, meta) = lumo_io::ktx2::read_ktx2_cube(path).map_err(|e| e.to_string())?;
    let mapping =
        lumo_io::ktx2::roughness_mapping(&meta, cube.mip_count()).map_err(|e| format!("{}: {e}", path.display()))?;
    let mapping_from_metadata = meta
        .iter()
        .any(|(k, _)| k == lumo_io::ktx2::KEY_MIP_ROUGHNESS || k == lumo_io::ktx2::KEY_ROUGHNESS_MAPPING);
    let sh_path = sibling(path, ".sh.json");
    let (irradiance, sh_file) = if sh_path.exists() {
        let sh = lumo_io::sh_json::read_sh_json(&sh_path).map_err(|e| e.to_string())?;
        (sh, Some(sh_path))
    } else {
        (sh::project_cube(&cube.levels[0]), None)
    };
    Ok(Baked {
        cube,
        mapping,
        mapping_from_metadata,
        irradiance,
        sh_file,
    })
}
