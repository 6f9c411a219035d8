//! `lumo bake ENV -o NAME.ktx2`: precomputed IBL for real-time renderers —
//! the GGX-prefiltered cube with all mips (KTX2), SH9 irradiance (JSON) and
//! the split-sum DFG table (EXR).

use crate::env::sibling;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_core::bake::prefilter::{default_samples_for_roughness, RoughnessMapping};
use lumo_core::bake::{dfg, sh};
use lumo_core::brdf::BrdfModel;
use lumo_core::environment::cube::CubeMap;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_io::ktx2::Ktx2Format;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// Environment: an .hdr/.exr equirect or a built-in (sky, white, axes).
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
    /// rgba16f, b10g11r11 or rgb9e5.
    #[arg(long, default_value = "rgba16f")]
    pub format: String,
    /// BRDF model of the DFG table.
    #[arg(long, default_value = "frostbite")]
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
    #[arg(long, default_value = "linear")]
    pub mapping: String,
    /// Also write NAME.irradiance.ktx2: diffuse irradiance E/pi as a cube map,
    /// by direct cosine convolution (exact where SH9 rings on a sun).
    #[arg(long)]
    pub irradiance_cube: bool,
    /// Face size of the irradiance cube.
    #[arg(long, default_value_t = 32)]
    pub irradiance_size: usize,
    /// cpu (rayon), gpu (lumo-gpu's compute shaders: a hardware GPU, else a
    /// software adapter) or auto (gpu if any adapter, else cpu).
    #[arg(long, default_value = "cpu")]
    pub device: crate::render::Device,
    /// Print the wall time of every stage (read, resample, SH, each mip, LUT, write).
    #[arg(long)]
    pub timings: bool,
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: BakeArgs) -> Result<(), String> {
    let format = match args.format.as_str() {
        "rgba16f" => Ktx2Format::Rgba16Float,
        "b10g11r11" => Ktx2Format::B10G11R11Ufloat,
        "rgb9e5" => Ktx2Format::E5B9G9R9Ufloat,
        f => {
            return Err(format!(
                "unknown --format '{f}' (expected rgba16f, b10g11r11 or rgb9e5)"
            ))
        }
    };
    if args.output.extension().and_then(|e| e.to_str()) != Some("ktx2") {
        return Err(format!("{}: the output must be a .ktx2 file", args.output.display()));
    }
    if let Some(parent) = args.output.parent().filter(|p| !p.as_os_str().is_empty()) {
        if !parent.is_dir() {
            return Err(format!("{}: output folder does not exist", parent.display()));
        }
    }
    if !args.size.is_power_of_two() || !(4..=4096).contains(&args.size) {
        return Err(format!("--size {} must be a power of two in 4..4096", args.size));
    }
    if !(1..=256).contains(&args.irradiance_size) {
        return Err(format!("--irradiance-size {} outside 1..256", args.irradiance_size));
    }
    if !(4..=1024).contains(&args.lut_size) {
        return Err(format!("--lut-size {} outside 4..1024", args.lut_size));
    }
    if args.samples == Some(0) {
        return Err("--samples must be at least 1".into());
    }
    let full = args.size.trailing_zeros() as usize + 1;
    let mips = args.mips.unwrap_or(full);
    if !(1..=full).contains(&mips) {
        return Err(format!("--mips {mips} outside 1..{full} for --size {}", args.size));
    }
    let mapping = match args.mapping.as_str() {
        "linear" => RoughnessMapping::Linear,
        "filament" => RoughnessMapping::filament(mips),
        m => return Err(format!("unknown --mapping '{m}' (expected linear or filament)")),
    };
    let source = crate::env::parse_env_arg(&args.env)?;
    let pool = crate::render::build_pool(args.threads)?;
    let start = Instant::now();
    let mut stages: Vec<(String, f64)> = Vec::new();
    let mut lap = Instant::now();
    let mut stage = |name: String| {
        stages.push((name, lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    // The source cube: a KTX2's level 0 as it is, or the equirect resampled
    // to at least the requested size (a source as fine as the output keeps
    // the mirror mip sharp).
    let (src_cube, irradiance) = match crate::env::ktx2_source(&source) {
        Some(path) => {
            let (cube, _) = lumo_io::ktx2::read_ktx2_cube(path).map_err(|e| e.to_string())?;
            stage("read".into());
            let level0 = cube.levels.into_iter().next().ok_or("empty cube")?;
            let sh = sh::project_cube(&level0);
            stage("SH".into());
            let c = CubeMap::with_mips(level0);
            stage("source mips".into());
            (c, sh)
        }
        None => {
            let img = crate::env::load_image(&source)?;
            stage("read".into());
            let src_size = args.size.max(lumo_core::environment::cube_size_for(img.width));
            let eq = lumo_core::environment::equirect::Equirect::new(img);
            let sh = sh::project_equirect(&eq);
            stage("SH".into());
            let c = CubeMap::from_equirect(&eq, src_size);
            stage("equirect to cube".into());
            (c, sh)
        }
    };
    let total: u64 = (0..mips).map(|m| 6 * ((args.size >> m).max(1) as u64).pow(2)).sum();
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} baking [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    if !args.quiet {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    let cap = args.samples;
    let samples = |m: usize| {
        let n = default_samples_for_roughness(mapping.roughness(m, mips));
        cap.map_or(n, |c| n.min(c).max(1))
    };
    let gpu = crate::bake_gpu::prefilter(&args, &src_cube, mips, &mapping, &samples, &|n| bar.inc(n as u64))?;
    let specular = match gpu {
        Some(chain) => chain,
        None => pool.install(|| {
            lumo_cpu::bake::prefilter_cube_mapped(&src_cube, args.size, mips, &mapping, &samples, &|n| {
                bar.inc(n as u64)
            })
        }),
    };
    bar.finish_and_clear();
    stage(format!("prefilter ({mips} mips)"));
    let irradiance_cube = args
        .irradiance_cube
        .then(|| pool.install(|| lumo_cpu::bake::irradiance_cube(&src_cube, args.irradiance_size)));
    if irradiance_cube.is_some() {
        stage(format!("irradiance cube {0}x{0}", args.irradiance_size));
    }
    let lut = pool.install(|| dfg::build(args.lut_size, 1024, args.brdf.distribution(), args.brdf.shadowing()));
    stage(format!("DFG {0}x{0}", args.lut_size));

    let mip_roughness: Vec<f32> = (0..mips).map(|m| mapping.roughness(m, mips)).collect();
    let sentence = match mapping {
        RoughnessMapping::Linear => format!(
            "mip m of {mips} holds perceptual roughness m/{} (alpha = roughness^2)",
            mips - 1
        ),
        _ => format!(
            "mip m of {mips} holds perceptual roughness r with m/{} = r(2 - r) (Filament; alpha = roughness^2)",
            mips - 1
        ),
    };
    let table = lumo_io::ktx2::mip_roughness_value(&mip_roughness);
    let meta = [
        (lumo_io::ktx2::KEY_ROUGHNESS_MAPPING, sentence.as_str()),
        (lumo_io::ktx2::KEY_MIP_ROUGHNESS, table.as_str()),
        (
            lumo_io::ktx2::KEY_FILTER,
            "GGX, n = v = r, N.L weighted, filtered importance sampling (Krivanek & Colbert 2008)",
        ),
    ];
    lumo_io::ktx2::write_ktx2_cube(&args.output, &specular, format, &meta).map_err(|e| e.to_string())?;
    if let Some(cube) = &irradiance_cube {
        let meta = [(
            "lumo.irradiance",
            "E/pi: the radiance a white Lambertian surface of normal n reflects (cosine convolution)",
        )];
        lumo_io::ktx2::write_ktx2_cube(&sibling(&args.output, ".irradiance.ktx2"), cube, format, &meta)
            .map_err(|e| e.to_string())?;
    }
    let sh_path = sibling(&args.output, ".sh.json");
    lumo_io::sh_json::write_sh_json(&sh_path, &irradiance, &sentence, &mip_roughness).map_err(|e| e.to_string())?;
    let lut_img = Image::from_pixels(
        lut.size,
        lut.size,
        lut.data.iter().map(|t| Vec3::new(t[0], t[1], t[2])).collect(),
    )
    .ok_or("DFG table size mismatch")?;
    let lut_path = sibling(&args.output, ".dfg.exr");
    lumo_io::exr::write_exr(&lut_path, &lut_img).map_err(|e| e.to_string())?;
    if args.faces {
        for (m, level) in specular.levels.iter().enumerate() {
            for (f, face) in level.faces.iter().enumerate() {
                let img = Image::from_pixels(level.size, level.size, face.clone()).ok_or("face size mismatch")?;
                lumo_io::exr::write_exr(&sibling(&args.output, &format!(".m{m}.f{f}.exr")), &img)
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    stage("write".into());
    let secs = start.elapsed().as_secs_f64();
    if args.timings {
        for (name, t) in &stages {
            eprintln!("lumo: {name:>20}: {:7.1} ms", t * 1e3);
        }
    }
    if !args.quiet {
        let t_prefilter = stages
            .iter()
            .find(|(n, _)| n.starts_with("prefilter"))
            .map_or(0.0, |s| s.1);
        eprintln!(
            "lumo: baked {} ({}², {mips} mips, {}) + {} + {} in {secs:.2} s (prefilter {t_prefilter:.2} s); mip roughness {}",
            args.output.display(),
            args.size,
            args.format,
            sh_path.display(),
            lut_path.display(),
            mip_roughness.iter().map(|r| format!("{r:.3}")).collect::<Vec<_>>().join("/")
        );
    }
    Ok(())
}
