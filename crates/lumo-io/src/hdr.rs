//! Radiance RGBE (`.hdr`, `.pic`) reading and writing, our own code.
//!
//! The `image` crate's decoder rejects the `#?RGBE` signature that some tools
//! write, and we want precise errors, so this is a small self-contained
//! implementation of Greg Ward's format:
//!
//! * signature line `#?RADIANCE` or `#?RGBE`;
//! * header lines up to an empty line: `FORMAT=32-bit_rle_rgbe` (the default;
//!   `32-bit_rle_xyze` and anything else are rejected by name), `EXPOSURE=`
//!   and `COLORCORR=` (cumulative multipliers already applied to the pixels,
//!   divided out on reading as the Radiance file-format spec says), `#`
//!   comments, everything else ignored;
//! * resolution line, normally `-Y H +X W` (rows top first, left to right);
//!   all eight orientations (`±Y H ±X W`, `±X W ±Y H`) are supported and
//!   remapped to rows top first;
//! * pixels as flat RGBE quadruples, old-style RLE (`1 1 1 n` repeats the
//!   previous pixel, consecutive repeats shift by 8 bits), or new-style
//!   per-channel RLE scanlines (`2 2 hi lo`, widths 8..=32767), detected per
//!   scanline as Radiance does.
//!
//! RGBE → float is `m / 256 · 2^(e-128)` (`e = 0` means exactly 0): the
//! convention of Bruce Walter's widely used `rgbe.c`, stb_image, three.js
//! and the renderers that read `.hdr` through them (Mitsuba, pbrt), so lumo
//! sees the same radiance they do. (Radiance's own `colr_color` reads the
//! bucket centre, m + 0.5, which is 0.2–0.4 % brighter.) Float → RGBE rounds
//! each mantissa to nearest, so 1.0 survives exactly and a round trip is
//! accurate to half a step: 1/512 of the largest channel.

use std::path::Path;

use glam::Vec3;
use lumo_core::image::Image;

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};
use crate::limits::check_dimensions;

/// Read a Radiance `.hdr` file into linear RGB (EXPOSURE/COLORCORR divided out).
pub fn read_hdr(path: &Path) -> Result<Image, IoError> {
    let bytes = read_file(path)?;
    decode_hdr(&bytes, path)
}

/// Decode Radiance `.hdr` bytes; `path_for_errors` only names the source in errors.
pub fn decode_hdr(bytes: &[u8], path_for_errors: &Path) -> Result<Image, IoError> {
    decode(bytes).map_err(|m| IoError::new(path_for_errors, m))
}

/// Write `image` as a Radiance `.hdr` file (new-style RLE scanlines),
/// atomically (see [`write_atomic`]).
pub fn write_hdr(path: &Path, image: &Image) -> Result<(), IoError> {
    if image.width == 0 || image.height == 0 {
        return Err(IoError::new(path, "cannot write an empty image"));
    }
    write_atomic(path, &encode_hdr(image))
}

/// Encode `image` as Radiance RGBE with `#?RADIANCE`, `FORMAT=32-bit_rle_rgbe`,
/// `-Y H +X W` and new-style RLE scanlines (flat scanlines where the format
/// does not allow RLE: widths below 8 or above 32767). Negative and NaN
/// channels are written as 0, values above ~1e38 (and +Inf) are clamped.
pub fn encode_hdr(image: &Image) -> Vec<u8> {
    let w = image.width;
    let h = image.height;
    let mut out = Vec::with_capacity(64 + w * h * 3);
    out.extend_from_slice(b"#?RADIANCE\n# written by lumo\nFORMAT=32-bit_rle_rgbe\n\n");
    out.extend_from_slice(format!("-Y {h} +X {w}\n").as_bytes());
    let rle = (8..=0x7fff).contains(&w);
    let mut channels: [Vec<u8>; 4] = std::array::from_fn(|_| Vec::with_capacity(w));
    for y in 0..h {
        let row = &image.pixels[y * w..(y + 1) * w];
        if rle {
            for c in &mut channels {
                c.clear();
            }
            for &p in row {
                let rgbe = float_to_rgbe(p);
                for (c, &b) in channels.iter_mut().zip(&rgbe) {
                    c.push(b);
                }
            }
            out.extend_from_slice(&[2, 2, (w >> 8) as u8, (w & 0xff) as u8]);
            for c in &channels {
                rle_encode_channel(c, &mut out);
            }
        } else {
            for &p in row {
                let rgbe = float_to_rgbe(p);
                // A flat pixel that reads as an old-style run marker (1,1,1,e)
                // would be misread; nudge it (it is ~1e-38·e anyway).
                if rgbe[0] == 1 && rgbe[1] == 1 && rgbe[2] == 1 {
                    out.extend_from_slice(&[1, 1, 0, rgbe[3]]);
                } else {
                    out.extend_from_slice(&rgbe);
                }
            }
        }
    }
    out
}

