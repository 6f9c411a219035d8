//! The parallel driver of lumo-core's precomputed IBL: prefiltered specular
//! mip chains (faces × rows with rayon).

use lumo_core::bake::bright;
use lumo_core::bake::irradiance;
use lumo_core::bake::prefilter::{lobe_normalization, PrefilterKernel};
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::environment::cube::{texel_dir, CubeLevel, CubeMap};
use lumo_core::environment::equirect::Equirect;
use lumo_core::environment::extract::ExtractOptions;
use lumo_core::glam::Vec3;
use rayon::prelude::*;

// Moved to lumo-core's bake (issue 10), beside the split they parametrise.

/// Prefilter `source` into a GGX specular chain of `mip_count` levels of
/// `size`, `size/2`, … (at least 1²): mip m holds perceptual roughness
/// m/(M − 1) ([`lumo_core::bake::roughness::roughness_for_mip`]) filtered
/// with `samples(m)` taps. Mip 0 (the mirror) is a copy of the source level
/// 0 when `size` is the source's, else the source read at the matching
/// level. `progress` is called from worker threads with the number of
/// texels just finished (one row).
pub fn prefilter_cube(
    source: &CubeMap,
    size: usize,
    mip_count: usize,
    samples: &dyn Fn(usize) -> u32,
    progress: &(dyn Fn(usize) + Sync),
) -> CubeMap {
    prefilter_cube_mapped(source, size, mip_count, &RoughnessMapping::Linear, samples, progress)
}

/// [`prefilter_cube`] with mip m holding `mapping.roughness(m, mip_count)`
/// (lumo's linear m/(M − 1), or another tool's table such as Filament's),
/// the bright texels split off by lumo-core's defaults
/// [`bright::BRIGHT_OVER_MEAN`] and [`bright::BRIGHT_MAX`].
pub fn prefilter_cube_mapped(
    source: &CubeMap,
    size: usize,
    mip_count: usize,
    mapping: &RoughnessMapping,
    samples: &dyn Fn(usize) -> u32,
    progress: &(dyn Fn(usize) + Sync),
) -> CubeMap {
    prefilter_cube_split(
        source,
        size,
        mip_count,
        mapping,
        Some((bright::BRIGHT_OVER_MEAN, bright::BRIGHT_MAX)),
        samples,
        progress,
    )
}

/// The prefilter with an explicit bright-texel split: `Some((over_mean,
/// max))` as [`bright::BrightTexels::split`], `None` for taps on the whole
/// source ([`bright::split_source`], the setup the GPU bake shares).
pub fn prefilter_cube_split(
    source: &CubeMap,
    size: usize,
    mip_count: usize,
    mapping: &RoughnessMapping,
    split: Option<(f32, usize)>,
    samples: &dyn Fn(usize) -> u32,
    progress: &(dyn Fn(usize) + Sync),
) -> CubeMap {
    let size = size.max(1);
    let mip_count = mip_count.max(1);
    let omega_p = source.texel_solid_angle();
    // The taps read `rest` (the source without its bright texels, with its
    // own box mips); the bright texels are added by exact quadrature.
    let (bright, rest) = bright::split_source(source, mip_count, split);
    let taps_source = rest.as_ref().unwrap_or(source);
    let mut levels = Vec::with_capacity(mip_count);
    for m in 0..mip_count {
        let n = (size >> m).max(1);
        let roughness = mapping.roughness(m, mip_count);
        if m == 0 && roughness == 0.0 && n == source.size() {
            let l0 = &source.levels[0];
            levels.push(CubeLevel::new(n, l0.faces.clone()));
            progress(6 * n * n);
            continue;
        }
        let kernel = if roughness == 0.0 {
            None
        } else {
            Some(PrefilterKernel::new(roughness, samples(m), omega_p))
        };
        let alpha = roughness * roughness;
        let inv_w = if bright.is_empty() || roughness == 0.0 {
            0.0
        } else {
            1.0 / lobe_normalization(alpha)
        };
        let mirror_lod = (source.size() as f32 / n as f32).log2().max(0.0);
        let rows: Vec<Vec<Vec3>> = (0..6 * n)
            .into_par_iter()
            .map(|fy| {
                let (face, y) = (fy / n, fy % n);
                let row: Vec<Vec3> = (0..n)
                    .map(|x| {
                        let r = texel_dir(face, x, y, n);
                        match &kernel {
                            Some(k) if inv_w > 0.0 => k.apply(taps_source, r) + bright.integrate(r, alpha) * inv_w,
                            Some(k) => k.apply(taps_source, r),
                            None => source.trilinear(r, mirror_lod),
                        }
                    })
                    .collect();
                progress(n);
                row
            })
            .collect();
        let mut it = rows.into_iter();
        let faces: [Vec<Vec3>; 6] = std::array::from_fn(|_| it.by_ref().take(n).flatten().collect());
        levels.push(CubeLevel::new(n, faces));
    }
    CubeMap { levels }
}

