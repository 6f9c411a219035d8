//! `lumo render`.

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lumo_core::brdf::BrdfModel;
use lumo_core::estimate::Mode;
use lumo_core::image::Image;
use lumo_core::scene::Scene;
use lumo_core::sensor::{Exposure, PhysicalCamera};
use lumo_core::tonemap::{to_display_srgb8_scaled, Tonemap};
use lumo_cpu::RenderSettings;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Built-in scene (spheres, layered) or a TOML scene file.
    #[arg(long, default_value = "spheres")]
    pub scene: String,
    /// Environment: an .hdr/.exr file or a built-in (sky, white, axes); overrides the scene's.
    #[arg(long)]
    pub env: Option<String>,
    /// Environment rotation about +Y in degrees (overrides the scene's).
    #[arg(long, allow_hyphen_values = true)]
    pub rotation: Option<f32>,
    /// Environment intensity multiplier (overrides the scene's).
    #[arg(long)]
    pub intensity: Option<f32>,
    /// mc (the lecture's estimator), reference (converged MIS ground truth) or
    /// prefiltered (split sum from baked mips, SH irradiance and DFG table).
    #[arg(long, default_value = "mc")]
    pub mode: Mode,
    /// Samples per pixel: each lobe's count in mc, the total in reference.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Diffuse samples per pixel (mc).
    #[arg(long)]
    pub diffuse_spp: Option<u32>,
    /// Specular samples per pixel (mc).
    #[arg(long)]
    pub specular_spp: Option<u32>,
    /// Cosine-weighted diffuse sampling instead of the lecture's uniform hemisphere (mc).
    #[arg(long)]
    pub cosine: bool,
    /// Turn off filtered importance sampling (mc reads only the full-resolution map).
    #[arg(long)]
    pub no_filter: bool,
    /// Multiple-scattering energy compensation in the prefiltered mode.
    #[arg(long)]
    pub multiscatter: bool,
    #[arg(long)]
    pub width: Option<usize>,
    #[arg(long)]
    pub height: Option<usize>,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output: .png (exposed, tone mapped, sRGB) or .exr/.hdr (linear radiance).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Exposure in stops (PNG only): manual EV, or the compensation of a physical camera.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    /// Physical camera f-number (PNG only; with --shutter and --iso, or the scene's).
    #[arg(long)]
    pub aperture: Option<f32>,
    /// Physical camera shutter time in seconds.
    #[arg(long)]
    pub shutter: Option<f32>,
    /// Physical camera ISO sensitivity.
    #[arg(long)]
    pub iso: Option<f32>,
    /// clamp, reinhard, aces, agx or pbr-neutral (PNG only).
    #[arg(long, default_value = "pbr-neutral")]
    pub tonemap: Tonemap,
    /// BRDF model: cook-torrance, ue4, frostbite, tri-ace (overrides the scene's).
    #[arg(long)]
    pub brdf: Option<BrdfModel>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// cpu (lumo's CPU renderer), gpu (wgpu: a hardware GPU, else a software
    /// adapter such as Mesa's lavapipe) or auto (gpu if any adapter, else cpu).
    #[arg(long, default_value = "cpu")]
    pub device: Device,
    /// GPU progressive frames: each frame draws new per-pixel sample rotations
    /// and a new sub-pixel position, and the image is their running mean.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// GPU: shade without the depth pre-pass (every rasterised fragment is shaded).
    #[arg(long)]
    pub no_prepass: bool,
}

/// Which renderer draws the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Device {
    Cpu,
    Gpu,
    Auto,
}

/// Output kinds by extension.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum OutputKind {
    Png,
    Exr,
    Hdr,
}

pub fn output_kind(path: &Path) -> Result<OutputKind, String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(OutputKind::Png),
        Some("exr") => Ok(OutputKind::Exr),
        Some("hdr") => Ok(OutputKind::Hdr),
        _ => Err(format!(
            "{}: unsupported output format (expected .png, .exr or .hdr)",
            path.display()
        )),
    }
}

/// Scene from a built-in name or a file.
pub fn load_scene(name: &str) -> Result<(Scene, String), String> {
    if let Some(s) = Scene::builtin(name) {
        return Ok((s, name.to_string()));
    }
    let path = Path::new(name);
    if !path.exists() && !name.ends_with(".toml") {
        return Err(format!(
            "{name}: no such scene file (nor a built-in scene: {})",
            lumo_core::scene::BUILTIN_SCENES.join(", ")
        ));
    }
    let scene = lumo_io::scene::read_scene(path).map_err(|e| e.to_string())?;
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("render")
        .to_string();
    Ok((scene, stem))
}

