//! TOML scene files → [`lumo_core::scene::Scene`].
//!
//! ```toml
//! brdf = "cook-torrance"            # optional: cook-torrance | ue4 | frostbite | tri-ace
//! [camera]
//! position = [0, 0, 8]
//! target = [0, 0, 0]
//! up = [0, 1, 0]
//! vfov = 30                         # degrees, vertical
//! aperture = 16                     # optional physical camera for PNG exposure:
//! shutter = 0.01                    #   f-number, seconds, ISO → EV100 (all three or none)
//! iso = 100
//! focal_length = 50                 # optional depth of field: mm, with aperture as f-number
//! focus_distance = 8                # m (scene units are metres)
//! [image]
//! width = 800
//! height = 600
//! [environment]
//! file = "studio.exr"               # or builtin = "sky" | "white" | "axes"
//! rotation = 90                     # degrees about +Y
//! intensity = 1.0
//! [[sphere]]
//! center = [0, 0, 0]
//! radius = 1
//! material = "coated"               # a [materials.NAME] or a preset name
//! [materials.coated]
//! preset = "red-plastic"            # optional starting point
//! base_color = [0.8, 0.1, 0.1]
//! metallic = 0.0
//! roughness = 0.3                   # or alpha = 0.09 (alpha = roughness²)
//! f0 = 0.04                         # or [r, g, b]
//! specular = 1.0
//! shadowing = "smith-correlated"
//! roughness_mask = "stripes:8"      # stripes[:N] | checker[:N] | gradient | a PNG path
//! clearcoat = 1.0
//! clearcoat_f0 = 0.04
//! clearcoat_white = 0.5
//! clearcoat_mask = "mask.png"
//! [[light]]
//! type = "directional"              # directional | point | spot
//! direction = [0, -1, -1]           # the way the light travels
//! color = [1, 0.95, 0.9]            # relative colour (default white)
//! irradiance = 3.0                  # W/m² per unit colour, or illuminance = 100000 (lux)
//! [[model]]                          # a glTF model (.gltf or .glb)
//! file = "models/helmet.glb"
//! translation = [0, 1, 0]
//! rotation = [0, 90, 0]             # degrees, applied X, then Y, then Z
//! scale = 2                         # or [sx, sy, sz]
//! [[light]]
//! type = "spot"
//! position = [0, 4, 4]
//! direction = [0, -1, -1]
//! flux = 100                        # W, or lumens = …, intensity = … (W/sr), candela = …
//! inner_angle = 20                  # half-angles, degrees
//! outer_angle = 30
//! ```
//!
//! `[environment] nits = N` (instead of `intensity`) says that a pixel value
//! of 1 means N cd/m² of luminance: intensity = N / 683.
//!
//! `[camera]` may be left out when the scene places a model: the first
//! model's own perspective camera is used, else one that frames the whole
//! scene's bounding sphere from +Z with a vertical field of view of 40°.
//!
//! Paths resolve against the scene file's folder. Unknown keys are errors.

mod lights;
mod materials;
pub mod models;

