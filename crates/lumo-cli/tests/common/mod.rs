//! What every CLI test binary shares: running the built `lumo` in a
//! folder, and a fresh scratch folder per test.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the built `lumo` with `args` in `dir`.
pub fn lumo(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumo"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .expect("run lumo")
}

/// An empty folder `<test binary>-<name>` under the target's temp dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{}-{name}", env!("CARGO_CRATE_NAME")));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `o` succeeded (else fail with its stderr).
pub fn ok(o: &Output) {
    assert!(o.status.success(), "lumo failed: {}", stderr(o));
}

/// `dir/env.hdr`, a 128×64 equirect: a smooth sky with distinct colours per
/// direction (so a wrong reflection or turn shows), values exact in RGBE
/// (k/16).
pub fn write_input(dir: &Path) {
    use lumo_core::glam::Vec3;
    let (w, h) = (128, 64);
    let mut px = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let q = |c: f32| (c * 16.0).round() / 16.0;
            px.push(Vec3::new(
                q(0.5 + 1.5 * u),
                q(2.0 - 1.5 * v),
                q(0.25 + (std::f32::consts::TAU * u).sin().abs()),
            ));
        }
    }
    let image = lumo_core::image::Image::from_pixels(w, h, px).unwrap();
    lumo_io::hdr::write_hdr(&dir.join("env.hdr"), &image).unwrap();
}

/// A KTX 1.1 file read by the specification: (header words, key/value
/// pairs, per level the six faces' bytes).
#[allow(clippy::type_complexity)]
pub fn ktx1(path: &Path) -> ([u32; 13], Vec<(String, Vec<u8>)>, Vec<Vec<u8>>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..12],
        &[0xAB, 0x4B, 0x54, 0x58, 0x20, 0x31, 0x31, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A]
    );
    let word = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    let h: [u32; 13] = std::array::from_fn(|i| word(12 + 4 * i));
    assert_eq!(h[0], 0x0403_0201);
    let mut p = 64;
    let end = 64 + h[12] as usize;
    let mut kv = Vec::new();
    while p < end {
        let len = word(p) as usize;
        let e = &b[p + 4..p + 4 + len];
        let nul = e.iter().position(|&c| c == 0).unwrap();
        kv.push((String::from_utf8(e[..nul].to_vec()).unwrap(), e[nul + 1..].to_vec()));
        p += 4 + len.div_ceil(4) * 4;
    }
    let mut levels = Vec::new();
    for _ in 0..h[11] {
        let image_size = word(p) as usize;
        p += 4;
        levels.push(b[p..p + 6 * image_size].to_vec());
        p += 6 * image_size;
    }
    assert_eq!(p, b.len(), "trailing bytes");
    (h, kv, levels)
}

/// Levels of a KTX2 file by the `ktx2` crate, inflated by libzstd where
/// supercompressed: (header, bytes of each level).
pub fn ktx2_levels(path: &Path) -> (ktx2::Header, Vec<Vec<u8>>) {
    let bytes = std::fs::read(path).unwrap();
    let r = ktx2::Reader::new(&bytes[..]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let h = r.header();
    let levels = r
        .levels()
        .map(|l| match h.supercompression_scheme {
            Some(ktx2::SupercompressionScheme::Zstandard) => {
                zstd::bulk::decompress(l.data, l.uncompressed_byte_length as usize).unwrap()
            }
            None => l.data.to_vec(),
            other => panic!("unexpected supercompression {other:?}"),
        })
        .collect();
    (h, levels)
}
