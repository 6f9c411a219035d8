//! OpenEXR reading and writing through the `exr` crate.
//!
//! Reading takes the first layer (first header) of a flat (non-deep) file,
//! scanline or tiled, largest resolution level, any compression `exr`
//! decodes; DWAA/DWAB files go to our own decoder in [`crate::exr_dwa`].
//! Channels used: `R`, `G`, `B` (any sample type, converted to f32), or a
//! single `Y` as grey; `A` and everything else is ignored. Data-window
//! rows, top first. Writing produces float32 RGB scanlines with ZIP (default)
//! or PIZ compression, both lossless, so a round trip is exact.

use std::io::Cursor;
use std::path::Path;

use exr::meta::header::Header;
use exr::prelude::{
    read, Blocks, Compression, Encoding, FlatSamples, LineOrder, MetaData, ReadChannels, ReadLayers, SpecificChannels,
    Vec2, WritableImage,
};
use glam::Vec3;
use lumo_core::image::Image;

use crate::atomic::write_atomic;
use crate::error::{read_file, IoError};
use crate::limits::{check_decoded, check_dimensions};

/// Lossless compressions [`encode_exr_with`] can write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExrCompression {
    /// ZIP, 16 scanlines per block.
    #[default]
    Zip,
    /// PIZ wavelet compression.
    Piz,
}

/// Read the first layer of an OpenEXR file as linear RGB.
pub fn read_exr(path: &Path) -> Result<Image, IoError> {
    let bytes = read_file(path)?;
    decode_exr(&bytes, path)
}

/// Decode OpenEXR bytes; `path_for_errors` only names the source in errors.
pub fn decode_exr(bytes: &[u8], path_for_errors: &Path) -> Result<Image, IoError> {
    decode(bytes).map_err(|m| IoError::new(path_for_errors, m))
}

/// Encode `image` as float32 RGB, ZIP-compressed scanlines.
pub fn encode_exr(image: &Image) -> Result<Vec<u8>, IoError> {
    encode_exr_with(image, ExrCompression::Zip)
}

/// Encode `image` as float32 RGB scanlines with the given compression.
pub fn encode_exr_with(image: &Image, compression: ExrCompression) -> Result<Vec<u8>, IoError> {
    let (w, h) = (image.width, image.height);
    check_dimensions(w, h).map_err(IoError::without_path)?;
    if image.pixels.len() != w * h {
        return Err(IoError::without_path(format!(
            "image has {} pixels, expected {w}x{h}",
            image.pixels.len()
        )));
    }
    let encoding = Encoding {
        compression: match compression {
            ExrCompression::Zip => Compression::ZIP16,
            ExrCompression::Piz => Compression::PIZ,
        },
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
        let p = image.pixels[pos.y() * w + pos.x()];
        (p.x, p.y, p.z)
    });
    let exr_image = exr::image::Image::from_encoded_channels((w, h), encoding, channels);
    let mut out = Cursor::new(Vec::new());
    exr_image
        .write()
        .to_buffered(&mut out)
        .map_err(|e| IoError::without_path(format!("cannot encode OpenEXR: {e}")))?;
    Ok(out.into_inner())
}

/// Write `image` as a float32 RGB, ZIP-compressed OpenEXR file, atomically.
pub fn write_exr(path: &Path, image: &Image) -> Result<(), IoError> {
    write_exr_with(path, image, ExrCompression::Zip)
}

/// Write `image` as float32 RGB OpenEXR with the given compression, atomically.
pub fn write_exr_with(path: &Path, image: &Image, compression: ExrCompression) -> Result<(), IoError> {
    let bytes = encode_exr_with(image, compression).map_err(|e| e.with_path(path))?;
    write_atomic(path, &bytes)
}

fn exr_message(e: exr::error::Error) -> String {
    match e {
        exr::error::Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "truncated OpenEXR data".to_string()
        }
        exr::error::Error::Io(io) => format!("cannot read OpenEXR data: {io}"),
        other => format!("OpenEXR {other}"),
    }
}

