//! PNG: 8-bit sRGB output images, and single-channel masks (roughness, coat
//! weight, ...) as input, both through the `image` crate.

use std::io::Cursor;
use std::path::Path;

use image::codecs::png::{PngDecoder, PngEncoder};
use image::{ColorType, ExtendedColorType, ImageDecoder, ImageEncoder};

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};
use crate::limits::check_dimensions;

/// Encode `rgb8` (`width·height·3` bytes, rows top first, already
/// sRGB-encoded by the caller) as an 8-bit RGB PNG tagged as sRGB by
/// convention (no colour-space chunk is written; viewers assume sRGB).
pub fn encode_png_srgb8(width: usize, height: usize, rgb8: &[u8]) -> Result<Vec<u8>, IoError> {
    check_dimensions(width, height).map_err(IoError::without_path)?;
    if Some(rgb8.len()) != width.checked_mul(height).and_then(|n| n.checked_mul(3)) {
        return Err(IoError::without_path(format!(
            "PNG data has {} bytes, expected {width}x{height}x3",
            rgb8.len()
        )));
    }
    let mut out = Vec::new();
    PngEncoder::new(&mut out)
        .write_image(rgb8, width as u32, height as u32, ExtendedColorType::Rgb8)
        .map_err(|e| IoError::without_path(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// [`encode_png_srgb8`] and write the result atomically to `path`.
pub fn write_png_srgb8(path: &Path, width: usize, height: usize, rgb8: &[u8]) -> Result<(), IoError> {
    let bytes = encode_png_srgb8(width, height, rgb8).map_err(|e| e.with_path(path))?;
    write_atomic(path, &bytes)
}

/// Read a PNG mask as `(width, height, values)`, values in [0, 1], rows top
/// first. See [`decode_png_luma`].
pub fn read_png_luma(path: &Path) -> Result<(usize, usize, Vec<f32>), IoError> {
    let bytes = read_file(path)?;
    decode_png_luma(&bytes, path)
}

/// Decode a PNG mask. Masks are data, not colour: values are the stored
/// integers divided by 255 (8-bit) or 65535 (16-bit), with **no** sRGB
/// decoding. Grey (with or without alpha) uses the grey channel; RGB(A) and
/// palette images use the **first (red) channel** (a grey mask saved as RGB
/// has R = G = B, so this is exact for it). Alpha is ignored.
pub fn decode_png_luma(bytes: &[u8], path_for_errors: &Path) -> Result<(usize, usize, Vec<f32>), IoError> {
    let err = |m: String| IoError::new(path_for_errors, m);
    check_chunks(bytes).map_err(err)?;
    let decoder = PngDecoder::new(Cursor::new(bytes)).map_err(|e| err(format!("not a valid PNG: {e}")))?;
    let (w, h) = decoder.dimensions();
    let (w, h) = (w as usize, h as usize);
    check_dimensions(w, h).map_err(err)?;
    let color = decoder.color_type();
    let total = usize::try_from(decoder.total_bytes()).map_err(|_| err(format!("absurd dimensions {w}x{h}")))?;
    let mut buf = vec![0u8; total];
    decoder
        .read_image(&mut buf)
        .map_err(|e| err(format!("cannot decode PNG: {e}")))?;

    let n = w * h;
    let values: Vec<f32> = match color {
        ColorType::L8 | ColorType::La8 | ColorType::Rgb8 | ColorType::Rgba8 => {
            let stride = color.bytes_per_pixel() as usize;
            buf.chunks_exact(stride).take(n).map(|p| p[0] as f32 / 255.0).collect()
        }
        ColorType::L16 | ColorType::La16 | ColorType::Rgb16 | ColorType::Rgba16 => {
            let stride = color.bytes_per_pixel() as usize;
            buf.chunks_exact(stride)
                .take(n)
                .map(|p| u16::from_ne_bytes([p[0], p[1]]) as f32 / 65535.0)
                .collect()
        }
        other => return Err(err(format!("unsupported PNG colour type {other:?}"))),
    };
    if values.len() != n {
        return Err(err("truncated pixel data".to_string()));
    }
    Ok((w, h, values))
}

/// What the `png` crate (0.18.1) does not check but panics on: a PLTE
/// chunk whose length is not a multiple of 3 (its palette expansion,
/// transform/palette.rs:74, slices 3 bytes past the end; found by the
/// `png_mask` fuzz target). The PNG spec (§11.2.3) requires 1 to 256
/// entries of 3 bytes. Chunks are walked from the signature; one that runs
/// past the end stops the walk (the decoder reports the truncation).
pub fn check_chunks(bytes: &[u8]) -> Result<(), String> {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if !bytes.starts_with(SIGNATURE) {
        return Ok(());
    }
    let mut p = SIGNATURE.len();
    while p + 8 <= bytes.len() {
        let len = u32::from_be_bytes([bytes[p], bytes[p + 1], bytes[p + 2], bytes[p + 3]]) as usize;
        let kind = &bytes[p + 4..p + 8];
        if kind == b"PLTE" && (len == 0 || !len.is_multiple_of(3) || len > 768) {
            return Err(format!(
                "corrupt PNG: a PLTE chunk of {len} bytes (1 to 256 entries of 3 bytes)"
            ));
        }
        if kind == b"IEND" {
            break;
        }
        p = match p.checked_add(12).and_then(|q| q.checked_add(len)) {
            Some(q) => q,
            None => break,
        };
    }
    Ok(())
}