/// The diffuse irradiance cube (one `size`² level of E/π,
/// `lumo_core::bake::irradiance`) of `source`, convolved from its box mip
/// of at most [`irradiance::SOURCE_SIZE`]², rows in parallel.
pub fn irradiance_cube(source: &CubeMap, size: usize) -> CubeMap {
    let n = size.max(1);
    let level = irradiance::source_level(&source.levels, irradiance::SOURCE_SIZE).unwrap_or(&source.levels[0]);
    let q = irradiance::CosineQuadrature::new(level);
    let rows: Vec<Vec<Vec3>> = (0..6 * n)
        .into_par_iter()
        .map(|fy| {
            (0..n)
                .map(|x| irradiance::irradiance_texel(&q, fy / n, x, fy % n, n))
                .collect()
        })
        .collect();
    let mut it = rows.into_iter();
    let faces: [Vec<Vec3>; 6] = std::array::from_fn(|_| it.by_ref().take(n).flatten().collect());
    CubeMap {
        levels: vec![CubeLevel::new(n, faces)],
    }
}

/// Everything the `prefiltered` mode needs for `scene` under `env`: the
/// map's bright sources extracted as cap lights (lumo-core's
/// `environment::extract` with its default options), the GGX-prefiltered
/// cube of the rest at the environment cube's size with its full mip chain
/// and the default per-mip sample counts (mip 0 the whole map), SH9
/// irradiance of the rest (the full-resolution equirect), and the scene's
/// DFG tables ([`dfg_tables`]).
pub fn bake_ibl(
    scene: &lumo_core::scene::Scene,
    env: &lumo_core::environment::Environment,
    progress: &(dyn Fn(usize) + Sync),
) -> lumo_core::estimate::prefiltered::PrefilteredIbl {
    bake_ibl_with(scene, env, Some(&ExtractOptions::default()), progress)
}

/// [`bake_ibl`] with the extraction's options, or `None` for none: the
/// whole map prefiltered and projected (`--no-extract`).
pub fn bake_ibl_with(
    scene: &lumo_core::scene::Scene,
    env: &lumo_core::environment::Environment,
    extract: Option<&ExtractOptions>,
    progress: &(dyn Fn(usize) + Sync),
) -> lumo_core::estimate::prefiltered::PrefilteredIbl {
    bake_map(env, extract, progress).into_ibl(scene, env.rotation_deg(), env.intensity)
}

/// The part of the `prefiltered` mode's data that depends on the map
/// alone (the costly part): what a browser page's worker bakes and hands
/// back ([`bake_map`]).
#[derive(Clone)]
pub struct BakedMap {
    /// The GGX-prefiltered chain (mip 0 the whole map).
    pub specular: CubeMap,
    /// SH9 irradiance of the map, or of its rest without the lights.
    pub irradiance: lumo_core::bake::sh::Sh9,
    /// The extracted bright sources (empty without extraction).
    pub lights: Vec<lumo_core::estimate::caps::CapLight>,
}

