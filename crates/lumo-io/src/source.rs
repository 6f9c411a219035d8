//! What a name means: the one rule every front end (the CLI's `--env` and
//! `--scene`, scene files' `[environment]`, the viewer's input and panel,
//! later Python) uses to turn text into an environment or scene source.
//!
//! - An **environment** is an existing file (a relative path taken against
//!   the base folder: the working directory, or a scene file's folder),
//!   else a built-in name (`sky`, `white`, `axes`); anything else is an
//!   error that lists the built-ins. A file beats a built-in of the same
//!   name, so a map called `sky` in the folder is always reachable.
//! - A **scene** is a built-in name (`spheres`, `layered`, `overlap`), else
//!   a glTF model (`.gltf`, `.glb`: the model alone under the sky), else an
//!   existing TOML file; a missing `.toml`, `.gltf` or `.glb` is reported by
//!   its reader (so the error names the file), anything else lists the
//!   built-ins.
//!
//! No file is read here: existence only. Reading is the format modules'.

use lumo_core::environment::builtin::BUILTIN_NAMES;
use lumo_core::scene::{EnvSource, BUILTIN_SCENES};
use std::path::{Path, PathBuf};

/// Extensions an environment file may have (lower case).
pub const ENVIRONMENT_EXTENSIONS: [&str; 4] = ["hdr", "exr", "ktx2", "ktx"];

/// `text` as a path against `base` (`None`: the working directory).
fn against(text: &str, base: Option<&Path>) -> PathBuf {
    match base {
        Some(b) if Path::new(text).is_relative() => b.join(text),
        _ => PathBuf::from(text),
    }
}

/// The environment `text` names ([module docs](self) for the rule). Leading
/// and trailing white space is ignored.
pub fn environment(text: &str, base: Option<&Path>) -> Result<EnvSource, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err(format!(
            "no environment given (a file, or a built-in: {})",
            BUILTIN_NAMES.join(", ")
        ));
    }
    let path = against(t, base);
    if path.exists() {
        Ok(EnvSource::File(path))
    } else if BUILTIN_NAMES.contains(&t) {
        Ok(EnvSource::Builtin(t.to_string()))
    } else {
        Err(format!(
            "{}: no such file (nor a built-in environment: {})",
            path.display(),
            BUILTIN_NAMES.join(", ")
        ))
    }
}

/// A built-in environment's name checked (scene files' `builtin = "..."`).
pub fn builtin_environment(name: &str) -> Result<EnvSource, String> {
    if BUILTIN_NAMES.contains(&name) {
        Ok(EnvSource::Builtin(name.to_string()))
    } else {
        Err(format!(
            "unknown built-in environment '{name}' (expected {})",
            BUILTIN_NAMES.join(", ")
        ))
    }
}

/// What a scene name is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneSource {
    Builtin(String),
    /// A TOML scene file.
    File(PathBuf),
    /// A glTF model (`.gltf`, `.glb`) rendered on its own.
    Model(PathBuf),
}

/// The scene `text` names ([module docs](self) for the rule).
pub fn scene(text: &str) -> Result<SceneSource, String> {
    let t = text.trim();
    if BUILTIN_SCENES.contains(&t) {
        return Ok(SceneSource::Builtin(t.to_string()));
    }
    let path = PathBuf::from(t);
    if has_extension(&path, &["gltf", "glb"]) {
        return Ok(SceneSource::Model(path));
    }
    if path.exists() || has_extension(&path, &["toml"]) {
        return Ok(SceneSource::File(path));
    }
    Err(format!(
        "{t}: no such scene file (nor a built-in scene: {})",
        BUILTIN_SCENES.join(", ")
    ))
}

/// Whether `path`'s extension is one of `exts` (lower case), in any case.
pub fn has_extension(path: &Path, exts: &[&str]) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| exts.contains(&e.to_ascii_lowercase().as_str()))
}

/// Whether `path` names an environment file by its extension.
pub fn is_environment_file(path: &Path) -> bool {
    has_extension(path, &ENVIRONMENT_EXTENSIONS)
}

/// Whether `source` is a cube map file (by extension: a KTX2, or a KTX 1.1
/// from Filament's cmgen): a baked chain or another tool's cube.
pub fn ktx2_path(source: &EnvSource) -> Option<&Path> {
    match source {
        EnvSource::File(p) if has_extension(p, &["ktx2", "ktx"]) => Some(p),
        _ => None,
    }
}

/// A short name for messages and the viewer's panel: the built-in's name
/// or the file name.
pub fn label(source: &EnvSource) -> String {
    match source {
        EnvSource::Builtin(name) => format!("built-in {name}"),
        EnvSource::File(p) => p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| p.display().to_string()),
        EnvSource::Image { name, .. } => name.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lumo-source-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_file_beats_a_builtin_and_a_missing_name_is_one_line() {
        let d = dir("env");
        assert_eq!(environment(" sky ", Some(&d)), Ok(EnvSource::Builtin("sky".into())));
        std::fs::write(d.join("sky"), b"x").unwrap();
        assert_eq!(environment("sky", Some(&d)), Ok(EnvSource::File(d.join("sky"))));
        let e = environment("moon.hdr", Some(&d)).unwrap_err();
        assert!(
            e.contains("moon.hdr") && e.contains("sky, white, axes") && !e.contains('\n'),
            "{e}"
        );
        assert!(environment("  ", None).is_err());
        // An absolute path is not taken against the base.
        let abs = d.join("sky");
        assert_eq!(
            environment(abs.to_str().unwrap(), Some(Path::new("/nowhere"))),
            Ok(EnvSource::File(abs))
        );
        assert!(builtin_environment("moon").unwrap_err().contains("moon"));
        assert_eq!(builtin_environment("white"), Ok(EnvSource::Builtin("white".into())));
    }

    #[test]
    fn scenes_builtin_or_file() {
        assert_eq!(scene("layered"), Ok(SceneSource::Builtin("layered".into())));
        assert_eq!(scene("missing.toml"), Ok(SceneSource::File("missing.toml".into())));
        assert!(scene("nothing").unwrap_err().contains("spheres, layered, overlap"));
        assert!(is_environment_file(Path::new("a/B.EXR")) && !is_environment_file(Path::new("a.png")));
        assert_eq!(ktx2_path(&EnvSource::File("x.KTX2".into())), Some(Path::new("x.KTX2")));
        assert_eq!(label(&EnvSource::File("a/b/c.exr".into())), "c.exr");
    }
}
