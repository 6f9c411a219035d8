//! Loading an environment: a built-in, or a file the user named, dropped
//! or gave on the command line — one path for all of them, so the tests'
//! bad file meets exactly the code the panel runs.
//!
//! `.hdr` and `.exr` go through lumo-io's `read_environment_file` (the
//! reader `lumo render` uses, NaN/Inf/negative texels zeroed); `.ktx2` is a
//! cube map (`lumo bake`'s output or another tool's): its level 0 — the
//! unfiltered radiance, roughness 0 — becomes the environment through
//! `Environment::from_cube`, as `lumo render --env X.ktx2` does.

use lumo_core::environment::builtin::{builtin_image, BUILTIN_NAMES};
use lumo_core::environment::Environment;
use lumo_core::scene::{EnvSource, EnvironmentSpec};
use std::path::Path;

/// Extensions an environment file may have (lower case).
pub const ENV_EXTENSIONS: [&str; 3] = ["hdr", "exr", "ktx2"];

/// A short name for the panel: the built-in's name or the file name.
pub fn source_label(source: &EnvSource) -> String {
    match source {
        EnvSource::Builtin(name) => format!("built-in {name}"),
        EnvSource::File(p) => p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| p.display().to_string()),
    }
}

/// Whether `path` names an environment file by its extension.
pub fn is_environment_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ENV_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// What the user typed: a built-in name, else a path.
pub fn parse_source(text: &str) -> Result<EnvSource, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("no environment given (a file path, or sky, white or axes)".into());
    }
    if BUILTIN_NAMES.contains(&t) && !Path::new(t).exists() {
        return Ok(EnvSource::Builtin(t.to_string()));
    }
    Ok(EnvSource::File(t.into()))
}

/// The environment `spec` describes, ready for upload, and how many texels
/// were zeroed as NaN, Inf or negative. Every failure is one line naming
/// the file.
pub fn load(spec: &EnvironmentSpec) -> Result<(Environment, usize), String> {
    let (rot, k) = (spec.rotation_deg, spec.intensity);
    let (img, bad) = match &spec.source {
        EnvSource::Builtin(name) => builtin_image(name).map(|img| (img, 0)).ok_or_else(|| {
            format!(
                "unknown built-in environment '{name}' (expected {})",
                BUILTIN_NAMES.join(", ")
            )
        })?,
        EnvSource::File(path) => {
            if !path.exists() {
                return Err(format!("{}: no such file", path.display()));
            }
            if !is_environment_file(path) {
                return Err(format!(
                    "{}: not an environment map (expected .hdr, .exr or .ktx2)",
                    path.display()
                ));
            }
            let is_ktx2 = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("ktx2"));
            if is_ktx2 {
                let (mut cube, _) = lumo_io::ktx2::read_ktx2_cube(path).map_err(|e| e.to_string())?;
                if cube.levels.is_empty() {
                    return Err(format!("{}: the cube map has no levels", path.display()));
                }
                // Level 0 of a prefiltered chain is the environment itself.
                cube.levels.truncate(1);
                let level0 = cube.levels.swap_remove(0);
                return Ok((Environment::from_cube(level0, rot, k), 0));
            }
            lumo_io::output::read_environment_file(path).map_err(|e| e.to_string())?
        }
    };
    if img.width == 0 || img.height == 0 {
        return Err(format!("{}: the image is empty", source_label(&spec.source)));
    }
    Ok((Environment::from_equirect(img, rot, k), bad))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::environment::cube::CubeMap;
    use lumo_core::environment::equirect::Equirect;
    use lumo_core::glam::Vec3;

    fn temp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("lumo-view-envload-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn builtins_and_text_parse() {
        assert_eq!(parse_source(" sky "), Ok(EnvSource::Builtin("sky".into())));
        assert_eq!(parse_source("maps/x.hdr"), Ok(EnvSource::File("maps/x.hdr".into())));
        assert!(parse_source("  ").is_err());
        let spec = |name: &str| EnvironmentSpec {
            source: EnvSource::Builtin(name.into()),
            ..Default::default()
        };
        for name in BUILTIN_NAMES {
            let (env, bad) = load(&spec(name)).unwrap();
            assert!(env.equirect.width() > 0 && bad == 0);
        }
        assert!(load(&spec("moon")).is_err());
        assert_eq!(source_label(&EnvSource::File("a/b/c.exr".into())), "c.exr");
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
            let e = load(&EnvironmentSpec {
                source: EnvSource::File(p.clone()),
                ..Default::default()
            })
            .unwrap_err();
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
        let (env, bad) = load(&EnvironmentSpec {
            source: EnvSource::File(path),
            ..Default::default()
        })
        .unwrap();
        assert_eq!(bad, 0);
        assert_eq!(env.equirect.width(), 64);
        for d in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, 0.5, -0.8).normalize()] {
            let got = env.radiance(d);
            let want = Vec3::splat(0.5) + 0.5 * d;
            assert!((got - want).abs().max_element() < 0.05, "{d:?}: {got:?} vs {want:?}");
        }
    }
}
