//! The precomputed-IBL pipeline behind `lumo bake` (Karis 2013's split
//! sum): the source cube, its SH9 irradiance, the GGX-prefiltered chain (on
//! the CPU, or by lumo-gpu's compute shaders — the same taps, bright-texel
//! split and sample counts, within 2·10⁻³ relative RMSE per mip), an
//! optional irradiance cube, and the DFG table; each stage timed. Writing
//! the files is [`crate::bundle`]'s.

use crate::device::{self, Adapter, Device};
use crate::environment;
use crate::notes::Notes;
use lumo_core::bake::dfg::{self, DfgLut};
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::samples::default_samples_for_roughness;
use lumo_core::bake::sh::{self, Sh9};
use lumo_core::brdf::BrdfModel;
use lumo_core::environment::cube::CubeMap;
use lumo_core::environment::equirect::Equirect;
use lumo_core::environment::extract::{self, ExtractOptions};
use lumo_core::environment::CUBE_TO_EQUIRECT_SUBSAMPLES;
use lumo_core::estimate::caps::CapLight;
use lumo_core::scene::EnvSource;
use web_time::Instant;

/// How mip m of M maps to perceptual roughness.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum MipMapping {
    /// m/(M − 1): lumo, glTF-IBL-Sampler, Bevy.
    #[default]
    Linear,
    /// Filament's cmgen: m/(M − 1) = r(2 − r).
    Filament,
}

impl MipMapping {
    pub fn mapping(self, mips: usize) -> RoughnessMapping {
        match self {
            MipMapping::Linear => RoughnessMapping::Linear,
            MipMapping::Filament => RoughnessMapping::filament(mips),
        }
    }
}

/// Samples of the DFG table's integrals per texel.
pub const DFG_SAMPLES: u32 = 1024;

/// What to bake.
#[derive(Clone, Debug)]
pub struct Request {
    pub source: EnvSource,
    /// Face size of mip 0 (a power of two in 4..4096).
    pub size: usize,
    /// Number of mips (default: the full chain down to 1²).
    pub mips: Option<usize>,
    pub mapping: MipMapping,
    /// Largest sample count per mip (default: 64 at mip 1, 4× per level, up to 2048).
    pub max_samples: Option<u32>,
    /// The BRDF model of the DFG table.
    pub brdf: BrdfModel,
    /// DFG table size; 0: no table (`Baked::dfg` empty).
    pub lut_size: usize,
    /// Face size of the irradiance cube, if one is wanted.
    pub irradiance_size: Option<usize>,
    pub device: Device,
    pub adapter: Adapter,
    pub threads: Option<usize>,
    /// Extract the map's bright sources as cap lights before prefiltering
    /// (`--no-extract` clears it).
    pub extract: bool,
}

impl Request {
    /// The number of mips, every size checked (one line naming the flag).
    pub fn validate(&self) -> Result<usize, String> {
        if !self.size.is_power_of_two() || !(4..=4096).contains(&self.size) {
            return Err(format!("--size {} must be a power of two in 4..4096", self.size));
        }
        if let Some(n) = self.irradiance_size {
            if !(1..=256).contains(&n) {
                return Err(format!("--irradiance-size {n} outside 1..256"));
            }
        }
        if self.lut_size != 0 && !(4..=1024).contains(&self.lut_size) {
            return Err(format!("--lut-size {} outside 4..1024", self.lut_size));
        }
        if self.max_samples == Some(0) {
            return Err("--samples must be at least 1".into());
        }
        let full = self.size.trailing_zeros() as usize + 1;
        let mips = self.mips.unwrap_or(full);
        if !(1..=full).contains(&mips) {
            return Err(format!("--mips {mips} outside 1..{full} for --size {}", self.size));
        }
        Ok(mips)
    }

    /// Texels of the whole chain (the progress total).
    pub fn texels(&self, mips: usize) -> u64 {
        (0..mips).map(|m| 6 * ((self.size >> m).max(1) as u64).pow(2)).sum()
    }
}

