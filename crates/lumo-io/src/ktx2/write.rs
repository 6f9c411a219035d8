//! The KTX2 container writer: header, level index, the Basic Data Format
//! Descriptor of each [`Ktx2Format`] (as Khronos `dfdutils` builds it) and
//! the key/value data, laid out as the docs of [`crate::ktx2`] describe.
//! Which keys lumo writes, and what they say, is `metadata.rs`'s business;
//! this file only checks that keys are legal and sorts them.

use std::path::Path;

use glam::Vec3;
use lumo_core::environment::cube::CubeMap;

use super::bc6h;
use super::packed::{f32_to_half_saturating, pack_b10g11r11, pack_e5b9g9r9};
use super::{
    align_up, full_chain_levels, mip_size, Ktx2Encoding, Ktx2Format, HEADER_LEN, KTX2_IDENTIFIER,
    LEVEL_INDEX_ENTRY_LEN, SUPERCOMPRESSION_ZSTD,
};
use crate::atomic::write_atomic;
use crate::error::IoError;
use crate::limits::check_dimensions;

impl Ktx2Format {
    /// Append an `n`×`n` face (rows top first): block by block for BC6H,
    /// texel by texel (linear RGB; alpha 1 where the format has one) for
    /// the others.
    fn encode_face(self, face: &[Vec3], n: usize, out: &mut Vec<u8>) {
        let texel: fn(Vec3, &mut Vec<u8>) = match self {
            Ktx2Format::Bc6hUfloat => return bc6h::encode_face(face, n, out),
            Ktx2Format::Rgba16Float => |v, out| {
                for c in [v.x, v.y, v.z, 1.0] {
                    out.extend_from_slice(&f32_to_half_saturating(c).to_bits().to_le_bytes());
                }
            },
            Ktx2Format::B10G11R11Ufloat => |v, out| out.extend_from_slice(&pack_b10g11r11(v).to_le_bytes()),
            Ktx2Format::E5B9G9R9Ufloat => |v, out| out.extend_from_slice(&pack_e5b9g9r9(v).to_le_bytes()),
            Ktx2Format::Rgba32Float => |v, out| {
                for c in [v.x, v.y, v.z, 1.0] {
                    // The other formats' clamp: negatives and NaN → 0.
                    let c = if c > 0.0 { c } else { 0.0 };
                    out.extend_from_slice(&c.to_le_bytes());
                }
            },
        };
        for &v in face {
            texel(v, out);
        }
    }

    /// The Basic Data Format Descriptor block (without the dfdTotalSize
    /// word), as Khronos `dfdutils` builds it for the format.
    fn dfd_block(self) -> Vec<u8> {
        // (bitOffset, bitLength, channelType | qualifiers, lower, upper)
        const FLOAT: u8 = 0x80;
        const SIGNED: u8 = 0x40;
        const EXPONENT: u8 = 0x20;
        let (r, g, b, a) = (0u8, 1u8, 2u8, 15u8);
        let samples: Vec<(u16, u16, u8, u32, u32)> = match self {
            Ktx2Format::Rgba16Float | Ktx2Format::Rgba32Float => {
                let bits = 8 * self.type_size() as u16;
                [r, g, b, a]
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| {
                        (
                            bits * i as u16,
                            bits,
                            c | FLOAT | SIGNED,
                            (-1.0f32).to_bits(),
                            1.0f32.to_bits(),
                        )
                    })
                    .collect()
            }
            Ktx2Format::B10G11R11Ufloat => vec![
                (0, 11, r | FLOAT, 0, 1.0f32.to_bits()),
                (11, 11, g | FLOAT, 0, 1.0f32.to_bits()),
                (22, 10, b | FLOAT, 0, 1.0f32.to_bits()),
            ],
            Ktx2Format::E5B9G9R9Ufloat => {
                let mut s = Vec::new();
                for (i, c) in [r, g, b].into_iter().enumerate() {
                    // Mantissa: upper 8448 = 256 · 33, "1.0" with the bias
                    // folded in (dfdutils); exponent: bias 15, max 31.
                    s.push((9 * i as u16, 9, c, 0, 8448));
                    s.push((27, 5, c | EXPONENT, 15, 31));
                }
                s
            }
            // One sample over the whole 128-bit block, channel 0 (BC6H's
            // colour), unsigned float: lower 0, upper 1.0 (dfdutils).
            Ktx2Format::Bc6hUfloat => vec![(0, 128, FLOAT, 0, 1.0f32.to_bits())],
        };
        // colorModel: RGBSDA (1), or KHR_DF_MODEL_BC6H (133); the block's
        // texel dimensions, stored minus one.
        let (model, block_dim) = match self {
            Ktx2Format::Bc6hUfloat => (133u8, 3u8),
            _ => (1, 0),
        };
        let block_size = 24 + 16 * samples.len();
        let mut out = Vec::with_capacity(block_size);
        // vendorId 0 (Khronos), descriptorType 0 (basic).
        out.extend_from_slice(&0u32.to_le_bytes());
        // versionNumber 2 (KDF 1.3), descriptorBlockSize.
        out.extend_from_slice(&(2u32 | (block_size as u32) << 16).to_le_bytes());
        // colorModel, colorPrimaries BT709 (1), transferFunction LINEAR (1),
        // flags 0 (straight alpha).
        out.extend_from_slice(&[model, 1, 1, 0]);
        // texelBlockDimension0..3 (width, height; depth and 4th 1).
        out.extend_from_slice(&[block_dim, block_dim, 0, 0]);
        // bytesPlane0..7.
        out.extend_from_slice(&[self.block_bytes() as u8, 0, 0, 0, 0, 0, 0, 0]);
        for (offset, length, channel, lower, upper) in samples {
            out.extend_from_slice(&offset.to_le_bytes());
            out.push((length - 1) as u8);
            out.push(channel);
            out.extend_from_slice(&[0, 0, 0, 0]); // samplePosition0..3
            out.extend_from_slice(&lower.to_le_bytes());
            out.extend_from_slice(&upper.to_le_bytes());
        }
        debug_assert_eq!(out.len(), block_size);
        out
    }
}

