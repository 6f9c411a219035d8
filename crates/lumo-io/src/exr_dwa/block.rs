//! Decompression of one DWAA/DWAB block (a run of scanlines).
//!
//! A block starts with eleven little-endian u64 counters (version, then the
//! sizes of the UNKNOWN, AC, DC and RLE sections and the AC/DC value counts,
//! then the AC compression method). Version 2 blocks follow with their channel
//! rules. Then come the sections in the order UNKNOWN (zlib), AC (static
//! Huffman or zlib), DC (zlib + ZIP predictor), RLE (zlib + byte RLE).

use super::huffman;
use super::lossy::{decode_group, AcCursor};
use super::rules::{classify, legacy_rules, parse_rules, SampleKind, Scheme};
use super::streams::{inflate_exact, rle_decode, unzip_predictor};
use super::tables::to_linear_table;
use half::f16;

/// What the block decoder needs to know about a channel.
pub(crate) struct ChannelSpec {
    pub name: String,
    pub kind: SampleKind,
    /// `pLinear`: stored without the perceptual transfer curve.
    pub linear: bool,
}

const NUM_COUNTERS: usize = 11;
const HEADER_BYTES: usize = NUM_COUNTERS * 8;

struct Counters {
    version: u64,
    unknown_uncompressed: u64,
    unknown_compressed: u64,
    ac_compressed: u64,
    dc_compressed: u64,
    rle_compressed: u64,
    rle_uncompressed: u64,
    rle_raw: u64,
    ac_count: u64,
    dc_count: u64,
    ac_compression: u64,
}

fn read_counters(data: &[u8]) -> Result<Counters, String> {
    let head = data.get(..HEADER_BYTES).ok_or("block header is truncated")?;
    let mut v = [0u64; NUM_COUNTERS];
    for (i, chunk) in head.chunks_exact(8).enumerate() {
        let mut b = [0u8; 8];
        b.copy_from_slice(chunk);
        v[i] = u64::from_le_bytes(b);
    }
    Ok(Counters {
        version: v[0],
        unknown_uncompressed: v[1],
        unknown_compressed: v[2],
        ac_compressed: v[3],
        dc_compressed: v[4],
        rle_compressed: v[5],
        rle_uncompressed: v[6],
        rle_raw: v[7],
        ac_count: v[8],
        dc_count: v[9],
        ac_compression: v[10],
    })
}

/// Convert a size read from the block to usize, refusing values above `max`
/// (the most the block's geometry allows) so nothing absurd is allocated.
fn checked_size(value: u64, max: usize, what: &str) -> Result<usize, String> {
    match usize::try_from(value) {
        Ok(v) if v <= max => Ok(v),
        _ => Err(format!(
            "declared {what} {value} exceeds what the block can hold ({max})"
        )),
    }
}

/// Take the next `len` bytes of the block as one section.
fn section<'a>(data: &'a [u8], pos: &mut usize, len: u64, what: &str) -> Result<&'a [u8], String> {
    let end = usize::try_from(len)
        .ok()
        .and_then(|l| pos.checked_add(l))
        .filter(|&end| end <= data.len())
        .ok_or_else(|| format!("{what} section extends past the end of the block"))?;
    let s = &data[*pos..end];
    *pos = end;
    Ok(s)
}

pub(crate) fn sample_to_f32(kind: SampleKind, bytes: &[u8]) -> f32 {
    match kind {
        SampleKind::Half => f16::from_bits(u16::from_le_bytes([bytes[0], bytes[1]])).to_f32(),
        SampleKind::Float => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        SampleKind::Uint => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
    }
}

