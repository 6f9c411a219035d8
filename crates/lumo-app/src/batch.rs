//! Batches of environment maps: `lumo bake IN... -o OUTDIR --target T`.
//!
//! - **Inputs**: files, folders (their .hdr/.exr/.ktx2 files, not
//!   recursive) and glob patterns (`glob` crate: `*`, `?`, `[...]`, `**`),
//!   expanded, de-duplicated and sorted, so every run and every shard sees
//!   one list in one order. Each input's name is its file stem; two inputs
//!   with one name would write one set of outputs, and are both refused.
//! - **Shards**: `--shard K/N` takes the inputs whose index i (in that
//!   sorted list) has i mod N = K − 1: N disjoint slices whose union is the
//!   list, each a job of a Slurm array or a GNU parallel line.
//! - **Resumable**: an input whose outputs all exist and are newer than it
//!   is skipped (`--force` bakes it anyway).
//! - **Manifest**: JSON of the settings and, per input (sorted by input),
//!   its path, SHA-256, status (baked, skipped, failed), outputs, seconds
//!   and error; the manifests of N shards merge ([`merge`]) into the one a
//!   single run writes (timings apart).

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// One input of a batch.
#[derive(Clone, Debug)]
pub struct Input {
    /// The path as found (a file).
    pub path: PathBuf,
    /// Its outputs' name: the file stem.
    pub name: String,
}

/// Expand `inputs` (files, folders, globs) into a sorted, de-duplicated
/// list of environment files; an argument that names nothing is an error.
pub fn expand(inputs: &[String]) -> Result<Vec<Input>, String> {
    let mut paths: Vec<PathBuf> = Vec::new();
    for text in inputs {
        let p = Path::new(text);
        if p.is_dir() {
            let rd = std::fs::read_dir(p).map_err(|e| format!("{}: cannot read the folder: {e}", p.display()))?;
            for entry in rd {
                let entry = entry.map_err(|e| format!("{}: cannot read the folder: {e}", p.display()))?;
                let path = entry.path();
                if path.is_file() && lumo_io::source::is_environment_file(&path) {
                    paths.push(path);
                }
            }
        } else if p.exists() {
            paths.push(p.to_path_buf());
        } else if text.contains(['*', '?', '[']) {
            let matches = glob::glob(text).map_err(|e| format!("{text}: bad pattern: {e}"))?;
            let before = paths.len();
            for m in matches {
                let path = m.map_err(|e| format!("{text}: {e}"))?;
                if path.is_file() && lumo_io::source::is_environment_file(&path) {
                    paths.push(path);
                }
            }
            if paths.len() == before {
                return Err(format!("{text}: the pattern matches no .hdr, .exr, .ktx2 or .ktx file"));
            }
        } else {
            return Err(format!("{}: no such file or folder", p.display()));
        }
    }
    paths.sort();
    paths.dedup();
    Ok(paths
        .into_iter()
        .map(|path| {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "env".into());
            Input { path, name }
        })
        .collect())
}

/// `K/N` → (K, N), 1 ≤ K ≤ N.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard {text}: expected K/N with 1 <= K <= N (e.g. 3/8)");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The K-th of N slices of `list` (see the module docs).
pub fn shard<T: Clone>(list: &[T], k: usize, n: usize) -> Vec<T> {
    list.iter()
        .enumerate()
        .filter(|(i, _)| i % n == k - 1)
        .map(|(_, x)| x.clone())
        .collect()
}

/// Names shared by several inputs, with the inputs sharing each.
pub fn name_clashes(inputs: &[Input]) -> Vec<(String, Vec<PathBuf>)> {
    let mut by_name: std::collections::BTreeMap<&str, Vec<PathBuf>> = Default::default();
    for i in inputs {
        by_name.entry(&i.name).or_default().push(i.path.clone());
    }
    by_name
        .into_iter()
        .filter(|(_, v)| v.len() > 1)
        .map(|(k, v)| (k.to_string(), v))
        .collect()
}

