//! KTX 2.0 cube maps (Khronos KTX File Format Specification 2.0).
//!
//! Writing: a cube map with all its mip levels, no supercompression, in one
//! of three formats ([`Ktx2Format`]); the file carries the identifier, the
//! header (pixelDepth 0, layerCount 0, faceCount 6, levelCount = mips), the
//! level index, a Basic Data Format Descriptor matching the Khronos
//! `dfdutils` descriptor of the format (linear transfer, BT.709 primaries,
//! RGBSDA model), and key/value data: `KTXwriter` = `lumo VERSION` plus the
//! caller's pairs, sorted by key as the specification requires. Level data
//! is laid out smallest mip first, each level aligned to
//! lcm(texel size, 4) bytes; within a level the six faces follow each
//! other in the order +X −X +Y −Y +Z −Z, rows top (t = 0) first.
//!
//! Reading: non-array (layerCount 0 or 1), non-3-D cube maps without
//! supercompression in RGBA16F, RGB16F, RGBA32F, RGB32F, B10G11R11 or
//! E5B9G9R9 — lumo's own files and those of other tools (glTF-IBL-Sampler
//! writes RGBA16F/RGBA32F). Every offset and length is checked against the
//! file size before use, so a truncated or corrupt file is an [`IoError`],
//! never a panic, and nothing is allocated beyond a small multiple of the
//! file size. Alpha is ignored; NaN, ±Inf and negative channels read as 0.
//! The levels stored are returned as they are (a file with fewer than the
//! full chain gives a [`CubeMap`] with fewer levels).
//!
//! # Precision of the formats
//! All encoders round to nearest, clamp negative values (and NaN) to 0, and
//! saturate at the format's largest finite value (+Inf included).
//! - RGBA16F (`half`): 11 significant bits, relative error ≤ 2⁻¹¹ (0.049 %)
//!   for 2⁻¹⁴ ≤ v ≤ 65504; below 2⁻¹⁴ (subnormal) absolute error ≤ 2⁻²⁵.
//!   8 bytes per texel.
//! - B10G11R11 (unsigned floats, 5-bit exponent, bias 15): R and G have 6
//!   mantissa bits, relative error ≤ 2⁻⁷ (0.78 %), max 65024; B has 5,
//!   relative error ≤ 2⁻⁶ (1.56 %), max 64512; below 2⁻¹⁴ absolute error
//!   ≤ 2⁻²¹ (R, G) and 2⁻²⁰ (B). 4 bytes per texel.
//! - E5B9G9R9 (9-bit mantissas sharing one 5-bit exponent, bias 15): every
//!   channel's absolute error is ≤ 2⁻⁹ (0.2 %) of the texel's largest
//!   channel (so small channels next to a bright one lose relative
//!   precision), max 65408, smallest non-zero step 2⁻²⁴. 4 bytes per texel.

use std::path::Path;

use glam::Vec3;
use half::f16;
use lumo_core::bake::prefilter::RoughnessMapping;
use lumo_core::environment::cube::{CubeLevel, CubeMap};

use crate::error::{check_dimensions, read_file, IoError};
use crate::output::write_atomic;

/// The 12-byte KTX 2.0 file identifier `«KTX 20»\r\n\x1A\n`.
pub const KTX2_IDENTIFIER: [u8; 12] = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];

/// VK_FORMAT_R16G16B16_SFLOAT.
pub const VK_FORMAT_R16G16B16_SFLOAT: u32 = 90;
/// VK_FORMAT_R16G16B16A16_SFLOAT.
pub const VK_FORMAT_R16G16B16A16_SFLOAT: u32 = 97;
/// VK_FORMAT_R32G32B32_SFLOAT.
pub const VK_FORMAT_R32G32B32_SFLOAT: u32 = 106;
/// VK_FORMAT_R32G32B32A32_SFLOAT.
pub const VK_FORMAT_R32G32B32A32_SFLOAT: u32 = 109;
/// VK_FORMAT_B10G11R11_UFLOAT_PACK32.
pub const VK_FORMAT_B10G11R11_UFLOAT_PACK32: u32 = 122;
/// VK_FORMAT_E5B9G9R9_UFLOAT_PACK32.
pub const VK_FORMAT_E5B9G9R9_UFLOAT_PACK32: u32 = 123;

