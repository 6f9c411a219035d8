//! glTF materials as lumo materials (glTF 2.0 §3.9 and the extensions lumo
//! reads), and their textures decoded once each.
//!
//! - pbrMetallicRoughness: factors × textures (base colour sRGB-decoded;
//!   metallicRoughness G = perceptual roughness, B = metallic, linear);
//! - normalTexture (scale), occlusionTexture (strength), emissive (sRGB,
//!   × KHR_materials_emissive_strength), alphaMode / alphaCutoff,
//!   doubleSided;
//! - KHR_materials_ior: the dielectric F0 = ((ior − 1)/(ior + 1))²;
//! - KHR_materials_specular: specularFactor × texture A is lumo's
//!   `specular` strength, specularColorFactor × texture (sRGB) scales F0;
//! - KHR_materials_clearcoat onto lumo's coat (F0 0.04 as glTF's IOR 1.5):
//!   factor × texture R, roughness × texture G, the coat's normal map;
//! - KHR_texture_transform on every texture slot.
//!
//! glTF's BRDF is GGX with the height-correlated Smith term (its V_GGX):
//! every glTF material shades with `Shadowing::SmithCorrelated` whatever
//! the scene's `--brdf` model picks for lumo's own materials. Samplers'
//! filters are not read: lumo filters every texture trilinearly (the
//! footprint's mip), as a GPU's default does; their wrap modes are.

use super::buffers::{decode_data_uri, read_limited, uri_path};
use crate::limits::{Budget, TEXTURE_TEXEL_BYTES};
use glam::{Vec2, Vec3, Vec4};
use lumo_core::brdf::Shadowing;
use lumo_core::color::srgb_decode;
use lumo_core::material::textures::{MaterialTextures, TextureSlot, UvTransform};
use lumo_core::material::{AlphaMode, Material};
use lumo_core::texture::{Texture, Wrap};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

pub use crate::limits::MAX_MODEL_TEXELS as MAX_TEXTURE_TEXELS;
/// Largest texture side, and most texels over all of a model's textures.
pub use crate::limits::MAX_TEXTURE_SIDE;

/// Material extensions lumo reads.
pub const SUPPORTED_MATERIAL_EXTENSIONS: [&str; 5] = [
    "KHR_materials_clearcoat",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
];

#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase")]
struct ClearcoatJson {
    #[serde(default)]
    clearcoat_factor: f32,
    #[serde(default)]
    clearcoat_roughness_factor: f32,
    clearcoat_texture: Option<TextureInfoJson>,
    clearcoat_roughness_texture: Option<TextureInfoJson>,
    clearcoat_normal_texture: Option<TextureInfoJson>,
}

#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct TextureInfoJson {
    index: usize,
    #[serde(default)]
    tex_coord: u32,
    #[serde(default = "one")]
    scale: f32,
    extensions: Option<serde_json::Value>,
}

fn one() -> f32 {
    1.0
}

/// Decodes images once per (image, colour space, wrap modes).
pub struct Textures<'a> {
    doc: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    base: &'a Path,
    cache: HashMap<(usize, bool, Wrap, Wrap), Arc<Texture>>,
    texels: u64,
    /// The model's memory budget (textures first, then the geometry).
    pub budget: Budget,
}

fn wrap(m: gltf::texture::WrappingMode) -> Wrap {
    match m {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    }
}