/// Which channels of the header to use: indices of R, G, B, or of Y thrice.
fn pick_channels(header: &Header) -> Result<[usize; 3], String> {
    let list = &header.channels.list;
    let find = |name: &str| list.iter().position(|c| c.name.eq(name));
    let picked = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(r), Some(g), Some(b), _) => [r, g, b],
        (_, _, _, Some(y)) => [y, y, y],
        _ => {
            let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
            return Err(format!(
                "unsupported OpenEXR channels [{}] (need R, G, B or Y in the first layer)",
                names.join(", ")
            ));
        }
    };
    for &i in &picked {
        let c = &list[i];
        if c.sampling != Vec2(1, 1) {
            return Err(format!(
                "unsupported subsampled OpenEXR channel '{}' ({}x{})",
                c.name, c.sampling.0, c.sampling.1
            ));
        }
    }
    Ok(picked)
}

fn decode(bytes: &[u8]) -> Result<Image, String> {
    let meta = MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(exr_message)?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| "OpenEXR file has no layers".to_string())?;
    if header.deep {
        return Err("unsupported OpenEXR deep data (only flat images are read)".into());
    }
    let (w, h) = (header.layer_size.0, header.layer_size.1);
    check_dimensions(w, h)?;
    // The decoder holds every channel of the layer; lumo's three planes and
    // the RGB image follow.
    let channel_bytes: u64 = header
        .channels
        .list
        .iter()
        .map(|c| c.sample_type.bytes_per_sample() as u64)
        .sum();
    check_decoded("the OpenEXR image", (w * h) as u64 * (channel_bytes + 12 + 12))?;
    let picked = pick_channels(header)?;
    let picked_names: Vec<String> = picked
        .iter()
        .map(|&i| header.channels.list[i].name.to_string())
        .collect();

    match header.compression {
        Compression::DWAA(_) | Compression::DWAB(_) => return decode_dwa(bytes, w, h),
        Compression::HTJ2K32 | Compression::HTJ2K256 => {
            return Err(format!("unsupported OpenEXR {}", header.compression));
        }
        _ => {}
    }

    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(exr_message)?;
    let layer = &image.layer_data;
    if layer.size != Vec2(w, h) {
        return Err(format!(
            "OpenEXR layer is {}x{}, header says {w}x{h}",
            layer.size.0, layer.size.1
        ));
    }
    let n = w * h;
    let mut planes: Vec<Vec<f32>> = Vec::with_capacity(3);
    for name in &picked_names {
        let channel = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.eq(name.as_str()))
            .ok_or_else(|| format!("OpenEXR channel '{name}' missing after decoding"))?;
        if channel.sample_data.len() != n {
            return Err(format!(
                "OpenEXR channel '{name}' has {} samples, expected {n}",
                channel.sample_data.len()
            ));
        }
        let values: Vec<f32> = match &channel.sample_data {
            FlatSamples::F32(v) => v.clone(),
            other => other.values_as_f32().collect(),
        };
        planes.push(values);
    }
    to_image(w, h, &planes[0], &planes[1], &planes[2])
}

fn to_image(w: usize, h: usize, r: &[f32], g: &[f32], b: &[f32]) -> Result<Image, String> {
    let pixels: Vec<Vec3> = r
        .iter()
        .zip(g)
        .zip(b)
        .map(|((&r, &g), &b)| Vec3::new(r, g, b))
        .collect();
    Image::from_pixels(w, h, pixels).ok_or_else(|| "internal error: pixel count mismatch".into())
}

fn decode_dwa(bytes: &[u8], w: usize, h: usize) -> Result<Image, String> {
    let dwa = crate::exr_dwa::decode_dwa_exr(bytes).map_err(|e| format!("DWA: {e}"))?;
    if (dwa.width, dwa.height) != (w, h) {
        return Err(format!(
            "DWA decoder returned {}x{}, header says {w}x{h}",
            dwa.width, dwa.height
        ));
    }
    let find = |name: &str| dwa.channels.iter().find(|c| c.name == name);
    let (r, g, b) = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(r), Some(g), Some(b), _) => (r, g, b),
        (_, _, _, Some(y)) => (y, y, y),
        _ => return Err("DWA decoder returned no R, G, B or Y channels".into()),
    };
    let n = w * h;
    for c in [r, g, b] {
        if c.values.len() != n {
            return Err(format!(
                "DWA channel '{}' has {} samples, expected {n}",
                c.name,
                c.values.len()
            ));
        }
    }
    to_image(w, h, &r.values, &g.values, &b.values)
}
