//! A set of output files encoded in memory first and then written, each
//! atomically (lumo-io's temporary name + rename): an encoding error leaves
//! nothing, and a write error removes what this set had already written,
//! so a target's outputs are all there or none of them is.

use std::path::{Path, PathBuf};

#[derive(Default)]
pub struct FileSet {
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl FileSet {
    pub fn add(&mut self, path: PathBuf, bytes: Vec<u8>) {
        self.files.push((path, bytes));
    }

    pub fn paths(&self) -> Vec<PathBuf> {
        self.files.iter().map(|(p, _)| p.clone()).collect()
    }

    /// Bytes of every file, by path.
    pub fn bytes(&self, path: &Path) -> Option<&[u8]> {
        self.files.iter().find(|(p, _)| p == path).map(|(_, b)| &b[..])
    }

    /// Write every file (creating their folders); on the first failure,
    /// remove the files written so far and return the error.
    pub fn commit(self) -> Result<Vec<PathBuf>, String> {
        let mut done: Vec<PathBuf> = Vec::new();
        for (path, bytes) in &self.files {
            let result = match path.parent() {
                Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir)
                    .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display())),
                _ => Ok(()),
            }
            .and_then(|()| lumo_io::atomic::write_atomic(path, bytes).map_err(|e| e.to_string()));
            if let Err(e) = result {
                for p in &done {
                    let _ = std::fs::remove_file(p);
                }
                return Err(e);
            }
            done.push(path.clone());
        }
        Ok(done)
    }
}