/// Greatest common divisor (for lcm(texel size, 4), the level alignment).
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The chain is writable: at least one level, each half the previous one's
/// side, six square faces of the right size.
fn check_cube(cube: &CubeMap) -> Result<(), String> {
    let Some(first) = cube.levels.first() else {
        return Err("cube map has no levels".into());
    };
    let size = first.size;
    check_dimensions(size, size)?;
    let full = full_chain_levels(size);
    if cube.levels.len() > full {
        return Err(format!(
            "cube map has {} levels, more than the {full} of a full chain from {size}",
            cube.levels.len()
        ));
    }
    for (i, level) in cube.levels.iter().enumerate() {
        let expected = mip_size(size, i);
        if level.size != expected {
            return Err(format!(
                "mip {i} is {0}x{0}, expected {expected}x{expected}",
                level.size
            ));
        }
        if let Some(f) = level.faces.iter().position(|face| face.len() != expected * expected) {
            return Err(format!(
                "mip {i} face {f} has {} texels, expected {}",
                level.faces[f].len(),
                expected * expected
            ));
        }
    }
    Ok(())
}

/// The key/value data section: `KTXwriter` and `metadata`, sorted by key.
fn key_value_data(metadata: &[(&str, &str)]) -> Result<Vec<u8>, String> {
    let writer = format!("lumo {}", env!("CARGO_PKG_VERSION"));
    let mut pairs: Vec<(&str, &str)> = vec![("KTXwriter", writer.as_str())];
    for &(k, v) in metadata {
        if k.is_empty() {
            return Err("metadata key is empty".into());
        }
        if k.starts_with("KTX") || k.starts_with("ktx") {
            return Err(format!("metadata key '{k}' is reserved (keys starting with KTX/ktx)"));
        }
        if k.contains('\0') || v.contains('\0') {
            return Err(format!(
                "metadata entry '{}' contains a NUL character",
                k.replace('\0', "\\0")
            ));
        }
        pairs.push((k, v));
    }
    pairs.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    if let Some(w) = pairs.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(format!("metadata key '{}' appears twice", w[0].0));
    }
    let mut out = Vec::new();
    for (k, v) in pairs {
        let len = k.len() + 1 + v.len() + 1;
        let len32 = u32::try_from(len).map_err(|_| format!("metadata entry '{k}' is too long"))?;
        out.extend_from_slice(&len32.to_le_bytes());
        out.extend_from_slice(k.as_bytes());
        out.push(0);
        out.extend_from_slice(v.as_bytes());
        out.push(0);
        out.resize(align_up(out.len(), 4), 0);
    }
    Ok(out)
}

