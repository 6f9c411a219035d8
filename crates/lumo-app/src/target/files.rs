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

    /// Every file in one `.zip`, named by its path under `root` ('/'
    /// between folders), deflated: what a browser page downloads in place
    /// of writing the set.
    pub fn zip(&self, root: &Path) -> Result<Vec<u8>, String> {
        use std::io::Write;
        let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .large_file(false);
        for (path, bytes) in &self.files {
            let rel = path.strip_prefix(root).unwrap_or(path);
            let name: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            let fail = |e: &dyn std::fmt::Display| format!("{}: cannot add it to the zip: {e}", path.display());
            w.start_file(name.join("/"), options).map_err(|e| fail(&e))?;
            w.write_all(bytes).map_err(|e| fail(&e))?;
        }
        w.finish()
            .map(|c| c.into_inner())
            .map_err(|e| format!("cannot finish the zip: {e}"))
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

#[cfg(test)]
mod tests {
    use super::FileSet;
    use std::io::Read;
    use std::path::Path;

    #[test]
    fn a_zip_holds_every_file_under_its_relative_path_byte_for_byte() {
        let root = Path::new("out");
        let mut set = FileSet::default();
        let big: Vec<u8> = (0..100_000u32).map(|i| (i % 251) as u8).collect();
        set.add(root.join("sky").join("ggx").join("specular.ktx2"), big.clone());
        set.add(root.join("sky.sh.json"), b"{\"radiance\": []}".to_vec());
        set.add(root.join("empty.txt"), Vec::new());
        let bytes = set.zip(root).unwrap();
        assert!(bytes.len() < big.len() / 2, "deflated: {} bytes", bytes.len());
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let mut names: Vec<String> = z.file_names().map(|n| n.unwrap().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["empty.txt", "sky.sh.json", "sky/ggx/specular.ktx2"]);
        for (path, want) in [
            ("sky/ggx/specular.ktx2", &big[..]),
            ("sky.sh.json", &b"{\"radiance\": []}"[..]),
            ("empty.txt", &b""[..]),
        ] {
            let mut got = Vec::new();
            z.by_name(path).unwrap().read_to_end(&mut got).unwrap();
            assert_eq!(got, want, "{path}");
        }
    }
}
