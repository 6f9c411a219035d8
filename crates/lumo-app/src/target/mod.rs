//! `lumo bake --target T`: the files each consumer loads as it is — formats,
//! face order and handedness, mip ↔ roughness mapping, SH and LUT
//! conventions, names — one file per consumer, each citing the source it
//! follows (docs/targets.md gathers them):
//!
//! - [`Target::Lumo`]: lumo's bundle ([`crate::bundle`]);
//! - [`Target::Bevy`] (`bevy.rs`): `NAME_diffuse_rgb9e5_zstd.ktx2` +
//!   `NAME_specular_rgb9e5_zstd.ktx2`, z-reflected;
//! - [`Target::Gltf`] (`gltf.rs`): glTF-IBL-Sampler's / glTF-Sample-
//!   Environments' `NAME/lambertian/diffuse.ktx2`, `NAME/ggx/specular.ktx2`,
//!   `NAME/lut_ggx.png`, and the sheen set `NAME/charlie/sheen.ktx2`,
//!   `NAME/lut_charlie.png`, `NAME/lut_sheen_E.png`;
//! - [`Target::Filament`] (`filament.rs`): cmgen's `NAME/NAME_ibl.ktx`,
//!   `NAME/NAME_skybox.ktx` (KTX 1.1, R11F_G11F_B10F) and `NAME/sh.txt`;
//! - [`Target::Cesium`] (`cesium.rs`): `NAME.ktx2` (RGBA16F, uncompressed)
//!   and `NAME.cesium.json` (the ImageBasedLighting options);
//! - [`Target::Three`] (`three.rs`): `NAME.hdr`, the cleaned equirect
//!   turned to three.js' panorama convention (three prefilters at runtime).
//!
//! Every target keeps lumo's world: a direction d in a lumo scene (glTF's
//! frame: +Y up, right-handed) is the direction d in the consumer's world,
//! so a glTF model lit by the bake looks in the engine as `lumo render`
//! shows it. Bevy's and three.js' conventions differ from lumo's, and the
//! texels are permuted to match (lumo_core::environment::reorient);
//! Filament's, glTF's and Cesium's agree with lumo's.
//!
//! Extraction of bright sources is off by default for every target but
//! lumo (the consumers' cubes must hold the whole map); with `--extract`
//! the cubes and SH hold the rest and `NAME.lights.json` +
//! `NAME.lights.gltf` (KHR_lights_punctual) are written beside them.

mod bevy;
mod cesium;
mod filament;
pub mod files;
mod gltf;
pub mod settings;
mod three;

use crate::bake::{Baked, MipMapping};
use files::FileSet;
use lumo_core::environment::cube::CubeMap;
use lumo_core::estimate::caps::CapLight;
use lumo_core::image::Image;
use lumo_io::ktx2::{Ktx2Encoding, Ktx2Format};
use std::path::{Path, PathBuf};

pub use three::THREE_QUARTER_TURNS;

/// Which consumer's files `lumo bake` writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Target {
    /// lumo's bundle: NAME.ktx2 + .sh.json + .dfg.exr + lights.
    #[default]
    Lumo,
    /// Bevy's EnvironmentMapLight pair (rgb9e5 + zstd KTX2, z-reflected).
    Bevy,
    /// glTF-IBL-Sampler / glTF Sample Viewer layout (RGBA16F KTX2 + LUT PNG).
    Gltf,
    /// Filament's cmgen layout (KTX 1.1 R11F_G11F_B10F + sh.txt).
    Filament,
    /// three.js: the cleaned equirect .hdr in three's panorama orientation.
    Three,
    /// Cesium's ImageBasedLighting: an RGBA16F KTX2 + SH JSON.
    Cesium,
}

/// What a target bakes unless a flag says otherwise.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Face size of mip 0.
    pub size: usize,
    /// Number of mips for a face size (`None`: the full chain).
    pub mips: fn(usize) -> Option<usize>,
    pub mapping: MipMapping,
    pub encoding: Ktx2Encoding,
    /// Face size of the diffuse (E/π) cube, when the target ships one.
    pub irradiance_size: Option<usize>,
    /// DFG table size, 0 for a consumer that computes its own (Bevy,
    /// Filament, Cesium, three.js): the bake skips it.
    pub lut_size: usize,
    /// Extract bright sources by default.
    pub extract: bool,
    /// The texel format is fixed by the consumer (`--format` refused).
    pub fixed_format: bool,
    /// The consumer's loader cannot inflate supercompressed files
    /// (`--zstd` refused).
    pub no_zstd: bool,
}

fn full_chain(_: usize) -> Option<usize> {
    None
}