use crate::error::IoError;
use lights::{build_light, LightFile};
use lumo_core::brdf::BrdfModel;
use lumo_core::camera::{Camera, ThinLens};
use lumo_core::glam::Vec3;
use lumo_core::material::{Material, Preset};
use lumo_core::scene::{EnvSource, EnvironmentSpec, Scene, Sphere};
use lumo_core::sensor::PhysicalCamera;
use materials::{build_material, MaterialFile};
use models::ModelFile;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Largest image side a scene may ask for.
pub use crate::limits::MAX_RENDER_SIDE as MAX_IMAGE_SIDE;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    brdf: Option<String>,
    camera: Option<CameraFile>,
    image: Option<ImageFile>,
    environment: Option<EnvironmentFile>,
    #[serde(default)]
    sphere: Vec<SphereFile>,
    #[serde(default)]
    materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    light: Vec<LightFile>,
    #[serde(default)]
    model: Vec<ModelFile>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    position: [f32; 3],
    target: [f32; 3],
    up: Option<[f32; 3]>,
    vfov: Option<f32>,
    /// f-number N.
    aperture: Option<f32>,
    /// Shutter time, seconds.
    shutter: Option<f32>,
    iso: Option<f32>,
    /// Thin-lens depth of field: focal length (mm) and focus distance (m),
    /// with `aperture` as the f-number.
    focal_length: Option<f32>,
    focus_distance: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageFile {
    width: usize,
    height: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentFile {
    file: Option<String>,
    builtin: Option<String>,
    rotation: Option<f32>,
    intensity: Option<f32>,
    /// Luminance (cd/m²) that a pixel value of 1 means: intensity = nits / 683.
    nits: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFile {
    center: [f32; 3],
    radius: f32,
    material: String,
}

#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum ScalarOrRgb {
    Scalar(f32),
    Rgb([f32; 3]),
}

impl ScalarOrRgb {
    pub(super) fn rgb(&self) -> Vec3 {
        match *self {
            ScalarOrRgb::Scalar(s) => Vec3::splat(s),
            ScalarOrRgb::Rgb(c) => Vec3::from(c),
        }
    }
}

/// Line (1-based) of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Read and parse a scene file.
pub fn read_scene(path: &Path) -> Result<Scene, IoError> {
    read_scene_warned(path).map(|(s, _)| s)
}

/// [`read_scene`], with the warnings of the models it places (extensions
/// ignored, primitives skipped), one line each.
pub fn read_scene_warned(path: &Path) -> Result<(Scene, Vec<String>), IoError> {
    if let Ok(meta) = std::fs::metadata(path) {
        let max = crate::limits::MAX_TEXT_BYTES;
        if meta.is_file() && meta.len() > max {
            return Err(IoError::new(
                path,
                format!("{} bytes, more than the {max} a scene file may have", meta.len()),
            ));
        }
    }
    let text = std::fs::read_to_string(path).map_err(|e| IoError::from_io(path, "read", &e))?;
    parse_scene_warned(&text, path)
}

/// Parse scene text; `path` names the file in errors and anchors relative paths.
pub fn parse_scene(text: &str, path: &Path) -> Result<Scene, IoError> {
    parse_scene_warned(text, path).map(|(s, _)| s)
}

pub(super) fn finite3(path: &Path, what: &str, v: [f32; 3]) -> Result<Vec3, IoError> {
    let v = Vec3::from(v);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(IoError::new(path, format!("{what} is not finite")))
    }
}