impl<'a> Textures<'a> {
    pub fn new(doc: &'a gltf::Document, buffers: &'a [Vec<u8>], base: &'a Path) -> Textures<'a> {
        Textures {
            doc,
            buffers,
            base,
            cache: HashMap::new(),
            texels: 0,
            budget: Budget::default(),
        }
    }

    /// The bytes of image `index` (a buffer view or a URI).
    fn image_bytes(&self, image: &gltf::Image) -> Result<Vec<u8>, String> {
        let name = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = self
                    .buffers
                    .get(view.buffer().index())
                    .ok_or_else(|| format!("{name}: its buffer is missing"))?;
                let end = view
                    .offset()
                    .checked_add(view.length())
                    .filter(|&e| e <= buffer.len())
                    .ok_or_else(|| format!("{name}: buffer view {} runs past its buffer", view.index()))?;
                Ok(buffer[view.offset()..end].to_vec())
            }
            gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                decode_data_uri(uri).map_err(|e| format!("{name}: {e}"))
            }
            gltf::image::Source::Uri { uri, .. } => {
                let path = uri_path(uri, self.base).map_err(|e| format!("{name}: {e}"))?;
                read_limited(&path, super::buffers::MAX_BUFFER_BYTES).map_err(|e| format!("{name}: {e}"))
            }
        }
    }

    /// Texture `index` decoded (sRGB-decoded when `srgb`), with its mips.
    pub fn get(&mut self, index: usize, srgb: bool) -> Result<Arc<Texture>, String> {
        let t = self
            .doc
            .textures()
            .nth(index)
            .ok_or_else(|| format!("texture {index} does not exist"))?;
        let image = t.source();
        let sampler = t.sampler();
        let key = (image.index(), srgb, wrap(sampler.wrap_s()), wrap(sampler.wrap_t()));
        if let Some(tex) = self.cache.get(&key) {
            return Ok(tex.clone());
        }
        let bytes = self.image_bytes(&image)?;
        // The size from the header, charged before the pixels are decoded.
        let (w, h) = image_dimensions(&bytes).map_err(|e| format!("image {}: {e}", image.index()))?;
        let n = w as u64 * h as u64;
        self.texels += n;
        if self.texels > MAX_TEXTURE_TEXELS {
            return Err(format!("the textures hold more than {MAX_TEXTURE_TEXELS} texels"));
        }
        // The decoder's own RGBA8/16 image lives beside the texels while
        // they are converted.
        self.budget.charge(
            n * (TEXTURE_TEXEL_BYTES + 8),
            &format!("image {} ({w}x{h})", image.index()),
        )?;
        let (w, h, texels) = decode_image(&bytes, srgb).map_err(|e| format!("image {}: {e}", image.index()))?;
        let tex = Arc::new(
            Texture::new(w as usize, h as usize, texels, key.2, key.3)
                .ok_or_else(|| format!("image {}: empty", image.index()))?,
        );
        self.cache.insert(key, tex.clone());
        Ok(tex)
    }

    /// A texture slot from a glTF texture reference.
    fn slot(
        &mut self,
        index: usize,
        tex_coord: u32,
        transform: Option<UvTransform>,
        tex_coord_override: Option<u32>,
        scale: f32,
        srgb: bool,
    ) -> Result<TextureSlot, String> {
        let tex_coord = tex_coord_override.unwrap_or(tex_coord);
        if tex_coord > 1 {
            return Err(format!("TEXCOORD_{tex_coord} (lumo reads sets 0 and 1)"));
        }
        Ok(TextureSlot {
            texture: self.get(index, srgb)?,
            tex_coord,
            transform: transform.unwrap_or_default(),
            scale,
        })
    }

    fn info(&mut self, info: Option<gltf::texture::Info>, srgb: bool) -> Result<Option<TextureSlot>, String> {
        let Some(info) = info else { return Ok(None) };
        let (t, o) = transform_of(info.texture_transform());
        self.slot(info.texture().index(), info.tex_coord(), t, o, 1.0, srgb)
            .map(Some)
    }

    fn json_info(&mut self, info: &Option<TextureInfoJson>, srgb: bool) -> Result<Option<TextureSlot>, String> {
        let Some(info) = info else { return Ok(None) };
        let (t, o) = json_transform(info.extensions.as_ref().and_then(|e| e.get("KHR_texture_transform")));
        self.slot(info.index, info.tex_coord, t, o, info.scale, srgb).map(Some)
    }
}

/// KHR_texture_transform from its JSON (normal and occlusion textures, and
/// the clear coat's, whose infos the `gltf` crate does not type).
fn json_transform(v: Option<&serde_json::Value>) -> (Option<UvTransform>, Option<u32>) {
    let Some(v) = v else { return (None, None) };
    let get2 = |k: &str, d: [f32; 2]| -> [f32; 2] {
        v.get(k)
            .and_then(|a| serde_json::from_value::<[f32; 2]>(a.clone()).ok())
            .unwrap_or(d)
    };
    let rotation = v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32;
    let tex_coord = v
        .get("texCoord")
        .and_then(|r| r.as_u64())
        .map(|x| x.min(u32::MAX as u64) as u32);
    (
        Some(UvTransform {
            offset: Vec2::from_array(get2("offset", [0.0, 0.0])),
            rotation,
            scale: Vec2::from_array(get2("scale", [1.0, 1.0])),
        }),
        tex_coord,
    )
}