pub fn write_image(path: &Path, img: &Image, exposure: &Exposure, tonemap: Tonemap) -> Result<(), String> {
    match output_kind(path)? {
        OutputKind::Png => {
            let rgb = to_display_srgb8_scaled(img, exposure.radiance_scale(), tonemap);
            lumo_io::png::write_png_srgb8(path, img.width, img.height, &rgb)
        }
        OutputKind::Exr => lumo_io::exr::write_exr(path, img),
        OutputKind::Hdr => lumo_io::hdr::write_hdr(path, img),
    }
    .map_err(|e| e.to_string())
}

/// The display exposure: a physical camera (the scene's, with any of
/// --aperture/--shutter/--iso overriding its settings; sunny-16 defaults
/// for settings given only on the command line) with --exposure as
/// compensation, or manual --exposure stops.
pub fn exposure_from(args: &RenderArgs, scene_camera: Option<PhysicalCamera>) -> Result<Exposure, String> {
    let any_flag = args.aperture.is_some() || args.shutter.is_some() || args.iso.is_some();
    let camera = match (scene_camera, any_flag) {
        (None, false) => None,
        (base, _) => {
            let base = base.unwrap_or_default();
            Some(PhysicalCamera::new(
                args.aperture.unwrap_or(base.aperture),
                args.shutter.unwrap_or(base.shutter_s),
                args.iso.unwrap_or(base.iso),
            )?)
        }
    };
    match camera {
        Some(c) => Exposure::physical(c, args.exposure),
        None => Exposure::manual(args.exposure),
    }
    .map_err(|e| format!("--exposure: {e}"))
}

pub fn settings_from(args: &RenderArgs) -> Result<RenderSettings, String> {
    let mut s = RenderSettings {
        mode: args.mode,
        seed: args.seed,
        ..RenderSettings::default()
    };
    if let Some(n) = args.spp {
        s.mc.diffuse_samples = n;
        s.mc.specular_samples = n;
        s.reference_spp = n;
    }
    if let Some(n) = args.diffuse_spp {
        s.mc.diffuse_samples = n;
    }
    if let Some(n) = args.specular_spp {
        s.mc.specular_samples = n;
    }
    let max = 1 << 20;
    for (what, n) in [
        ("--spp", s.reference_spp),
        ("--diffuse-spp", s.mc.diffuse_samples),
        ("--specular-spp", s.mc.specular_samples),
    ] {
        if n > max {
            return Err(format!("{what} {n} is too large (at most {max})"));
        }
    }
    if args.mode == Mode::Reference && s.reference_spp == 0 {
        return Err("--spp must be at least 1 in reference mode".into());
    }
    if args.mode == Mode::Mc && s.mc.diffuse_samples == 0 && s.mc.specular_samples == 0 {
        return Err("mc needs at least one diffuse or specular sample".into());
    }
    if args.mode == Mode::Prefiltered && args.spp.is_none() {
        // No sampling in the shading: 16 sub-pixel positions box-filter the pixel.
        s.reference_spp = 16;
    }
    s.mc.cosine_diffuse = args.cosine;
    s.mc.filtered = !args.no_filter;
    Ok(s)
}

