//! `lumo bake IN... -o OUTDIR [--target T] [--shard K/N] [--force]`: many
//! environment maps in one run — inputs expanded, sharded, skipped when
//! up to date, baked in parallel within the core budget (one thread per
//! map while there are more maps than cores), one progress bar, a summary
//! and the manifest. The rules are lumo_app::batch's; this is wiring.

use crate::bake::{BakeArgs, Settings};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_app::bake::{self, Request};
use lumo_app::batch::{self, Entry, Job, Status};
use lumo_app::bundle::{BundlePaths, IblBundle};
use lumo_app::target::{self, Target};
use lumo_app::Notes;
use lumo_core::scene::EnvSource;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn run(args: &BakeArgs, settings: &Settings) -> Result<(), String> {
    let dir = &args.output;
    if lumo_io::source::has_extension(dir, &["ktx2"]) {
        return Err(format!(
            "{}: a batch writes into a folder: give -o a folder",
            dir.display()
        ));
    }
    let mut inputs = batch::expand(&args.env)?;
    let shard = args.shard.as_deref().map(batch::parse_shard).transpose()?;
    if let Some((k, n)) = shard {
        inputs = batch::shard(&inputs, k, n);
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
    let clashes = batch::name_clashes(&inputs);
    let clashing = |p: &Path| clashes.iter().find(|(_, v)| v.iter().any(|x| x == p));
    let mut entries: Vec<Entry> = Vec::new();
    let mut jobs: Vec<Job> = Vec::new();
    for input in inputs {
        if let Some((name, paths)) = clashing(&input.path) {
            let others: Vec<String> = paths
                .iter()
                .filter(|p| **p != input.path)
                .map(|p| p.display().to_string())
                .collect();
            entries.push(Entry {
                input: input.path.clone(),
                sha256: batch::sha256_file(&input.path).ok(),
                status: Status::Failed(format!(
                    "{}: its outputs ('{name}') would overwrite those of {}",
                    input.path.display(),
                    others.join(", ")
                )),
                outputs: Vec::new(),
                seconds: 0.0,
            });
            continue;
        }
        let outputs = settings
            .target
            .outputs(dir, &input.name, settings.extract, settings.encoding);
        jobs.push(Job { input, outputs });
    }

    let cores = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // GPU bakes share one device: one at a time.
    let gpu = settings.template.device != lumo_app::Device::Cpu;
    let concurrency = if gpu { 1 } else { cores.min(jobs.len()).max(1) };
    let threads_per_job = (cores / concurrency).max(1);
    let notes = Notes::stderr(args.quiet);
    let bar = ProgressBar::with_draw_target(Some(jobs.len() as u64), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} {pos}/{len} maps [{bar:40}] {elapsed} (eta {eta}, {per_sec})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    if !args.quiet {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    let start = Instant::now();
    let quiet_notes = Notes::stderr(true);
    let bake_one = |job: &Job| -> Result<Vec<PathBuf>, String> {
        let req = Request {
            source: EnvSource::File(job.input.path.clone()),
            threads: Some(threads_per_job),
            ..settings.template.clone()
        };
        match settings.target {
            Target::Lumo => bundle(args, settings, &req, &dir.join(format!("{}.ktx2", job.input.name))),
            t => target::encode(t, &req, settings.encoding, dir, &job.input.name, &quiet_notes, &|_| {})
                .and_then(target::write)
                .map(|w| w.files),
        }
    };
    let done = |e: &Entry| {
        if let Status::Failed(msg) = &e.status {
            bar.suspend(|| eprintln!("lumo: error: {msg}"));
        }
        bar.inc(1);
    };
    entries.extend(batch::run_jobs(&jobs, concurrency, args.force, &bake_one, &done)?);
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();

    let count = |f: fn(&Status) -> bool| entries.iter().filter(|e| f(&e.status)).count();
    let baked = count(|s| *s == Status::Baked);
    let skipped = count(|s| *s == Status::Skipped);
    let failed: Vec<&Entry> = entries
        .iter()
        .filter(|e| matches!(e.status, Status::Failed(_)))
        .collect();
    let manifest = args.manifest.clone().unwrap_or_else(|| match shard {
        Some((k, n)) => dir.join(format!("lumo-manifest.{k}-of-{n}.json")),
        None => dir.join("lumo-manifest.json"),
    });
    let text = batch::manifest_json(settings.json(), shard, &entries);
    lumo_io::atomic::write_atomic(&manifest, text.as_bytes()).map_err(|e| e.to_string())?;
    let rate = if secs > 0.0 { baked as f64 / secs } else { 0.0 };
    notes.note(format!(
        "{} maps for {}: {baked} baked, {skipped} up to date, {} failed in {secs:.1} s ({rate:.2} maps/s, {concurrency} at a time); manifest {}",
        entries.len(),
        settings.target.name(),
        failed.len(),
        manifest.display()
    ));
    if failed.is_empty() {
        Ok(())
    } else {
        for e in &failed {
            if let Status::Failed(msg) = &e.status {
                eprintln!("lumo: failed: {msg}");
            }
        }
        Err(format!(
            "{} of {} maps failed (listed above and in {})",
            failed.len(),
            entries.len(),
            manifest.display()
        ))
    }
}

/// lumo's bundle for one map of a batch (no progress bar, no notes).
fn bundle(args: &BakeArgs, settings: &Settings, req: &Request, out: &Path) -> Result<Vec<PathBuf>, String> {
    let baked = bake::run(req, &Notes::stderr(true), &|_| {})?;
    let paths = BundlePaths::of(out);
    let bundle = IblBundle::of(&baked, settings.encoding, args.faces);
    bundle.write(&paths)?;
    Ok(bundle.files(&paths))
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard manifests (lumo-manifest.K-of-N.json), or the folder holding them.
    #[arg(required = true, num_args = 1..)]
    pub manifests: Vec<PathBuf>,
    /// The merged manifest (default: lumo-manifest.json beside the first).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// `lumo merge-manifests`: the shards' manifests as one.
pub fn merge(args: MergeArgs) -> Result<(), String> {
    let mut files: Vec<PathBuf> = Vec::new();
    for m in &args.manifests {
        if m.is_dir() {
            let rd = std::fs::read_dir(m).map_err(|e| format!("{}: cannot read the folder: {e}", m.display()))?;
            let mut found: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    let n = p
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    n.starts_with("lumo-manifest.") && n.contains("-of-") && n.ends_with(".json")
                })
                .collect();
            if found.is_empty() {
                return Err(format!("{}: no lumo-manifest.K-of-N.json in the folder", m.display()));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(m.clone());
        }
    }
    let texts = files
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .map(|t| (p.clone(), t))
                .map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let merged = batch::merge(&texts)?;
    let out = args.output.clone().unwrap_or_else(|| {
        let first = &files[0];
        first.with_file_name("lumo-manifest.json")
    });
    lumo_io::atomic::write_atomic(&out, merged.as_bytes()).map_err(|e| e.to_string())?;
    eprintln!("lumo: merged {} manifests into {}", files.len(), out.display());
    Ok(())
}
