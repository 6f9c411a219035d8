//! `lumo bench`: timing of the CPU renderer on the built-in scene, or of
//! the GPU renderer with `--device gpu` (crate::bench_gpu).

use clap::Args;
use lumo_app::args::DeviceArgs;
use lumo_app::Device;
use lumo_core::estimate::Mode;
use lumo_cpu::RenderSettings;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Image width (default 1024 on the CPU, 1920 on the GPU).
    #[arg(long)]
    pub width: Option<usize>,
    /// Image height (default 1024 on the CPU, 1080 on the GPU).
    #[arg(long)]
    pub height: Option<usize>,
    /// Diffuse and specular samples per pixel each.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Timed repetitions.
    #[arg(long, default_value_t = 3)]
    pub runs: u32,
    #[arg(long)]
    pub threads: Option<usize>,
    /// Environment (file or built-in).
    #[arg(long, default_value = "sky")]
    pub env: String,
    /// Also time the reference estimator at this many samples per pixel.
    #[arg(long)]
    pub reference_spp: Option<u32>,
    /// Scene: a built-in (spheres, layered, overlap) or a TOML file.
    #[arg(long, default_value = "spheres")]
    pub scene: String,
    /// --device gpu: frame times of the wgpu renderer (GPU timestamps) for
    /// each of --gpu-spp with the depth pre-pass on and off, and the counted
    /// overdraw; cpu: the CPU renderer's render times.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// GPU: diffuse = specular samples per pixel per frame, comma-separated.
    #[arg(long, default_value = "16,64,256", value_delimiter = ',')]
    pub gpu_spp: Vec<u32>,
    /// Geometry instead: a model of about this many triangles — .glb load,
    /// BVH build, primary rays per second (closest hit; hit + shading).
    #[arg(long)]
    pub mesh_triangles: Option<usize>,
    /// The reference's noise against time instead: one sphere per case
    /// over the CC0 maps in this folder (interior, studio, sunrise, forest,
    /// sunset, night .exr or .hdr), two seeds each, at --reference-spp
    /// (default 4096) — and Mitsuba 3's with --mitsuba.
    #[arg(long, value_name = "MAPS")]
    pub reference: Option<std::path::PathBuf>,
    /// --reference: a Python with Mitsuba 3 (bench/mitsuba/install.sh
    /// makes one) to measure the same cases side by side.
    #[arg(long, value_name = "PYTHON")]
    pub mitsuba: Option<std::path::PathBuf>,
    /// --reference: the script that renders a case in Mitsuba.
    #[arg(long, default_value = "bench/mitsuba/sphere.py")]
    pub mitsuba_script: std::path::PathBuf,
    /// --reference: scattering events per path (Mitsuba's max depth − 1).
    #[arg(long, default_value_t = 1)]
    pub bounces: u32,
}

pub fn run(args: BenchArgs) -> Result<(), String> {
    let gpu = args.device.device != Device::Cpu;
    let width = args.width.unwrap_or(if gpu { 1920 } else { 1024 });
    let height = args.height.unwrap_or(if gpu { 1080 } else { 1024 });
    lumo_io::scene::check_image_size(width, height)?;
    if args.runs == 0 || args.spp == 0 {
        return Err("--runs and --spp must be at least 1".into());
    }
    if let Some(maps) = &args.reference {
        let spp = args.reference_spp.unwrap_or(4096);
        if spp == 0 || args.bounces == 0 {
            return Err("--reference-spp and --bounces must be at least 1".into());
        }
        let pool = lumo_app::pool::build(args.threads)?;
        return crate::bench_reference::run(&crate::bench_reference::ReferenceBench {
            maps,
            spp,
            bounces: args.bounces,
            mitsuba: args.mitsuba.as_deref(),
            mitsuba_script: &args.mitsuba_script,
            pool: &pool,
        });
    }
    if let Some(n) = args.mesh_triangles {
        if n == 0 || n > 100_000_000 {
            return Err(format!("--mesh-triangles {n} outside 1..100000000"));
        }
        let pool = lumo_app::pool::build(args.threads)?;
        return crate::bench_mesh::run(n, width, height, args.runs, &pool);
    }
    let mut scene = lumo_app::scene::load(&args.scene)?.scene;
    scene.width = width;
    scene.height = height;
    scene.environment.source = lumo_io::source::environment(&args.env, None)?;
    let t0 = Instant::now();
    let env = lumo_app::environment::load(&scene.environment)?.env;
    let env_secs = t0.elapsed().as_secs_f64();
    if gpu {
        return crate::bench_gpu::run(&scene, &env, &args);
    }
    let pool = lumo_app::pool::build(args.threads)?;
    crate::outln!(
        "lumo bench: {} {}x{}, env {} ({:.3} s to load and prepare), {} threads",
        args.scene,
        width,
        height,
        args.env,
        env_secs,
        pool.current_num_threads()
    );
    let mut configs = vec![(Mode::Mc, args.spp)];
    if let Some(r) = args.reference_spp {
        configs.push((Mode::Reference, r));
    }
    for (mode, spp) in configs {
        let mut settings = RenderSettings {
            mode,
            ..RenderSettings::default()
        };
        settings.mc.diffuse_samples = spp;
        settings.mc.specular_samples = spp;
        settings.reference_spp = spp;
        let samples_per_pixel = if mode == Mode::Mc { 2 * spp } else { spp } as f64;
        let mut times = Vec::new();
        for _ in 0..args.runs {
            let t = Instant::now();
            let img = pool.install(|| lumo_cpu::render(&scene, &env, &settings, &|_| {}));
            times.push(t.elapsed().as_secs_f64());
            std::hint::black_box(&img);
        }
        times.sort_by(f64::total_cmp);
        let best = times[0];
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let samples = (width * height) as f64 * samples_per_pixel;
        let label = match mode {
            Mode::Mc => format!("mc {spp}+{spp} spp"),
            Mode::Reference => format!("reference {spp} spp"),
            Mode::Prefiltered => format!("prefiltered {spp} spp"),
        };
        crate::outln!(
            "{label:<22} best {best:.3} s, mean {mean:.3} s over {} runs; {:.1} M samples/s (best)",
            args.runs,
            samples / best / 1e6
        );
    }
    Ok(())
}
