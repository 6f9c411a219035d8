//! The one error type of lumo-io: which file, and what is wrong with it, in
//! one line ("PATH: MESSAGE").

use std::fmt;
use std::path::{Path, PathBuf};

/// A failure reading or writing a file. `Display` prints `PATH: MESSAGE` on
/// one line (just `MESSAGE` when the path is empty, e.g. for in-memory
/// encoders that have no file yet).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IoError {
    pub path: PathBuf,
    pub message: String,
}

impl IoError {
    /// An error about `path`. Line breaks in `message` are folded into spaces
    /// so the error always prints on one line.
    pub fn new(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        let mut message = message.into();
        if message.contains(['\n', '\r']) {
            message = message
                .split(['\n', '\r'])
                .filter(|s| !s.is_empty())
                .collect::<Vec<_>>()
                .join(" ");
        }
        Self {
            path: path.as_ref().to_path_buf(),
            message,
        }
    }

    /// An error not (yet) tied to a file; see [`IoError::with_path`].
    pub fn without_path(message: impl Into<String>) -> Self {
        Self::new(PathBuf::new(), message)
    }

    /// The same error, now naming `path`.
    pub fn with_path(mut self, path: impl AsRef<Path>) -> Self {
        self.path = path.as_ref().to_path_buf();
        self
    }

    /// An error from the operating system while touching `path`; a missing
    /// file reads "no such file", everything else "`what`: os message".
    pub fn from_io(path: impl AsRef<Path>, what: &str, err: &std::io::Error) -> Self {
        if err.kind() == std::io::ErrorKind::NotFound {
            Self::new(path, "no such file")
        } else {
            Self::new(path, format!("{what}: {err}"))
        }
    }
}

// Display by hand, not `thiserror`: the line depends on whether there is a
// path at all, which one `#[error("...")]` format string cannot say.
// (`thiserror` derives the enum `exr_dwa::DwaError`, where it fits.)
impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.as_os_str().is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path.display(), self.message)
        }
    }
}

impl std::error::Error for IoError {}

/// Read a whole file of at most [`crate::limits::MAX_INPUT_BYTES`],
/// mapping failures to [`IoError`].
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, IoError> {
    let max = crate::limits::MAX_INPUT_BYTES;
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.is_file() && meta.len() > max {
            return Err(IoError::new(
                path,
                format!("{} bytes, more than the {max} lumo reads", meta.len()),
            ));
        }
    }
    std::fs::read(path).map_err(|e| IoError::from_io(path, "cannot read", &e))
}
