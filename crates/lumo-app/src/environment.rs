//! Loading the environment a scene names: a built-in, an equirect (`.hdr`,
//! `.exr`: lumo-io's `read_linear_image`, NaN/Inf/negative texels zeroed
//! and counted) or a cube map (`.ktx2`: `lumo bake`'s output or another
//! tool's; its level 0 — the unfiltered radiance, roughness 0 — is the
//! environment, through `Environment::from_cube`). And reading a KTX2
//! chain back as a prefiltered IBL with its SH9 ([`load_baked`]).
//!
//! Every front end loads through here, so a bad file meets the same code
//! and gets the same one-line error naming it.

use crate::bundle::BundlePaths;
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::sh::{self, Sh9};
use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::cube::CubeMap;
use lumo_core::environment::Environment;
use lumo_core::estimate::caps::CapLight;
use lumo_core::image::Image;
use lumo_core::scene::{EnvSource, EnvironmentSpec};
use lumo_io::source;
use std::path::{Path, PathBuf};

/// An environment ready for rendering, and how many of its texels were
/// NaN, Inf or negative (replaced by 0).
pub struct Loaded {
    pub env: Environment,
    pub bad_texels: usize,
}

/// The warning a front end shows for replaced texels.
pub fn bad_texels_message(source: &EnvSource, bad: usize) -> String {
    let name = match source {
        EnvSource::File(p) => p.display().to_string(),
        EnvSource::Builtin(n) => n.clone(),
        EnvSource::Image { name, .. } => name.clone(),
    };
    format!("{name}: {bad} texel(s) with NaN, Inf or negative values set to 0")
}

/// A KTX2 cube map's texels (every level). Level 0 of a lumo bake is the
/// whole map even when its extraction took the bright sources out of the
/// other mips (see [`read_lights`]).
pub fn read_cube(path: &Path) -> Result<CubeMap, String> {
    let (cube, _) = lumo_io::image_file::read_cube_file(path).map_err(|e| e.to_string())?;
    if cube.levels.is_empty() {
        return Err(format!("{}: the cube map has no levels", path.display()));
    }
    Ok(cube)
}

/// The extracted lights of the bundle whose cube is `path`: its
/// `NAME.lights.json` when that exists (none otherwise). The chain's mips
/// ≥ 1 and its SH lack them; its mip 0 holds them.
pub fn read_lights(path: &Path) -> Result<Vec<CapLight>, String> {
    let p = BundlePaths::of(path).lights;
    if !p.exists() {
        return Ok(Vec::new());
    }
    lumo_io::lights_json::read_lights_json(&p).map_err(|e| e.to_string())
}

/// The environment's name for a bake's files: a file's stem, a built-in's
/// name, an in-memory map's name without its extension (a page's dropped
/// `studio.hdr` bakes as `studio`, as `lumo bake studio.hdr` does).
pub fn source_name(source: &EnvSource) -> String {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "env".into())
    };
    match source {
        EnvSource::File(p) => stem(p),
        EnvSource::Builtin(n) => n.clone(),
        EnvSource::Image { name, .. } => stem(Path::new(name)),
    }
}

/// The equirect image a source names (a KTX2 cube's level 0 resampled to
/// 4n × 2n), with the count of replaced texels.
pub fn load_image(source: &EnvSource) -> Result<(Image, usize), String> {
    let (img, bad) = match source {
        EnvSource::Builtin(name) => {
            let img = builtin_image(name).ok_or_else(|| {
                source::builtin_environment(name)
                    .err()
                    .unwrap_or_else(|| format!("unknown built-in environment '{name}'"))
            })?;
            (img, 0)
        }
        EnvSource::Image { image, .. } => {
            // The caller's texels, with non-finite and negative ones zeroed
            // and counted as a file's are.
            let mut img = (**image).clone();
            let bad = img.sanitize();
            (img, bad)
        }
        EnvSource::File(path) => {
            if !path.exists() {
                return Err(format!("{}: no such file", path.display()));
            }
            if !source::is_environment_file(path) {
                return Err(format!(
                    "{}: not an environment map (expected .hdr, .exr, .ktx2 or .ktx)",
                    path.display()
                ));
            }
            if source::ktx2_path(source).is_some() {
                (level0_equirect(&read_cube(path)?, &path.display().to_string())?, 0)
            } else {
                lumo_io::image_file::read_linear_image(path).map_err(|e| e.to_string())?
            }
        }
    };
    if img.width == 0 || img.height == 0 {
        return Err(format!("{}: the image is empty", source::label(source)));
    }
    Ok((img, bad))
}