/// Float RGB → RGBE: the largest channel `v` sets the shared exponent `e`
/// with `v < 2^e` (as Radiance's `setcolr`), each mantissa is
/// `round(c·256/2^e)`; a largest mantissa that rounds up to 256 moves to the
/// next exponent.
pub fn float_to_rgbe(p: Vec3) -> [u8; 4] {
    let clean = |c: f32| -> f64 {
        if c.is_nan() || c <= 0.0 {
            0.0
        } else {
            (c as f64).min(1.0e38)
        }
    };
    let (r, g, b) = (clean(p.x), clean(p.y), clean(p.z));
    let v = r.max(g).max(b);
    if v < 1e-32 {
        return [0, 0, 0, 0];
    }
    // frexp: v = f·2^e with f in [0.5, 1)
    let mut e = frexp_exponent(v);
    if (v * 256.0 / 2f64.powi(e)).round() >= 256.0 {
        e += 1;
    }
    if e + 128 > 255 {
        return [255, 255, 255, 255];
    }
    if e + 128 < 1 {
        return [0, 0, 0, 0];
    }
    let scale = 256.0 / 2f64.powi(e);
    let m = |c: f64| ((c * scale).round() as u32).min(255) as u8;
    [m(r), m(g), m(b), (e + 128) as u8]
}

/// RGBE → float RGB: `m/256 · 2^(e-128)` (rgbe.c, stb_image), `e = 0` → black.
pub fn rgbe_to_float(rgbe: [u8; 4]) -> Vec3 {
    if rgbe[3] == 0 {
        return Vec3::ZERO;
    }
    let f = 2f64.powi(rgbe[3] as i32 - (128 + 8));
    let c = |m: u8| (m as f64 * f) as f32;
    Vec3::new(c(rgbe[0]), c(rgbe[1]), c(rgbe[2]))
}

/// The exponent `e` of `frexp(v)` (`v = f·2^e`, `0.5 <= f < 1`) for a normal
/// positive finite `v`.
fn frexp_exponent(v: f64) -> i32 {
    let biased = ((v.to_bits() >> 52) & 0x7ff) as i32;
    biased - 1022
}

/// New-style RLE of one channel of one scanline: runs of 4..=127 equal bytes
/// as `128+n, byte`, everything else as literal blocks `n (1..=128), bytes`.
fn rle_encode_channel(data: &[u8], out: &mut Vec<u8>) {
    const MIN_RUN: usize = 4;
    let n = data.len();
    let run_at = |i: usize, cap: usize| -> usize {
        let mut r = 1;
        while i + r < n && r < cap && data[i + r] == data[i] {
            r += 1;
        }
        r
    };
    let mut i = 0;
    while i < n {
        let r = run_at(i, 127);
        if r >= MIN_RUN {
            out.push(128 + r as u8);
            out.push(data[i]);
            i += r;
            continue;
        }
        let mut j = i;
        while j < n && j - i < 128 && run_at(j, MIN_RUN) < MIN_RUN {
            j += 1;
        }
        out.push((j - i) as u8);
        out.extend_from_slice(&data[i..j]);
        i = j;
    }
}

/// Byte cursor over the file with line reading.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    /// The next line without its `\n` (and a trailing `\r`), or `None` when
    /// the data ends before a `\n`.
    fn line(&mut self) -> Option<&'a [u8]> {
        let rest = &self.bytes[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n')?;
        self.pos += end + 1;
        let mut line = &rest[..end];
        if let Some(stripped) = line.strip_suffix(b"\r") {
            line = stripped;
        }
        Some(line)
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }
}

fn shown(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let s: String = s.chars().take(60).collect();
    s.escape_debug().to_string()
}

/// One axis of the resolution line: which axis, whether it runs in the
/// "standard" direction (-Y: top to bottom, +X: left to right), its length.
struct Axis {
    is_y: bool,
    forward: bool,
    len: usize,
}

