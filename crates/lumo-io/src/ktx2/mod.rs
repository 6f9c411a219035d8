//! KTX 2.0 cube maps (Khronos KTX File Format Specification 2.0).
//!
//! Writing: a cube map with all its mip levels, in one of five formats
//! ([`Ktx2Format`]), stored as they are or Zstandard-supercompressed level
//! by level ([`Ktx2Encoding`]; scheme 2, levels then unaligned as the
//! specification asks); the file carries the identifier, the
//! header (pixelDepth 0, layerCount 0, faceCount 6, levelCount = mips), the
//! level index, a Basic Data Format Descriptor matching the Khronos
//! `dfdutils` descriptor of the format (linear transfer, BT.709 primaries,
//! RGBSDA model), and key/value data: `KTXwriter` = `lumo VERSION` plus the
//! caller's pairs, sorted by key as the specification requires. Level data
//! is laid out smallest mip first, each level aligned to
//! lcm(texel size, 4) bytes (1 when supercompressed); within a level the six faces follow each
//! other in the order +X −X +Y −Y +Z −Z, rows top (t = 0) first.
//!
//! Reading: non-array (layerCount 0 or 1), non-3-D cube maps, stored as
//! they are or Zstandard-supercompressed (each level inflated into a
//! buffer of exactly the size its dimensions give, never more), in
//! RGBA16F, RGB16F, RGBA32F, RGB32F, B10G11R11, E5B9G9R9 or BC6H — lumo's own files and those of other tools (glTF-IBL-Sampler
//! writes RGBA16F/RGBA32F). Every offset and length is checked against the
//! file size before use, so a truncated or corrupt file is an [`IoError`],
//! never a panic, and nothing is allocated beyond a small multiple of the
//! file size (of a supercompressed file: beyond what its dimensions, held
//! to lumo's image limits, give). Alpha is ignored; NaN, ±Inf and negative channels read as 0.
//! The levels stored are returned as they are (a file with fewer than the
//! full chain gives a [`CubeMap`] with fewer levels).
//!
//! # Where things are
//! One concept per file, every public item re-exported here so that callers
//! write `lumo_io::ktx2::NAME` whatever file it lives in:
//! - this file: the container's constants and [`Ktx2Format`], shared by
//!   both directions;
//! - `write.rs`: the container writer ([`encode_ktx2_cube`],
//!   [`write_ktx2_cube`]) and the Data Format Descriptors;
//! - `read.rs`: the container reader ([`read_ktx2_cube`],
//!   [`decode_ktx2_cube`]) with its bounds checks;
//! - `bc6h.rs`: BC6H faces, encoded and decoded block by block;
//! - `packed.rs`: the packed floats (f32 → half saturating, B10G11R11,
//!   E5B9G9R9), pure bit arithmetic that knows nothing of files;
//! - `metadata.rs`: lumo's own key/value schema on top of the container —
//!   the keys, the texts `lumo bake` writes, and how a reader recovers the
//!   mip ↔ roughness mapping from them.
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
//! - BC6H (unsigned, `bc6h.rs`): each 4×4 block holds two or four
//!   endpoints in a 16-bit-float-like integer space and 3- or 4-bit
//!   interpolation weights, so a texel's error depends on its neighbours:
//!   smooth prefiltered mips come through within a few per cent, a sharp
//!   sun edge in mip 0 loses more (docs/targets.md has the figures). The
//!   encoder is Intel's ISPC Texture Compressor kernel as the
//!   `block_compression` crate ports it, at [`BC6H_SETTINGS`]; mips below
//!   4×4 are padded by repeating their edge texels. 1 byte per texel.
//!
//! [`IoError`]: crate::error::IoError
//! [`CubeMap`]: lumo_core::environment::cube::CubeMap

mod bc6h;
mod metadata;
mod packed;
mod read;
mod write;

