//! `lumo bench`: timing of the CPU renderer on the built-in scene.

use clap::Args;
use lumo_core::estimate::Mode;
use lumo_core::scene::Scene;
use lumo_cpu::RenderSettings;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[arg(long, default_value_t = 1024)]
    pub width: usize,
    #[arg(long, default_value_t = 1024)]
    pub height: usize,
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
}

pub fn run(args: BenchArgs) -> Result<(), String> {
    lumo_io::scene::check_image_size(args.width, args.height)?;
    if args.runs == 0 || args.spp == 0 {
        return Err("--runs and --spp must be at least 1".into());
    }
    let mut scene = Scene::spheres();
    scene.width = args.width;
    scene.height = args.height;
    scene.environment.source = crate::env::parse_env_arg(&args.env)?;
    let t0 = Instant::now();
    let env = crate::env::load(&scene.environment)?;
    let env_secs = t0.elapsed().as_secs_f64();
    let pool = crate::render::build_pool(args.threads)?;
    crate::outln!(
        "lumo bench: spheres {}x{}, env {} ({:.3} s to load and prepare), {} threads",
        args.width,
        args.height,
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
        let samples = (args.width * args.height) as f64 * samples_per_pixel;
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