fn parse_resolution(line: &[u8]) -> Result<(Axis, Axis), String> {
    let text = std::str::from_utf8(line).map_err(|_| format!("bad resolution line '{}'", shown(line)))?;
    let parts: Vec<&str> = text.split_ascii_whitespace().collect();
    let bad = || format!("bad resolution line '{}' (expected '-Y H +X W')", shown(line));
    if parts.len() != 4 {
        return Err(bad());
    }
    let axis = |tag: &str, len: &str| -> Result<Axis, String> {
        let (is_y, forward) = match tag {
            "-Y" => (true, true),
            "+Y" => (true, false),
            "+X" => (false, true),
            "-X" => (false, false),
            _ => return Err(bad()),
        };
        let len: usize = len.parse().map_err(|_| bad())?;
        Ok(Axis { is_y, forward, len })
    };
    let slow = axis(parts[0], parts[1])?;
    let fast = axis(parts[2], parts[3])?;
    if slow.is_y == fast.is_y {
        return Err(bad());
    }
    Ok((slow, fast))
}

struct Header {
    exposure: f64,
    colorcorr: [f64; 3],
}

fn parse_header(cur: &mut Cursor) -> Result<Header, String> {
    let first = cur
        .line()
        .ok_or_else(|| "truncated header (not a Radiance HDR file?)".to_string())?;
    let sig = first.split(|b| b.is_ascii_whitespace()).next().unwrap_or(&[]);
    if sig != b"#?RADIANCE" && sig != b"#?RGBE" {
        return Err(format!(
            "not a Radiance HDR file (signature '{}', expected '#?RADIANCE' or '#?RGBE')",
            shown(first)
        ));
    }
    let mut header = Header {
        exposure: 1.0,
        colorcorr: [1.0; 3],
    };
    loop {
        let line = cur
            .line()
            .ok_or_else(|| "truncated header (no empty line before the resolution)".to_string())?;
        if line.is_empty() {
            return Ok(header);
        }
        if line.starts_with(b"#") {
            continue;
        }
        let text = String::from_utf8_lossy(line);
        if let Some(v) = text.strip_prefix("FORMAT=") {
            match v.trim() {
                "32-bit_rle_rgbe" => {}
                "32-bit_rle_xyze" => {
                    return Err("unsupported FORMAT=32-bit_rle_xyze (CIE XYZ); \
                                only 32-bit_rle_rgbe is supported"
                        .into())
                }
                other => {
                    return Err(format!(
                        "unsupported FORMAT={} (only 32-bit_rle_rgbe is supported)",
                        shown(other.as_bytes())
                    ))
                }
            }
        } else if let Some(v) = text.strip_prefix("EXPOSURE=") {
            let e: f64 = v
                .trim()
                .parse()
                .ok()
                .filter(|e: &f64| e.is_finite() && *e > 0.0)
                .ok_or_else(|| format!("bad EXPOSURE value '{}'", shown(v.as_bytes())))?;
            header.exposure *= e;
        } else if let Some(v) = text.strip_prefix("COLORCORR=") {
            let vals: Vec<f64> = v
                .split_ascii_whitespace()
                .map(|s| s.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("bad COLORCORR value '{}'", shown(v.as_bytes())))?;
            if vals.len() != 3 || vals.iter().any(|c| !c.is_finite() || *c <= 0.0) {
                return Err(format!("bad COLORCORR value '{}'", shown(v.as_bytes())));
            }
            for (h, c) in header.colorcorr.iter_mut().zip(&vals) {
                *h *= c;
            }
        }
        // other variables (SOFTWARE=, GAMMA=, PRIMARIES=, VIEW=, ...) ignored
    }
}

