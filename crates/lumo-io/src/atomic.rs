//! Safe output: [`write_atomic`] never leaves a partial file behind. Every
//! writer of lumo-io (EXR, HDR, PNG, KTX2, SH JSON) ends in it, so it lives
//! apart from any one format.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::IoError;

/// Write `bytes` to `path` atomically: the data goes to a temporary file
/// `.NAME.tmp-PID-N` in the same folder, is fsynced, and is then renamed over
/// `path`. On any failure the temporary file is removed, so `path` either
/// keeps its old content (or stays absent) or holds the complete new content.
/// A process killed mid-write (SIGKILL, power loss) cannot remove its
/// temporary file; the next write of the same `path` removes those whose
/// process is gone (tests/atomic_kill.rs of lumo-cli kills renders to
/// check both).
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
    remove_stale_temporaries(&dir, name);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    let tmp = dir.join(tmp_name);

    let result = (|| -> std::io::Result<()> {
        {
            // Closed at the end of this block, before the rename.
            let mut file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
            file.write_all(bytes)?;
            file.sync_all()?;
        }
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

/// Remove `.NAME.tmp-PID-N` files in `dir` left by processes that no
/// longer run (Linux: no `/proc/PID`). Best effort; elsewhere nothing is
/// removed, since whether a PID is alive cannot be told as cheaply.
fn remove_stale_temporaries(dir: &Path, name: &std::ffi::OsStr) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Some(name) = name.to_str() else { return };
    let prefix = format!(".{name}.tmp-");
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        let Some((pid, n)) = rest.split_once('-') else { continue };
        if pid.parse::<u32>().is_err() || n.parse::<u64>().is_err() {
            continue;
        }
        if !Path::new("/proc").join(pid).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_process_temporary_is_removed_and_a_live_one_kept() {
        let dir = std::env::temp_dir().join(format!("lumo-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        // PID 4194304 is above Linux's largest (2^22): never alive.
        let dead = dir.join(".out.exr.tmp-4194304-0");
        let live = dir.join(format!(".out.exr.tmp-{}-99", std::process::id()));
        let other = dir.join(".other.exr.tmp-4194304-0");
        for p in [&dead, &live, &other] {
            fs::write(p, b"partial").unwrap();
        }
        write_atomic(&dir.join("out.exr"), b"whole").unwrap();
        assert_eq!(fs::read(dir.join("out.exr")).unwrap(), b"whole");
        if Path::new("/proc/self").exists() {
            assert!(!dead.exists(), "a dead process's temporary stays");
        }
        assert!(live.exists() && other.exists(), "only this name's dead temporaries go");
        fs::remove_dir_all(&dir).unwrap();
    }
}
