//! `lumo bake ENV -o NAME.ktx2`: precomputed IBL for real-time renderers —
//! the GGX-prefiltered cube with all mips (KTX2), SH9 irradiance (JSON) and
//! the split-sum DFG table (EXR). Wiring only: the pipeline is
//! `lumo_app::bake`, the files `lumo_app::bundle`.

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_app::args::DeviceArgs;
use lumo_app::bake::{self, MipMapping, Request};
use lumo_app::bundle::{BundlePaths, IblBundle};
use lumo_app::target::settings::Overrides;
use lumo_app::target::{self, Target};
use lumo_app::Notes;
use lumo_core::brdf::BrdfModel;
use lumo_io::ktx2::Ktx2Format;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// Environments: .hdr/.exr equirects or .ktx2 cubes, folders of them,
    /// glob patterns, or (one input) a built-in (sky, white, axes).
    #[arg(required = true, num_args = 1..)]
    pub env: Vec<String>,
    /// Output: NAME.ktx2 (one input, --target lumo: NAME.sh.json, NAME.dfg.exr
    /// beside it), else a folder, created if missing.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Whose files to write: lumo's bundle, or what Bevy, glTF viewers
    /// (glTF-IBL-Sampler layout), Filament (cmgen layout), three.js or
    /// Cesium load as they are (docs/targets.md).
    #[arg(long, value_enum, default_value_t = Target::Lumo)]
    pub target: Target,
    /// Cube face size of mip 0 (a power of two; default 256).
    #[arg(long)]
    pub size: Option<usize>,
    /// Largest sample count per mip (default: 64 at mip 1, 4× per level, up to 2048).
    #[arg(long)]
    pub samples: Option<u32>,
    /// Texel format of the KTX2 cube maps (default: the target's; lumo rgba16f, bevy rgb9e5).
    #[arg(long, value_enum)]
    pub format: Option<Ktx2Format>,
    /// Zstandard-supercompress every KTX2 level at this level (1-22; 0: off;
    /// default: 3 for bevy, off otherwise).
    #[arg(long)]
    pub zstd: Option<i32>,
    /// BRDF model of the DFG table.
    #[arg(long, value_enum, default_value_t = BrdfModel::Frostbite)]
    pub brdf: BrdfModel,
    /// DFG table size (default: the target's: lumo 64, gltf 128; the targets
    /// whose engines compute their own skip it).
    #[arg(long)]
    pub lut_size: Option<usize>,
    /// Also write every face of every mip as NAME.mM.fF.exr for inspection (--target lumo).
    #[arg(long)]
    pub faces: bool,
    /// Number of mips (default: the target's; the full chain down to 1²,
    /// gltf log2(size), filament log2(size) - 3).
    #[arg(long)]
    pub mips: Option<usize>,
    /// Roughness of mip m of M: linear (m/(M-1): lumo, glTF-IBL-Sampler, Bevy)
    /// or filament (cmgen's m/(M-1) = r(2-r)); default: the target's.
    #[arg(long, value_enum)]
    pub mapping: Option<MipMapping>,
    /// Also write NAME.irradiance.ktx2: diffuse irradiance E/pi as a cube map,
    /// by direct cosine convolution (exact where SH9 rings on a sun). The
    /// bevy and gltf targets always write theirs.
    #[arg(long)]
    pub irradiance_cube: bool,
    /// Face size of the irradiance cube (default 32; gltf 64).
    #[arg(long)]
    pub irradiance_size: Option<usize>,
    /// Extract the map's bright sources (a sun, softboxes) as cap lights into
    /// NAME.lights.json and NAME.lights.gltf (KHR_lights_punctual); the
    /// cubes and SH hold the rest. The default for --target lumo.
    #[arg(long, conflicts_with = "no_extract")]
    pub extract: bool,
    /// Keep the bright sources in the cubes and SH (the default for every
    /// target but lumo).
    #[arg(long)]
    pub no_extract: bool,
    /// Bake only the K-th of N deterministic slices of the inputs (K/N), e.g.
    /// one job of a Slurm array; `lumo merge-manifests` joins their manifests.
    #[arg(long)]
    pub shard: Option<String>,
    /// Bake inputs whose outputs exist and are newer than them too.
    #[arg(long)]
    pub force: bool,
    /// Where a batch writes its manifest (default: OUTDIR/lumo-manifest.json,
    /// or lumo-manifest.K-of-N.json for a shard).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Print the wall time of every stage (read, resample, SH, each mip, LUT,
    /// with --target the target's own files, write).
    #[arg(long)]
    pub timings: bool,
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, short)]
    pub quiet: bool,
}