fn decode(bytes: &[u8]) -> Result<Image, String> {
    let mut cur = Cursor { bytes, pos: 0 };
    let header = parse_header(&mut cur)?;
    let res_line = cur.line().ok_or_else(|| "truncated (no resolution line)".to_string())?;
    let (slow, fast) = parse_resolution(res_line)?;
    let (width, height) = if slow.is_y {
        (fast.len, slow.len)
    } else {
        (slow.len, fast.len)
    };
    check_dimensions(width, height)?;

    let n_lines = slow.len;
    let line_len = fast.len;
    let total = width * height;
    // Grow with the data actually decoded: a truncated file never causes an
    // allocation for its claimed size.
    let mut rgbe: Vec<[u8; 4]> = Vec::with_capacity(total.min(cur.remaining() / 2 + 1));
    let data = &bytes[cur.pos..];
    let mut pos = 0usize;
    let mut channels: [Vec<u8>; 4] = std::array::from_fn(|_| vec![0u8; line_len]);
    for line in 0..n_lines {
        let truncated = || format!("truncated pixel data (scanline {line} of {n_lines})");
        let is_new_rle = (8..=0x7fff).contains(&line_len)
            && data.len() >= pos + 4
            && data[pos] == 2
            && data[pos + 1] == 2
            && data[pos + 2] & 0x80 == 0;
        if is_new_rle {
            let n = ((data[pos + 2] as usize) << 8) | data[pos + 3] as usize;
            if n != line_len {
                return Err(format!("RLE scanline {line} has length {n}, expected {line_len}"));
            }
            pos += 4;
            for ch in channels.iter_mut() {
                let mut x = 0;
                while x < line_len {
                    let &code = data.get(pos).ok_or_else(truncated)?;
                    pos += 1;
                    if code > 128 {
                        let count = (code - 128) as usize;
                        let &value = data.get(pos).ok_or_else(truncated)?;
                        pos += 1;
                        if x + count > line_len {
                            return Err(format!("bad RLE run overruns scanline {line}"));
                        }
                        ch[x..x + count].fill(value);
                        x += count;
                    } else {
                        let count = code as usize;
                        if count == 0 {
                            return Err(format!("bad RLE data (zero-length block) in scanline {line}"));
                        }
                        if x + count > line_len {
                            return Err(format!("bad RLE run overruns scanline {line}"));
                        }
                        let src = data.get(pos..pos + count).ok_or_else(truncated)?;
                        ch[x..x + count].copy_from_slice(src);
                        pos += count;
                        x += count;
                    }
                }
            }
            let [r, g, b, e] = &channels;
            rgbe.extend(r.iter().zip(g).zip(b).zip(e).map(|(((&r, &g), &b), &e)| [r, g, b, e]));
        } else {
            // flat pixels, possibly with old-style runs
            let line_start = rgbe.len();
            let mut shift = 0u32;
            let mut x = 0;
            while x < line_len {
                let px = data.get(pos..pos + 4).ok_or_else(truncated)?;
                pos += 4;
                let px = [px[0], px[1], px[2], px[3]];
                if px[0] == 1 && px[1] == 1 && px[2] == 1 {
                    if rgbe.len() == line_start {
                        return Err(format!("bad old-style RLE run at the start of scanline {line}"));
                    }
                    if shift > 16 {
                        return Err(format!("bad old-style RLE run in scanline {line}"));
                    }
                    let count = (px[3] as usize) << shift;
                    if x + count > line_len {
                        return Err(format!("bad old-style RLE run overruns scanline {line}"));
                    }
                    let prev = rgbe[rgbe.len() - 1];
                    rgbe.resize(rgbe.len() + count, prev);
                    x += count;
                    shift += 8;
                } else {
                    rgbe.push(px);
                    x += 1;
                    shift = 0;
                }
            }
        }
    }

    let inv = [
        1.0 / (header.exposure * header.colorcorr[0]),
        1.0 / (header.exposure * header.colorcorr[1]),
        1.0 / (header.exposure * header.colorcorr[2]),
    ];
    let unit = inv == [1.0; 3];
    let convert = |q: [u8; 4]| -> Vec3 {
        let v = rgbe_to_float(q);
        if unit {
            v
        } else {
            Vec3::new(
                (v.x as f64 * inv[0]) as f32,
                (v.y as f64 * inv[1]) as f32,
                (v.z as f64 * inv[2]) as f32,
            )
        }
    };

    let standard = slow.is_y && slow.forward && fast.forward;
    let pixels: Vec<Vec3> = if standard {
        rgbe.into_iter().map(convert).collect()
    } else {
        let mut out = vec![Vec3::ZERO; total];
        for (i, &q) in rgbe.iter().enumerate() {
            let (s, f) = (i / line_len, i % line_len);
            let s = if slow.forward { s } else { slow.len - 1 - s };
            let f = if fast.forward { f } else { fast.len - 1 - f };
            let (x, y) = if slow.is_y { (f, s) } else { (s, f) };
            out[y * width + x] = convert(q);
        }
        out
    };
    Image::from_pixels(width, height, pixels).ok_or_else(|| "internal error: pixel count mismatch".to_string())
}