pub use bc6h::BC6H_SETTINGS;
pub use metadata::{
    chain_metadata, mapping_sentence, mip_roughness_value, roughness_mapping, FILTER_DESCRIPTION,
    IRRADIANCE_DESCRIPTION, KEY_FILTER, KEY_IRRADIANCE, KEY_MIP_ROUGHNESS, KEY_ROUGHNESS_MAPPING,
};
pub use packed::{
    f32_to_half_saturating, pack_b10g11r11, pack_e5b9g9r9, unpack_b10g11r11, unpack_e5b9g9r9, RGB9E5_MAX,
};
pub use read::{decode_ktx2_cube, read_ktx2_cube};
pub use write::{encode_ktx2_cube, write_ktx2_cube};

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
/// VK_FORMAT_BC6H_UFLOAT_BLOCK.
pub const VK_FORMAT_BC6H_UFLOAT_BLOCK: u32 = 143;
/// VK_FORMAT_BC6H_SFLOAT_BLOCK (read only).
pub const VK_FORMAT_BC6H_SFLOAT_BLOCK: u32 = 144;

/// Bytes of the fixed header (identifier included) before the level index.
const HEADER_LEN: usize = 80;
/// Bytes of one level-index entry (byteOffset, byteLength,
/// uncompressedByteLength, each a u64).
const LEVEL_INDEX_ENTRY_LEN: usize = 24;

/// Texel formats [`encode_ktx2_cube`] writes (see the module docs for their
/// precision).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Ktx2Format {
    /// VK_FORMAT_R16G16B16A16_SFLOAT (97): half floats, alpha 1.
    #[default]
    #[cfg_attr(feature = "clap", value(name = "rgba16f"))]
    Rgba16Float,
    /// VK_FORMAT_B10G11R11_UFLOAT_PACK32 (122): packed unsigned floats.
    #[cfg_attr(feature = "clap", value(name = "b10g11r11"))]
    B10G11R11Ufloat,
    /// VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 (123): shared-exponent RGB.
    #[cfg_attr(feature = "clap", value(name = "rgb9e5"))]
    E5B9G9R9Ufloat,
    /// VK_FORMAT_R32G32B32A32_SFLOAT (109): full floats, alpha 1 (lossless
    /// apart from the clamp of negatives and NaN to 0).
    #[cfg_attr(feature = "clap", value(name = "rgba32f"))]
    Rgba32Float,
    /// VK_FORMAT_BC6H_UFLOAT_BLOCK (143): BC6H, 4×4 texels in 16 bytes
    /// (1 byte per texel), unsigned half floats; lossy (see the module
    /// docs). Desktop GPUs sample it natively (wgpu's
    /// `TEXTURE_COMPRESSION_BC`); most phones and WebGL do not.
    #[cfg_attr(feature = "clap", value(name = "bc6h"))]
    Bc6hUfloat,
}

impl Ktx2Format {
    /// The Vulkan format number written as `vkFormat`.
    pub fn vk_format(self) -> u32 {
        match self {
            Ktx2Format::Rgba16Float => VK_FORMAT_R16G16B16A16_SFLOAT,
            Ktx2Format::B10G11R11Ufloat => VK_FORMAT_B10G11R11_UFLOAT_PACK32,
            Ktx2Format::E5B9G9R9Ufloat => VK_FORMAT_E5B9G9R9_UFLOAT_PACK32,
            Ktx2Format::Rgba32Float => VK_FORMAT_R32G32B32A32_SFLOAT,
            Ktx2Format::Bc6hUfloat => VK_FORMAT_BC6H_UFLOAT_BLOCK,
        }
    }