/// A finished bake.
pub struct Baked {
    pub specular: CubeMap,
    pub mapping: RoughnessMapping,
    pub irradiance_sh: Sh9,
    pub irradiance_cube: Option<CubeMap>,
    pub dfg: DfgLut,
    /// The bright sources extracted from the map (empty without
    /// extraction), and their share of its energy.
    pub lights: Vec<CapLight>,
    pub lights_energy_fraction: f32,
    /// (stage, seconds), in order.
    pub stages: Vec<(String, f64)>,
}

/// Bake `req`; `progress` is called with finished texels of the chain.
pub fn run(req: &Request, notes: &Notes, progress: &(dyn Fn(usize) + Sync)) -> Result<Baked, String> {
    let mips = req.validate()?;
    let mapping = req.mapping.mapping(mips);
    let pool = crate::pool::build(req.threads)?;
    let mut stages: Vec<(String, f64)> = Vec::new();
    let mut lap = Instant::now();
    let mut stage = |name: String| {
        stages.push((name, lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    // The source cube: a KTX2's level 0 as it is, or the equirect resampled
    // to at least the requested size (a source as fine as the output keeps
    // the mirror mip sharp).
    // Extraction works on an equirect view of the source (a KTX2's level 0
    // resampled to 4n × 2n); the rest of the map is then resampled to the
    // cube and projected to SH in place of the whole map, which stays in
    // mip 0 (`whole`: the mirror sees the sources' true shapes).
    let extract = req.extract.then(ExtractOptions::default);
    let (src_cube, irradiance_sh, lights, lights_energy_fraction, whole) = match lumo_io::source::ktx2_path(&req.source)
    {
        Some(path) => {
            let cube = environment::read_cube(path)?;
            stage("read".into());
            let level0 = cube.levels.into_iter().next().ok_or("empty cube")?;
            let n = level0.size;
            let x = extract.as_ref().map(|o| {
                let eq = Equirect::new(level0.to_equirect(4 * n, 2 * n, CUBE_TO_EQUIRECT_SUBSAMPLES));
                extract::extract(&eq, o)
            });
            match x.filter(|x| !x.lights.is_empty()) {
                Some(x) => {
                    stage(format!("extract ({} lights)", x.lights.len()));
                    let eq = Equirect::new(x.remainder);
                    let sh = sh::project_equirect(&eq);
                    stage("SH".into());
                    let c = CubeMap::from_equirect(&eq, n);
                    stage("equirect to cube".into());
                    (
                        c,
                        sh,
                        x.lights,
                        x.energy_fraction,
                        Some(CubeMap { levels: vec![level0] }),
                    )
                }
                None => {
                    let sh = sh::project_cube(&level0);
                    stage("SH".into());
                    let c = CubeMap::with_mips(level0);
                    stage("source mips".into());
                    (c, sh, Vec::new(), 0.0, None)
                }
            }
        }
        None => {
            let (img, bad) = environment::load_image(&req.source)?;
            if bad > 0 {
                notes.warn(environment::bad_texels_message(&req.source, bad));
            }
            stage("read".into());
            let src_size = req.size.max(lumo_core::environment::cube_size_for(img.width));
            let mut eq = Equirect::new(img);
            let (mut lights, mut fraction, mut whole) = (Vec::new(), 0.0, None);
            if let Some(x) = extract.as_ref().map(|o| extract::extract(&eq, o)) {
                if !x.lights.is_empty() {
                    stage(format!("extract ({} lights)", x.lights.len()));
                    (lights, fraction) = (x.lights, x.energy_fraction);
                    whole = Some(CubeMap::from_equirect(&eq, src_size));
                    eq = Equirect::new(x.remainder);
                    stage("whole map to cube".into());
                }
            }
            let sh = sh::project_equirect(&eq);
            stage("SH".into());
            let c = CubeMap::from_equirect(&eq, src_size);
            stage("equirect to cube".into());
            (c, sh, lights, fraction, whole)
        }
    };
    let cap = req.max_samples;
    let samples = |m: usize| {
        let n = default_samples_for_roughness(mapping.roughness(m, mips));
        cap.map_or(n, |c| n.min(c).max(1))
    };
    // The bright-texel split in the whole map's terms (the rest's mean is lower).
    let split = if whole.is_some() {
        lumo_core::bake::bright::rest_split(lights_energy_fraction)
    } else {
        (
            lumo_core::bake::bright::BRIGHT_OVER_MEAN,
            lumo_core::bake::bright::BRIGHT_MAX,
        )
    };
    let spec = ChainSpec {
        source: &src_cube,
        mips,
        mapping: &mapping,
        split,
        samples: &samples,
    };
    let mut specular = match prefilter_gpu(req, &spec, progress, notes)? {
        Some(chain) => chain,
        None => pool.install(|| {
            let s = &spec;
            lumo_cpu::bake::prefilter_cube_split(
                s.source,
                req.size,
                s.mips,
                s.mapping,
                Some(s.split),
                s.samples,
                progress,
            )
        }),
    };
    if let Some(whole) = &whole {
        // Mip 0 (roughness 0: a copy or a resampling, no taps) of the whole map.
        let m0 = lumo_cpu::bake::prefilter_cube_mapped(whole, req.size, 1, &mapping, &samples, &|_| {});
        if let (Some(dst), Some(src)) = (specular.levels.first_mut(), m0.levels.into_iter().next()) {
            *dst = src;
        }
    }
    stage(format!("prefilter ({mips} mips)"));
    let irradiance_cube = req
        .irradiance_size
        .map(|n| pool.install(|| lumo_cpu::bake::irradiance_cube(&src_cube, n)));
    if let Some(n) = req.irradiance_size {
        stage(format!("irradiance cube {n}x{n}"));
    }
    // lut_size 0: a target that ships no table (the engine has its own).
    let dfg = if req.lut_size == 0 {
        DfgLut {
            size: 0,
            data: Vec::new(),
        }
    } else {
        let d = pool.install(|| dfg::build(req.lut_size, DFG_SAMPLES, req.brdf.distribution(), req.brdf.shadowing()));
        stage(format!("DFG {0}x{0}", req.lut_size));
        d
    };
    Ok(Baked {
        specular,
        mapping,
        irradiance_sh,
        irradiance_cube,
        dfg,
        lights,
        lights_energy_fraction,
        stages,
    })
}

/// What the chain's prefilter takes, on either device.
struct ChainSpec<'a> {
    source: &'a CubeMap,
    mips: usize,
    mapping: &'a RoughnessMapping,
    /// The bright-texel split, `(over_mean, max)`.
    split: (f32, usize),
    samples: &'a (dyn Fn(usize) -> u32 + Sync),
}

/// The chain on the GPU when `req.device` asks for it; `Ok(None)`: bake on the CPU.
#[cfg(feature = "gpu")]
fn prefilter_gpu(
    req: &Request,
    spec: &ChainSpec,
    progress: &(dyn Fn(usize) + Sync),
    notes: &Notes,
) -> Result<Option<CubeMap>, String> {
    let Some(ctx) = device::open(req.device, req.adapter, "baking", notes)? else {
        return Ok(None);
    };
    let s = spec;
    lumo_gpu::bake::prefilter_cube_gpu(
        &ctx,
        s.source,
        req.size,
        s.mips,
        s.mapping,
        Some(s.split),
        s.samples,
        &|n| progress(n),
    )
    .map(Some)
    .map_err(|e| format!("--device gpu: {e}"))
}

#[cfg(not(feature = "gpu"))]
fn prefilter_gpu(
    req: &Request,
    _spec: &ChainSpec,
    _progress: &(dyn Fn(usize) + Sync),
    notes: &Notes,
) -> Result<Option<CubeMap>, String> {
    device::check(req.device, "baking", notes).map(|_| None)
}