fn transform_of(t: Option<gltf::texture::TextureTransform>) -> (Option<UvTransform>, Option<u32>) {
    match t {
        Some(t) => (
            Some(UvTransform {
                offset: Vec2::from_array(t.offset()),
                rotation: t.rotation(),
                scale: Vec2::from_array(t.scale()),
            }),
            t.tex_coord(),
        ),
        None => (None, None),
    }
}

/// A PNG's or JPEG's size from its header, nothing decoded.
pub fn image_dimensions(bytes: &[u8]) -> Result<(u32, u32), String> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read: {e}"))?;
    if !matches!(
        reader.format(),
        Some(image::ImageFormat::Png) | Some(image::ImageFormat::Jpeg)
    ) {
        return Err("not a PNG or JPEG image (the formats glTF core allows)".into());
    }
    crate::png::check_chunks(bytes)?;
    let (w, h) = reader.into_dimensions().map_err(|e| format!("cannot decode: {e}"))?;
    if w == 0 || h == 0 || w > MAX_TEXTURE_SIDE || h > MAX_TEXTURE_SIDE {
        return Err(format!("{w}x{h} is outside 1..={MAX_TEXTURE_SIDE} per side"));
    }
    Ok((w, h))
}

/// Decode a PNG or JPEG into linear RGBA texels (sRGB-decoded when `srgb`;
/// alpha always linear), its size checked before its pixels are decoded.
pub fn decode_image(bytes: &[u8], srgb: bool) -> Result<(u32, u32, Vec<Vec4>), String> {
    // The format, the size and the chunks checked first.
    image_dimensions(bytes)?;
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read: {e}"))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(1 << 31);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| format!("cannot decode: {e}"))?;
    let (w, h) = (img.width(), img.height());
    let sixteen = matches!(
        img,
        image::DynamicImage::ImageLuma16(_)
            | image::DynamicImage::ImageLumaA16(_)
            | image::DynamicImage::ImageRgb16(_)
            | image::DynamicImage::ImageRgba16(_)
    );
    let texels = if sixteen {
        img.to_rgba16()
            .pixels()
            .map(|p| texel(p.0.map(|v| v as f32 / 65535.0), srgb))
            .collect()
    } else {
        // 8 bits: one table of the 256 decoded values.
        let lut: Vec<f32> = (0..256)
            .map(|i| {
                let x = i as f32 / 255.0;
                if srgb {
                    srgb_decode(x)
                } else {
                    x
                }
            })
            .collect();
        img.to_rgba8()
            .pixels()
            .map(|p| {
                Vec4::new(
                    lut[p.0[0] as usize],
                    lut[p.0[1] as usize],
                    lut[p.0[2] as usize],
                    p.0[3] as f32 / 255.0,
                )
            })
            .collect()
    };
    Ok((w, h, texels))
}

fn texel(c: [f32; 4], srgb: bool) -> Vec4 {
    let d = |x: f32| if srgb { srgb_decode(x) } else { x };
    Vec4::new(d(c[0]), d(c[1]), d(c[2]), c[3])
}

/// glTF's default material (a primitive without one): white, metallic 1,
/// roughness 1, single-sided.
pub fn default_material() -> Material {
    Material {
        base_color: Vec3::ONE,
        metallic: 1.0,
        roughness: 1.0,
        shadowing: Some(Shadowing::SmithCorrelated),
        clearcoat_white: 0.0,
        double_sided: false,
        ..Material::default()
    }
}

