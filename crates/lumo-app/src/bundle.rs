//! The IBL bundle `lumo bake` writes, one layout for every front end:
//!
//! - `NAME.ktx2` — the GGX-prefiltered cube, all mips, with lumo's
//!   metadata (the roughness of every mip, the mapping, the filter);
//! - `NAME.sh.json` — nine SH coefficients of the radiance and of E/π;
//! - `NAME.dfg.exr` — the split sum's DFG table (scale, bias, Disney diffuse);
//! - `NAME.irradiance.ktx2` — E/π by cosine convolution (optional);
//! - `NAME.lights.json`, `NAME.lights.gltf` — the bright sources (a sun,
//!   softboxes) extracted from the map as cap lights, which the cube and
//!   the SH no longer hold (lumo_io::lights_json; empty with `--no-extract`);
//! - `NAME.mM.fF.exr` — every face of every mip, for inspection (optional).
//!
//! The files are encoded in memory first ([`IblBundle::encode`]: a page
//! downloads them as they are) and written as one set, each atomically
//! (temporary name + rename): a failure leaves no partial file under a
//! final name, and none of the set.

use crate::target::files::FileSet;
use lumo_core::bake::dfg::DfgLut;
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::sh::Sh9;
use lumo_core::environment::cube::CubeMap;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_io::ktx2::{self, Ktx2Encoding};
use std::path::{Path, PathBuf};

/// `NAME.ktx2` → `NAME{suffix}` beside it.
pub fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("ibl");
    out.with_file_name(format!("{stem}{suffix}"))
}

/// The files of a bundle whose cube is `specular`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BundlePaths {
    pub specular: PathBuf,
    pub sh: PathBuf,
    pub dfg: PathBuf,
    pub irradiance: PathBuf,
    /// The extracted bright sources: lumo's JSON, and glTF KHR_lights_punctual.
    pub lights: PathBuf,
    pub lights_gltf: PathBuf,
}

impl BundlePaths {
    pub fn of(specular: &Path) -> BundlePaths {
        BundlePaths {
            specular: specular.to_path_buf(),
            sh: sibling(specular, ".sh.json"),
            dfg: sibling(specular, ".dfg.exr"),
            irradiance: sibling(specular, ".irradiance.ktx2"),
            lights: sibling(specular, ".lights.json"),
            lights_gltf: sibling(specular, ".lights.gltf"),
        }
    }

    /// The inspection image of face `face` of mip `mip`.
    pub fn face(&self, mip: usize, face: usize) -> PathBuf {
        sibling(&self.specular, &format!(".m{mip}.f{face}.exr"))
    }
}

/// What a bundle holds.
pub struct IblBundle<'a> {
    pub specular: &'a CubeMap,
    pub mapping: &'a RoughnessMapping,
    pub irradiance_sh: &'a Sh9,
    pub dfg: &'a DfgLut,
    pub irradiance_cube: Option<&'a CubeMap>,
    /// Texel format and supercompression of the KTX2 files.
    pub format: Ktx2Encoding,
    /// Also every face of every mip as an EXR.
    pub faces: bool,
    /// The bright sources extracted from the map (not in `specular` nor
    /// `irradiance_sh`), and their share of its energy. Written even when
    /// empty, so that a re-bake with `--no-extract` leaves no stale lights.
    pub lights: &'a [lumo_core::estimate::caps::CapLight],
    pub lights_energy_fraction: f32,
}

impl<'a> IblBundle<'a> {
    /// The bundle of a finished bake, its cubes in `format`.
    pub fn of(baked: &'a crate::bake::Baked, format: Ktx2Encoding, faces: bool) -> Self {
        IblBundle {
            specular: &baked.specular,
            mapping: &baked.mapping,
            irradiance_sh: &baked.irradiance_sh,
            dfg: &baked.dfg,
            irradiance_cube: baked.irradiance_cube.as_ref(),
            format,
            faces,
            lights: &baked.lights,
            lights_energy_fraction: baked.lights_energy_fraction,
        }
    }

    /// The files [`Self::write`] writes to `paths` (inspection faces aside).
    pub fn files(&self, paths: &BundlePaths) -> Vec<PathBuf> {
        let mut files = vec![
            paths.specular.clone(),
            paths.sh.clone(),
            paths.dfg.clone(),
            paths.lights.clone(),
            paths.lights_gltf.clone(),
        ];
        if self.irradiance_cube.is_some() {
            files.push(paths.irradiance.clone());
        }
        files
    }

    /// The perceptual roughness of every mip of the chain.
    pub fn mip_roughness(&self) -> Vec<f32> {
        let m = self.specular.mip_count();
        (0..m).map(|i| self.mapping.roughness(i, m)).collect()
    }

    /// Every file of the bundle at `paths`, encoded in memory (nothing is
    /// written until the set is committed).
    pub fn encode(&self, paths: &BundlePaths) -> Result<FileSet, String> {
        let mut files = FileSet::default();
        let mip_roughness = self.mip_roughness();
        let meta = ktx2::chain_metadata(self.mapping, &mip_roughness);
        let meta: Vec<(&str, &str)> = meta.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let cube = |c: &CubeMap, meta: &[(&str, &str)], path: &Path| {
            ktx2::encode_ktx2_cube(c, self.format, meta).map_err(|e| e.with_path(path).to_string())
        };
        files.add(paths.specular.clone(), cube(self.specular, &meta, &paths.specular)?);
        if let Some(c) = self.irradiance_cube {
            let meta = [(ktx2::KEY_IRRADIANCE, ktx2::IRRADIANCE_DESCRIPTION)];
            files.add(paths.irradiance.clone(), cube(c, &meta, &paths.irradiance)?);
        }
        let sentence = ktx2::mapping_sentence(self.mapping, mip_roughness.len());
        files.add(
            paths.sh.clone(),
            lumo_io::sh_json::encode_sh_json(self.irradiance_sh, &sentence, &mip_roughness).into_bytes(),
        );
        let lut = &self.dfg;
        let lut_img = Image::from_pixels(
            lut.size,
            lut.size,
            lut.data.iter().map(|t| Vec3::new(t[0], t[1], t[2])).collect(),
        )
        .ok_or("DFG table size mismatch")?;
        let exr = |img: &Image, path: &Path| lumo_io::exr::encode_exr(img).map_err(|e| e.with_path(path).to_string());
        files.add(paths.dfg.clone(), exr(&lut_img, &paths.dfg)?);
        files.add(
            paths.lights.clone(),
            lumo_io::lights_json::encode_lights_json(self.lights, self.lights_energy_fraction).into_bytes(),
        );
        files.add(
            paths.lights_gltf.clone(),
            lumo_io::lights_json::encode_lights_gltf(self.lights).into_bytes(),
        );
        if self.faces {
            for (m, level) in self.specular.levels.iter().enumerate() {
                for (f, face) in level.faces.iter().enumerate() {
                    let img = Image::from_pixels(level.size, level.size, face.clone()).ok_or("face size mismatch")?;
                    let path = paths.face(m, f);
                    let bytes = exr(&img, &path)?;
                    files.add(path, bytes);
                }
            }
        }
        Ok(files)
    }

    /// Write every file of the bundle, all or none ([`FileSet::commit`]).
    pub fn write(&self, paths: &BundlePaths) -> Result<(), String> {
        self.encode(paths)?.commit().map(|_| ())
    }
}
