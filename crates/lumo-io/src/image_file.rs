//! Linear-light images by file name: [`read_linear_image`] picks the reader
//! from the extension (`.hdr` Radiance RGBE, `.exr` OpenEXR) and sanitizes
//! what it read. It serves every caller that wants "a linear RGB image from
//! this file" — environment maps, and the test and reference images `lumo
//! compare` and `lumo info` read — so it is named for what it reads, not
//! for one of its uses. (KTX2 cube maps, PNGs and the other formats keep
//! their own modules; this is only the extension dispatch.)

use std::path::Path;

use lumo_core::image::Image;

use crate::error::IoError;

/// Read a linear RGB image, choosing the reader by extension (`.hdr`,
/// `.exr`, case-insensitive), and sanitize it: NaN, ±Inf and negative
/// channels become 0. Returns the image and the number of texels replaced
/// (the caller warns when it is not 0).
pub fn read_linear_image(path: &Path) -> Result<(Image, usize), IoError> {
    let kind = LinearKind::of(path)?;
    let bytes = crate::error::read_file(path)?;
    kind.decode(&bytes, path)
}

/// [`read_linear_image`] of bytes already in memory (a file a browser page
/// was given): `path_for_errors` names them and its extension picks the
/// reader, as a file's would.
pub fn decode_linear_image(bytes: &[u8], path_for_errors: &Path) -> Result<(Image, usize), IoError> {
    LinearKind::of(path_for_errors)?.decode(bytes, path_for_errors)
}

/// The linear-light formats, by extension.
#[derive(Clone, Copy)]
enum LinearKind {
    Hdr,
    Exr,
}

impl LinearKind {
    fn of(path: &Path) -> Result<LinearKind, IoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "hdr" => Ok(LinearKind::Hdr),
            "exr" => Ok(LinearKind::Exr),
            _ => {
                let shown = if ext.is_empty() {
                    "no extension".to_string()
                } else {
                    format!("'.{}'", path.extension().unwrap_or_default().to_string_lossy())
                };
                // The wording predates this module's name; kept so that the
                // message callers print (and test) does not change.
                Err(IoError::new(
                    path,
                    format!("unsupported environment format {shown} (expected .hdr or .exr)"),
                ))
            }
        }
    }

    /// Decode and sanitize: NaN, ±Inf and negative channels become 0.
    fn decode(self, bytes: &[u8], path: &Path) -> Result<(Image, usize), IoError> {
        let mut image = match self {
            LinearKind::Hdr => crate::hdr::decode_hdr(bytes, path)?,
            LinearKind::Exr => crate::exr::decode_exr(bytes, path)?,
        };
        let bad = image.sanitize();
        Ok((image, bad))
    }
}

/// Read a cube map, choosing the reader by extension: `.ktx2` (lumo's and
/// other tools' KTX 2.0, [`crate::ktx2`]) or `.ktx` (KTX 1.1, Filament's
/// cmgen layout, [`crate::ktx1`]); with its key/value data.
pub fn read_cube_file(path: &Path) -> Result<(lumo_core::environment::cube::CubeMap, Vec<(String, String)>), IoError> {
    if crate::source::has_extension(path, &["ktx"]) {
        crate::ktx1::read_ktx1_cube(path)
    } else {
        crate::ktx2::read_ktx2_cube(path)
    }
}
