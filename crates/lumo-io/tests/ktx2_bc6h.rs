//! BC6H KTX2 cube maps: the container as the `ktx2` crate reads it (format,
//! DFD, level sizes of whole 4×4 blocks), lumo's decoding equal to an
//! independent decoder's (`bcdec_rs`) texel for texel, the encoder's error
//! on smooth (prefiltered-like) faces and on small mips, and corrupt blocks
//! or files read without a panic.

use std::path::Path;

use glam::Vec3;
use lumo_core::environment::cube::{CubeLevel, CubeMap};
use lumo_io::ktx2::{decode_ktx2_cube, encode_ktx2_cube, Ktx2Encoding, Ktx2Format, DEFAULT_ZSTD_LEVEL};

const BC6H: Ktx2Format = Ktx2Format::Bc6hUfloat;

fn p() -> &'static Path {
    Path::new("test.ktx2")
}

/// A smooth HDR face set (what rough prefiltered mips look like): two
/// broad lobes over a sky-like gradient, values from about 0.05 to 10,
/// different on each face, with as much detail at every mip size.
fn smooth(f: usize, x: usize, y: usize, n: usize) -> Vec3 {
    let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
    let lobe = |cx: f32, cy: f32, w: f32| (-((u - cx).powi(2) + (v - cy).powi(2)) / w).exp();
    let base = 0.05 + 0.4 * (1.0 - v) + 0.1 * f as f32;
    let bright = 10.0 * lobe(0.3 + 0.05 * f as f32, 0.4, 0.05) + 3.0 * lobe(0.7, 0.8, 0.1);
    Vec3::new(base + bright, 0.8 * base + 0.9 * bright, 0.6 * base + 0.7 * bright)
}

/// A full chain from `n`² of the smooth faces, every level filled
/// (not downsampled: each level is its own smooth image).
fn smooth_chain(n: usize) -> CubeMap {
    let mut levels = Vec::new();
    let mut s = n;
    loop {
        levels.push(CubeLevel::new(
            s,
            std::array::from_fn(|f| (0..s * s).map(|i| smooth(f, i % s, i / s, s)).collect()),
        ));
        if s == 1 {
            break;
        }
        s /= 2;
    }
    CubeMap { levels }
}

/// Relative RMSE of `b` against `a` over every channel of every texel.
fn rel_rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let (mut se, mut sum) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        se += (*x - *y).length_squared() as f64;
        sum += x.length_squared() as f64;
    }
    (se / sum).sqrt()
}

#[test]
fn ktx2_crate_reads_bc6h_files() {
    let cube = smooth_chain(16);
    for zstd_level in [None, Some(DEFAULT_ZSTD_LEVEL)] {
        let enc = Ktx2Encoding {
            format: BC6H,
            zstd_level,
        };
        let bytes = encode_ktx2_cube(&cube, enc, &[("lumo.test", "1")]).unwrap();
        let reader = ktx2::Reader::new(&bytes[..]).unwrap();
        let h = reader.header();
        assert_eq!(h.format, Some(ktx2::Format::BC6H_UFLOAT_BLOCK));
        assert_eq!(
            (h.pixel_width, h.pixel_height, h.face_count, h.level_count),
            (16, 16, 6, 5)
        );
        let vk = ktx2::Format::BC6H_UFLOAT_BLOCK;
        let (expected, type_size) = ktx2::dfd::Basic::from_format(vk).unwrap();
        assert_eq!(h.type_size, type_size);
        assert_eq!(reader.basic_dfd(), Some(&expected), "{zstd_level:?}");
        for (i, level) in reader.levels().enumerate() {
            // 16² → 4×4 blocks, 8² → 2×2, then 4², 2², 1² → one block each.
            let blocks = (16usize >> i).div_ceil(4).pow(2);
            assert_eq!(level.uncompressed_byte_length, 6 * 16 * blocks as u64, "mip {i}");
            if zstd_level.is_none() {
                assert_eq!(level.data.len(), 6 * 16 * blocks);
                let offset = level.data.as_ptr() as usize - bytes.as_ptr() as usize;
                assert_eq!(offset % 16, 0, "mip {i} misaligned");
            }
        }
    }
}

/// lumo's reader decodes every block exactly as `bcdec_rs` does: the same
/// texels, bit for bit, with the padding of the small mips dropped.
#[test]
fn decoding_matches_an_independent_decoder() {
    let cube = smooth_chain(32);
    let bytes = encode_ktx2_cube(&cube, BC6H, &[]).unwrap();
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    let reader = ktx2::Reader::new(&bytes[..]).unwrap();
    for (i, level) in reader.levels().enumerate() {
        let n = 32usize >> i;
        let blocks = n.div_ceil(4);
        let face_len = blocks * blocks * 16;
        for f in 0..6 {
            let face = &level.data[f * face_len..(f + 1) * face_len];
            for (b, block) in face.chunks_exact(16).enumerate() {
                let mut texels = [0f32; 48];
                bcdec_rs::bc6h_float(block, &mut texels, 12, false);
                for y in 0..4 {
                    for x in 0..4 {
                        let (fx, fy) = ((b % blocks) * 4 + x, (b / blocks) * 4 + y);
                        if fx < n && fy < n {
                            let t = &texels[y * 12 + x * 3..][..3];
                            let ours = back.levels[i].faces[f][fy * n + fx];
                            assert_eq!(ours, Vec3::new(t[0], t[1], t[2]), "mip {i} face {f} ({fx}, {fy})");
                        }
                    }
                }
            }
        }
    }
}