pub fn run(args: RenderArgs) -> Result<(), String> {
    let (mut scene, stem) = load_scene(&args.scene)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.png")));
    output_kind(&output)?;
    if let Some(parent) = output.parent().filter(|p| !p.as_os_str().is_empty()) {
        if !parent.is_dir() {
            return Err(format!("{}: output folder does not exist", parent.display()));
        }
    }
    let exposure = exposure_from(&args, scene.sensor)?;
    if let Some(e) = &args.env {
        scene.environment.source = crate::env::parse_env_arg(e)?;
    }
    if let Some(r) = args.rotation {
        if !r.is_finite() {
            return Err("--rotation must be finite".into());
        }
        scene.environment.rotation_deg = r;
    }
    if let Some(i) = args.intensity {
        if !(i.is_finite() && i >= 0.0) {
            return Err("--intensity must be finite and >= 0".into());
        }
        scene.environment.intensity = i;
    }
    if let Some(b) = args.brdf {
        scene.brdf = b;
    }
    scene.width = args.width.unwrap_or(scene.width);
    scene.height = args.height.unwrap_or(scene.height);
    lumo_io::scene::check_image_size(scene.width, scene.height)?;
    let settings = settings_from(&args)?;
    // A KTX2 environment in the prefiltered mode is a baked chain, used as
    // it is; in the other modes (or with a single level) its level 0 is the
    // environment.
    let baked = match crate::env::ktx2_source(&scene.environment.source) {
        Some(path) if settings.mode == Mode::Prefiltered => {
            let b = crate::env::load_baked(path)?;
            if b.cube.mip_count() > 1 {
                Some((path.to_path_buf(), b))
            } else {
                if !args.quiet {
                    eprintln!(
                        "lumo: {} has a single level, not a prefiltered chain: baking it in memory",
                        path.display()
                    );
                }
                None
            }
        }
        _ => None,
    };
    let env = match &baked {
        Some((_, b)) => crate::env::environment_from_cube(b.cube.clone(), &scene.environment),
        None => crate::env::load(&scene.environment)?,
    };

    let pool = build_pool(args.threads)?;
    let total = (scene.width * scene.height) as u64;
    // The bar stays hidden for the first half second, so quick renders print
    // nothing but their summary line; longer ones show progress on stderr.
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let shown = AtomicBool::new(args.quiet);
    let start = Instant::now();
    let progress = |n: usize| {
        bar.inc(n as u64);
        if !shown.load(Ordering::Relaxed) && start.elapsed().as_millis() >= 500 && !shown.swap(true, Ordering::Relaxed)
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    };
    let ibl = (settings.mode == Mode::Prefiltered).then(|| {
        let t = Instant::now();
        let mut ibl = match baked {
            Some((path, b)) => {
                if !args.quiet {
                    let m = b.cube.mip_count();
                    let rough: Vec<String> = (0..m).map(|i| format!("{:.3}", b.mapping.roughness(i, m))).collect();
                    eprintln!(
                        "lumo: prefiltered chain from {} ({}², {m} mips, roughness {} by {}), SH {}",
                        path.display(),
                        b.cube.size(),
                        rough.join("/"),
                        if b.mapping_from_metadata {
                            "its metadata"
                        } else {
                            "the linear default m/(M-1)"
                        },
                        match &b.sh_file {
                            Some(p) => format!("from {}", p.display()),
                            None => "projected from its level 0".to_string(),
                        }
                    );
                }
                let (rot, k) = (scene.environment.rotation_deg, scene.environment.intensity);
                pool.install(|| lumo_cpu::bake::ibl_from_baked(&scene, b.cube, b.mapping, b.irradiance, rot, k))
            }
            None => {
                let ibl = pool.install(|| lumo_cpu::bake::bake_ibl(&scene, &env, &|_| {}));
                if !args.quiet {
                    eprintln!("lumo: baked the prefiltered IBL in {:.2} s", t.elapsed().as_secs_f64());
                }
                ibl
            }
        };
        ibl.multiscatter = args.multiscatter;
        ibl
    });
    // A GPU render of a PNG comes back tone mapped by the GPU's display pass
    // (the same WGSL tone mappers, byte-equal to lumo-core's).
    let (img, display) =
        match crate::render_gpu::gpu_render(&args, &scene, &env, ibl.as_ref(), &settings, &exposure, &output)? {
            Some(r) => r,
            None => (
                pool.install(|| lumo_cpu::render_with(&scene, &env, ibl.as_ref(), &settings, &progress)),
                None,
            ),
        };
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    match display {
        Some(rgb) => lumo_io::png::write_png_srgb8(&output, img.width, img.height, &rgb).map_err(|e| e.to_string())?,
        None => write_image(&output, &img, &exposure, args.tonemap)?,
    }
    if !args.quiet {
        let spp = match settings.mode {
            Mode::Mc => format!(
                "{}+{} spp (diffuse+specular)",
                settings.mc.diffuse_samples, settings.mc.specular_samples
            ),
            Mode::Reference => format!("{} spp", settings.reference_spp),
            Mode::Prefiltered => format!("{} sub-pixel samples", settings.reference_spp),
        };
        eprintln!(
            "lumo: wrote {} ({}x{}, {:?}, {}, {}, {:.2} s)",
            output.display(),
            scene.width,
            scene.height,
            settings.mode,
            spp,
            scene.brdf,
            secs
        );
    }
    Ok(())
}

pub fn build_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 || n > 1024 {
            return Err(format!("--threads {n} outside 1..1024"));
        }
        b = b.num_threads(n);
    }
    b.build().map_err(|e| format!("cannot start worker threads: {e}"))
}