/// Every output exists and is at least as new as the input.
pub fn up_to_date(input: &Path, outputs: &[PathBuf]) -> bool {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let Some(t_in) = modified(input) else {
        return false;
    };
    !outputs.is_empty() && outputs.iter().all(|o| modified(o).is_some_and(|t| t >= t_in))
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> Result<String, String> {
    let mut f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut h = Sha256::new();
    std::io::copy(&mut f, &mut h).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// What happened to one input.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Baked,
    Skipped,
    Failed(String),
}

/// One manifest entry.
#[derive(Clone, Debug)]
pub struct Entry {
    pub input: PathBuf,
    pub sha256: Option<String>,
    pub status: Status,
    pub outputs: Vec<PathBuf>,
    pub seconds: f64,
}

impl Entry {
    fn to_json(&self) -> serde_json::Value {
        let (status, error) = match &self.status {
            Status::Baked => ("baked", None),
            Status::Skipped => ("skipped", None),
            Status::Failed(e) => ("failed", Some(e.clone())),
        };
        serde_json::json!({
            "input": self.input.to_string_lossy(),
            "sha256": self.sha256,
            "status": status,
            "outputs": self.outputs.iter().map(|p| p.to_string_lossy().into_owned()).collect::<Vec<_>>(),
            "seconds": (self.seconds * 1000.0).round() / 1000.0,
            "error": error,
        })
    }
}

/// The manifest of a run: `settings` (what the run was asked, shard
/// excluded) and the entries, sorted by input.
pub fn manifest_json(settings: serde_json::Value, shard: Option<(usize, usize)>, entries: &[Entry]) -> String {
    let mut e: Vec<&Entry> = entries.iter().collect();
    e.sort_by(|a, b| a.input.cmp(&b.input));
    let v = serde_json::json!({
        "lumo": env!("CARGO_PKG_VERSION"),
        "settings": settings,
        "shard": shard.map(|(k, n)| format!("{k}/{n}")),
        "entries": e.iter().map(|x| x.to_json()).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

/// Merge shard manifests into one: the settings must agree; entries are
/// pooled and sorted by input; `shard` becomes null. Errors name the file.
pub fn merge(manifests: &[(PathBuf, String)]) -> Result<String, String> {
    let mut settings: Option<serde_json::Value> = None;
    let mut entries: Vec<serde_json::Value> = Vec::new();
    for (path, text) in manifests {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("{}: not a lumo manifest: {e}", path.display()))?;
        let s = v.get("settings").cloned().unwrap_or_default();
        match &settings {
            None => settings = Some(s),
            Some(first) if *first != s => {
                return Err(format!(
                    "{}: its settings differ from the other manifests'",
                    path.display()
                ))
            }
            _ => {}
        }
        let list = v
            .get("entries")
            .and_then(|e| e.as_array())
            .ok_or_else(|| format!("{}: no entries list", path.display()))?;
        entries.extend(list.iter().cloned());
    }
    let key = |e: &serde_json::Value| e.get("input").and_then(|i| i.as_str()).unwrap_or_default().to_string();
    entries.sort_by_key(key);
    if let Some(w) = entries.windows(2).find(|w| key(&w[0]) == key(&w[1])) {
        return Err(format!("{}: listed by two shards", key(&w[0])));
    }
    let v = serde_json::json!({
        "lumo": env!("CARGO_PKG_VERSION"),
        "settings": settings.unwrap_or_default(),
        "shard": null,
        "entries": entries,
    });
    Ok(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n")
}

/// One input to bake, its outputs listed beforehand (for the skip rule
/// and the manifest).
#[derive(Clone, Debug)]
pub struct Job {
    pub input: Input,
    pub outputs: Vec<PathBuf>,
}

/// Run `jobs`, `concurrency` at a time (rayon), each through `bake`;
/// `done` is called as each finishes (a progress bar). An input whose
/// outputs are up to date is skipped unless `force`. Returns one entry per
/// job, in the order of `jobs`. A failing job does not stop the others.
pub fn run_jobs(
    jobs: &[Job],
    concurrency: usize,
    force: bool,
    bake: &(dyn Fn(&Job) -> Result<Vec<PathBuf>, String> + Sync),
    done: &(dyn Fn(&Entry) + Sync),
) -> Result<Vec<Entry>, String> {
    use rayon::prelude::*;
    let pool = crate::pool::build(Some(concurrency.clamp(1, 1024)))?;
    Ok(pool.install(|| {
        jobs.par_iter()
            .map(|job| {
                let t0 = web_time::Instant::now();
                let sha256 = sha256_file(&job.input.path);
                let (status, outputs) = match &sha256 {
                    Err(e) => (Status::Failed(e.clone()), Vec::new()),
                    Ok(_) if !force && up_to_date(&job.input.path, &job.outputs) => {
                        (Status::Skipped, job.outputs.clone())
                    }
                    Ok(_) => match bake(job) {
                        Ok(files) => (Status::Baked, files),
                        Err(e) => (Status::Failed(e), Vec::new()),
                    },
                };
                let entry = Entry {
                    input: job.input.path.clone(),
                    sha256: sha256.ok(),
                    status,
                    outputs,
                    seconds: t0.elapsed().as_secs_f64(),
                };
                done(&entry);
                entry
            })
            .collect()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_list() {
        let list: Vec<usize> = (0..23).collect();
        for n in 1..6 {
            let mut all: Vec<usize> = (1..=n).flat_map(|k| shard(&list, k, n)).collect();
            all.sort();
            assert_eq!(all, list, "{n} shards");
        }
        assert_eq!(parse_shard("2/8"), Ok((2, 8)));
        for bad in ["0/3", "4/3", "x", "1/0", "1/"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
