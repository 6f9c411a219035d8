//! KTX 1.1 cube maps as Filament loads them (Khronos KTX File Format
//! Specification 1.1; what Filament's `cmgen --format=ktx` writes and
//! `libs/ktxreader` `Ktx1Reader` reads).
//!
//! The layout: the 12-byte identifier `«KTX 11»\r\n\x1A\n`, the endianness
//! word 0x04030201, twelve u32 header words, the key/value data (each
//! entry: its byte size, `key\0value`, padded to 4 bytes), then per mip,
//! largest first: `imageSize` (the bytes of **one** face, for a non-array
//! cube map), the six faces +X −X +Y −Y +Z −Z each padded to 4 bytes
//! (`cubePadding`), rows top first.
//!
//! Texels are packed R11F_G11F_B10F (4 bytes, [`pack_b10g11r11`]: the
//! precision of the KTX2 B10G11R11 format), with cmgen's header words:
//! glType = glInternalFormat = glBaseInternalFormat = GL_R11F_G11F_B10F
//! (0x8C3A), glTypeSize 1, glFormat GL_RGB (0x1907) — Filament's
//! `Ktx1Reader::toPixelDataType` recognises the packed type by 0x8C3A, not
//! by the specification's GL_UNSIGNED_INT_10F_11F_11F_REV (0x8C3B), so the
//! quirk is what its loader needs.
//!
//! Reading ([`read_ktx1_cube`]): little-endian, non-array cube maps in
//! R11F_G11F_B10F (glType 0x8C3A as cmgen writes it, or the
//! specification's 0x8C3B), half or full floats in RGB or RGBA — cmgen's
//! files and lumo's. Every length is checked against the file before use
//! (a corrupt file is an error line, never a panic); NaN, ±Inf and
//! negative channels read as 0. A KTX 1.1 IBL is Filament's layout, so the
//! key/value data returned carries lumo's `lumo.mipRoughness` table of
//! Filament's mapping (mip k of L at 1 − √(1 − k/(L − 1))) unless the file
//! has its own — what `render --env` and `bake-check` then look the chain
//! up with.

use std::path::Path;

use glam::Vec3;
use half::f16;
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::environment::cube::{CubeLevel, CubeMap};

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};
use crate::ktx2::{mip_roughness_value, pack_b10g11r11, unpack_b10g11r11, KEY_MIP_ROUGHNESS};
use crate::limits::{check_decoded, check_dimensions};

/// The 12-byte KTX 1.1 identifier.
pub const KTX1_IDENTIFIER: [u8; 12] = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x31, 0x31, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];
/// GL_R11F_G11F_B10F.
pub const GL_R11F_G11F_B10F: u32 = 0x8C3A;
/// GL_RGB.
pub const GL_RGB: u32 = 0x1907;

fn pad4(out: &mut Vec<u8>) {
    out.resize(out.len().div_ceil(4) * 4, 0);
}

/// Encode `cube` (all its levels) as a KTX 1.1 R11F_G11F_B10F cube map
/// with the key/value pairs `metadata` (values written with a trailing NUL).
pub fn encode_ktx1_cube(cube: &CubeMap, metadata: &[(&str, &str)]) -> Result<Vec<u8>, IoError> {
    let size = cube.size();
    if cube.levels.is_empty() || size == 0 {
        return Err(IoError::without_path("cannot encode KTX1: the cube map has no levels"));
    }
    let mut kvd = Vec::new();
    for (k, v) in metadata {
        if k.is_empty() || k.contains('\0') || v.contains('\0') {
            return Err(IoError::without_path(format!(
                "cannot encode KTX1: bad metadata key '{}'",
                k.replace('\0', "\\0")
            )));
        }
        let len = (k.len() + 1 + v.len() + 1) as u32;
        kvd.extend_from_slice(&len.to_le_bytes());
        kvd.extend_from_slice(k.as_bytes());
        kvd.push(0);
        kvd.extend_from_slice(v.as_bytes());
        kvd.push(0);
        pad4(&mut kvd);
    }
    let mut out = Vec::new();
    out.extend_from_slice(&KTX1_IDENTIFIER);
    for word in [
        0x0403_0201, // endianness
        GL_R11F_G11F_B10F,
        1, // glTypeSize
        GL_RGB,
        GL_R11F_G11F_B10F,
        GL_R11F_G11F_B10F,
        size as u32,
        size as u32,
        0, // pixelDepth
        0, // numberOfArrayElements
        6, // numberOfFaces
        cube.levels.len() as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&u32::to_le_bytes(word));
    }
    out.extend_from_slice(&kvd);
    for (i, level) in cube.levels.iter().enumerate() {
        let n = level.size;
        if n != (size >> i).max(1) || level.faces.iter().any(|f| f.len() != n * n) {
            return Err(IoError::without_path(format!(
                "cannot encode KTX1: mip {i} is not a {0}x{0} level",
                (size >> i).max(1)
            )));
        }
        out.extend_from_slice(&((n * n * 4) as u32).to_le_bytes());
        for face in &level.faces {
            for &v in face {
                out.extend_from_slice(&pack_b10g11r11(v).to_le_bytes());
            }
            pad4(&mut out); // cubePadding (none: 4-byte texels)
        }
        pad4(&mut out); // mipPadding
    }
    Ok(out)
}