impl Target {
    pub fn name(self) -> &'static str {
        match self {
            Target::Lumo => "lumo",
            Target::Bevy => "bevy",
            Target::Gltf => "gltf",
            Target::Filament => "filament",
            Target::Three => "three",
            Target::Cesium => "cesium",
        }
    }

    /// Every target, in `--target`'s order.
    pub const ALL: [Target; 6] = [
        Target::Lumo,
        Target::Bevy,
        Target::Gltf,
        Target::Filament,
        Target::Three,
        Target::Cesium,
    ];

    /// The target of a `--target` name.
    pub fn from_name(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == name)
    }

    pub fn preset(self) -> Preset {
        let base = Preset {
            size: 256,
            mips: full_chain,
            mapping: MipMapping::Linear,
            encoding: Ktx2Format::Rgba16Float.into(),
            irradiance_size: None,
            lut_size: 0,
            extract: false,
            fixed_format: false,
            no_zstd: false,
        };
        match self {
            Target::Lumo => Preset {
                extract: true,
                lut_size: 64,
                ..base
            },
            Target::Bevy => bevy::preset(base),
            Target::Gltf => gltf::preset(base),
            Target::Filament => filament::preset(base),
            Target::Cesium => cesium::preset(base),
            Target::Three => base,
        }
    }

    /// The bake `lumo bake ENV --target T` asks for with no other flag (the
    /// preset's sizes, mapping, LUT, extraction; Frostbite's DFG; the CPU)
    /// and the texel encoding it writes: what the viewer's Bake button bakes.
    pub fn default_request(self, source: lumo_core::scene::EnvSource) -> (crate::bake::Request, Ktx2Encoding) {
        // One resolution of presets: the command's, with nothing overridden.
        // A preset is a constant that resolves (lumo-cli's tests resolve
        // every target this way), so this cannot fail on anything a user
        // gives.
        let s = settings::Settings::resolve(self, &settings::Overrides::default())
            .unwrap_or_else(|e| panic!("the preset of --target {} does not resolve: {e}", self.name()));
        let req = crate::bake::Request { source, ..s.template };
        (req, s.encoding)
    }

    /// Whether the target needs a prefiltered chain (three.js prefilters
    /// the equirect itself).
    pub fn bakes_chain(self) -> bool {
        self != Target::Three
    }

    /// The files the target writes for the environment `name` into `dir`
    /// (the lumo target: into `dir/NAME.ktx2` and its siblings).
    pub fn outputs(self, dir: &Path, name: &str, extract: bool, encoding: Ktx2Encoding) -> Vec<PathBuf> {
        let mut out = match self {
            Target::Lumo => {
                let p = crate::bundle::BundlePaths::of(&dir.join(format!("{name}.ktx2")));
                vec![p.specular, p.sh, p.dfg, p.lights, p.lights_gltf]
            }
            Target::Bevy => bevy::paths(dir, name, encoding).to_vec(),
            Target::Gltf => gltf::outputs(dir, name).to_vec(),
            Target::Filament => filament::outputs(dir, name).to_vec(),
            Target::Cesium => cesium::outputs(dir, name).to_vec(),
            Target::Three => three::outputs(dir, name).to_vec(),
        };
        if extract && self != Target::Lumo {
            if self == Target::Three {
                out.push(three::rest_path(dir, name));
            }
            out.extend(lights_paths(self, dir, name));
        }
        out
    }

    /// Encode the target's files for a finished bake (every target but
    /// three), all in memory: nothing is written until [`FileSet::commit`].
    pub fn encode_baked(
        self,
        baked: &Baked,
        dir: &Path,
        name: &str,
        encoding: Ktx2Encoding,
    ) -> Result<FileSet, String> {
        let mut files = match self {
            Target::Bevy => bevy::encode(baked, dir, name, encoding)?,
            Target::Gltf => gltf::encode(baked, dir, name, encoding)?,
            Target::Filament => filament::encode(baked, dir, name)?,
            Target::Cesium => cesium::encode(baked, dir, name, encoding)?,
            Target::Lumo | Target::Three => {
                return Err(format!("--target {}: not a chain target", self.name()));
            }
        };
        add_lights(&mut files, self, dir, name, &baked.lights, baked.lights_energy_fraction);
        Ok(files)
    }

    /// Encode three.js' files from the source equirect (and, when
    /// extracted, the rest of it and its lights).
    pub fn encode_equirect(
        self,
        whole: &Image,
        rest: Option<(&Image, &[CapLight], f32)>,
        dir: &Path,
        name: &str,
    ) -> FileSet {
        let mut files = three::encode(whole, rest.map(|r| r.0), dir, name);
        if let Some((_, lights, fraction)) = rest {
            add_lights(&mut files, self, dir, name, lights, fraction);
        }
        files
    }
}

fn lights_paths(target: Target, dir: &Path, name: &str) -> [PathBuf; 2] {
    let base = match target {
        Target::Gltf | Target::Filament => dir.join(name).join(name),
        _ => dir.join(name),
    };
    let s = base.to_string_lossy();
    [format!("{s}.lights.json").into(), format!("{s}.lights.gltf").into()]
}