fn parse_scene_warned(text: &str, path: &Path) -> Result<(Scene, Vec<String>), IoError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let msg = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => IoError::new(path, format!("line {}: {msg}", line_of(text, span.start))),
            None => IoError::new(path, msg),
        }
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let resolve = |p: &str| -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        }
    };

    let brdf = match &file.brdf {
        Some(b) => b.parse::<BrdfModel>().map_err(|e| IoError::new(path, e))?,
        None => BrdfModel::CookTorrance,
    };
    let explicit_camera = match &file.camera {
        Some(c) => {
            let camera = Camera {
                position: finite3(path, "camera.position", c.position)?,
                target: finite3(path, "camera.target", c.target)?,
                up: finite3(path, "camera.up", c.up.unwrap_or([0.0, 1.0, 0.0]))?,
                vfov_deg: c.vfov.unwrap_or(40.0),
            };
            camera.validate().map_err(|e| IoError::new(path, e))?;
            Some(camera)
        }
        None => None,
    };
    let (width, height) = match &file.image {
        Some(i) => (i.width, i.height),
        None => (800, 600),
    };
    check_image_size(width, height).map_err(|e| IoError::new(path, e))?;

    let environment = match &file.environment {
        None => EnvironmentSpec::default(),
        Some(e) => {
            let source = match (&e.file, &e.builtin) {
                (Some(_), Some(_)) => {
                    return Err(IoError::new(path, "environment has both file and builtin; give one"))
                }
                (Some(f), None) => EnvSource::File(resolve(f)),
                (None, Some(b)) => crate::source::builtin_environment(b)
                    .map_err(|e| IoError::new(path, format!("environment: {e}")))?,
                (None, None) => EnvSource::Builtin("sky".into()),
            };
            let intensity = match (e.intensity, e.nits) {
                (Some(_), Some(_)) => return Err(IoError::new(path, "environment: give intensity or nits, not both")),
                (Some(i), None) => i,
                (None, Some(n)) => n / lumo_core::units::LUMINOUS_EFFICACY,
                (None, None) => 1.0,
            };
            if !(intensity.is_finite() && intensity >= 0.0) {
                return Err(IoError::new(
                    path,
                    format!("environment.intensity = {intensity} must be finite and >= 0"),
                ));
            }
            let rotation_deg = e.rotation.unwrap_or(0.0);
            if !rotation_deg.is_finite() {
                return Err(IoError::new(path, "environment.rotation is not finite"));
            }
            EnvironmentSpec {
                source,
                rotation_deg,
                intensity,
            }
        }
    };

    let mut materials: Vec<(String, Material)> = Vec::new();
    for (name, m) in &file.materials {
        materials.push((name.clone(), build_material(path, &base, name, m)?));
    }
    let mut spheres = Vec::new();
    for (i, s) in file.sphere.iter().enumerate() {
        let center = finite3(path, &format!("sphere {} center", i + 1), s.center)?;
        if !(s.radius.is_finite() && s.radius > 0.0) {
            return Err(IoError::new(
                path,
                format!("sphere {} radius {} must be > 0", i + 1, s.radius),
            ));
        }
        let material = match materials.iter().position(|(n, _)| n == &s.material) {
            Some(idx) => idx,
            None => match Preset::from_name(&s.material) {
                Some(p) => {
                    materials.push((s.material.clone(), p.material(0.5)));
                    materials.len() - 1
                }
                None => {
                    return Err(IoError::new(
                        path,
                        format!(
                            "sphere {} uses unknown material '{}' (not in [materials] nor a preset)",
                            i + 1,
                            s.material
                        ),
                    ))
                }
            },
        };
        spheres.push(Sphere {
            center,
            radius: s.radius,
            material,
        });
    }
    let no_camera = CameraFile::default();
    let cam = file.camera.as_ref().unwrap_or(&no_camera);
    let dof = cam.focal_length.is_some() || cam.focus_distance.is_some();
    let sensor = match (cam.aperture, cam.shutter, cam.iso) {
        (None, None, None) => None,
        (Some(_), None, None) if dof => None,
        (Some(n), Some(t), Some(s)) => {
            Some(PhysicalCamera::new(n, t, s).map_err(|e| IoError::new(path, format!("camera: {e}")))?)
        }
        _ => {
            return Err(IoError::new(
                path,
                "camera: give all of aperture, shutter and iso (exposure), \
                 or aperture with focal_length and focus_distance (depth of field)",
            ))
        }
    };
    let lens = match (cam.focal_length, cam.focus_distance) {
        (None, None) => None,
        (Some(f), Some(d)) => {
            let n = cam
                .aperture
                .ok_or_else(|| IoError::new(path, "camera: depth of field needs aperture (f-number)"))?;
            Some(ThinLens::new(f, n, d).map_err(|e| IoError::new(path, format!("camera: {e}")))?)
        }
        _ => {
            return Err(IoError::new(
                path,
                "camera: depth of field needs both focal_length and focus_distance",
            ))
        }
    };
    let mut lights = Vec::new();
    for (i, l) in file.light.iter().enumerate() {
        lights.push(build_light(path, i + 1, l)?);
    }
    let mut scene = Scene {
        camera: explicit_camera.unwrap_or(Camera {
            position: Vec3::new(0.0, 0.0, 8.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 40.0,
        }),
        width,
        height,
        environment,
        spheres,
        materials,
        brdf,
        lights,
        sensor,
        lens,
        meshes: Vec::new(),
    };
    let mut warnings = Vec::new();
    let mut model_camera = None;
    for (i, m) in file.model.iter().enumerate() {
        let transform = models::placement(path, i + 1, m)?;
        let model = models::load(&resolve(&m.file), transform)?;
        let name = Path::new(&m.file).display().to_string();
        warnings.extend(model.warnings.iter().map(|w| format!("{name}: {w}")));
        if model_camera.is_none() {
            model_camera = model.camera;
        }
        models::add_model(&mut scene, model);
    }
    if explicit_camera.is_none() {
        scene.camera = match (&model_camera, scene.bounds()) {
            (Some(c), _) => models::model_camera(c),
            (None, Some(b)) => models::framing_camera(b),
            (None, None) => return Err(IoError::new(path, "no [camera], and nothing in the scene to frame")),
        };
        scene
            .camera
            .validate()
            .map_err(|e| IoError::new(path, format!("camera: {e}")))?;
    }
    Ok((scene, warnings))
}