    /// lumo's short name of the format (the `--format` value, and the format
    /// part of Bevy's file names): rgba16f, b10g11r11, rgb9e5, rgba32f, bc6h.
    pub fn name(self) -> &'static str {
        match self {
            Ktx2Format::Rgba16Float => "rgba16f",
            Ktx2Format::B10G11R11Ufloat => "b10g11r11",
            Ktx2Format::E5B9G9R9Ufloat => "rgb9e5",
            Ktx2Format::Rgba32Float => "rgba32f",
            Ktx2Format::Bc6hUfloat => "bc6h",
        }
    }

    /// Side of the format's texel block: 4 for BC6H, 1 for the others.
    pub fn block_side(self) -> usize {
        match self {
            Ktx2Format::Bc6hUfloat => 4,
            _ => 1,
        }
    }

    /// Bytes per texel block (per texel for the uncompressed formats).
    pub fn block_bytes(self) -> usize {
        match self {
            Ktx2Format::Rgba16Float => 8,
            Ktx2Format::B10G11R11Ufloat | Ktx2Format::E5B9G9R9Ufloat => 4,
            Ktx2Format::Rgba32Float | Ktx2Format::Bc6hUfloat => 16,
        }
    }

    /// Bytes of one `n`×`n` face: whole blocks, a mip smaller than a block
    /// taking one (the KTX2 specification's level size rule).
    pub fn face_bytes(self, n: usize) -> usize {
        n.div_ceil(self.block_side()).pow(2) * self.block_bytes()
    }

    /// The header's `typeSize`: component size, 4 for the packed formats,
    /// 1 for block-compressed ones.
    pub fn type_size(self) -> u32 {
        match self {
            Ktx2Format::Bc6hUfloat => 1,
            Ktx2Format::Rgba16Float => 2,
            Ktx2Format::B10G11R11Ufloat | Ktx2Format::E5B9G9R9Ufloat | Ktx2Format::Rgba32Float => 4,
        }
    }

    /// The Vulkan name of the format.
    pub fn vk_name(self) -> &'static str {
        match self {
            Ktx2Format::Rgba16Float => "R16G16B16A16_SFLOAT",
            Ktx2Format::B10G11R11Ufloat => "B10G11R11_UFLOAT_PACK32",
            Ktx2Format::E5B9G9R9Ufloat => "E5B9G9R9_UFLOAT_PACK32",
            Ktx2Format::Rgba32Float => "R32G32B32A32_SFLOAT",
            Ktx2Format::Bc6hUfloat => "BC6H_UFLOAT_BLOCK",
        }
    }
}

/// Supercompression scheme 2 of the specification: each mip level's bytes
/// compressed as one Zstandard frame (what Bevy's `*_zstd.ktx2` assets and
/// `ktx create --zstd` use).
pub const SUPERCOMPRESSION_ZSTD: u32 = 2;

/// Zstandard level lumo writes by default: 3, zstd's own default. On a
/// 256² rgb9e5 chain of a 1024×512 map (sunrise) it stores 1.71 MB of
/// 2.10 MB in 0.07 s; level 19 stores 1.57 MB but takes 0.6 s more per
/// map, which a batch of a hundred maps pays a hundred times (`--zstd 19`
/// when the files matter more than the time). Prefiltered floats compress
/// little: their low mantissa bits are noise.
pub const DEFAULT_ZSTD_LEVEL: i32 = 3;

/// How the texels of a KTX2 file are stored: the texel format, and the
/// Zstandard level of the supercompression (`None`: stored as they are).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Ktx2Encoding {
    pub format: Ktx2Format,
    pub zstd_level: Option<i32>,
}

impl From<Ktx2Format> for Ktx2Encoding {
    fn from(format: Ktx2Format) -> Self {
        Ktx2Encoding {
            format,
            zstd_level: None,
        }
    }
}

/// `x` rounded up to a multiple of `a` (the container's alignment rule, for
/// key/value entries and level data alike).
fn align_up(x: usize, a: usize) -> usize {
    x.div_ceil(a) * a
}

/// Levels of a full mip chain from `size`² down to 1² (`⌊log2 size⌋ + 1`).
fn full_chain_levels(size: usize) -> usize {
    (usize::BITS - size.leading_zeros()) as usize
}

/// Side of mip `level` of a chain from `size`² (at least 1).
fn mip_size(size: usize, level: usize) -> usize {
    (size >> level).max(1)
}
