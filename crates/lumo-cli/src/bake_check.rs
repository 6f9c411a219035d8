//! `lumo bake-check CHAIN`: the error of every mip of a GGX-prefiltered
//! chain against a ground truth of the filter it claims to be — lumo's own
//! KTX2 bakes, another tool's KTX2, or Filament cmgen's face images. The
//! checks are `lumo_cpu::bake_check` (see its docs for the two truths);
//! this file reads the chain and prints the table.

use crate::outln;
use clap::Args;
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_cpu::bake_check::{check_chain, seam_ratio};
use std::path::PathBuf;

/// How a chain's mips map to roughness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ChainMapping {
    /// The KTX2's own metadata, else linear.
    Auto,
    /// m/(M-1).
    Linear,
    /// cmgen's m/(M-1) = r(2-r).
    Filament,
}

#[derive(Args, Debug)]
pub struct BakeCheckArgs {
    /// A KTX2 chain, a KTX 1.1 one (Filament: cmgen --format=ktx, lumo --target filament), or a folder of face images m{M}_{px,nx,py,ny,pz,nz}.exr|.hdr
    /// (cmgen --ibl-ld=DIR --format=exr writes DIR/NAME/).
    pub chain: PathBuf,
    /// Roughness of each mip.
    #[arg(long, value_enum, default_value_t = ChainMapping::Auto)]
    pub mapping: ChainMapping,
    /// Texels evaluated per mip (a uniform stride; every texel of a smaller mip).
    #[arg(long, default_value_t = 1536)]
    pub texels: usize,
    /// Taps of the brute-force truth.
    #[arg(long, default_value_t = 65536)]
    pub brute_samples: u32,
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn run(args: BakeCheckArgs) -> Result<(), String> {
    let is_ktx2 = lumo_io::source::has_extension(&args.chain, &["ktx2", "ktx"]);
    let (chain, meta) = if is_ktx2 {
        lumo_io::image_file::read_cube_file(&args.chain).map_err(|e| e.to_string())?
    } else {
        (
            lumo_io::faces::read_face_chain(&args.chain).map_err(|e| e.to_string())?,
            vec![],
        )
    };
    if chain.mip_count() < 2 {
        return Err(format!(
            "{}: a single level, nothing prefiltered to check",
            args.chain.display()
        ));
    }
    let m = chain.mip_count();
    let mapping = match args.mapping {
        ChainMapping::Auto => {
            lumo_io::ktx2::roughness_mapping(&meta, m).map_err(|e| format!("{}: {e}", args.chain.display()))?
        }
        ChainMapping::Linear => RoughnessMapping::Linear,
        ChainMapping::Filament => RoughnessMapping::filament(m),
    };
    if args.texels == 0 || args.brute_samples == 0 {
        return Err("--texels and --brute-samples must be at least 1".into());
    }
    let pool = lumo_app::pool::build(args.threads)?;
    // A lumo bake's extracted lights (mips 1.. lack them, mip 0 has them).
    let lights = if is_ktx2 {
        lumo_app::environment::read_lights(&args.chain)?
    } else {
        Vec::new()
    };
    let errors = pool.install(|| check_chain(&chain, &mapping, &lights, args.texels, args.brute_samples));
    outln!(
        "{}: {}², {m} mips; truth from its mip 0{}; seam ratio at mip 0 {:.2} (about 1: faces fit)",
        args.chain.display(),
        chain.size(),
        match lights.len() {
            0 => String::new(),
            n => format!(" ({n} extracted light(s) added to mips 1..)"),
        },
        seam_ratio(&chain)
    );
    outln!("| mip | size | roughness | texels | truth | rel. RMSE | vs other truth | truths' gap | max / truth max |");
    outln!("|---|---|---|---|---|---|---|---|---|");
    for e in &errors {
        outln!(
            "| {} | {} | {:.3} | {} | {} | {:.2} % | {:.2} % | {:.2} % | {:.3} |",
            e.mip,
            e.size,
            e.roughness,
            e.texels,
            if e.truth_is_quadrature {
                "quadrature"
            } else {
                "brute force"
            },
            100.0 * e.error,
            100.0 * e.error_other,
            100.0 * e.truth_gap,
            e.max_ratio
        );
    }
    let mean = errors.iter().map(|e| e.error).sum::<f64>() / errors.len() as f64;
    let worst = errors.iter().map(|e| e.error).fold(0.0, f64::max);
    outln!(
        "mean over mips 1..{}: {:.2} %, worst {:.2} %",
        m - 1,
        100.0 * mean,
        100.0 * worst
    );
    Ok(())
}
