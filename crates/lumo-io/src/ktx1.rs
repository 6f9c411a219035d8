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

use std::path::Path;

use lumo_core::environment::cube::CubeMap;

use crate::atomic::write_atomic;
use crate::error::IoError;
use crate::ktx2::pack_b10g11r11;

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