const HEADER_LEN: usize = 80;
const LEVEL_INDEX_ENTRY_LEN: usize = 24;

/// Texel formats [`encode_ktx2_cube`] writes (see the module docs for their
/// precision).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ktx2Format {
    /// VK_FORMAT_R16G16B16A16_SFLOAT (97): half floats, alpha 1.
    #[default]
    Rgba16Float,
    /// VK_FORMAT_B10G11R11_UFLOAT_PACK32 (122): packed unsigned floats.
    B10G11R11Ufloat,
    /// VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 (123): shared-exponent RGB.
    E5B9G9R9Ufloat,
}

impl Ktx2Format {
    /// The Vulkan format number written as `vkFormat`.
    pub fn vk_format(self) -> u32 {
        match self {
            Ktx2Format::Rgba16Float => VK_FORMAT_R16G16B16A16_SFLOAT,
            Ktx2Format::B10G11R11Ufloat => VK_FORMAT_B10G11R11_UFLOAT_PACK32,
            Ktx2Format::E5B9G9R9Ufloat => VK_FORMAT_E5B9G9R9_UFLOAT_PACK32,
        }
    }

    /// Bytes per texel.
    pub fn texel_bytes(self) -> usize {
        match self {
            Ktx2Format::Rgba16Float => 8,
            Ktx2Format::B10G11R11Ufloat | Ktx2Format::E5B9G9R9Ufloat => 4,
        }
    }

    /// The header's `typeSize`: component size, or 4 for the packed formats.
    pub fn type_size(self) -> u32 {
        match self {
            Ktx2Format::Rgba16Float => 2,
            Ktx2Format::B10G11R11Ufloat | Ktx2Format::E5B9G9R9Ufloat => 4,
        }
    }