/// The encoder's error on smooth faces. BC6H interpolates with 16 (or,
/// two-region, 8) weights between endpoints quantized to 7–16 bits of the
/// half-float bit pattern, which is close to log2: a block spanning one
/// octave steps by 1/15 of an octave, ±2.3 % (1.3 % RMS). So where the
/// lobes span many blocks (mips ≥ 32² here) the error is within 2 %, and
/// where one block holds a whole face's contrast (the 8², 4², 2² mips of
/// this chain hold a 10:1 lobe in a few blocks) within 6 %; the mean
/// within 1 % everywhere. Intel's slowest profile measured no better on
/// real bakes (docs/targets.md): this is the format's floor.
#[test]
fn smooth_faces_within_the_formats_precision() {
    let cube = smooth_chain(64);
    let bytes = encode_ktx2_cube(&cube, BC6H, &[]).unwrap();
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    for (a, b) in cube.levels.iter().zip(&back.levels) {
        let (fa, fb): (Vec<Vec3>, Vec<Vec3>) = (a.faces.concat(), b.faces.concat());
        let e = rel_rmse(&fa, &fb);
        let sum = |v: &[Vec3]| v.iter().map(|t| t.element_sum() as f64).sum::<f64>();
        let bias = sum(&fb) / sum(&fa) - 1.0;
        eprintln!(
            "mip {}²: relative RMSE {:.3} %, mean {:+.3} %",
            a.size,
            100.0 * e,
            100.0 * bias
        );
        let allowed = if a.size >= 32 { 0.02 } else { 0.06 };
        assert!(e < allowed, "mip {}²: relative RMSE {e}", a.size);
        assert!(bias.abs() < 0.01, "mip {}²: mean off by {bias}", a.size);
    }
}

/// Constant faces (a uniform sky, the 1² top of a chain) come back within
/// half-float precision; out-of-range input is clamped as in the other
/// formats: negatives and NaN to 0, +Inf and > 65504 to the largest half.
#[test]
fn constants_and_out_of_range_values() {
    for (value, expected) in [
        (Vec3::new(0.25, 1.5, 7.0), Vec3::new(0.25, 1.5, 7.0)),
        (Vec3::new(-1.0, f32::NAN, 0.0), Vec3::ZERO),
        (Vec3::new(f32::INFINITY, 1e9, 3.0), Vec3::new(65504.0, 65504.0, 3.0)),
    ] {
        for n in [1, 2, 4, 8] {
            let cube = CubeMap {
                levels: vec![CubeLevel::new(n, std::array::from_fn(|_| vec![value; n * n]))],
            };
            let bytes = encode_ktx2_cube(&cube, BC6H, &[]).unwrap();
            let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
            for t in back.levels[0].faces.iter().flatten() {
                for c in 0..3 {
                    let tol = expected[c] * 2f32.powi(-10) + 1e-6;
                    assert!(
                        (t[c] - expected[c]).abs() <= tol,
                        "{value:?} at {n}²: channel {c} read back as {} (expected {})",
                        t[c],
                        expected[c]
                    );
                }
            }
        }
    }
}

/// Any 16 bytes decode to finite, non-negative texels (reserved modes to
/// zeros), signed or not; a truncated BC6H file is an error line.
#[test]
fn corrupt_blocks_and_files_never_panic() {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let cube = CubeMap {
        levels: vec![CubeLevel::new(8, std::array::from_fn(|_| vec![Vec3::ONE; 64]))],
    };
    let good = encode_ktx2_cube(&cube, BC6H, &[]).unwrap();
    let data_start = good.len() - 6 * 4 * 16;
    for round in 0..200 {
        let mut b = good.clone();
        for byte in &mut b[data_start..] {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *byte = (state >> 56) as u8;
        }
        if round % 2 == 1 {
            // The same blocks read as BC6H_SFLOAT_BLOCK (144).
            b[12..16].copy_from_slice(&144u32.to_le_bytes());
        }
        let (back, _) = decode_ktx2_cube(&b, p()).unwrap();
        for t in back.levels[0].faces.iter().flatten() {
            assert!(t.is_finite() && t.min_element() >= 0.0, "{t:?}");
        }
    }
    for cut in (0..good.len()).step_by(7) {
        let e = decode_ktx2_cube(&good[..cut], p()).unwrap_err().to_string();
        assert!(e.contains("test.ktx2"), "{e}");
    }
}
