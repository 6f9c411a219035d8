//! The KTX2 container reader: the header's checks (cube, not array, not
//! 3-D, stored as is or Zstandard, a readable format), the key/value data, and
//! each level's faces, every offset and length checked against the file
//! size first so that a corrupt file is an error line, never a panic.

use std::path::Path;

use glam::Vec3;
use half::f16;
use lumo_core::environment::cube::{CubeLevel, CubeMap};

use super::bc6h;
use super::packed::{unpack_b10g11r11, unpack_e5b9g9r9};
use super::{
    align_up, full_chain_levels, mip_size, HEADER_LEN, KTX2_IDENTIFIER, LEVEL_INDEX_ENTRY_LEN, SUPERCOMPRESSION_ZSTD,
    VK_FORMAT_B10G11R11_UFLOAT_PACK32, VK_FORMAT_BC6H_SFLOAT_BLOCK, VK_FORMAT_BC6H_UFLOAT_BLOCK,
    VK_FORMAT_E5B9G9R9_UFLOAT_PACK32, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R16G16B16_SFLOAT,
    VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32G32B32_SFLOAT,
};
use crate::error::{read_file, IoError};
use crate::limits::{check_decoded, check_dimensions};

/// The identifier of a KTX 1.1 file, recognised only to say so.
const KTX1_IDENTIFIER: [u8; 12] = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x31, 0x31, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];

/// Read a KTX2 cube map; returns it and its key/value data (UTF-8 lossy,
/// one trailing NUL removed from each value), `KTXwriter` included.
pub fn read_ktx2_cube(path: &Path) -> Result<(CubeMap, Vec<(String, String)>), IoError> {
    let bytes = read_file(path)?;
    decode_ktx2_cube(&bytes, path)
}

/// Decode KTX2 bytes (see [`read_ktx2_cube`]); `path_for_errors` only
/// names the source in errors.
pub fn decode_ktx2_cube(bytes: &[u8], path_for_errors: &Path) -> Result<(CubeMap, Vec<(String, String)>), IoError> {
    decode(bytes).map_err(|m| IoError::new(path_for_errors, m))
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// `offset..offset + len` if it lies within a file of `file_len` bytes.
fn section(what: &str, offset: u64, len: u64, file_len: usize) -> Result<std::ops::Range<usize>, String> {
    match offset.checked_add(len) {
        Some(end) if end <= file_len as u64 => Ok(offset as usize..end as usize),
        _ => Err(format!(
            "truncated or corrupt KTX2: {what} (offset {offset}, {len} bytes) lies beyond the end of the \
             {file_len}-byte file"
        )),
    }
}

fn supercompression_name(s: u32) -> &'static str {
    match s {
        1 => "BasisLZ",
        2 => "Zstandard",
        3 => "ZLIB",
        _ => "unknown",
    }
}

/// Readable formats: (name, texel block side, bytes per block).
fn read_format(vk: u32) -> Option<(&'static str, usize, usize)> {
    Some(match vk {
        VK_FORMAT_R16G16B16_SFLOAT => ("R16G16B16_SFLOAT", 1, 6),
        VK_FORMAT_R16G16B16A16_SFLOAT => ("R16G16B16A16_SFLOAT", 1, 8),
        VK_FORMAT_R32G32B32_SFLOAT => ("R32G32B32_SFLOAT", 1, 12),
        VK_FORMAT_R32G32B32A32_SFLOAT => ("R32G32B32A32_SFLOAT", 1, 16),
        VK_FORMAT_B10G11R11_UFLOAT_PACK32 => ("B10G11R11_UFLOAT_PACK32", 1, 4),
        VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 => ("E5B9G9R9_UFLOAT_PACK32", 1, 4),
        VK_FORMAT_BC6H_UFLOAT_BLOCK => ("BC6H_UFLOAT_BLOCK", 4, 16),
        VK_FORMAT_BC6H_SFLOAT_BLOCK => ("BC6H_SFLOAT_BLOCK", 4, 16),
        _ => return None,
    })
}

