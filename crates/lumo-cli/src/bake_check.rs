//! `lumo bake-check CHAIN`: the error of every mip of a GGX-prefiltered
//! chain against a ground truth of the filter it claims to be — lumo's own
//! KTX2 bakes, another tool's KTX2, or Filament cmgen's face images.
//!
//! The filter (Karis 2013, "Real Shading in Unreal Engine 4", p. 4; the same
//! in Filament's `CubemapIBL::roughnessFilter` and glTF-IBL-Sampler):
//!
//! ```text
//!   L_pref(R) = ∫ L(l) D(h)(n·l) dl / ∫ D(h)(n·l) dl,   n = v = R, α = r²
//! ```
//!
//! with the perceptual roughness r of each mip from the chain's mapping.
//! The source L is the chain's own mip 0 (its roughness-0 mirror level, a
//! copy of the tool's source cube at the chain's resolution), so each tool
//! is held to its own input, with bilinear lookups in it. Two truths, both
//! deterministic:
//!
//! - brute force: `prefilter_brute_force`, N (default 2¹⁶) Hammersley GGX
//!   taps, every tap a bilinear lookup of mip 0 — converged for narrow
//!   lobes, but a tiny sun is hit by few taps of a wide one;
//! - texel quadrature (`TexelQuadrature`): every source texel once, with
//!   its exact solid angle — noise-free, but a midpoint rule that needs the
//!   lobe to span many texels.
//!
//! The headline truth is the brute force when the lobe (≈ 2α rad across)
//! spans fewer than [`QUADRATURE_MIN_TEXELS`] source texels, else the
//! quadrature; the table prints both errors and the truths' own gap.
//! Errors are relative RMSE √(Σ|t − g|²/Σ|g|²) over the evaluated texels
//! (all of a small mip, else a uniform stride of `--texels` of them), and
//! the brightest texel's ratio to the truth's (fireflies show as > 1).

use clap::Args;
use lumo_core::bake::prefilter::{prefilter_brute_force, texel_dir, RoughnessMapping, TexelQuadrature};
use lumo_core::environment::cube::CubeMap;
use lumo_core::glam::Vec3;
use rayon::prelude::*;
use std::path::PathBuf;

use crate::outln;

#[derive(Args, Debug)]
pub struct BakeCheckArgs {
    /// A KTX2 chain, or a folder of face images m{M}_{px,nx,py,ny,pz,nz}.exr|.hdr
    /// (cmgen --ibl-ld=DIR --format=exr writes DIR/NAME/).
    pub chain: PathBuf,
    /// Roughness of each mip: auto (the KTX2's metadata, else linear), linear
    /// (m/(M-1)) or filament (cmgen: m/(M-1) = r(2-r)).
    #[arg(long, default_value = "auto")]
    pub mapping: String,
    /// Texels evaluated per mip (a uniform stride; every texel of a smaller mip).
    #[arg(long, default_value_t = 1536)]
    pub texels: usize,
    /// Taps of the brute-force truth.
    #[arg(long, default_value_t = 65536)]
    pub brute_samples: u32,
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The lobe width, in source texels, from which the texel quadrature is
/// the truth: its midpoint rule errs by O((texel/lobe)²) — a few tenths of
/// a percent at 8 texels — while the brute force's few taps on a small sun
/// only get worse as the lobe widens. The table prints the gap between the
/// two truths, so the choice is visible.
pub const QUADRATURE_MIN_TEXELS: f32 = 8.0;

/// One mip's errors.
pub struct MipError {
    pub mip: usize,
    pub size: usize,
    pub roughness: f32,
    pub texels: usize,
    pub truth_is_quadrature: bool,
    pub error: f64,
    pub error_other: f64,
    pub truth_gap: f64,
    pub max_ratio: f64,
}

fn rel_rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let num: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).as_dvec3().length_squared())
        .sum();
    let den: f64 = b.iter().map(|y| y.as_dvec3().length_squared()).sum();
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        0.0
    }
}

fn max_channel(v: &[Vec3]) -> f64 {
    v.iter().map(|c| c.max_element() as f64).fold(0.0, f64::max)
}