/// A cube map's level 0 as an equirect of 4n × 2n, the image every
/// equirect consumer of a KTX2 environment reads; `name` for the error.
fn level0_equirect(cube: &CubeMap, name: &str) -> Result<Image, String> {
    let level0 = cube
        .levels
        .first()
        .ok_or_else(|| format!("{name}: the cube map has no levels"))?;
    Ok(level0.to_equirect(
        4 * level0.size,
        2 * level0.size,
        lumo_core::environment::CUBE_TO_EQUIRECT_SUBSAMPLES,
    ))
}

/// An environment file's bytes already in memory (a file a browser page
/// was given, by the file picker or a drop), named `name` for messages and
/// decoded by its extension as a file on disk is: `.hdr`, `.exr` (DWA
/// included) as they are, a `.ktx2` cube's level 0 resampled to 4n × 2n.
/// The source it becomes (`EnvSource::Image`), with the count of replaced
/// texels.
pub fn decode_file_bytes(name: &str, bytes: &[u8]) -> Result<(EnvSource, usize), String> {
    let path = Path::new(name);
    if !source::is_environment_file(path) {
        return Err(format!("{name}: not an environment map (expected .hdr, .exr or .ktx2)"));
    }
    let (img, bad) = if source::has_extension(path, &["ktx2"]) {
        let (cube, _) = lumo_io::ktx2::decode_ktx2_cube(bytes, path).map_err(|e| e.to_string())?;
        (level0_equirect(&cube, name)?, 0)
    } else if source::has_extension(path, &["ktx"]) {
        return Err(format!(
            "{name}: KTX 1 cube maps are read from files only (convert it to .ktx2)"
        ));
    } else {
        lumo_io::image_file::decode_linear_image(bytes, path).map_err(|e| e.to_string())?
    };
    if img.width == 0 || img.height == 0 {
        return Err(format!("{name}: the image is empty"));
    }
    let source = EnvSource::Image {
        name: name.to_string(),
        image: std::sync::Arc::new(img),
    };
    Ok((source, bad))
}

/// The environment `spec` describes: an equirect (file or built-in), or
/// the level 0 of a KTX2 cube map, rotated and scaled as the spec says.
pub fn load(spec: &EnvironmentSpec) -> Result<Loaded, String> {
    if let Some(path) = source::ktx2_path(&spec.source) {
        if !path.exists() {
            return Err(format!("{}: no such file", path.display()));
        }
        let cube = read_cube(path)?;
        return Ok(Loaded {
            env: from_cube(cube, spec),
            bad_texels: 0,
        });
    }
    let (img, bad_texels) = load_image(&spec.source)?;
    Ok(Loaded {
        env: Environment::from_equirect(img, spec.rotation_deg, spec.intensity),
        bad_texels,
    })
}

/// The environment of a cube read from a KTX2: its level 0 (the mirror mip
/// of a prefiltered chain is the environment itself, lumo's extracting
/// bakes included).
pub fn from_cube(mut cube: CubeMap, spec: &EnvironmentSpec) -> Environment {
    cube.levels.truncate(1);
    let level0 = cube.levels.swap_remove(0);
    Environment::from_cube(level0, spec.rotation_deg, spec.intensity)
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
    /// The bright sources the bake extracted (`NAME.lights.json`; none for
    /// other tools' chains or `--no-extract`): the chain and SH lack them.
    pub lights: Vec<CapLight>,
}

impl Baked {
    /// One line saying what was read ("…², M mips, roughness … by …, SH …").
    pub fn describe(&self, path: &Path) -> String {
        let m = self.cube.mip_count();
        let rough: Vec<String> = (0..m).map(|i| format!("{:.3}", self.mapping.roughness(i, m))).collect();
        format!(
            "prefiltered chain from {} ({}², {m} mips, roughness {} by {}), SH {}",
            path.display(),
            self.cube.size(),
            rough.join("/"),
            if self.mapping_from_metadata {
                "its metadata"
            } else {
                "the linear default m/(M-1)"
            },
            match &self.sh_file {
                Some(p) => format!("from {}", p.display()),
                None => "projected from its level 0".to_string(),
            }
        ) + &match self.lights.len() {
            0 => String::new(),
            n => format!(", {n} extracted light(s)"),
        }
    }
}