/// Negative, NaN and ±Inf channels read as 0.
fn clean(v: Vec3) -> Vec3 {
    let c = |c: f32| if c.is_finite() && c > 0.0 { c } else { 0.0 };
    Vec3::new(c(v.x), c(v.y), c(v.z))
}

/// One `n`×`n` face from its stored bytes (exactly the face's blocks).
fn decode_face(vk: u32, bytes: &[u8], n: usize, block_bytes: usize) -> Vec<Vec3> {
    match vk {
        VK_FORMAT_BC6H_UFLOAT_BLOCK | VK_FORMAT_BC6H_SFLOAT_BLOCK => {
            let mut face = bc6h::decode_face(bytes, n, vk == VK_FORMAT_BC6H_SFLOAT_BLOCK);
            face.iter_mut().for_each(|v| *v = clean(*v));
            face
        }
        _ => bytes.chunks_exact(block_bytes).map(|t| decode_texel(vk, t)).collect(),
    }
}

fn decode_texel(vk: u32, t: &[u8]) -> Vec3 {
    let h = |i: usize| f16::from_bits(u16::from_le_bytes([t[2 * i], t[2 * i + 1]])).to_f32();
    let f = |i: usize| f32::from_le_bytes(t[4 * i..4 * i + 4].try_into().expect("4 bytes"));
    let v = match vk {
        VK_FORMAT_R16G16B16_SFLOAT | VK_FORMAT_R16G16B16A16_SFLOAT => Vec3::new(h(0), h(1), h(2)),
        VK_FORMAT_R32G32B32_SFLOAT | VK_FORMAT_R32G32B32A32_SFLOAT => Vec3::new(f(0), f(1), f(2)),
        VK_FORMAT_B10G11R11_UFLOAT_PACK32 => unpack_b10g11r11(u32::from_le_bytes(t[..4].try_into().expect("4"))),
        _ => unpack_e5b9g9r9(u32::from_le_bytes(t[..4].try_into().expect("4"))),
    };
    clean(v)
}

