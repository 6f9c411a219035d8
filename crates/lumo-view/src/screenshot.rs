//! Screenshots of the rendered image (not the window): PNG through the same
//! GPU tone mapping the window shows and `lumo render --device gpu` writes
//! (`lumo_gpu::display::display_srgb8`), EXR as linear radiance — both
//! from the renderer's running mean, so a screenshot after N frames is the
//! headless render of N frames. Files are written atomically by lumo-io.

use lumo_core::image::Image;
use lumo_core::tonemap::Tonemap;
use lumo_gpu::GpuContext;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShotKind {
    /// Exposed, tone mapped, sRGB.
    Png,
    /// Linear radiance.
    Exr,
}

impl ShotKind {
    pub fn extension(self) -> &'static str {
        match self {
            ShotKind::Png => "png",
            ShotKind::Exr => "exr",
        }
    }

    /// By a file name's extension.
    pub fn of_path(path: &Path) -> Result<ShotKind, String> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(ShotKind::Png),
            Some("exr") => Ok(ShotKind::Exr),
            _ => Err(format!(
                "{}: unsupported screenshot format (expected .png or .exr)",
                path.display()
            )),
        }
    }
}

/// `dir/lumo-view-NNNN.ext` with the first NNNN not yet taken.
pub fn next_free_path(dir: &Path, kind: ShotKind) -> PathBuf {
    (1..100_000)
        .map(|i| dir.join(format!("lumo-view-{i:04}.{}", kind.extension())))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("lumo-view.{}", kind.extension())))
}

/// Write `image` (the renderer's read-back) to `path` as `kind`.
pub fn write(
    ctx: &GpuContext,
    path: &Path,
    kind: ShotKind,
    image: &Image,
    radiance_scale: f32,
    tonemap: Tonemap,
) -> Result<(), String> {
    match kind {
        ShotKind::Png => {
            let rgb =
                lumo_gpu::display::display_srgb8(ctx, image, radiance_scale, tonemap).map_err(|e| e.to_string())?;
            lumo_io::png::write_png_srgb8(path, image.width, image.height, &rgb).map_err(|e| e.to_string())
        }
        ShotKind::Exr => lumo_io::exr::write_exr(path, image).map_err(|e| e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_by_extension_and_free_names() {
        assert_eq!(ShotKind::of_path(Path::new("a.PNG")), Ok(ShotKind::Png));
        assert_eq!(ShotKind::of_path(Path::new("a.exr")), Ok(ShotKind::Exr));
        assert!(ShotKind::of_path(Path::new("a.jpg")).is_err());
        let dir = std::env::temp_dir().join(format!("lumo-view-shot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = next_free_path(&dir, ShotKind::Png);
        assert!(first.ends_with("lumo-view-0001.png"));
        std::fs::write(&first, b"x").unwrap();
        assert!(next_free_path(&dir, ShotKind::Png).ends_with("lumo-view-0002.png"));
        assert!(next_free_path(&dir, ShotKind::Exr).ends_with("lumo-view-0001.exr"));
    }
}