pub use lumo_app::target::settings::Settings;

/// The flags as overrides of the target's preset, resolved by lumo-app
/// (the same resolution `lumo.bake(..., target=T)` runs).
pub fn settings_of(args: &BakeArgs) -> Result<Settings, String> {
    let overrides = Overrides {
        size: args.size,
        mips: args.mips,
        mapping: args.mapping,
        samples: args.samples,
        format: args.format,
        zstd: args.zstd,
        brdf: args.brdf,
        lut_size: args.lut_size,
        irradiance_cube: args.irradiance_cube,
        irradiance_size: args.irradiance_size,
        extract: if args.extract {
            Some(true)
        } else if args.no_extract {
            Some(false)
        } else {
            None
        },
        device: args.device.device,
        adapter: args.device.adapter.adapter,
        threads: args.threads,
    };
    Settings::resolve(args.target, &overrides)
}

/// Extensions of files `-o` cannot be (a folder or a .ktx2 is expected):
/// `-o out.png` is a mistake, not a folder.
const NOT_FOLDERS: [&str; 11] = [
    "png", "exr", "hdr", "jpg", "jpeg", "json", "ktx", "gltf", "glb", "txt", "toml",
];

pub fn run(args: BakeArgs) -> Result<(), String> {
    if lumo_io::source::has_extension(&args.output, &NOT_FOLDERS) {
        return Err(format!(
            "{}: the output must be a .ktx2 file or a folder",
            args.output.display()
        ));
    }
    let settings = settings_of(&args)?;
    let looks_batch = args.env.len() > 1
        || args.shard.is_some()
        || args.manifest.is_some()
        || args
            .env
            .iter()
            .any(|e| Path::new(e).is_dir() || (!Path::new(e).exists() && e.contains(['*', '?', '['])));
    if looks_batch {
        return crate::bake_batch::run(&args, &settings);
    }
    let source = lumo_io::source::environment(&args.env[0], None)?;
    if lumo_io::source::has_extension(&args.output, &["ktx2"]) {
        if settings.target != Target::Lumo {
            return Err(format!(
                "{}: --target {} writes several files: give -o a folder",
                args.output.display(),
                settings.target.name()
            ));
        }
        lumo_app::output::check_folder(&args.output)?;
        return run_bundle(&args, &settings, source, &args.output);
    }
    let dir = &args.output;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
    let name = lumo_app::environment::source_name(&source);
    if settings.target == Target::Lumo {
        return run_bundle(&args, &settings, source, &dir.join(format!("{name}.ktx2")));
    }
    run_target(&args, &settings, source, dir, &name)
}

/// One environment for a consumer's target, with a progress bar.
fn run_target(
    args: &BakeArgs,
    settings: &Settings,
    source: lumo_core::scene::EnvSource,
    dir: &Path,
    name: &str,
) -> Result<(), String> {
    let (req, _, notes, bar) = start_one(args, settings, source)?;
    let start = Instant::now();
    let written = target::write(target::encode(
        settings.target,
        &req,
        settings.encoding,
        dir,
        name,
        &notes,
        &|n| bar.inc(n as u64),
    )?)?;
    bar.finish_and_clear();
    if args.timings {
        for (stage, t) in &written.stages {
            eprintln!("lumo: {stage:>20}: {:7.1} ms", t * 1e3);
        }
    }
    let list: Vec<String> = written.files.iter().map(|p| p.display().to_string()).collect();
    notes.note(format!(
        "baked {} for {} in {:.2} s: {}",
        name,
        settings.target.name(),
        start.elapsed().as_secs_f64(),
        list.join(", ")
    ));
    if written.lights > 0 {
        notes.note(format!(
            "extracted {} bright source(s) holding {:.0} % of the map's energy (the cubes and SH hold the rest)",
            written.lights,
            100.0 * written.lights_energy_fraction
        ));
    }
    Ok(())
}