    fn encode_texel(self, v: Vec3, out: &mut Vec<u8>) {
        match self {
            Ktx2Format::Rgba16Float => {
                for c in [v.x, v.y, v.z, 1.0] {
                    out.extend_from_slice(&f32_to_half_saturating(c).to_bits().to_le_bytes());
                }
            }
            Ktx2Format::B10G11R11Ufloat => out.extend_from_slice(&pack_b10g11r11(v).to_le_bytes()),
            Ktx2Format::E5B9G9R9Ufloat => out.extend_from_slice(&pack_e5b9g9r9(v).to_le_bytes()),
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
        let samples: Vec<(u16, u8, u8, u32, u32)> = match self {
            Ktx2Format::Rgba16Float => [r, g, b, a]
                .iter()
                .enumerate()
                .map(|(i, &c)| {
                    (
                        16 * i as u16,
                        16,
                        c | FLOAT | SIGNED,
                        (-1.0f32).to_bits(),
                        1.0f32.to_bits(),
                    )
                })
                .collect(),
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
        };
        let block_size = 24 + 16 * samples.len();
        let mut out = Vec::with_capacity(block_size);
        // vendorId 0 (Khronos), descriptorType 0 (basic).
        out.extend_from_slice(&0u32.to_le_bytes());
        // versionNumber 2 (KDF 1.3), descriptorBlockSize.
        out.extend_from_slice(&(2u32 | (block_size as u32) << 16).to_le_bytes());
        // colorModel RGBSDA (1), colorPrimaries BT709 (1), transferFunction
        // LINEAR (1), flags 0 (straight alpha).
        out.extend_from_slice(&[1, 1, 1, 0]);
        // texelBlockDimension0..3: 1×1×1×1, stored minus one.
        out.extend_from_slice(&[0, 0, 0, 0]);
        // bytesPlane0..7.
        out.extend_from_slice(&[self.texel_bytes() as u8, 0, 0, 0, 0, 0, 0, 0]);
        for (offset, length, channel, lower, upper) in samples {
            out.extend_from_slice(&offset.to_le_bytes());
            out.push(length - 1);
            out.push(channel);
            out.extend_from_slice(&[0, 0, 0, 0]); // samplePosition0..3
            out.extend_from_slice(&lower.to_le_bytes());
            out.extend_from_slice(&upper.to_le_bytes());
        }
        debug_assert_eq!(out.len(), block_size);
        out
    }
}

// ---------------------------------------------------------------- packing

/// f32 → half, round to nearest even, negatives and NaN → 0, saturating at
/// 65504 (+Inf included).
pub fn f32_to_half_saturating(v: f32) -> f16 {
    if v.is_nan() || v <= 0.0 {
        f16::ZERO
    } else if v >= 65504.0 {
        f16::MAX
    } else {
        // Values in (65504, 65520) would round to +Inf; they are caught
        // above, and from_f32 rounds to nearest even below.
        f16::from_f32(v)
    }
}

/// f32 → unsigned float with a 5-bit exponent (bias 15) and `mbits`
/// mantissa bits (the 10- and 11-bit floats of B10G11R11), round to
/// nearest even, negatives and NaN → 0, saturating at the largest finite
/// value.
fn f32_to_ufloat5(v: f32, mbits: u32) -> u32 {
    let max_bits = (30u32 << mbits) | ((1 << mbits) - 1);
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    let max = ufloat5_to_f32(max_bits, mbits);
    if v >= max {
        return max_bits;
    }
    if v < pow2(-14) {
        // Subnormal (exponent field 0): the mantissa counts 2^(−14−mbits)
        // steps; scaling by a power of two is exact, and a result of
        // 2^mbits is exactly the encoding of the smallest normal.
        let steps = v * f32::from_bits((127 + 14 + mbits) << 23);
        return steps.round_ties_even() as u32;
    }
    let bits = v.to_bits();
    let exp = ((bits >> 23) & 0xFF) as i32 - 127 + 15; // 1..=30 here
    let combined = ((exp as u32) << 23) | (bits & 0x7F_FFFF);
    let shift = 23 - mbits;
    let half = 1u32 << (shift - 1);
    let odd = (combined >> shift) & 1;
    // Round to nearest even; a mantissa carry moves into the exponent.
    let rounded = (combined + half - 1 + odd) >> shift;
    rounded.min(max_bits)
}

/// Unsigned 5-bit-exponent float (bias 15) with `mbits` mantissa bits → f32.
fn ufloat5_to_f32(bits: u32, mbits: u32) -> f32 {
    let e = (bits >> mbits) & 0x1F;
    let m = bits & ((1 << mbits) - 1);
    let scale = (1u32 << mbits) as f32;
    match e {
        0 => m as f32 / scale * f32::from_bits((127 - 14) << 23),
        31 => {
            if m == 0 {
                f32::INFINITY
            } else {
                f32::NAN
            }
        }
        _ => (1.0 + m as f32 / scale) * f32::from_bits(((e as i32 - 15 + 127) as u32) << 23),
    }
}

/// Pack linear RGB into VK_FORMAT_B10G11R11_UFLOAT_PACK32: R in bits 0–10,
/// G in 11–21 (5-bit exponent, 6-bit mantissa), B in 22–31 (5-bit mantissa).
pub fn pack_b10g11r11(v: Vec3) -> u32 {
    f32_to_ufloat5(v.x, 6) | (f32_to_ufloat5(v.y, 6) << 11) | (f32_to_ufloat5(v.z, 5) << 22)
}

/// Unpack VK_FORMAT_B10G11R11_UFLOAT_PACK32.
pub fn unpack_b10g11r11(p: u32) -> Vec3 {
    Vec3::new(
        ufloat5_to_f32(p & 0x7FF, 6),
        ufloat5_to_f32((p >> 11) & 0x7FF, 6),
        ufloat5_to_f32(p >> 22, 5),
    )
}

/// Largest finite value of E5B9G9R9: 511/512 · 2¹⁶.
pub const RGB9E5_MAX: f32 = 65408.0;

/// 2^k as f32 for k in the normal range.
fn pow2(k: i32) -> f32 {
    f32::from_bits(((k + 127) as u32) << 23)
}

/// Pack linear RGB into VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 (the algorithm of
/// EXT_texture_shared_exponent, rounding to nearest): R in bits 0–8, G in
/// 9–17, B in 18–26, the shared exponent (bias 15) in 27–31.
pub fn pack_e5b9g9r9(v: Vec3) -> u32 {
    let clamp = |c: f32| if c.is_nan() || c <= 0.0 { 0.0 } else { c.min(RGB9E5_MAX) };
    let (r, g, b) = (clamp(v.x), clamp(v.y), clamp(v.z));
    let maxc = r.max(g).max(b);
    // floor(log2(maxc)), at least −16 (B + 1): exact from the bits.
    let floor_log2 = if maxc < pow2(-16) {
        -16
    } else {
        ((maxc.to_bits() >> 23) & 0xFF) as i32 - 127
    };
    let mut exp = floor_log2 + 1 + 15; // 0..=31
    let mut step = pow2(exp - 15 - 9);
    if (maxc / step + 0.5).floor() >= 512.0 {
        exp += 1;
        step *= 2.0;
    }
    let q = |c: f32| ((c / step + 0.5).floor() as u32).min(511);
    q(r) | (q(g) << 9) | (q(b) << 18) | ((exp as u32) << 27)
}

/// Unpack VK_FORMAT_E5B9G9R9_UFLOAT_PACK32.
pub fn unpack_e5b9g9r9(p: u32) -> Vec3 {
    let step = pow2((p >> 27) as i32 - 15 - 9);
    Vec3::new(
        (p & 0x1FF) as f32 * step,
        ((p >> 9) & 0x1FF) as f32 * step,
        ((p >> 18) & 0x1FF) as f32 * step,
    )
}

// ---------------------------------------------------------------- writing

fn align_up(x: usize, a: usize) -> usize {
    x.div_ceil(a) * a
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

fn check_cube(cube: &CubeMap) -> Result<(), String> {
    let Some(first) = cube.levels.first() else {
        return Err("cube map has no levels".into());
    };
    let size = first.size;
    check_dimensions(size, size)?;
    let full = (usize::BITS - size.leading_zeros()) as usize;
    if cube.levels.len() > full {
        return Err(format!(
            "cube map has {} levels, more than the {full} of a full chain from {size}",
            cube.levels.len()
        ));
    }
    for (i, level) in cube.levels.iter().enumerate() {
        let expected = (size >> i).max(1);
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

/// Encode `cube` (all its levels) as a KTX2 cube map in `format`, with
/// `KTXwriter` and `metadata` as key/value data. Keys must be non-empty,
/// unique, free of NUL and must not start with the reserved `KTX`/`ktx`.
pub fn encode_ktx2_cube(cube: &CubeMap, format: Ktx2Format, metadata: &[(&str, &str)]) -> Result<Vec<u8>, IoError> {
    check_cube(cube).map_err(|m| IoError::without_path(format!("cannot encode KTX2: {m}")))?;
    let kvd = key_value_data(metadata).map_err(|m| IoError::without_path(format!("cannot encode KTX2: {m}")))?;
    let dfd_block = format.dfd_block();
    let levels = cube.levels.len();
    let size = cube.size();
    let texel = format.texel_bytes();
    let level_align = texel / gcd(texel, 4) * 4; // lcm(texel size, 4)

    let dfd_offset = HEADER_LEN + LEVEL_INDEX_ENTRY_LEN * levels;
    let dfd_len = 4 + dfd_block.len();
    let kvd_offset = dfd_offset + dfd_len;
    let mut pos = kvd_offset + kvd.len();
    // Level data, smallest mip first.
    let mut offsets = vec![0usize; levels];
    for i in (0..levels).rev() {
        pos = align_up(pos, level_align);
        offsets[i] = pos;
        let n = cube.levels[i].size;
        pos += 6 * n * n * texel;
    }
    let total = pos;
    if u32::try_from(kvd_offset + kvd.len()).is_err() {
        return Err(IoError::without_path("cannot encode KTX2: metadata too large"));
    }

    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&KTX2_IDENTIFIER);
    let kvd_offset_field = if kvd.is_empty() { 0 } else { kvd_offset };
    for word in [
        format.vk_format(),
        format.type_size(),
        size as u32, // pixelWidth
        size as u32, // pixelHeight
        0,           // pixelDepth
        0,           // layerCount
        6,           // faceCount
        levels as u32,
        0, // supercompressionScheme
        dfd_offset as u32,
        dfd_len as u32,
        kvd_offset_field as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteOffset
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteLength
    for (i, level) in cube.levels.iter().enumerate() {
        let len = (6 * level.size * level.size * texel) as u64;
        out.extend_from_slice(&(offsets[i] as u64).to_le_bytes());
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&len.to_le_bytes()); // uncompressedByteLength
    }
    out.extend_from_slice(&(dfd_len as u32).to_le_bytes());
    out.extend_from_slice(&dfd_block);
    out.extend_from_slice(&kvd);
    for i in (0..levels).rev() {
        out.resize(offsets[i], 0);
        for face in &cube.levels[i].faces {
            for &v in face {
                format.encode_texel(v, &mut out);
            }
        }
    }
    debug_assert_eq!(out.len(), total);
    Ok(out)
}

/// Write `cube` as a KTX2 file (atomically; see [`encode_ktx2_cube`]).
pub fn write_ktx2_cube(
    path: &Path,
    cube: &CubeMap,
    format: Ktx2Format,
    metadata: &[(&str, &str)],
) -> Result<(), IoError> {
    let bytes = encode_ktx2_cube(cube, format, metadata).map_err(|e| e.with_path(path))?;
    write_atomic(path, &bytes)
}

// ---------------------------------------------------------------- metadata

/// Key/value key of lumo's machine-readable roughness table: the
/// perceptual roughness of every mip, finest first, as space-separated
/// decimals ("0 0.125 0.25 …").
pub const KEY_MIP_ROUGHNESS: &str = "lumo.mipRoughness";
/// Key of lumo's sentence describing the mapping ("mip m of 9 holds
/// perceptual roughness m/8 …"); files from before [`KEY_MIP_ROUGHNESS`]
/// carry only this one.
pub const KEY_ROUGHNESS_MAPPING: &str = "lumo.roughnessMapping";
/// Key of lumo's description of the filter.
pub const KEY_FILTER: &str = "lumo.filter";

/// The value of [`KEY_MIP_ROUGHNESS`] for a chain whose mip m holds `table[m]`.
pub fn mip_roughness_value(table: &[f32]) -> String {
    table.iter().map(|r| format!("{r}")).collect::<Vec<_>>().join(" ")
}

/// How a baked chain of `mip_count` levels maps mips to roughness, from its
/// key/value data: lumo's table ([`KEY_MIP_ROUGHNESS`]) when present; else
/// the "m/K" of an older lumo file's [`KEY_ROUGHNESS_MAPPING`]; else (files
/// of other tools, glTF-IBL-Sampler's among them) the linear m/(M − 1).
/// A table that does not fit the chain is an error, not a guess.
pub fn roughness_mapping(metadata: &[(String, String)], mip_count: usize) -> Result<RoughnessMapping, String> {
    let get = |key: &str| metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str());
    if let Some(v) = get(KEY_MIP_ROUGHNESS) {
        let table = v
            .split_ascii_whitespace()
            .map(|t| t.parse::<f32>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| format!("{KEY_MIP_ROUGHNESS} '{v}' is not a list of numbers"))?;
        return RoughnessMapping::from_table(table, mip_count).map_err(|e| format!("{KEY_MIP_ROUGHNESS}: {e}"));
    }
    if let Some(v) = get(KEY_ROUGHNESS_MAPPING) {
        // "... roughness m/K ...": mip m holds m/K.
        let k = v
            .split("m/")
            .nth(1)
            .map(|rest| rest.chars().take_while(char::is_ascii_digit).collect::<String>())
            .and_then(|d| d.parse::<usize>().ok());
        return match k {
            Some(k) if k == mip_count.saturating_sub(1) => Ok(RoughnessMapping::Linear),
            Some(k) if k >= mip_count.saturating_sub(1) && k > 0 => {
                RoughnessMapping::from_table((0..mip_count).map(|m| m as f32 / k as f32).collect(), mip_count)
            }
            _ => Err(format!(
                "{KEY_ROUGHNESS_MAPPING} '{v}' does not fit a chain of {mip_count} mips"
            )),
        };
    }
    Ok(RoughnessMapping::Linear)
}

// ---------------------------------------------------------------- reading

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

/// Readable formats: (name, bytes per texel).
fn read_format(vk: u32) -> Option<(&'static str, usize)> {
    Some(match vk {
        VK_FORMAT_R16G16B16_SFLOAT => ("R16G16B16_SFLOAT", 6),
        VK_FORMAT_R16G16B16A16_SFLOAT => ("R16G16B16A16_SFLOAT", 8),
        VK_FORMAT_R32G32B32_SFLOAT => ("R32G32B32_SFLOAT", 12),
        VK_FORMAT_R32G32B32A32_SFLOAT => ("R32G32B32A32_SFLOAT", 16),
        VK_FORMAT_B10G11R11_UFLOAT_PACK32 => ("B10G11R11_UFLOAT_PACK32", 4),
        VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 => ("E5B9G9R9_UFLOAT_PACK32", 4),
        _ => return None,
    })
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
    let clean = |c: f32| if c.is_finite() && c > 0.0 { c } else { 0.0 };
    Vec3::new(clean(v.x), clean(v.y), clean(v.z))
}

fn decode(b: &[u8]) -> Result<(CubeMap, Vec<(String, String)>), String> {
    if b.len() < 12 || b[..12] != KTX2_IDENTIFIER {
        return Err(
            if b.len() >= 12 && b[..12] == [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x31, 0x31, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A] {
                "a KTX 1.1 file, not KTX 2.0".to_string()
            } else {
                "not a KTX2 file (bad identifier)".to_string()
            },
        );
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

    if scheme != 0 {
        return Err(format!(
            "KTX2 supercompression scheme {scheme} ({}) is not supported (only uncompressed files)",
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
    let Some((format_name, texel)) = read_format(vk) else {
        return Err(format!(
            "unsupported KTX2 vkFormat {vk} (expected R16G16B16A16_SFLOAT, R16G16B16_SFLOAT, R32G32B32A32_SFLOAT, \
             R32G32B32_SFLOAT, B10G11R11_UFLOAT_PACK32 or E5B9G9R9_UFLOAT_PACK32)"
        ));
    };
    if width != height {
        return Err(format!("corrupt KTX2 cube map: faces are {width}x{height}, not square"));
    }
    let size = width as usize;
    check_dimensions(size, size)?;
    let full = (u32::BITS - width.leading_zeros()) as usize;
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
        let (offset, len) = (u64_at(b, e), u64_at(b, e + 8));
        let n = (size >> i).max(1);
        let expected = 6 * (n * n) as u64 * texel as u64;
        if len != expected {
            return Err(format!(
                "corrupt KTX2: mip {i} holds {len} bytes, expected {expected} for six {n}x{n} {format_name} faces"
            ));
        }
        let data = &b[section(&format!("mip {i}"), offset, len, b.len())?];
        let faces: [Vec<Vec3>; 6] = std::array::from_fn(|f| {
            data[f * n * n * texel..(f + 1) * n * n * texel]
                .chunks_exact(texel)
                .map(|t| decode_texel(vk, t))
                .collect()
        });
        cube_levels.push(CubeLevel::new(n, faces));
    }
    Ok((CubeMap { levels: cube_levels }, metadata))
}