/// Encode `cube` (all its levels) as a KTX2 cube map in `encoding` (a
/// [`Ktx2Format`] alone: stored as it is), with `KTXwriter` and
/// `metadata` as key/value data. Keys must be non-empty, unique, free of
/// NUL and must not start with the reserved `KTX`/`ktx`.
pub fn encode_ktx2_cube(
    cube: &CubeMap,
    encoding: impl Into<Ktx2Encoding>,
    metadata: &[(&str, &str)],
) -> Result<Vec<u8>, IoError> {
    let Ktx2Encoding { format, zstd_level } = encoding.into();
    let fail = |m: String| IoError::without_path(format!("cannot encode KTX2: {m}"));
    check_cube(cube).map_err(fail)?;
    let kvd = key_value_data(metadata).map_err(fail)?;
    let dfd_block = format.dfd_block();
    let levels = cube.levels.len();
    let size = cube.size();
    let block = format.block_bytes();
    // The specification's levelAlignment: lcm(texel block size, 4), or 1
    // when the levels are supercompressed.
    let level_align = if zstd_level.is_some() {
        1
    } else {
        block / gcd(block, 4) * 4
    };

    // Every level's bytes, compressed where asked.
    let mut data: Vec<(Vec<u8>, usize)> = Vec::with_capacity(levels);
    for level in &cube.levels {
        let mut raw = Vec::with_capacity(6 * format.face_bytes(level.size));
        for face in &level.faces {
            format.encode_face(face, level.size, &mut raw);
        }
        let uncompressed = raw.len();
        let stored = match zstd_level {
            None => raw,
            Some(l) => zstd::bulk::compress(&raw, l).map_err(|e| fail(format!("Zstandard: {e}")))?,
        };
        data.push((stored, uncompressed));
    }

    let dfd_offset = HEADER_LEN + LEVEL_INDEX_ENTRY_LEN * levels;
    let dfd_len = 4 + dfd_block.len();
    let kvd_offset = dfd_offset + dfd_len;
    let mut pos = kvd_offset + kvd.len();
    // Level data, smallest mip first.
    let mut offsets = vec![0usize; levels];
    for i in (0..levels).rev() {
        pos = align_up(pos, level_align);
        offsets[i] = pos;
        pos += data[i].0.len();
    }
    let total = pos;
    if u32::try_from(kvd_offset + kvd.len()).is_err() {
        return Err(fail("metadata too large".into()));
    }

    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&KTX2_IDENTIFIER);
    let kvd_offset_field = if kvd.is_empty() { 0 } else { kvd_offset };
    let scheme = if zstd_level.is_some() { SUPERCOMPRESSION_ZSTD } else { 0 };
    for word in [
        format.vk_format(),
        format.type_size(),
        size as u32, // pixelWidth
        size as u32, // pixelHeight
        0,           // pixelDepth
        0,           // layerCount
        6,           // faceCount
        levels as u32,
        scheme,
        dfd_offset as u32,
        dfd_len as u32,
        kvd_offset_field as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteOffset
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteLength
    for (i, (stored, uncompressed)) in data.iter().enumerate() {
        out.extend_from_slice(&(offsets[i] as u64).to_le_bytes());
        out.extend_from_slice(&(stored.len() as u64).to_le_bytes());
        out.extend_from_slice(&(*uncompressed as u64).to_le_bytes());
    }
    out.extend_from_slice(&(dfd_len as u32).to_le_bytes());
    out.extend_from_slice(&dfd_block);
    out.extend_from_slice(&kvd);
    for i in (0..levels).rev() {
        out.resize(offsets[i], 0);
        out.extend_from_slice(&data[i].0);
    }
    debug_assert_eq!(out.len(), total);
    Ok(out)
}

/// Write `cube` as a KTX2 file (atomically; see [`encode_ktx2_cube`]).
pub fn write_ktx2_cube(
    path: &Path,
    cube: &CubeMap,
    encoding: impl Into<Ktx2Encoding>,
    metadata: &[(&str, &str)],
) -> Result<(), IoError> {
    let bytes = encode_ktx2_cube(cube, encoding, metadata).map_err(|e| e.with_path(path))?;
    write_atomic(path, &bytes)
}