/// Decode one block of `lines` scanlines of `width` pixels. Returns each
/// channel's samples (row-major, `width * lines`), in `channels` order.
pub(crate) fn decode_block(
    data: &[u8],
    channels: &[ChannelSpec],
    width: usize,
    lines: usize,
) -> Result<Vec<Vec<f32>>, String> {
    let counters = read_counters(data)?;
    let mut pos = HEADER_BYTES;
    if counters.version > 2 {
        return Err(format!("unsupported DWA block version {}", counters.version));
    }
    let rules = if counters.version < 2 {
        legacy_rules()
    } else {
        let size_bytes = data.get(pos..pos + 2).ok_or("channel rules are truncated")?;
        let rule_size = usize::from(u16::from_le_bytes([size_bytes[0], size_bytes[1]]));
        if rule_size < 2 {
            return Err("channel rule size is corrupt".into());
        }
        let rule_bytes = data
            .get(pos + 2..pos + rule_size)
            .ok_or("channel rules are truncated")?;
        pos += rule_size;
        parse_rules(rule_bytes)?
    };

    let names: Vec<(&str, SampleKind)> = channels.iter().map(|c| (c.name.as_str(), c.kind)).collect();
    let class = classify(&names, &rules);
    for set in &class.csc_sets {
        if set.iter().any(|&c| class.schemes[c] != Scheme::LossyDct) {
            return Err("bad compression scheme in an R,G,B set".into());
        }
    }

    let pixels = width * lines;
    let blocks = width.div_ceil(8) * lines.div_ceil(8);
    let bytes_of = |scheme: Scheme| -> usize {
        channels
            .iter()
            .zip(&class.schemes)
            .filter(|(_, &s)| s == scheme)
            .map(|(c, _)| pixels * c.kind.bytes())
            .sum()
    };
    let lossy_channels = class.schemes.iter().filter(|&&s| s == Scheme::LossyDct).count();
    let unknown_bytes = bytes_of(Scheme::Unknown);
    let rle_bytes = bytes_of(Scheme::Rle);

    let unknown_section = section(data, &mut pos, counters.unknown_compressed, "UNKNOWN")?;
    let ac_section = section(data, &mut pos, counters.ac_compressed, "AC")?;
    let dc_section = section(data, &mut pos, counters.dc_compressed, "DC")?;
    let rle_section = section(data, &mut pos, counters.rle_compressed, "RLE")?;

    // UNKNOWN: channels stored losslessly, planar, zlib'd.
    let unknown = if unknown_bytes > 0 {
        let declared = checked_size(counters.unknown_uncompressed, unknown_bytes, "unknownUncompressedSize")?;
        if declared < unknown_bytes || unknown_section.is_empty() {
            return Err("UNKNOWN stream ends early".into());
        }
        inflate_exact(unknown_section, declared, "UNKNOWN")?
    } else {
        Vec::new()
    };

    // AC coefficients of all lossy channels.
    let ac_count = checked_size(counters.ac_count, lossy_channels * blocks * 63, "AC value count")?;
    let ac_values: Vec<u16> = if ac_section.is_empty() {
        Vec::new()
    } else {
        match counters.ac_compression {
            0 => huffman::decode(ac_section, ac_count)?,
            1 => inflate_exact(ac_section, ac_count * 2, "AC")?
                .chunks_exact(2)
                .map(|b| u16::from_le_bytes([b[0], b[1]]))
                .collect(),
            other => return Err(format!("unknown AC compression method {other}")),
        }
    };

    // DC coefficients: one per 8x8 block and lossy channel.
    let dc_count = checked_size(counters.dc_count, lossy_channels * blocks, "DC value count")?;
    let dc_values: Vec<u16> = if dc_section.is_empty() {
        Vec::new()
    } else {
        unzip_predictor(inflate_exact(dc_section, dc_count * 2, "DC")?)
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
            .collect()
    };

    // RLE channels: byte planes, RLE'd, then zlib'd.
    let rle = if rle_bytes > 0 {
        let raw = checked_size(counters.rle_raw, rle_bytes, "rleRawSize")?;
        if raw < rle_bytes {
            return Err("RLE stream ends early".into());
        }
        // Byte RLE at worst doubles (plus one count byte per 128).
        let packed = checked_size(counters.rle_uncompressed, 2 * rle_bytes + 2, "rleUncompressedSize")?;
        rle_decode(&inflate_exact(rle_section, packed, "RLE")?, raw)?
    } else {
        Vec::new()
    };

    let mut out: Vec<Vec<f32>> = vec![Vec::new(); channels.len()];

    // Lossy groups: R,G,B sets first, then single channels, in order.
    let lut = to_linear_table();
    let mut ac = AcCursor {
        values: &ac_values,
        pos: 0,
    };
    let mut dc_pos = 0;
    let mut groups: Vec<(Vec<usize>, bool)> = class.csc_sets.iter().map(|s| (s.to_vec(), false)).collect();
    let mut in_set = vec![false; channels.len()];
    for &c in class.csc_sets.iter().flatten() {
        in_set[c] = true;
    }
    for (c, spec) in channels.iter().enumerate() {
        if class.schemes[c] == Scheme::LossyDct && !in_set[c] {
            groups.push((vec![c], spec.linear));
        }
    }
    for (members, linear) in groups {
        let dc = dc_values.get(dc_pos..).unwrap_or(&[]);
        let table = if linear { None } else { Some(lut) };
        let planes = decode_group(width, lines, members.len(), &mut ac, dc, table)?;
        dc_pos += members.len() * blocks;
        for (&c, plane) in members.iter().zip(planes) {
            out[c] = plane.into_iter().map(|b| f16::from_bits(b).to_f32()).collect();
        }
    }

    // Lossless channels, planar in channel order within their section.
    let mut unknown_pos = 0;
    let mut rle_pos = 0;
    for (c, spec) in channels.iter().enumerate() {
        let size = spec.kind.bytes();
        match class.schemes[c] {
            Scheme::LossyDct => {}
            Scheme::Unknown => {
                let bytes = &unknown[unknown_pos..unknown_pos + pixels * size];
                unknown_pos += pixels * size;
                out[c] = bytes.chunks_exact(size).map(|b| sample_to_f32(spec.kind, b)).collect();
            }
            Scheme::Rle => {
                let planes = &rle[rle_pos..rle_pos + pixels * size];
                rle_pos += pixels * size;
                let mut sample = [0u8; 4];
                out[c] = (0..pixels)
                    .map(|i| {
                        for (b, s) in sample.iter_mut().enumerate().take(size) {
                            *s = planes[b * pixels + i];
                        }
                        sample_to_f32(spec.kind, &sample[..size])
                    })
                    .collect();
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// The first block of the 37x21 test file and its channels.
    fn small_block() -> (Vec<u8>, Vec<ChannelSpec>) {
        let file = include_bytes!("../../tests/data/small_dwab.exr");
        let reader = ::exr::block::read(std::io::Cursor::new(&file[..]), false).unwrap();
        let specs = reader.headers()[0]
            .channels
            .list
            .iter()
            .map(|c| ChannelSpec {
                name: c.name.to_string(),
                kind: match c.sample_type {
                    ::exr::meta::attribute::SampleType::U32 => SampleKind::Uint,
                    ::exr::meta::attribute::SampleType::F16 => SampleKind::Half,
                    ::exr::meta::attribute::SampleType::F32 => SampleKind::Float,
                },
                linear: c.quantize_linearly,
            })
            .collect();
        let chunk = reader.all_chunks(false).unwrap().next().unwrap().unwrap();
        match chunk.compressed_block {
            ::exr::block::chunk::CompressedBlock::ScanLine(b) => (b.compressed_pixels_le, specs),
            _ => panic!("scanline file"),
        }
    }

    /// libOpenEXR only writes Huffman-coded AC data; re-pack a real block
    /// with zlib'd AC values (method 1) and check it decodes identically.
    #[test]
    fn deflate_ac_decodes_like_huffman() {
        let (data, specs) = small_block();
        let c = read_counters(&data).unwrap();
        assert_eq!(c.ac_compression, 0);
        let rule_size = usize::from(u16::from_le_bytes([data[88], data[89]]));
        let ac_start = HEADER_BYTES + rule_size + c.unknown_compressed as usize;
        let ac_end = ac_start + c.ac_compressed as usize;
        let ac = huffman::decode(&data[ac_start..ac_end], c.ac_count as usize).unwrap();
        let raw: Vec<u8> = ac.iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(&raw).unwrap();
        let z = z.finish().unwrap();

        let mut repacked = data[..ac_start].to_vec();
        repacked.extend_from_slice(&z);
        repacked.extend_from_slice(&data[ac_end..]);
        repacked[3 * 8..4 * 8].copy_from_slice(&(z.len() as u64).to_le_bytes());
        repacked[10 * 8..11 * 8].copy_from_slice(&1u64.to_le_bytes());

        let expected = decode_block(&data, &specs, 37, 21).unwrap();
        let got = decode_block(&repacked, &specs, 37, 21).unwrap();
        for (a, b) in expected.iter().zip(&got) {
            assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }

    /// Every prefix of a real block is rejected without panicking.
    #[test]
    fn truncated_block_is_an_error() {
        let (data, specs) = small_block();
        for cut in 0..data.len() {
            assert!(decode_block(&data[..cut], &specs, 37, 21).is_err(), "cut {cut}");
        }
    }
}