impl BakedMap {
    /// The mode's data for `scene` (its DFG tables, [`dfg_tables`]), the
    /// map turned by `rotation_deg` and scaled by `intensity`.
    pub fn into_ibl(
        self,
        scene: &lumo_core::scene::Scene,
        rotation_deg: f32,
        intensity: f32,
    ) -> lumo_core::estimate::prefiltered::PrefilteredIbl {
        lumo_core::estimate::prefiltered::PrefilteredIbl::new(
            self.specular,
            self.irradiance,
            dfg_tables(scene),
            rotation_deg,
            intensity,
        )
        .with_lights(&self.lights)
    }
}

impl BakedMap {
    /// The whole as one run of f32s (levels with their sizes, SH, lights):
    /// how a page's worker sends it back, exactly.
    pub fn to_f32s(&self) -> Vec<f32> {
        let mut v = vec![self.specular.levels.len() as f32];
        for l in &self.specular.levels {
            v.push(l.size as f32);
            for f in &l.faces {
                v.extend(f.iter().flat_map(|t| t.to_array()));
            }
        }
        v.extend(self.irradiance.coeffs.iter().flat_map(|c| c.to_array()));
        v.push(self.lights.len() as f32);
        for c in &self.lights {
            v.extend(c.direction.to_array());
            v.push(c.one_minus_cos);
            v.extend(c.radiance.to_array());
        }
        v
    }

    /// [`Self::to_f32s`] read back; Err on a run of another shape.
    pub fn from_f32s(v: &[f32]) -> Result<BakedMap, String> {
        use lumo_core::glam::Vec3;
        let mut at = 0usize;
        let mut take = |n: usize| -> Result<&[f32], String> {
            let s = v.get(at..at + n).ok_or("a baked map cut short")?;
            at += n;
            Ok(s)
        };
        let count = |x: f32, max: usize| -> Result<usize, String> {
            let n = x as usize;
            (x >= 0.0 && x.fract() == 0.0 && n <= max)
                .then_some(n)
                .ok_or_else(|| format!("a baked map with a bad count {x}"))
        };
        let vec3s = |s: &[f32]| s.chunks_exact(3).map(Vec3::from_slice).collect::<Vec<_>>();
        let levels = count(take(1)?[0], 16)?;
        let mut out = Vec::with_capacity(levels);
        for _ in 0..levels {
            let size = count(take(1)?[0], 4096)?;
            let faces: [Vec<Vec3>; 6] = std::array::from_fn(|_| Vec::new());
            let mut faces = faces;
            for f in &mut faces {
                *f = vec3s(take(3 * size * size)?);
            }
            out.push(CubeLevel::new(size, faces));
        }
        let sh = vec3s(take(27)?);
        let n = count(take(1)?[0], 4096)?;
        let mut lights = Vec::with_capacity(n);
        for _ in 0..n {
            let c = take(7)?;
            lights.push(lumo_core::estimate::caps::CapLight {
                direction: Vec3::from_slice(&c[0..3]),
                one_minus_cos: c[3],
                radiance: Vec3::from_slice(&c[4..7]),
            });
        }
        if at != v.len() {
            return Err("a baked map with trailing values".into());
        }
        Ok(BakedMap {
            specular: CubeMap { levels: out },
            irradiance: lumo_core::bake::sh::Sh9 {
                coeffs: std::array::from_fn(|i| sh[i]),
            },
            lights,
        })
    }
}

