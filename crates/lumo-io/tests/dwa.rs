//! Integration tests of the pure-Rust DWAA/DWAB decoder against libOpenEXR.
//!
//! All references were produced by libOpenEXR 3.1.5 (Debian bookworm) on an
//! x86-64 CPU with AVX, using scratch tools that are not part of the build.
//! DWA is lossy, so the references are OpenEXR's *decoding* of the DWA files,
//! not the pixels that were encoded.
//!
//! Tolerance: none, comparisons are bit-exact (f32 bit patterns, with +0 and
//! -0 treated as equal). That works because the decoder reproduces OpenEXR's
//! arithmetic exactly: the nonlinear→linear table equals OpenEXR's compiled-in
//! table, and the inverse DCT sums in the same order as OpenEXR's AVX code
//! path before rounding to half. (OpenEXR's own SSE2 / scalar paths, used on
//! CPUs without AVX, differ from its AVX path by one half ULP on a few
//! hundred of the ~500k samples of a channel; that is the size of deviation
//! to expect against references made on such machines.)

use lumo_io::exr_dwa::{decode_dwa_exr, DwaError, DwaImage};
use std::path::PathBuf;

fn data_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(data_path(name)).unwrap_or_else(|e| panic!("cannot read {name}: {e}"))
}

fn decode(name: &str) -> DwaImage {
    decode_dwa_exr(&read(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn same(a: f32, b: f32) -> bool {
    a == b || a.to_bits() == b.to_bits()
}

/// Compare every channel of a decoded DWA file with a losslessly stored
/// reference image read through the `exr` crate.
fn assert_matches_reference(dwa: &str, reference: &str) {
    let image = decode(dwa);
    let reference = exr::prelude::read_all_flat_layers_from_file(data_path(reference))
        .unwrap_or_else(|e| panic!("{reference}: {e}"));
    let layer = &reference.layer_data[0];
    assert_eq!((image.width, image.height), (layer.size.0, layer.size.1), "{dwa}: size");
    assert_eq!(
        image.channels.len(),
        layer.channel_data.list.len(),
        "{dwa}: channel count"
    );
    for expected in &layer.channel_data.list {
        let name = expected.name.to_string();
        let ours = image
            .channel(&name)
            .unwrap_or_else(|| panic!("{dwa}: channel {name} missing"));
        let theirs: Vec<f32> = expected.sample_data.values_as_f32().collect();
        assert_eq!(ours.values.len(), theirs.len(), "{dwa}/{name}: sample count");
        let mismatches: Vec<usize> = (0..theirs.len())
            .filter(|&i| !same(ours.values[i], theirs[i]))
            .collect();
        if let Some(&i) = mismatches.first() {
            panic!(
                "{dwa}/{name}: {} of {} samples differ; first at x={} y={}: ours {} vs OpenEXR {}",
                mismatches.len(),
                theirs.len(),
                i % image.width,
                i / image.width,
                ours.values[i],
                theirs[i]
            );
        }
    }
}

// 37x21 (not a multiple of 8): HALF R,G,B (lossy, Y'CbCr), HALF A (RLE),
// FLOAT Z and UINT id (zlib'd "unknown"); one block.
#[test]
fn small_dwaa_matches_openexr() {
    assert_matches_reference("small_dwaa.exr", "small_ref_zip.exr");
}

#[test]
fn small_dwab_matches_openexr() {
    assert_matches_reference("small_dwab.exr", "small_ref_zip.exr");
}

// 21x270: FLOAT R,G,B (lossy via half), HALF Y (single lossy channel),
// HALF diffuse.R/G/B (a second, prefixed triplet), FLOAT mask.A (RLE),
// FLOAT Z (unknown). 9 DWAA blocks / 2 DWAB blocks, the last one short.
// DWAA and DWAB use the same 8x8 grid here, so OpenEXR decodes both to the
// same pixels and one reference serves both.
#[test]
fn tall_dwaa_matches_openexr() {
    assert_matches_reference("tall_dwaa.exr", "tall_ref_zip.exr");
}

#[test]
fn tall_dwab_matches_openexr() {
    assert_matches_reference("tall_dwab.exr", "tall_ref_zip.exr");
}

fn fnv1a(values: &[f32]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        hash ^= u64::from(v.to_bits());
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

fn parse_hex(s: &str) -> u64 {
    u64::from_str_radix(s.trim_start_matches("0x"), 16).expect("hex number")
}

#[test]
fn studio_dwab_matches_openexr() {
    let image = decode("studio_dwab.exr");
    assert_eq!((image.width, image.height), (1024, 512));
    let names: Vec<&str> = image.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["B", "G", "R"]);

    let reference = String::from_utf8(read("studio_dwab_reference.txt")).expect("utf-8");
    let mut order: Vec<String> = Vec::new();
    let (mut hashes, mut samples) = (0, 0);
    for line in reference.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = line.split_whitespace().collect();
        match f[0] {
            "size" => assert_eq!(f[1..], ["1024", "512"]),
            "channels" => order = f[1..].iter().map(|s| s.to_string()).collect(),
            "hash" => {
                let ch = image.channel(f[1]).expect("channel");
                let (r0, r1): (usize, usize) = (f[2].parse().unwrap(), f[3].parse().unwrap());
                let got = fnv1a(&ch.values[r0 * image.width..r1 * image.width]);
                assert_eq!(got, parse_hex(f[4]), "channel {} rows {r0}..{r1} differ", f[1]);
                hashes += 1;
            }
            "sample" => {
                let (x, y): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
                for (name, bits) in order.iter().zip(&f[3..]) {
                    let ours = image.channel(name).expect("channel").values[y * image.width + x];
                    let theirs = f32::from_bits(parse_hex(bits) as u32);
                    assert!(
                        same(ours, theirs),
                        "{name} at ({x},{y}): ours {ours} vs OpenEXR {theirs}"
                    );
                }
                samples += 1;
            }
            other => panic!("unexpected reference line {other}"),
        }
    }
    assert_eq!((hashes, samples), (24, 300));

    // The small negative values of the original survive (the .hdr clamps them).
    let min = image
        .channels
        .iter()
        .flat_map(|c| &c.values)
        .fold(f32::MAX, |m, &v| m.min(v));
    assert!(min < 0.0, "expected some negative samples, min is {min}");
}

#[test]
fn non_dwa_file_is_rejected() {
    let err = decode_dwa_exr(&read("small_ref_zip.exr")).expect_err("ZIP file");
    assert!(matches!(err, DwaError::Unsupported(_)), "{err}");
    assert!(err.to_string().contains("not DWAA or DWAB"), "{err}");
}

#[test]
fn truncated_files_give_errors() {
    for name in ["small_dwaa.exr", "small_dwab.exr", "tall_dwaa.exr", "studio_dwab.exr"] {
        let bytes = read(name);
        let step = (bytes.len() / 97).max(1);
        let cuts = (0..bytes.len()).step_by(step).chain([bytes.len() - 1, bytes.len() - 9]);
        for cut in cuts {
            let result = decode_dwa_exr(&bytes[..cut]);
            assert!(result.is_err(), "{name} cut at {cut} of {} decoded", bytes.len());
        }
    }
}

/// Position of the first chunk (y = 0) of a single-part scanline file: the
/// offset table (n entries) ends right before it and its first entry points
/// at it.
fn first_chunk(bytes: &[u8]) -> usize {
    let entry = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    (8 * 16..bytes.len() - 8)
        .find(|&p| bytes[p..p + 4] == [0, 0, 0, 0] && (1..=16).any(|n| entry(p - 8 * n) == p as u64))
        .expect("first chunk")
}

#[test]
fn flipped_bytes_never_panic() {
    for name in ["small_dwab.exr", "tall_dwab.exr"] {
        let bytes = read(name);
        let chunk = first_chunk(&bytes);
        let mut errors = 0;
        let mut total = 0;
        for pos in (0..bytes.len()).step_by((bytes.len() / 400).max(1) | 1) {
            for mask in [0x01u8, 0xff] {
                let mut corrupt = bytes.clone();
                corrupt[pos] ^= mask;
                // Must return, Ok or Err, without panicking.
                let result = decode_dwa_exr(&corrupt);
                if pos >= chunk {
                    total += 1;
                    errors += usize::from(result.is_err());
                }
            }
        }
        // Most flips inside the block data break a zlib checksum, a size or
        // the Huffman code's exact value count; the Huffman bit stream has no
        // checksum, so some flips there just decode to different coefficients.
        assert!(
            errors * 3 >= total * 2,
            "{name}: only {errors} of {total} flips detected"
        );
    }
}

/// Overwrite one of the eleven u64 counters of the first DWA block.
fn with_counter(bytes: &[u8], index: usize, value: u64) -> Vec<u8> {
    let block = first_chunk(bytes) + 8; // skip y and byte size
    let mut out = bytes.to_vec();
    out[block + index * 8..block + index * 8 + 8].copy_from_slice(&value.to_le_bytes());
    out
}

fn corrupt_message(bytes: &[u8]) -> String {
    match decode_dwa_exr(bytes) {
        Ok(_) => panic!("corrupt file decoded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn corrupt_block_headers_give_clear_errors() {
    let bytes = read("small_dwab.exr");
    let cases: [(usize, u64, &str); 7] = [
        (0, 3, "unsupported DWA block version 3"),
        (1, 1 << 40, "unknownUncompressedSize"),
        (2, u64::MAX, "extends past the end of the block"),
        (3, 1 << 33, "extends past the end of the block"),
        (8, u64::MAX / 2, "AC value count"),
        (9, 1 << 50, "DC value count"),
        (10, 7, "unknown AC compression method 7"),
    ];
    for (index, value, expected) in cases {
        let message = corrupt_message(&with_counter(&bytes, index, value));
        assert!(
            message.starts_with("corrupt DWAB block at line 0: ") && message.contains(expected),
            "counter {index} = {value}: {message}"
        );
    }
    // Claiming fewer AC values than the blocks need.
    let message = corrupt_message(&with_counter(&bytes, 8, 10));
    assert!(message.contains("AC"), "{message}");
}
