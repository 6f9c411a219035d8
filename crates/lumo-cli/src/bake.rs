//! `lumo bake ENV -o NAME.ktx2`: precomputed IBL for real-time renderers —
//! the GGX-prefiltered cube with all mips (KTX2), SH9 irradiance (JSON) and
//! the split-sum DFG table (EXR). Wiring only: the pipeline is
//! `lumo_app::bake`, the files `lumo_app::bundle`.

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_app::args::DeviceArgs;
use lumo_app::bake::{self, MipMapping, Request};
use lumo_app::bundle::{BundlePaths, IblBundle};
use lumo_app::Notes;
use lumo_core::brdf::BrdfModel;
use lumo_io::ktx2::Ktx2Format;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// Environment: an .hdr/.exr equirect, a .ktx2 cube or a built-in (sky, white, axes).
    pub env: String,
    /// Output cube map (.ktx2); NAME.sh.json and NAME.dfg.exr are written beside it.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Cube face size of mip 0 (a power of two).
    #[arg(long, default_value_t = 256)]
    pub size: usize,
    /// Largest sample count per mip (default: 64 at mip 1, 4× per level, up to 2048).
    #[arg(long)]
    pub samples: Option<u32>,
    /// Texel format of the cube maps.
    #[arg(long, value_enum, default_value_t = Ktx2Format::Rgba16Float)]
    pub format: Ktx2Format,
    /// BRDF model of the DFG table.
    #[arg(long, value_enum, default_value_t = BrdfModel::Frostbite)]
    pub brdf: BrdfModel,
    /// DFG table size.
    #[arg(long, default_value_t = 64)]
    pub lut_size: usize,
    /// Also write every face of every mip as NAME.mM.fF.exr for inspection.
    #[arg(long)]
    pub faces: bool,
    /// Number of mips (default: the full chain down to 1²).
    #[arg(long)]
    pub mips: Option<usize>,
    /// Roughness of mip m of M: linear (m/(M-1): lumo, glTF-IBL-Sampler, Bevy)
    /// or filament (cmgen's m/(M-1) = r(2-r)); written into the KTX2 either way.
    #[arg(long, value_enum, default_value_t = MipMapping::Linear)]
    pub mapping: MipMapping,
    /// Also write NAME.irradiance.ktx2: diffuse irradiance E/pi as a cube map,
    /// by direct cosine convolution (exact where SH9 rings on a sun).
    #[arg(long)]
    pub irradiance_cube: bool,
    /// Face size of the irradiance cube.
    #[arg(long, default_value_t = 32)]
    pub irradiance_size: usize,
    /// Keep the map's bright sources (a sun, softboxes) in the chain and SH
    /// instead of extracting them as cap lights into NAME.lights.json and
    /// NAME.lights.gltf (KHR_lights_punctual).
    #[arg(long)]
    pub no_extract: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Print the wall time of every stage (read, resample, SH, each mip, LUT, write).
    #[arg(long)]
    pub timings: bool,
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, short)]
    pub quiet: bool,
}

fn format_name(f: Ktx2Format) -> &'static str {
    match f {
        Ktx2Format::Rgba16Float => "rgba16f",
        Ktx2Format::B10G11R11Ufloat => "b10g11r11",
        Ktx2Format::E5B9G9R9Ufloat => "rgb9e5",
    }
}

pub fn run(args: BakeArgs) -> Result<(), String> {
    if !lumo_io::source::has_extension(&args.output, &["ktx2"]) {
        return Err(format!("{}: the output must be a .ktx2 file", args.output.display()));
    }
    lumo_app::output::check_folder(&args.output)?;
    if !(1..=256).contains(&args.irradiance_size) {
        return Err(format!("--irradiance-size {} outside 1..256", args.irradiance_size));
    }
    let req = Request {
        source: lumo_io::source::environment(&args.env, None)?,
        size: args.size,
        mips: args.mips,
        mapping: args.mapping,
        max_samples: args.samples,
        brdf: args.brdf,
        lut_size: args.lut_size,
        irradiance_size: args.irradiance_cube.then_some(args.irradiance_size),
        device: args.device.device,
        adapter: args.device.adapter.adapter,
        threads: args.threads,
        extract: !args.no_extract,
    };
    let mips = req.validate()?;
    let notes = Notes::stderr(args.quiet);
    let start = Instant::now();
    let bar = ProgressBar::with_draw_target(Some(req.texels(mips)), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} baking [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    if !args.quiet {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    let baked = bake::run(&req, &notes, &|n| bar.inc(n as u64))?;
    bar.finish_and_clear();
    let paths = BundlePaths::of(&args.output);
    let bundle = IblBundle {
        specular: &baked.specular,
        mapping: &baked.mapping,
        irradiance_sh: &baked.irradiance_sh,
        dfg: &baked.dfg,
        irradiance_cube: baked.irradiance_cube.as_ref(),
        format: args.format,
        faces: args.faces,
        lights: &baked.lights,
        lights_energy_fraction: baked.lights_energy_fraction,
    };
    let t_write = Instant::now();
    bundle.write(&paths)?;
    let mut stages = baked.stages;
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
        args.output.display(),
        args.size,
        format_name(args.format),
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