/// Read `path` (a KTX2 cube with its mips) as a prefiltered chain: the
/// roughness mapping from its metadata ([`lumo_io::ktx2::roughness_mapping`]),
/// the SH9 from `NAME.sh.json` beside it when that exists, else projected
/// from level 0 (the mirror mip, i.e. the environment at the chain's
/// resolution; with exact texel solid angles, `sh::project_cube`).
pub fn load_baked(path: &Path) -> Result<Baked, String> {
    let (cube, meta) = lumo_io::image_file::read_cube_file(path).map_err(|e| e.to_string())?;
    if cube.levels.is_empty() {
        return Err(format!("{}: the cube map has no levels", path.display()));
    }
    let mapping =
        lumo_io::ktx2::roughness_mapping(&meta, cube.mip_count()).map_err(|e| format!("{}: {e}", path.display()))?;
    let mapping_from_metadata = meta
        .iter()
        .any(|(k, _)| k == lumo_io::ktx2::KEY_MIP_ROUGHNESS || k == lumo_io::ktx2::KEY_ROUGHNESS_MAPPING);
    let sh_path = BundlePaths::of(path).sh;
    let lights = read_lights(path)?;
    let (irradiance, sh_file) = if sh_path.exists() {
        let sh = lumo_io::sh_json::read_sh_json(&sh_path).map_err(|e| e.to_string())?;
        (sh, Some(sh_path))
    } else {
        // Level 0 is the whole map: take the extracted lights' exact
        // projections out, as the bake's SH of the rest did.
        let whole = sh::project_cube(&cube.levels[0]);
        let rest = lights.iter().fold(whole, |s, c| {
            s.add(&Sh9::cap(c.direction, c.one_minus_cos, c.radiance), -1.0)
        });
        (rest, None)
    };
    Ok(Baked {
        cube,
        mapping,
        mapping_from_metadata,
        irradiance,
        sh_file,
        lights,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::environment::builtin::BUILTIN_NAMES;
    use lumo_core::environment::equirect::Equirect;
    use lumo_core::glam::Vec3;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lumo-app-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn spec(source: EnvSource) -> EnvironmentSpec {
        EnvironmentSpec {
            source,
            ..Default::default()
        }
    }

    #[test]
    fn builtins_load() {
        for name in BUILTIN_NAMES {
            let l = load(&spec(EnvSource::Builtin(name.into()))).unwrap();
            assert!(l.env.equirect.width() > 0 && l.bad_texels == 0);
        }
        assert!(load(&spec(EnvSource::Builtin("moon".into()))).is_err());
    }

    #[test]
    fn bad_files_give_one_line_naming_the_file() {
        let missing = temp("missing.hdr");
        let corrupt = temp("corrupt.hdr");
        std::fs::write(&corrupt, b"#?RADIANCE\nthis is not a picture").unwrap();
        let truncated = temp("truncated.ktx2");
        std::fs::write(&truncated, b"\xABKTX 20\xBB\r\n\x1A\n").unwrap();
        let wrong = temp("notes.txt");
        std::fs::write(&wrong, b"hello").unwrap();
        for p in [&missing, &corrupt, &truncated, &wrong] {
            let e = load(&spec(EnvSource::File(p.clone()))).err().expect("an error");
            assert!(e.contains(&*p.file_name().unwrap().to_string_lossy()), "{e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn a_ktx2_cube_loads_as_its_level_zero() {
        // A direction-coloured cube: after cube -> equirect -> cube the
        // colour in each direction is the same within resampling blur.
        let eq = Equirect::new(lumo_core::environment::builtin::rasterize(64, 2, |d| {
            Vec3::splat(0.5) + 0.5 * d
        }));
        let cube = CubeMap::from_equirect(&eq, 16);
        let path = temp("axes.ktx2");
        lumo_io::ktx2::write_ktx2_cube(&path, &cube, lumo_io::ktx2::Ktx2Format::Rgba16Float, &[]).unwrap();
        let l = load(&spec(EnvSource::File(path.clone()))).unwrap();
        assert_eq!(l.bad_texels, 0);
        for d in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, 0.5, -0.8).normalize()] {
            let got = l.env.radiance(d);
            let want = Vec3::splat(0.5) + 0.5 * d;
            assert!((got - want).abs().max_element() < 0.05, "{d:?}: {got:?} vs {want:?}");
        }
        // Its level 0 as an equirect of 4n × 2n.
        let (img, _) = load_image(&EnvSource::File(path)).unwrap();
        assert_eq!((img.width, img.height), (64, 32));
    }
}