/// Write `cube` as a KTX 1.1 file (atomically; see [`encode_ktx1_cube`]).
pub fn write_ktx1_cube(path: &Path, cube: &CubeMap, metadata: &[(&str, &str)]) -> Result<(), IoError> {
    let bytes = encode_ktx1_cube(cube, metadata).map_err(|e| e.with_path(path))?;
    write_atomic(path, &bytes)
}

/// GL_UNSIGNED_INT_10F_11F_11F_REV, the specification's type of packed 11/11/10 texels.
const GL_UNSIGNED_INT_10F_11F_11F_REV: u32 = 0x8C3B;
const GL_HALF_FLOAT: u32 = 0x140B;
const GL_FLOAT: u32 = 0x1406;
const GL_RGBA: u32 = 0x1908;

/// Read a KTX 1.1 cube map (see the module docs) and its key/value data.
pub fn read_ktx1_cube(path: &Path) -> Result<(CubeMap, Vec<(String, String)>), IoError> {
    let bytes = read_file(path)?;
    decode_ktx1_cube(&bytes).map_err(|m| IoError::new(path, m))
}

fn word(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// Decode KTX 1.1 bytes (see [`read_ktx1_cube`]).
pub fn decode_ktx1_cube(b: &[u8]) -> Result<(CubeMap, Vec<(String, String)>), String> {
    if b.len() < 12 || b[..12] != KTX1_IDENTIFIER {
        return Err("not a KTX 1.1 file (bad identifier)".into());
    }
    if b.len() < 64 {
        return Err(format!(
            "truncated KTX: {} bytes, shorter than the 64-byte header",
            b.len()
        ));
    }
    let h: [u32; 13] = std::array::from_fn(|i| word(b, 12 + 4 * i));
    let [endian, gl_type, _type_size, gl_format, _internal, _base, width, height, depth, arrays, faces, mips, kvd_len] =
        h;
    if endian != 0x0403_0201 {
        return Err("big-endian KTX files are not supported".into());
    }
    if faces != 6 || depth != 0 || arrays != 0 {
        return Err(format!(
            "not a cube map: numberOfFaces {faces}, pixelDepth {depth}, numberOfArrayElements {arrays}"
        ));
    }
    let channels = match gl_format {
        GL_RGB => 3usize,
        GL_RGBA => 4,
        // cmgen's source tree writes the internal format as glFormat.
        GL_R11F_G11F_B10F => 3,
        f => return Err(format!("unsupported KTX glFormat 0x{f:04X} (expected RGB or RGBA)")),
    };
    let texel = match gl_type {
        GL_R11F_G11F_B10F | GL_UNSIGNED_INT_10F_11F_11F_REV => 4,
        GL_HALF_FLOAT => 2 * channels,
        GL_FLOAT => 4 * channels,
        t => {
            return Err(format!(
                "unsupported KTX glType 0x{t:04X} (expected R11F_G11F_B10F, HALF_FLOAT or FLOAT)"
            ))
        }
    };
    if width != height {
        return Err(format!("corrupt KTX cube map: faces are {width}x{height}, not square"));
    }
    let size = width as usize;
    check_dimensions(size, size)?;
    let full = (usize::BITS - size.leading_zeros()) as usize;
    let levels = (mips as usize).max(1);
    if levels > full {
        return Err(format!(
            "corrupt KTX: {mips} mip levels exceed the {full} of a {size}x{size} chain"
        ));
    }
    let decoded: u64 = (0..levels).map(|i| 6 * ((size >> i).max(1) as u64).pow(2) * 12).sum();
    check_decoded("the KTX cube map", decoded)?;
    let mut p = 64usize;
    let kvd_end = p
        .checked_add(kvd_len as usize)
        .filter(|&e| e <= b.len())
        .ok_or("truncated KTX: key/value data runs past the end of the file")?;
    let mut meta = Vec::new();
    while p + 4 <= kvd_end {
        let len = word(b, p) as usize;
        let end = (p + 4)
            .checked_add(len)
            .filter(|&e| e <= kvd_end)
            .ok_or("corrupt KTX: a key/value entry runs past its section")?;
        let entry = &b[p + 4..end];
        let nul = entry
            .iter()
            .position(|&c| c == 0)
            .ok_or("corrupt KTX: a key without its NUL")?;
        let mut value = &entry[nul + 1..];
        if let [rest @ .., 0] = value {
            value = rest;
        }
        meta.push((
            String::from_utf8_lossy(&entry[..nul]).into_owned(),
            String::from_utf8_lossy(value).into_owned(),
        ));
        p = (end.div_ceil(4) * 4).min(kvd_end);
    }
    p = kvd_end;
    let mut cube_levels = Vec::with_capacity(levels);
    for i in 0..levels {
        let n = (size >> i).max(1);
        if p + 4 > b.len() {
            return Err(format!("truncated KTX: mip {i} missing"));
        }
        let image_size = word(b, p) as usize;
        p += 4;
        if image_size != n * n * texel {
            return Err(format!(
                "corrupt KTX: mip {i} declares {image_size} bytes per face, expected {} for {n}x{n}",
                n * n * texel
            ));
        }
        let face_stride = image_size.div_ceil(4) * 4;
        let end = p
            .checked_add(6 * face_stride)
            .filter(|&e| e <= b.len())
            .ok_or_else(|| format!("truncated KTX: mip {i} runs past the end of the file"))?;
        let faces: [Vec<Vec3>; 6] = std::array::from_fn(|f| {
            let at = p + f * face_stride;
            b[at..at + image_size]
                .chunks_exact(texel)
                .map(|t| decode_texel(gl_type, t))
                .collect()
        });
        cube_levels.push(CubeLevel::new(n, faces));
        p = end.div_ceil(4) * 4;
    }
    if !meta.iter().any(|(k, _)| k == KEY_MIP_ROUGHNESS) {
        let m = cube_levels.len();
        let mapping = RoughnessMapping::filament(m);
        let table: Vec<f32> = (0..m).map(|i| mapping.roughness(i, m)).collect();
        meta.push((KEY_MIP_ROUGHNESS.to_string(), mip_roughness_value(&table)));
    }
    Ok((CubeMap { levels: cube_levels }, meta))
}

fn decode_texel(gl_type: u32, t: &[u8]) -> Vec3 {
    let v = match gl_type {
        GL_HALF_FLOAT => {
            let h = |i: usize| f16::from_bits(u16::from_le_bytes([t[2 * i], t[2 * i + 1]])).to_f32();
            Vec3::new(h(0), h(1), h(2))
        }
        GL_FLOAT => {
            let f = |i: usize| f32::from_le_bytes([t[4 * i], t[4 * i + 1], t[4 * i + 2], t[4 * i + 3]]);
            Vec3::new(f(0), f(1), f(2))
        }
        _ => unpack_b10g11r11(u32::from_le_bytes([t[0], t[1], t[2], t[3]])),
    };
    let clean = |c: f32| if c.is_finite() && c > 0.0 { c } else { 0.0 };
    Vec3::new(clean(v.x), clean(v.y), clean(v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> CubeMap {
        let level = |n: usize, k: f32| {
            CubeLevel::new(
                n,
                std::array::from_fn(|f| {
                    (0..n * n)
                        .map(|i| Vec3::new(k + f as f32, i as f32 / 8.0, 0.25))
                        .collect()
                }),
            )
        };
        CubeMap {
            levels: vec![level(4, 1.0), level(2, 3.0)],
        }
    }

    #[test]
    fn round_trip_within_the_packing_and_filament_mapping() {
        let c = cube();
        let bytes = encode_ktx1_cube(&c, &[("sh", "1 2 3\n")]).unwrap();
        let (back, meta) = decode_ktx1_cube(&bytes).unwrap();
        assert_eq!(back.mip_count(), 2);
        for (a, b) in c.levels.iter().zip(&back.levels) {
            for f in 0..6 {
                for (x, y) in a.faces[f].iter().zip(&b.faces[f]) {
                    assert!(
                        ((*x - *y).abs() / x.max(Vec3::splat(1e-3))).max_element() < 1.6e-2,
                        "{x} vs {y}"
                    );
                }
            }
        }
        assert!(meta.iter().any(|(k, v)| k == "sh" && v == "1 2 3\n"));
        // Two levels of Filament's mapping: roughness 0 and 1.
        let (_, table) = meta.iter().find(|(k, _)| k == KEY_MIP_ROUGHNESS).unwrap();
        assert!(table.starts_with('0') && table.contains('1'), "{table}");
    }

    #[test]
    fn truncated_and_corrupt_files_fail_without_panic() {
        let bytes = encode_ktx1_cube(&cube(), &[("k", "v")]).unwrap();
        for cut in 0..bytes.len() {
            assert!(decode_ktx1_cube(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        for (at, v, needle) in [
            (12 + 40, 1u32, "not a cube map"),
            (12 + 4, 0x1401, "glType"),
            (12 + 24, 8, "not square"),
            (12 + 44, 9, "mip levels"),
        ] {
            let mut b = bytes.clone();
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            let e = decode_ktx1_cube(&b).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
    }
}
