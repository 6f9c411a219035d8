//! `lumo`: the command-line tool. One file per command, wiring only: each
//! parses its flags (lumo-app's shared groups), calls lumo-app (or the
//! library crate that does the work) and prints. Every formula lives in
//! lumo-core, every file format in lumo-io, every rule a front end shares
//! in lumo-app.

mod bake;
mod bake_batch;
mod bake_check;
mod bench;
mod bench_gpu;
mod bench_mesh;
mod bench_reference;
mod compare;
mod furnace;
mod info;
mod render;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Write to stdout; a closed pipe (`lumo furnace | head`) ends the program
/// quietly instead of panicking as `print!` would.
pub fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("lumo: error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

/// `print!` through [`write_stdout`].
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::write_stdout(format_args!($($t)*)) };
}

/// `println!` through [`write_stdout`].
#[macro_export]
macro_rules! outln {
    () => { $crate::write_stdout(format_args!("\n")) };
    ($($t:tt)*) => { $crate::write_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

#[derive(Parser)]
#[command(
    name = "lumo",
    version,
    about = "Physically based image-based lighting: render, inspect and verify."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (default: the built-in `spheres` test scene on the built-in sky).
    Render(render::RenderArgs),
    /// White-furnace table: energy reflected by every preset, roughness and BRDF model.
    Furnace(furnace::FurnaceArgs),
    /// Statistics of an environment map.
    Info(info::InfoArgs),
    /// Bake precomputed IBL: prefiltered GGX cube (KTX2), SH irradiance (JSON), DFG table (EXR).
    Bake(bake::BakeArgs),
    /// Merge the manifests of a sharded batch (`lumo bake --shard K/N`) into the one a single run writes.
    MergeManifests(bake_batch::MergeArgs),
    /// Error of each mip of a prefiltered chain (KTX2 or cmgen faces) against its filter's ground truth.
    BakeCheck(bake_check::BakeCheckArgs),
    /// Benchmark the CPU renderer.
    Bench(bench::BenchArgs),
    /// Error metrics of a linear image against a reference (relative RMSE, bias, ...).
    Compare(compare::CompareArgs),
    /// Interactive viewer: orbit the scene, edit materials and lighting, watch it converge.
    View(view::ViewArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One clear line, not clap's multi-line usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: bad arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("lumo: error: {first} (see lumo --help)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Render(a) => render::run(a),
        Command::Furnace(a) => furnace::run(a),
        Command::Info(a) => info::run(a),
        Command::Bake(a) => bake::run(a),
        Command::BakeCheck(a) => bake_check::run(a),
        Command::MergeManifests(a) => bake_batch::merge(a),
        Command::Bench(a) => bench::run(a),
        Command::Compare(a) => compare::run(a),
        Command::View(a) => view::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("lumo: error: {msg}");
            ExitCode::FAILURE
        }
    }
}