/// The lumo material of glTF material `m`; `warn` hears of extensions
/// lumo does not read.
pub fn material(m: &gltf::Material, textures: &mut Textures, warn: &mut dyn FnMut(String)) -> Result<Material, String> {
    let what = format!(
        "material {}",
        m.index().map_or("default".to_string(), |i| i.to_string())
    );
    let err = |e: String| format!("{what}: {e}");
    let pbr = m.pbr_metallic_roughness();
    let bc = pbr.base_color_factor();
    let ior = m.ior().unwrap_or(1.5);
    if !(ior.is_finite() && ior >= 1.0) {
        return Err(err(format!("ior {ior} (glTF requires ≥ 1)")));
    }
    let f0_ior = ((ior - 1.0) / (ior + 1.0)).powi(2);
    let mut mat = Material {
        base_color: Vec3::new(bc[0], bc[1], bc[2]),
        alpha: bc[3],
        metallic: pbr.metallic_factor(),
        roughness: pbr.roughness_factor(),
        f0: Vec3::splat(f0_ior),
        specular: 1.0,
        shadowing: Some(Shadowing::SmithCorrelated),
        clearcoat: 0.0,
        clearcoat_white: 0.0,
        emission: Vec3::from_array(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0),
        alpha_mode: match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: m.alpha_cutoff().unwrap_or(0.5),
            },
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        double_sided: m.double_sided(),
        ..Material::default()
    };
    let mut t = MaterialTextures {
        base_color: textures.info(pbr.base_color_texture(), true).map_err(err)?,
        metallic_roughness: textures.info(pbr.metallic_roughness_texture(), false).map_err(err)?,
        emissive: textures.info(m.emissive_texture(), true).map_err(err)?,
        ..Default::default()
    };
    if let Some(n) = m.normal_texture() {
        let (tr, o) = json_transform(n.extension_value("KHR_texture_transform"));
        t.normal = Some(
            textures
                .slot(n.texture().index(), n.tex_coord(), tr, o, n.scale(), false)
                .map_err(err)?,
        );
    }
    if let Some(n) = m.occlusion_texture() {
        let (tr, o) = json_transform(n.extension_value("KHR_texture_transform"));
        t.occlusion = Some(
            textures
                .slot(n.texture().index(), n.tex_coord(), tr, o, n.strength(), false)
                .map_err(err)?,
        );
    }
    if let Some(s) = m.specular() {
        mat.specular = s.specular_factor();
        mat.f0 = (mat.f0 * Vec3::from_array(s.specular_color_factor())).min(Vec3::ONE);
        t.specular = textures.info(s.specular_texture(), false).map_err(err)?;
        t.specular_color = textures.info(s.specular_color_texture(), true).map_err(err)?;
    }
    if let Some(v) = m.extension_value("KHR_materials_clearcoat") {
        let cc: ClearcoatJson =
            serde_json::from_value(v.clone()).map_err(|e| err(format!("KHR_materials_clearcoat: {e}")))?;
        mat.clearcoat = cc.clearcoat_factor;
        mat.clearcoat_roughness = cc.clearcoat_roughness_factor;
        t.clearcoat = textures.json_info(&cc.clearcoat_texture, false).map_err(err)?;
        t.clearcoat_roughness = textures
            .json_info(&cc.clearcoat_roughness_texture, false)
            .map_err(err)?;
        t.clearcoat_normal = textures.json_info(&cc.clearcoat_normal_texture, false).map_err(err)?;
    }
    if let Some(ext) = m.extensions() {
        for name in ext.keys() {
            if !SUPPORTED_MATERIAL_EXTENSIONS.contains(&name.as_str()) {
                warn(format!("{what}: {name} is not supported (ignored)"));
            }
        }
    }
    for (name, v) in [
        ("metallic", mat.metallic),
        ("roughness", mat.roughness),
        ("alpha", mat.alpha),
        ("clearcoat", mat.clearcoat),
        ("clearcoat roughness", mat.clearcoat_roughness),
        ("specular", mat.specular),
    ] {
        if !v.is_finite() {
            return Err(err(format!("{name} factor is not finite")));
        }
    }
    if !mat.base_color.is_finite() || !mat.emission.is_finite() || !mat.f0.is_finite() {
        return Err(err("a colour factor is not finite".into()));
    }
    if t != MaterialTextures::default() {
        mat.textures = Some(Arc::new(t));
    }
    Ok(mat)
}