/// The extracted lights beside a target's files (only when there are any).
fn add_lights(files: &mut FileSet, target: Target, dir: &Path, name: &str, lights: &[CapLight], fraction: f32) {
    if lights.is_empty() {
        return;
    }
    let [json, gltf] = lights_paths(target, dir, name);
    files.add(
        json,
        lumo_io::lights_json::encode_lights_json(lights, fraction).into_bytes(),
    );
    files.add(gltf, lumo_io::lights_json::encode_lights_gltf(lights).into_bytes());
}

/// KTX2 bytes of `cube` with lumo's chain metadata (the roughness of every
/// mip, so `lumo render --env` and `bake-check` read the file back right;
/// other readers ignore the keys) and `extra` pairs.
fn chain_ktx2(
    cube: &CubeMap,
    mapping: &lumo_core::bake::roughness::RoughnessMapping,
    encoding: Ktx2Encoding,
    extra: &[(&str, &str)],
) -> Result<Vec<u8>, String> {
    let m = cube.mip_count();
    let table: Vec<f32> = (0..m).map(|i| mapping.roughness(i, m)).collect();
    let meta = lumo_io::ktx2::chain_metadata(mapping, &table);
    let mut meta: Vec<(&str, &str)> = meta.iter().map(|(k, v)| (*k, v.as_str())).collect();
    meta.extend_from_slice(extra);
    lumo_io::ktx2::encode_ktx2_cube(cube, encoding, &meta).map_err(|e| e.to_string())
}

/// The diffuse (E/π) cube a target ships, which its preset asks the bake for.
fn diffuse_cube(baked: &Baked, target: Target) -> Result<&CubeMap, String> {
    baked
        .irradiance_cube
        .as_ref()
        .ok_or_else(|| format!("--target {}: the bake has no irradiance cube", target.name()))
}

/// One environment's files for a target, encoded in memory.
pub struct Encoded {
    pub files: FileSet,
    /// Bright sources extracted (0 without extraction).
    pub lights: usize,
    pub lights_energy_fraction: f32,
    /// (stage, seconds), in order.
    pub stages: Vec<(String, f64)>,
}

/// One environment baked for a target and written.
pub struct Written {
    pub files: Vec<PathBuf>,
    /// Bright sources extracted (0 without extraction).
    pub lights: usize,
    pub lights_energy_fraction: f32,
    /// (stage, seconds), in order.
    pub stages: Vec<(String, f64)>,
}

/// Bake `req` for `target` and encode its files for `dir` under `name`
/// (lumo's bundle: `dir/NAME.ktx2` and its siblings), nothing written: the
/// CLI writes the set ([`write`]), a browser page zips it.
pub fn encode(
    target: Target,
    req: &crate::bake::Request,
    encoding: Ktx2Encoding,
    dir: &Path,
    name: &str,
    notes: &crate::Notes,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Encoded, String> {
    let t0 = web_time::Instant::now();
    if target.bakes_chain() {
        let baked = crate::bake::run(req, notes, progress)?;
        // The target's own work after the bake (its cubes' texel formats;
        // for gltf the sheen cube and LUTs, most of that target's time).
        let t_encode = web_time::Instant::now();
        let files = if target == Target::Lumo {
            let paths = crate::bundle::BundlePaths::of(&dir.join(format!("{name}.ktx2")));
            crate::bundle::IblBundle::of(&baked, encoding, false).encode(&paths)?
        } else {
            target.encode_baked(&baked, dir, name, encoding)?
        };
        let mut stages = baked.stages;
        stages.push((format!("{} files", target.name()), t_encode.elapsed().as_secs_f64()));
        return Ok(Encoded {
            files,
            lights: baked.lights.len(),
            lights_energy_fraction: baked.lights_energy_fraction,
            stages,
        });
    }
    let (img, bad) = crate::environment::load_image(&req.source)?;
    if bad > 0 {
        notes.warn(crate::environment::bad_texels_message(&req.source, bad));
    }
    let x = req.extract.then(|| {
        let eq = lumo_core::environment::equirect::Equirect::new(img.clone());
        lumo_core::environment::extract::extract(&eq, &lumo_core::environment::extract::ExtractOptions::default())
    });
    let x = x.filter(|x| !x.lights.is_empty());
    let rest = x.as_ref().map(|x| (&x.remainder, &x.lights[..], x.energy_fraction));
    let files = target.encode_equirect(&img, rest, dir, name);
    let (lights, lights_energy_fraction) = x.as_ref().map_or((0, 0.0), |x| (x.lights.len(), x.energy_fraction));
    Ok(Encoded {
        files,
        lights,
        lights_energy_fraction,
        stages: vec![("read + encode".to_string(), t0.elapsed().as_secs_f64())],
    })
}

/// Write a bake's files, all or none (`lumo bake --target T`:
/// `write(encode(…)?)`).
pub fn write(e: Encoded) -> Result<Written, String> {
    let mut stages = e.stages;
    let t_write = web_time::Instant::now();
    let files = e.files.commit()?;
    stages.push(("write".into(), t_write.elapsed().as_secs_f64()));
    Ok(Written {
        files,
        lights: e.lights,
        lights_energy_fraction: e.lights_energy_fraction,
        stages,
    })
}