fn decode(b: &[u8]) -> Result<(CubeMap, Vec<(String, String)>), String> {
    if b.len() < 12 || b[..12] != KTX2_IDENTIFIER {
        return Err(if b.len() >= 12 && b[..12] == KTX1_IDENTIFIER {
            "a KTX 1.1 file, not KTX 2.0".to_string()
        } else {
            "not a KTX2 file (bad identifier)".to_string()
        });
    }
    if b.len() < HEADER_LEN {
        return Err(format!(
            "truncated KTX2: {} bytes, shorter than the 80-byte header",
            b.len()
        ));
    }
    let vk = u32_at(b, 12);
    let width = u32_at(b, 20);
    let height = u32_at(b, 24);
    let depth = u32_at(b, 28);
    let layers = u32_at(b, 32);
    let faces = u32_at(b, 36);
    let level_count = u32_at(b, 40);
    let scheme = u32_at(b, 44);
    let (kvd_offset, kvd_len) = (u32_at(b, 56) as u64, u32_at(b, 60) as u64);

    if scheme != 0 && scheme != SUPERCOMPRESSION_ZSTD {
        return Err(format!(
            "KTX2 supercompression scheme {scheme} ({}) is not supported (only uncompressed or Zstandard files)",
            supercompression_name(scheme)
        ));
    }
    if faces != 6 {
        return Err(format!("not a cube map: KTX2 faceCount is {faces} (expected 6)"));
    }
    if depth != 0 {
        return Err(format!("not a cube map: KTX2 pixelDepth is {depth} (a 3-D texture)"));
    }
    if layers > 1 {
        return Err(format!("KTX2 cube map arrays are not supported (layerCount {layers})"));
    }
    let Some((format_name, block_side, block_bytes)) = read_format(vk) else {
        return Err(format!(
            "unsupported KTX2 vkFormat {vk} (expected R16G16B16A16_SFLOAT, R16G16B16_SFLOAT, R32G32B32A32_SFLOAT, \
             R32G32B32_SFLOAT, B10G11R11_UFLOAT_PACK32, E5B9G9R9_UFLOAT_PACK32 or BC6H_UFLOAT/SFLOAT_BLOCK)"
        ));
    };
    // Bytes of one n×n face: whole blocks (a mip below a block takes one).
    let face_bytes = |n: usize| n.div_ceil(block_side).pow(2) * block_bytes;
    if width != height {
        return Err(format!("corrupt KTX2 cube map: faces are {width}x{height}, not square"));
    }
    let size = width as usize;
    check_dimensions(size, size)?;
    let full = full_chain_levels(size);
    let levels = (level_count as usize).max(1);
    if levels > full {
        return Err(format!(
            "corrupt KTX2: levelCount {level_count} exceeds the {full} levels of a {size}x{size} chain"
        ));
    }
    let index_end = HEADER_LEN + LEVEL_INDEX_ENTRY_LEN * levels;
    if b.len() < index_end {
        return Err(format!(
            "truncated KTX2: {} bytes, too short for the level index of {levels} levels",
            b.len()
        ));
    }

    // What the levels decode to (the inflated bytes of a supercompressed
    // level and lumo's RGB faces), bounded before any level is read: a
    // small Zstandard frame may declare gigabytes.
    let decoded: u64 = (0..levels)
        .map(|i| 6 * (face_bytes(mip_size(size, i)) as u64 + 12 * (mip_size(size, i) as u64).pow(2)))
        .sum();
    check_decoded("the KTX2 cube map", decoded)?;

    // Key/value data.
    let mut metadata = Vec::new();
    if kvd_len > 0 {
        let kvd = &b[section("key/value data", kvd_offset, kvd_len, b.len())?];
        let mut p = 0usize;
        while p < kvd.len() {
            if kvd.len() - p < 4 {
                return Err("corrupt KTX2: key/value data ends inside an entry length".into());
            }
            let len = u32_at(kvd, p) as usize;
            p += 4;
            if len > kvd.len() - p {
                return Err("corrupt KTX2: key/value entry runs past the end of its section".into());
            }
            let entry = &kvd[p..p + len];
            let Some(nul) = entry.iter().position(|&c| c == 0) else {
                return Err("corrupt KTX2: key/value entry without a NUL-terminated key".into());
            };
            let key = String::from_utf8_lossy(&entry[..nul]).into_owned();
            let mut value = &entry[nul + 1..];
            if let [rest @ .., 0] = value {
                value = rest;
            }
            metadata.push((key, String::from_utf8_lossy(value).into_owned()));
            p = align_up(p + len, 4).min(kvd.len());
        }
    }

    // Levels.
    let mut cube_levels = Vec::with_capacity(levels);
    for i in 0..levels {
        let e = HEADER_LEN + LEVEL_INDEX_ENTRY_LEN * i;
        let (offset, len, unpacked_len) = (u64_at(b, e), u64_at(b, e + 8), u64_at(b, e + 16));
        let n = mip_size(size, i);
        let face_len = face_bytes(n);
        let expected = 6 * face_len as u64;
        let stored_len = if scheme == 0 { len } else { unpacked_len };
        if stored_len != expected {
            return Err(format!(
                "corrupt KTX2: mip {i} holds {stored_len} bytes, expected {expected} for six {n}x{n} {format_name} faces"
            ));
        }
        let stored = &b[section(&format!("mip {i}"), offset, len, b.len())?];
        let inflated;
        let data = if scheme == 0 {
            stored
        } else {
            // The output buffer is exactly the level's size: a frame that
            // inflates to more (a zip bomb) is an error, not an allocation.
            inflated = zstd::bulk::decompress(stored, expected as usize)
                .map_err(|e| format!("corrupt KTX2: mip {i} is not a valid Zstandard frame ({e})"))?;
            if inflated.len() as u64 != expected {
                return Err(format!(
                    "corrupt KTX2: mip {i} inflates to {} bytes, expected {expected}",
                    inflated.len()
                ));
            }
            &inflated[..]
        };
        let faces: [Vec<Vec3>; 6] =
            std::array::from_fn(|f| decode_face(vk, &data[f * face_len..(f + 1) * face_len], n, block_bytes));
        cube_levels.push(CubeLevel::new(n, faces));
    }
    Ok((CubeMap { levels: cube_levels }, metadata))
}
