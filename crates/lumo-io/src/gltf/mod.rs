//! glTF 2.0 models (`.gltf` with external or `data:` buffers, `.glb`) as
//! lumo geometry and materials: [`read_model`].
//!
//! The `gltf` crate parses and validates the JSON (every index refers to
//! something that exists); everything that reads bytes is lumo's own and
//! checked first — buffers against their declared lengths ([`buffers`]),
//! accessors against their views and semantics ([`accessor`]), images
//! against size limits before decoding ([`materials`]), the node graph
//! against cycles and depth ([`geometry`]) — so a broken or hostile file
//! is one line naming the file and the problem, never a panic or an
//! allocation of what a header claims.
//!
//! Extensions: lumo reads KHR_materials_clearcoat, KHR_materials_specular,
//! KHR_materials_ior, KHR_materials_emissive_strength and
//! KHR_texture_transform. A file that *requires* any other is refused
//! (naming it); one that merely *uses* another loads with a warning.

pub mod accessor;
pub mod buffers;
pub mod geometry;
pub mod materials;
pub mod write;

use crate::error::IoError;
use glam::Mat4;
use lumo_core::geometry::mesh::TriangleMesh;
use lumo_core::material::Material;
use std::path::Path;

pub use geometry::ModelCamera;

/// Largest model file accepted.
pub use crate::limits::MAX_INPUT_BYTES as MAX_MODEL_BYTES;

/// Extensions lumo reads (a file may require these).
pub const SUPPORTED_EXTENSIONS: [&str; 5] = materials::SUPPORTED_MATERIAL_EXTENSIONS;

/// A model in world space, ready to join a scene.
pub struct Model {
    /// Every triangle primitive, world space; `material` indexes `materials`.
    pub meshes: Vec<TriangleMesh>,
    /// The file's materials (named "name" or "material N"), plus glTF's
    /// default material when a primitive has none.
    pub materials: Vec<(String, Material)>,
    /// The first perspective camera of the scene, in world space.
    pub camera: Option<ModelCamera>,
    /// Lines the user should see (ignored extensions, skipped primitives).
    pub warnings: Vec<String>,
}

/// Whether `path` names a glTF model by its extension.
pub fn is_model_file(path: &Path) -> bool {
    crate::source::has_extension(path, &["gltf", "glb"])
}

/// Read the model at `path`, placed by `placement` (applied above the
/// file's own node transforms).
pub fn read_model(path: &Path, placement: Mat4) -> Result<Model, IoError> {
    read(path, placement).map_err(|e| IoError::new(path, e))
}

fn read(path: &Path, placement: Mat4) -> Result<Model, String> {
    if !path.exists() {
        return Err("no such file".into());
    }
    let bytes = buffers::read_limited(path, MAX_MODEL_BYTES).map_err(|e| {
        // read_limited names the path itself; the caller adds it again.
        e.split_once(": ").map_or(e.clone(), |(_, m)| m.to_string())
    })?;
    decode(&bytes, path.parent().unwrap_or(Path::new(".")), placement)
}

/// A model from the bytes of a `.gltf` or `.glb`; `base` is the folder its
/// relative URIs name files in. Errors are the message alone (no path).
pub fn decode_model(bytes: &[u8], base: &Path, placement: Mat4) -> Result<Model, String> {
    decode(bytes, base, placement)
}

fn decode(bytes: &[u8], base: &Path, placement: Mat4) -> Result<Model, String> {
    let invalid = |e: gltf::Error| format!("not a valid glTF file: {}", e.to_string().replace('\n', " "));
    // Parsed first, validated after lumo's own checks of what the gltf
    // crates' validation misses and then panics on (found by fuzz/ target
    // gltf): see [`validation_gaps`].
    let parsed = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    validation_gaps(parsed.document.as_json())?;
    let blob = parsed.blob;
    let doc = gltf::Document::from_json(parsed.document.into_json()).map_err(invalid)?;
    let mut warnings = Vec::new();
    for ext in doc.extensions_required() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            return Err(format!("requires the extension {ext}, which lumo does not support"));
        }
    }
    for ext in doc.extensions_used() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            warnings.push(format!("uses the extension {ext}, which lumo ignores"));
        }
    }
    let data = buffers::load(&doc, blob, base)?;
    let mut textures = materials::Textures::new(&doc, &data, base);
    let mut mats = Vec::new();
    let mut material_warnings = Vec::new();
    for m in doc.materials() {
        let mut warn = |w: String| {
            if !material_warnings.contains(&w) {
                material_warnings.push(w)
            }
        };
        let name = m
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {}", m.index().unwrap_or(0)));
        mats.push((name, materials::material(&m, &mut textures, &mut warn)?));
    }
    warnings.extend(material_warnings);
    // A normal map (the base's or the coat's) needs tangents: MikkTSpace
    // from its texture coordinates where the file has none.
    let tangent_sets: Vec<Option<u32>> = mats
        .iter()
        .map(|(_, m)| {
            m.textures
                .as_ref()
                .and_then(|t| t.normal.as_ref().or(t.clearcoat_normal.as_ref()).map(|s| s.tex_coord))
        })
        .collect();
    let needs_tangents = |material: Option<usize>| material.and_then(|i| tangent_sets.get(i).copied().flatten());
    let mut budget = textures.budget;
    let geo = geometry::load(&doc, &data, placement, &needs_tangents, &mut budget)?;
    warnings.extend(geo.warnings);
    let mut meshes = geo.meshes;
    if meshes.iter().any(|m| m.material == geometry::DEFAULT_MATERIAL) {
        let i = mats.len();
        mats.push(("default material".into(), materials::default_material()));
        for m in &mut meshes {
            if m.material == geometry::DEFAULT_MATERIAL {
                m.material = i;
            }
        }
    }
    if meshes.is_empty() {
        return Err("the scene has no triangles".into());
    }
    Ok(Model {
        meshes,
        materials: mats,
        camera: geo.camera,
        warnings,
    })
}

/// What gltf 1.4.1 / gltf-json 1.4.1 do not validate but index or unwrap:
/// a primitive's POSITION accessor (the validation hook itself indexes it,
/// gltf-json mesh.rs:151), and an image with neither a URI nor a buffer
/// view, or a buffer view without a MIME type (gltf image.rs:124-128; the
/// glTF spec requires one of the two, and the type with a view).
fn validation_gaps(root: &gltf::json::Root) -> Result<(), String> {
    for (i, image) in root.images.iter().enumerate() {
        match (&image.buffer_view, &image.uri, &image.mime_type) {
            (Some(_), None, Some(_)) | (None, Some(_), _) => {}
            (Some(_), None, None) => {
                return Err(format!(
                    "not a valid glTF file: image {i} has a buffer view but no mimeType"
                ))
            }
            _ => {
                return Err(format!(
                    "not a valid glTF file: image {i} needs exactly one of uri and bufferView"
                ))
            }
        }
    }
    let positions = gltf::json::validation::Checked::Valid(gltf::Semantic::Positions);
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(i) = prim.attributes.get(&positions) {
                if i.value() >= root.accessors.len() {
                    return Err(format!(
                        "not a valid glTF file: mesh {m} primitive {p}: POSITION accessor {} does not exist",
                        i.value()
                    ));
                }
            }
        }
    }
    Ok(())
}