/// One input's request, its mip count, the notes and the progress bar.
fn start_one(
    args: &BakeArgs,
    settings: &Settings,
    source: lumo_core::scene::EnvSource,
) -> Result<(Request, usize, Notes, ProgressBar), String> {
    let req = Request {
        source,
        ..settings.template.clone()
    };
    let mips = req.validate()?;
    let bar = progress_bar(req.texels(mips), args.quiet);
    Ok((req, mips, Notes::stderr(args.quiet), bar))
}

/// The progress bar of one bake (hidden with --quiet).
fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} baking [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    if !quiet {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    bar
}

/// One environment as lumo's bundle at `output` (NAME.ktx2 and siblings).
fn run_bundle(
    args: &BakeArgs,
    settings: &Settings,
    source: lumo_core::scene::EnvSource,
    output: &Path,
) -> Result<(), String> {
    let (req, mips, notes, bar) = start_one(args, settings, source)?;
    let start = Instant::now();
    let baked = bake::run(&req, &notes, &|n| bar.inc(n as u64))?;
    bar.finish_and_clear();
    let paths = BundlePaths::of(output);
    let bundle = IblBundle::of(&baked, settings.encoding, args.faces);
    let t_write = Instant::now();
    bundle.write(&paths)?;
    let mut stages = baked.stages.clone();
    stages.push(("write".into(), t_write.elapsed().as_secs_f64()));
    let secs = start.elapsed().as_secs_f64();
    if args.timings {
        for (name, t) in &stages {
            eprintln!("lumo: {name:>20}: {:7.1} ms", t * 1e3);
        }
    }
    let t_prefilter = stages
        .iter()
        .find(|(n, _)| n.starts_with("prefilter"))
        .map_or(0.0, |s| s.1);
    notes.note(format!(
        "baked {} ({}², {mips} mips, {}) + {} + {} in {secs:.2} s (prefilter {t_prefilter:.2} s); mip roughness {}",
        output.display(),
        req.size,
        settings.encoding.format.name(),
        paths.sh.display(),
        paths.dfg.display(),
        bundle
            .mip_roughness()
            .iter()
            .map(|r| format!("{r:.3}"))
            .collect::<Vec<_>>()
            .join("/")
    ));
    if !baked.lights.is_empty() {
        notes.note(format!(
            "extracted {} bright source(s) holding {:.0} % of the map's energy into {} and {} (the chain and SH hold the rest; --no-extract keeps them in)",
            baked.lights.len(),
            100.0 * baked.lights_energy_fraction,
            paths.lights.display(),
            paths.lights_gltf.display()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{settings_of, BakeArgs};
    use clap::{Parser, ValueEnum};
    use lumo_app::target::Target;

    #[derive(Parser)]
    struct Words {
        #[command(flatten)]
        bake: BakeArgs,
    }

    /// The viewer's Bake button (and the page's download) bakes
    /// `Target::default_request`: it must stay what `lumo bake ENV --target
    /// T` does with no other flag.
    #[test]
    fn the_viewers_bake_is_the_command_with_no_other_flag() {
        assert_eq!(Target::ALL.len(), Target::value_variants().len());
        for t in Target::value_variants() {
            let w = Words::try_parse_from(["bake", "sky", "-o", "out", "--target", t.name()]).unwrap();
            let s = settings_of(&w.bake).unwrap();
            let (req, encoding) = t.default_request(s.template.source.clone());
            assert_eq!(format!("{:?}", s.template), format!("{req:?}"), "{}", t.name());
            assert_eq!(format!("{:?}", s.encoding), format!("{encoding:?}"), "{}", t.name());
            assert_eq!(s.extract, req.extract);
        }
    }

    /// `Ktx2Format::name` (the manifest's "format", Bevy's file names) is
    /// the `--format` value that selects it.
    #[test]
    fn format_names_are_the_flag_values() {
        for f in lumo_io::ktx2::Ktx2Format::value_variants() {
            assert_eq!(f.to_possible_value().unwrap().get_name(), f.name());
        }
    }
}