/// A glTF model on its own as a scene: the model at the origin under the
/// built-in sky, its own camera (or one that frames it from +Z, vfov 40°),
/// 800 pixels wide at the camera's aspect (800 × 600 without one). Also
/// the model's warnings.
pub fn model_scene(path: &Path) -> Result<(Scene, Vec<String>), IoError> {
    let model = models::load(path, lumo_core::glam::Mat4::IDENTITY)?;
    scene_of_model(model, path)
}

/// [`model_scene`] of a `.gltf`/`.glb` file's bytes already in memory (a
/// file a browser page was given), named `name` in errors. A `.gltf` whose
/// buffers or images are separate files cannot be resolved from its bytes
/// alone: a `.glb`, or a `.gltf` with data URIs.
pub fn model_scene_from_bytes(bytes: &[u8], name: &Path) -> Result<(Scene, Vec<String>), IoError> {
    if bytes.len() as u64 > crate::gltf::MAX_MODEL_BYTES {
        return Err(IoError::new(name, "the model is larger than lumo reads"));
    }
    let model = crate::gltf::decode_model(bytes, Path::new(""), lumo_core::glam::Mat4::IDENTITY)
        .map_err(|e| IoError::new(name, e))?;
    scene_of_model(model, name)
}

fn scene_of_model(model: crate::gltf::Model, path: &Path) -> Result<(Scene, Vec<String>), IoError> {
    let warnings = model.warnings.clone();
    let mut scene = Scene::builtin("spheres").ok_or_else(|| IoError::new(path, "no built-in scene"))?;
    scene.spheres.clear();
    scene.materials.clear();
    scene.width = 800;
    scene.height = 600;
    if let Some(aspect) = model
        .camera
        .and_then(|c| c.aspect)
        .filter(|a| a.is_finite() && *a > 0.05 && *a < 20.0)
    {
        scene.height = ((800.0 / aspect).round() as usize).clamp(1, MAX_IMAGE_SIDE);
    }
    let camera = model.camera;
    models::add_model(&mut scene, model);
    scene.camera = match (&camera, scene.bounds()) {
        (Some(c), _) => models::model_camera(c),
        (None, Some(b)) => models::framing_camera(b),
        (None, None) => return Err(IoError::new(path, "the model has no geometry")),
    };
    scene
        .camera
        .validate()
        .map_err(|e| IoError::new(path, format!("camera: {e}")))?;
    Ok((scene, warnings))
}

/// Image sizes lumo accepts: 1..=16384 per side.
pub fn check_image_size(width: usize, height: usize) -> Result<(), String> {
    if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        Err(format!(
            "image size {width}x{height} outside 1..{MAX_IMAGE_SIDE} per side"
        ))
    } else {
        Ok(())
    }
}