/// The map's part of [`bake_ibl_with`].
pub fn bake_map(
    env: &lumo_core::environment::Environment,
    extract: Option<&ExtractOptions>,
    progress: &(dyn Fn(usize) + Sync),
) -> BakedMap {
    use lumo_core::bake::{samples::default_samples, sh};
    let m = env.cube.mip_count();
    let split = extract
        .map(|o| lumo_core::environment::extract::extract(&env.equirect, o))
        .filter(|x| !x.lights.is_empty());
    let (specular, irradiance, lights) = match split {
        Some(x) => {
            // The rest of the map, resampled to the environment's cube
            // size as the environment's own cube was.
            let eq = Equirect::new(x.remainder);
            let cube = CubeMap::from_equirect(&eq, env.cube.size());
            let split = Some(bright::rest_split(x.energy_fraction));
            let samples = |mip: usize| default_samples(mip, m);
            let mut specular = prefilter_cube_split(
                &cube,
                cube.size(),
                m,
                &RoughnessMapping::Linear,
                split,
                &samples,
                progress,
            );
            // Mip 0, the mirror, holds the whole map: a near-mirror lobe
            // sees the sources' true shapes there, and the caps add only
            // what the lod leaves out (`PrefilteredIbl::lobe_weights`).
            specular.levels[0] = CubeLevel::new(env.cube.size(), env.cube.levels[0].faces.clone());
            (specular, sh::project_equirect(&eq), x.lights)
        }
        None => (
            prefilter_cube(&env.cube, env.cube.size(), m, &|mip| default_samples(mip, m), progress),
            sh::project_equirect(&env.equirect),
            Vec::new(),
        ),
    };
    BakedMap {
        specular,
        irradiance,
        lights,
    }
}

/// Size of the DFG tables of the `prefiltered` mode (the size it has used
/// since it landed): (A, B) are smooth in n·v and roughness and are read
/// bilinearly; 1024 samples per texel put the Monte Carlo error near 1e-3
/// (64² tables: 1.1e-3 worst texel against 8192 samples).
pub const RENDER_DFG_SIZE: usize = 32;
/// Samples per texel of those tables.
pub const RENDER_DFG_SAMPLES: u32 = 1024;

/// One DFG table ([`RENDER_DFG_SIZE`]²) for each (distribution, shadowing)
/// pair `scene`'s materials use (rough clear coats: [`lumo_core::material::COAT_LOBE`]), built in parallel. Cheap (~0.1 s per table
/// on one core: 32² texels × 1024 samples), so a render from a baked file computes them rather than
/// reading a baked table whose model may not be the scene's.
pub fn dfg_tables(
    scene: &lumo_core::scene::Scene,
) -> Vec<(
    (lumo_core::brdf::Distribution, lumo_core::brdf::Shadowing),
    lumo_core::bake::dfg::DfgLut,
)> {
    let mut pairs = Vec::new();
    for (_, mat) in &scene.materials {
        let key = (
            scene.brdf.distribution(),
            mat.shadowing.unwrap_or(scene.brdf.shadowing()),
        );
        if !pairs.contains(&key) {
            pairs.push(key);
        }
        if mat.has_rough_coat() && !pairs.contains(&lumo_core::material::COAT_LOBE) {
            pairs.push(lumo_core::material::COAT_LOBE);
        }
    }
    pairs
        .into_par_iter()
        .map(|(d, g)| {
            (
                (d, g),
                lumo_core::bake::dfg::build(RENDER_DFG_SIZE, RENDER_DFG_SAMPLES, d, g),
            )
        })
        .collect()
}

/// The `prefiltered` mode's data from a baked chain (a KTX2 read back):
/// `specular` as it is with its roughness `mapping`, the SH9 `irradiance`
/// (the bake's, or projected from the chain's level 0 by the caller), and
/// freshly computed DFG tables for `scene` — no prefiltering.
pub fn ibl_from_baked(
    scene: &lumo_core::scene::Scene,
    specular: CubeMap,
    mapping: RoughnessMapping,
    irradiance: lumo_core::bake::sh::Sh9,
    rotation_deg: f32,
    intensity: f32,
) -> lumo_core::estimate::prefiltered::PrefilteredIbl {
    let mut ibl = lumo_core::estimate::prefiltered::PrefilteredIbl::new(
        specular,
        irradiance,
        dfg_tables(scene),
        rotation_deg,
        intensity,
    );
    ibl.mapping = mapping;
    ibl
}