/// Errors of mips 1.. of `chain` (mapping `mapping`) against the truths
/// built from its mip 0.
pub fn check_chain(chain: &CubeMap, mapping: &RoughnessMapping, texels: usize, brute_samples: u32) -> Vec<MipError> {
    let source = CubeMap {
        levels: vec![chain.levels[0].clone()],
    };
    let quad = TexelQuadrature::new(&chain.levels[0]);
    let n0 = chain.size() as f32;
    let texel_angle = std::f32::consts::FRAC_PI_2 / n0;
    let m_count = chain.mip_count();
    let mut out = Vec::new();
    for (m, level) in chain.levels.iter().enumerate().skip(1) {
        let n = level.size;
        let r = mapping.roughness(m, m_count);
        let total = 6 * n * n;
        let stride = total.div_ceil(texels.max(1)).max(1);
        let idx: Vec<usize> = (0..total).step_by(stride).collect();
        let dir = |i: usize| texel_dir(i / (n * n), i % n, (i / n) % n, n);
        let ours: Vec<Vec3> = idx.iter().map(|&i| level.faces[i / (n * n)][i % (n * n)]).collect();
        let bf: Vec<Vec3> = idx
            .par_iter()
            .map(|&i| prefilter_brute_force(&source, dir(i), r, brute_samples))
            .collect();
        let qd: Vec<Vec3> = idx.par_iter().map(|&i| quad.apply(dir(i), r)).collect();
        let lobe_texels = 2.0 * r * r / texel_angle;
        let use_quad = lobe_texels >= QUADRATURE_MIN_TEXELS;
        let (truth, other) = if use_quad { (&qd, &bf) } else { (&bf, &qd) };
        out.push(MipError {
            mip: m,
            size: n,
            roughness: r,
            texels: idx.len(),
            truth_is_quadrature: use_quad,
            error: rel_rmse(&ours, truth),
            error_other: rel_rmse(&ours, other),
            truth_gap: rel_rmse(other, truth),
            max_ratio: max_channel(&ours) / max_channel(truth).max(f64::MIN_POSITIVE),
        });
    }
    out
}

/// Max |Δ| across face edges over mean |Δ| inside faces, at mip 0: about 1
/// for faces that fit together, far above for a wrong face layout.
fn seam_ratio(chain: &CubeMap) -> f64 {
    let l = &chain.levels[0];
    let n = l.size;
    if n < 4 {
        return 1.0;
    }
    let (mut edge, mut ne, mut inner, mut ni) = (0.0f64, 0usize, 0.0f64, 0usize);
    for f in 0..6 {
        for i in 0..n {
            // Across the right edge: this face's last column vs the texel one
            // step beyond, looked up through its direction (another face).
            let d_out = lumo_core::environment::cube::face_dir(
                f,
                (n as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
            );
            let (fo, st) = lumo_core::environment::cube::dir_to_face(d_out);
            let xo = ((st.x * n as f32) as usize).min(n - 1);
            let yo = ((st.y * n as f32) as usize).min(n - 1);
            edge += (l.faces[f][i * n + n - 1] - l.faces[fo][yo * n + xo])
                .abs()
                .element_sum() as f64;
            ne += 1;
            inner += (l.faces[f][i * n + n - 2] - l.faces[f][i * n + n - 1])
                .abs()
                .element_sum() as f64;
            ni += 1;
        }
    }
    (edge / ne as f64) / (inner / ni as f64).max(1e-12)
}

pub fn run(args: BakeCheckArgs) -> Result<(), String> {
    let is_ktx2 = args.chain.extension().is_some_and(|e| e.eq_ignore_ascii_case("ktx2"));
    let (chain, meta) = if is_ktx2 {
        lumo_io::ktx2::read_ktx2_cube(&args.chain).map_err(|e| e.to_string())?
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
    let mapping = match args.mapping.as_str() {
        "auto" => lumo_io::ktx2::roughness_mapping(&meta, m).map_err(|e| format!("{}: {e}", args.chain.display()))?,
        "linear" => RoughnessMapping::Linear,
        "filament" => RoughnessMapping::filament(m),
        s => return Err(format!("unknown --mapping '{s}' (expected auto, linear or filament)")),
    };
    if args.texels == 0 || args.brute_samples == 0 {
        return Err("--texels and --brute-samples must be at least 1".into());
    }
    let pool = crate::render::build_pool(args.threads)?;
    let errors = pool.install(|| check_chain(&chain, &mapping, args.texels, args.brute_samples));
    outln!(
        "{}: {}², {m} mips; truth from its mip 0; seam ratio at mip 0 {:.2} (about 1: faces fit)",
        args.chain.display(),
        chain.size(),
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
