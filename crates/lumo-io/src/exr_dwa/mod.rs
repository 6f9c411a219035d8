//! Pure-Rust decoder for DWAA/DWAB-compressed scanline OpenEXR files.
//!
//! DWA (DreamWorks Animation's lossy codec) is common for HDR environment
//! maps (Blender, Poly Haven). The container (header, offset table, chunk
//! framing) is read with the `exr` crate; each chunk is decompressed here:
//!
//! * `block`: per-block counters, section framing, channel dispatch;
//! * `rules`: channel classification into lossy / RLE / zlib schemes;
//! * `huffman`: OpenEXR's static Huffman code for the AC coefficients;
//! * `lossy`, `dct`, `tables`: the lossy 8x8 DCT path;
//! * `streams`: zlib, the DC predictor and byte RLE.
//!
//! The output matches libOpenEXR (3.1, x86-64 with AVX) bit for bit on the
//! files we test against; see `tests/dwa.rs`.

mod block;
mod dct;
mod huffman;
mod lossy;
mod rules;
mod streams;
mod tables;

use ::exr::block::chunk::CompressedBlock;
use ::exr::compression::Compression;
use ::exr::meta::attribute::SampleType;
use ::exr::meta::BlockDescription;
use block::{decode_block, ChannelSpec};
use rules::SampleKind;
use std::io::Cursor;

/// One decoded channel of a scanline OpenEXR image, full data window, rows top first.
#[derive(Debug, Clone)]
pub struct DwaChannel {
    pub name: String,
    pub values: Vec<f32>,
}

/// A decoded image: every channel has `width * height` values.
#[derive(Debug, Clone)]
pub struct DwaImage {
    pub width: usize,
    pub height: usize,
    pub channels: Vec<DwaChannel>,
}

impl DwaImage {
    /// The channel with exactly this name, if any.
    pub fn channel(&self, name: &str) -> Option<&DwaChannel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// Why a DWA file could not be decoded.
#[derive(Debug, thiserror::Error)]
pub enum DwaError {
    /// The OpenEXR container (header, offsets, chunk framing) is invalid.
    #[error("invalid OpenEXR file: {0}")]
    Container(String),
    /// A valid file this decoder does not handle (not DWA, tiled, deep, ...).
    #[error("unsupported OpenEXR file: {0}")]
    Unsupported(String),
    /// A compressed block is corrupt or truncated.
    #[error("corrupt {compression} block at line {line}: {reason}")]
    CorruptBlock {
        compression: &'static str,
        line: i64,
        reason: String,
    },
    /// Some scanlines are not covered by any block.
    #[error("OpenEXR file has no block for line {line}")]
    MissingBlock { line: i64 },
}

/// Upper bound on decoded samples (width * height * channels), so a corrupt
/// header cannot make us allocate absurd amounts of memory.
use crate::limits::MAX_DWA_SAMPLES as MAX_SAMPLES;

/// Split an uncompressed block (per scanline, per channel) into channels.
fn decode_raw(data: &[u8], specs: &[ChannelSpec], width: usize, lines: usize) -> Vec<Vec<f32>> {
    let mut out: Vec<Vec<f32>> = specs.iter().map(|_| Vec::with_capacity(width * lines)).collect();
    let mut rest = data;
    for _ in 0..lines {
        for (spec, dst) in specs.iter().zip(out.iter_mut()) {
            let size = spec.kind.bytes();
            let (row, tail) = rest.split_at(width * size);
            dst.extend(row.chunks_exact(size).map(|b| block::sample_to_f32(spec.kind, b)));
            rest = tail;
        }
    }
    out
}

/// Decode a whole scanline EXR file whose compression is DWAA or DWAB.
pub fn decode_dwa_exr(bytes: &[u8]) -> Result<DwaImage, DwaError> {
    let reader = ::exr::block::read(Cursor::new(bytes), false).map_err(|e| DwaError::Container(e.to_string()))?;
    let header = reader
        .headers()
        .first()
        .ok_or_else(|| DwaError::Container("no header".into()))?
        .clone();

    let (compression, lines_per_block) = match header.compression {
        Compression::DWAA(_) => ("DWAA", 32usize),
        Compression::DWAB(_) => ("DWAB", 256usize),
        other => {
            return Err(DwaError::Unsupported(format!(
                "compression is {other}, not DWAA or DWAB"
            )))
        }
    };
    if header.deep || !matches!(header.blocks, BlockDescription::ScanLines) {
        return Err(DwaError::Unsupported("only flat scanline images are supported".into()));
    }

    let width = header.layer_size.0;
    let height = header.layer_size.1;
    let min_y = i64::from(header.own_attributes.layer_position.1);
    let mut specs = Vec::new();
    for ch in &header.channels.list {
        if ch.sampling.0 != 1 || ch.sampling.1 != 1 {
            return Err(DwaError::Unsupported(format!("channel {} is subsampled", ch.name)));
        }
        let kind = match ch.sample_type {
            SampleType::U32 => SampleKind::Uint,
            SampleType::F16 => SampleKind::Half,
            SampleType::F32 => SampleKind::Float,
        };
        specs.push(ChannelSpec {
            name: ch.name.to_string(),
            kind,
            linear: ch.quantize_linearly,
        });
    }
    width
        .checked_mul(height)
        .and_then(|p| p.checked_mul(specs.len()))
        .filter(|&s| s <= MAX_SAMPLES)
        .ok_or_else(|| DwaError::Unsupported(format!("image of {width}x{height} is too large")))?;

    let mut channels: Vec<Vec<f32>> = vec![vec![0.0; width * height]; specs.len()];
    let block_count = height.div_ceil(lines_per_block);
    let mut seen = vec![false; block_count];

    // Read all chunks first, so a truncated file fails before any decoding.
    let chunks = reader
        .all_chunks(false)
        .map_err(|e| DwaError::Container(e.to_string()))?
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| DwaError::Container(e.to_string()))?;
    for chunk in chunks {
        if chunk.layer_index != 0 {
            continue;
        }
        let block = match chunk.compressed_block {
            CompressedBlock::ScanLine(b) => b,
            _ => return Err(DwaError::Unsupported("unexpected non-scanline chunk".into())),
        };
        let line = i64::from(block.y_coordinate);
        let corrupt = |reason: String| DwaError::CorruptBlock {
            compression,
            line,
            reason,
        };
        let row0 = usize::try_from(line - min_y)
            .ok()
            .filter(|r| r % lines_per_block == 0 && *r < height)
            .ok_or_else(|| corrupt("block y coordinate is outside the data window".into()))?;
        let index = row0 / lines_per_block;
        if std::mem::replace(&mut seen[index], true) {
            return Err(corrupt("duplicate block".into()));
        }
        let lines = lines_per_block.min(height - row0);
        let data = &block.compressed_pixels_le;
        // OpenEXR stores a block uncompressed when compression would not
        // make it smaller.
        let raw_size = lines * width * specs.iter().map(|s| s.kind.bytes()).sum::<usize>();
        let decoded = if data.len() >= raw_size {
            decode_raw(&data[..raw_size], &specs, width, lines)
        } else {
            decode_block(data, &specs, width, lines).map_err(corrupt)?
        };
        for (dst, src) in channels.iter_mut().zip(decoded) {
            dst[row0 * width..(row0 + lines) * width].copy_from_slice(&src);
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(DwaError::MissingBlock {
            line: min_y + (missing * lines_per_block) as i64,
        });
    }

    Ok(DwaImage {
        width,
        height,
        channels: specs
            .into_iter()
            .zip(channels)
            .map(|(s, values)| DwaChannel { name: s.name, values })
            .collect(),
    })
}
