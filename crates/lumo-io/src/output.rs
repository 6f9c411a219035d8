//! Safe output (never a partial file) and the environment-map loader that
//! picks the format from the file extension.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use lumo_core::image::Image;

use crate::error::IoError;

/// Write `bytes` to `path` atomically: the data goes to a temporary file
/// `.NAME.tmp-PID-N` in the same folder, is fsynced, and is then renamed over
/// `path`. On any failure the temporary file is removed, so `path` either
/// keeps its old content (or stays absent) or holds the complete new content.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);

    let name = path.file_name().ok_or_else(|| IoError::new(path, "not a file path"))?;
    let dir: PathBuf = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(IoError::new(
            path,
            format!("cannot write: folder '{}' does not exist", dir.display()),
        ));
    }
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    let tmp = dir.join(tmp_name);

    let result = (|| -> std::io::Result<()> {
        let mut file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    match result {
        Ok(()) => {
            // Best effort: make the rename itself durable.
            #[cfg(unix)]
            if let Ok(d) = fs::File::open(&dir) {
                let _ = d.sync_all();
            }
            Ok(())
        }
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(IoError::new(path, format!("cannot write: {e}")))
        }
    }
}

/// Load an environment map, choosing the reader by extension (`.hdr`,
/// `.exr`, case-insensitive), and sanitize it: NaN, ±Inf and negative
/// channels become 0. Returns the image and the number of texels replaced
/// (the caller warns when it is not 0).
pub fn read_environment_file(path: &Path) -> Result<(Image, usize), IoError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let mut image = match ext.as_str() {
        "hdr" => crate::hdr::read_hdr(path)?,
        "exr" => crate::exr::read_exr(path)?,
        _ => {
            let shown = if ext.is_empty() {
                "no extension".to_string()
            } else {
                format!("'.{}'", path.extension().unwrap_or_default().to_string_lossy())
            };
            return Err(IoError::new(
                path,
                format!("unsupported environment format {shown} (expected .hdr or .exr)"),
            ));
        }
    };
    let bad = image.sanitize();
    Ok((image, bad))
}
