//! KTX2 cube maps: round trips in each format within the format's
//! precision, the packings' rounding and saturation, the container checked
//! independently by the `ktx2` crate, files as other tools write them, and
//! truncated or corrupt input. BC6H, lossy by blocks, has its own file
//! (tests/ktx2_bc6h.rs).

use std::path::{Path, PathBuf};

use glam::Vec3;
use half::f16;
use lumo_core::environment::cube::{CubeLevel, CubeMap};
use lumo_io::ktx2::{
    decode_ktx2_cube, encode_ktx2_cube, pack_b10g11r11, pack_e5b9g9r9, read_ktx2_cube, unpack_b10g11r11,
    unpack_e5b9g9r9, write_ktx2_cube, Ktx2Encoding, Ktx2Format, DEFAULT_ZSTD_LEVEL, RGB9E5_MAX,
};

const ALL: [Ktx2Format; 4] = [
    Ktx2Format::Rgba16Float,
    Ktx2Format::B10G11R11Ufloat,
    Ktx2Format::E5B9G9R9Ufloat,
    Ktx2Format::Rgba32Float,
];

fn p() -> &'static Path {
    Path::new("test.ktx2")
}

/// Deterministic pseudo-random numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A value spanning 0, tiny, small, moderate and large (up to 3e4).
fn value(rng: &mut Lcg) -> f32 {
    let scale = [0.0, 1e-6, 3e-5, 1e-3, 0.1, 1.0, 7.0, 250.0, 3e4][(rng.next() * 9.0) as usize % 9];
    scale * (0.5 + rng.next())
}

/// An 8² cube with all 4 mips, every level filled independently.
fn test_cube() -> CubeMap {
    let mut rng = Lcg(42);
    let mut levels = Vec::new();
    let mut n = 8;
    loop {
        let faces = std::array::from_fn(|_| {
            (0..n * n)
                .map(|_| Vec3::new(value(&mut rng), value(&mut rng), value(&mut rng)))
                .collect::<Vec<_>>()
        });
        levels.push(CubeLevel::new(n, faces));
        if n == 1 {
            break;
        }
        n /= 2;
    }
    // Make sure the extremes are present.
    levels[0].faces[0][0] = Vec3::ZERO;
    levels[0].faces[0][1] = Vec3::new(3e4, 1e-3, 0.0);
    levels[0].faces[5][63] = Vec3::splat(3e4);
    let levels = levels.into_iter().map(|l| CubeLevel::new(l.size, l.faces)).collect();
    CubeMap { levels }
}

/// Largest error allowed for channel `c` of texel `v` in `format`.
fn tolerance(format: Ktx2Format, v: Vec3, c: usize) -> f32 {
    let x = v[c];
    let slack = 1.0 + 1e-6;
    match format {
        // 11 significant bits; subnormals below 2^-14 step by 2^-24.
        Ktx2Format::Rgba16Float => (x * 2f32.powi(-11)).max(2f32.powi(-25)) * slack,
        // 6 (R, G) or 5 (B) mantissa bits; subnormal steps 2^-20 / 2^-19.
        Ktx2Format::B10G11R11Ufloat => {
            let m = if c == 2 { 5 } else { 6 };
            (x * 2f32.powi(-(m + 1))).max(2f32.powi(-(14 + m + 1))) * slack
        }
        // 9-bit mantissas relative to the largest channel; step ≥ 2^-24.
        Ktx2Format::E5B9G9R9Ufloat => (v.max_element() * 2f32.powi(-9)).max(2f32.powi(-25)) * slack,
        // Stored as it is.
        Ktx2Format::Rgba32Float => 0.0,
        Ktx2Format::Bc6hUfloat => unreachable!("BC6H is lossy by blocks: tests/ktx2_bc6h.rs"),
    }
}

fn assert_close(format: Ktx2Format, a: &CubeMap, b: &CubeMap) {
    assert_eq!(a.mip_count(), b.mip_count());
    let mut worst = 0.0f32;
    for (la, lb) in a.levels.iter().zip(&b.levels) {
        assert_eq!(la.size, lb.size);
        for f in 0..6 {
            for (i, (&x, &y)) in la.faces[f].iter().zip(&lb.faces[f]).enumerate() {
                for c in 0..3 {
                    let err = (x[c] - y[c]).abs();
                    let tol = tolerance(format, x, c);
                    assert!(
                        err <= tol,
                        "{format:?} mip {} face {f} texel {i} channel {c}: {} read back as {} (error {err}, allowed {tol})",
                        la.size,
                        x[c],
                        y[c]
                    );
                    // Relative to the channel, or for the shared exponent to
                    // the texel's largest channel.
                    let reference = if format == Ktx2Format::E5B9G9R9Ufloat {
                        x.max_element()
                    } else {
                        x[c]
                    };
                    if reference > 1e-3 {
                        worst = worst.max(err / reference);
                    }
                }
            }
        }
    }
    eprintln!("{format:?}: worst relative error (values > 1e-3) {worst:.3e}");
}

#[test]
fn round_trip_each_format_within_its_precision() {
    let cube = test_cube();
    for format in ALL {
        let bytes = encode_ktx2_cube(&cube, format, &[]).unwrap();
        let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
        assert_close(format, &cube, &back);
        // Exact zeros stay zero, 3e4 stays within range.
        assert_eq!(back.levels[0].faces[0][0], Vec3::ZERO);
        assert!((back.levels[0].faces[5][63].x - 3e4).abs() <= 3e4 * 2f32.powi(-6));
        // Re-encoding what was read is lossless (idempotent quantization).
        let again = encode_ktx2_cube(&back, format, &[]).unwrap();
        assert_eq!(again, bytes, "{format:?}: re-encoding changed the file");
    }
}

#[test]
fn metadata_round_trip_and_writer() {
    let cube = test_cube();
    let meta = [
        ("lumo.roughnessMapping", "roughness = mip / (mips - 1)"),
        ("a", ""),
        ("zzz", "ünïcode ✓"),
    ];
    let bytes = encode_ktx2_cube(&cube, Ktx2Format::Rgba16Float, &meta).unwrap();
    let (_, back) = decode_ktx2_cube(&bytes, p()).unwrap();
    let writer = format!("lumo {}", env!("CARGO_PKG_VERSION"));
    assert!(back.contains(&("KTXwriter".to_string(), writer)), "{back:?}");
    for (k, v) in meta {
        assert!(
            back.contains(&(k.to_string(), v.to_string())),
            "{k} missing from {back:?}"
        );
    }
    assert_eq!(back.len(), 4);
    // Sorted by key, as the specification requires.
    let keys: Vec<&str> = back.iter().map(|(k, _)| k.as_str()).collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);

    for bad in [("KTXwriter", "x"), ("ktxFoo", "x"), ("", "x"), ("a\0b", "x")] {
        let e = encode_ktx2_cube(&cube, Ktx2Format::Rgba16Float, &[bad]).unwrap_err();
        assert!(e.to_string().contains("metadata"), "{e}");
    }
    let e = encode_ktx2_cube(&cube, Ktx2Format::Rgba16Float, &[("k", "1"), ("k", "2")]).unwrap_err();
    assert!(e.to_string().contains("twice"), "{e}");
}

#[test]
fn ktx2_crate_parses_our_files() {
    let cube = test_cube();
    for format in ALL {
        let bytes = encode_ktx2_cube(&cube, format, &[("lumo.test", "1")]).unwrap();
        let reader = ktx2::Reader::new(&bytes[..]).unwrap_or_else(|e| panic!("{format:?}: {e}"));
        let h = reader.header();
        assert_eq!(h.format.map(|f| f.value()), Some(format.vk_format()));
        assert_eq!(h.type_size, format.type_size());
        assert_eq!((h.pixel_width, h.pixel_height, h.pixel_depth), (8, 8, 0));
        assert_eq!((h.layer_count, h.face_count, h.level_count), (0, 6, 4));
        assert!(h.supercompression_scheme.is_none());
        assert_eq!(h.index.sgd_byte_length, 0);

        // The DFD is exactly the one the format calls for.
        let vk = ktx2::Format::new(format.vk_format()).unwrap();
        let (expected, type_size) = ktx2::dfd::Basic::from_format(vk).unwrap();
        assert_eq!(type_size, format.type_size());
        assert_eq!(reader.dfd_blocks().len(), 1);
        assert_eq!(reader.basic_dfd(), Some(&expected), "{format:?}");
        assert_eq!(reader.transfer_function(), Some(ktx2::TransferFunction::Linear));

        assert_eq!(
            reader.writer(),
            Some(format!("lumo {}\0", env!("CARGO_PKG_VERSION")).as_str())
        );
        assert!(reader.key_value_data().any(|(k, v)| k == "lumo.test" && v == b"1\0"));

        // Levels: sizes, smallest mip stored first, aligned, data matching.
        let levels: Vec<_> = reader.levels().collect();
        assert_eq!(levels.len(), 4);
        let align = match format {
            Ktx2Format::Rgba16Float => 8,
            Ktx2Format::Rgba32Float => 16,
            _ => 4,
        };
        let mut prev_offset = usize::MAX;
        for (i, level) in levels.iter().enumerate() {
            let n = 8 >> i;
            assert_eq!(level.data.len(), 6 * format.face_bytes(n));
            assert_eq!(level.uncompressed_byte_length, level.data.len() as u64);
            let offset = level.data.as_ptr() as usize - bytes.as_ptr() as usize;
            assert_eq!(offset % align, 0, "{format:?} mip {i} misaligned");
            assert!(
                offset < prev_offset,
                "mip {i} is not stored before mip {}",
                i.saturating_sub(1)
            );
            prev_offset = offset;
        }
        // The largest mip ends the file.
        let offset0 = levels[0].data.as_ptr() as usize - bytes.as_ptr() as usize;
        assert_eq!(offset0 + levels[0].data.len(), bytes.len());
        // First texel of +X at mip 0 decodes to what we stored.
        if format == Ktx2Format::Rgba16Float {
            let t = &levels[0].data[8..16];
            let r = f16::from_bits(u16::from_le_bytes([t[0], t[1]])).to_f32();
            let a = f16::from_bits(u16::from_le_bytes([t[6], t[7]])).to_f32();
            assert_eq!((r, a), (f16::from_f32(3e4).to_f32(), 1.0));
        }
    }
}

/// A KTX2 cube as another tool might write it: `ktx2` crate's DFD, levels
/// stored largest first, `levels` = raw bytes per level.
fn foreign_ktx2(vk: u32, size: u32, levels: &[Vec<u8>]) -> Vec<u8> {
    let format = ktx2::Format::new(vk).unwrap();
    let (dfd, type_size) = ktx2::dfd::Basic::from_format(format).unwrap();
    let dfd = ktx2::dfd::Block::Basic(dfd).to_vec();
    let dfd_offset = 80 + 24 * levels.len();
    let dfd_len = 4 + dfd.len();
    let mut offset = (dfd_offset + dfd_len).div_ceil(16) * 16;
    let mut index = Vec::new();
    let mut data_at = Vec::new();
    for l in levels {
        index.push(ktx2::LevelIndex {
            byte_offset: offset as u64,
            byte_length: l.len() as u64,
            uncompressed_byte_length: l.len() as u64,
        });
        data_at.push(offset);
        offset = (offset + l.len()).div_ceil(16) * 16;
    }
    let header = ktx2::Header {
        format: Some(format),
        type_size,
        pixel_width: size,
        pixel_height: size,
        pixel_depth: 0,
        layer_count: 0,
        face_count: 6,
        level_count: levels.len() as u32,
        supercompression_scheme: None,
        index: ktx2::Index {
            dfd_byte_offset: dfd_offset as u32,
            dfd_byte_length: dfd_len as u32,
            kvd_byte_offset: 0,
            kvd_byte_length: 0,
            sgd_byte_offset: 0,
            sgd_byte_length: 0,
        },
    };
    let mut out = header.as_bytes().to_vec();
    for i in &index {
        out.extend_from_slice(&i.as_bytes());
    }
    out.extend_from_slice(&(dfd_len as u32).to_le_bytes());
    out.extend_from_slice(&dfd);
    for (l, at) in levels.iter().zip(data_at) {
        out.resize(at, 0);
        out.extend_from_slice(l);
    }
    out
}

#[test]
fn reads_rgba32f_and_rgb16f_from_other_tools() {
    let cube = test_cube();
    let texels = |l: &CubeLevel| l.faces.iter().flatten().copied().collect::<Vec<Vec3>>();

    let rgba32: Vec<Vec<u8>> = cube
        .levels
        .iter()
        .map(|l| {
            texels(l)
                .iter()
                .flat_map(|v| [v.x, v.y, v.z, 1.0])
                .flat_map(f32::to_le_bytes)
                .collect()
        })
        .collect();
    let bytes = foreign_ktx2(109, 8, &rgba32);
    if let Err(e) = ktx2::Reader::new(&bytes[..]) {
        panic!("ktx2 crate rejects the test file: {e}");
    }
    let (back, meta) = decode_ktx2_cube(&bytes, p()).unwrap();
    assert!(meta.is_empty());
    for (a, b) in cube.levels.iter().zip(&back.levels) {
        assert_eq!(a.faces, b.faces, "RGBA32F must be exact");
    }

    let rgb16: Vec<Vec<u8>> = cube
        .levels
        .iter()
        .map(|l| {
            texels(l)
                .iter()
                .flat_map(|v| [v.x, v.y, v.z])
                .flat_map(|c| f16::from_f32(c).to_bits().to_le_bytes())
                .collect()
        })
        .collect();
    let bytes = foreign_ktx2(90, 8, &rgb16);
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    assert_close(Ktx2Format::Rgba16Float, &cube, &back);

    // A partial chain (two levels) reads as two levels.
    let bytes = foreign_ktx2(109, 8, &rgba32[..2]);
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    assert_eq!(back.mip_count(), 2);

    // Negative / non-finite texels from other tools read as 0.
    let mut level = vec![0u8; 6 * 16];
    for (i, v) in [-1.0f32, f32::NAN, f32::INFINITY, 2.5].iter().enumerate() {
        level[i * 4..i * 4 + 4].copy_from_slice(&v.to_le_bytes());
    }
    let bytes = foreign_ktx2(109, 1, &[level]);
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    assert_eq!(back.levels[0].faces[0][0], Vec3::new(0.0, 0.0, 0.0));
}

#[test]
fn b10g11r11_rounds_to_nearest_and_saturates() {
    let mut rng = Lcg(7);
    for _ in 0..20000 {
        let v = Vec3::new(value(&mut rng), value(&mut rng), value(&mut rng));
        let packed = pack_b10g11r11(v);
        // Each channel's code is the nearest representable value.
        for (c, shift, bits) in [(0usize, 0u32, 11u32), (1, 11, 11), (2, 22, 10)] {
            let code = (packed >> shift) & ((1 << bits) - 1);
            let err = |k: u32| (unpack_b10g11r11(k << shift)[c] - v[c]).abs();
            let e = err(code);
            if code > 0 {
                assert!(e <= err(code - 1), "channel {c} of {v}: code {code} not nearest");
            }
            if code + 1 < (31 << (bits - 5)) {
                assert!(e <= err(code + 1), "channel {c} of {v}: code {code} not nearest");
            }
        }
    }
    assert_eq!(
        unpack_b10g11r11(pack_b10g11r11(Vec3::new(-1.0, f32::NAN, -0.0))),
        Vec3::ZERO
    );
    let max = Vec3::new(65024.0, 65024.0, 64512.0);
    for big in [1e5, 1e30, f32::INFINITY] {
        assert_eq!(unpack_b10g11r11(pack_b10g11r11(Vec3::splat(big))), max);
    }
    assert_eq!(unpack_b10g11r11(pack_b10g11r11(max)), max);
    assert_eq!(unpack_b10g11r11(pack_b10g11r11(Vec3::ONE)), Vec3::ONE);
    // Subnormals: the smallest steps.
    assert_eq!(
        unpack_b10g11r11(pack_b10g11r11(Vec3::splat(2f32.powi(-20)))).x,
        2f32.powi(-20)
    );
    assert_eq!(
        unpack_b10g11r11(pack_b10g11r11(Vec3::splat(2f32.powi(-19)))).z,
        2f32.powi(-19)
    );
}

#[test]
fn e5b9g9r9_precision_and_saturation() {
    let mut rng = Lcg(9);
    for _ in 0..20000 {
        let v = Vec3::new(value(&mut rng), value(&mut rng), value(&mut rng));
        let back = unpack_e5b9g9r9(pack_e5b9g9r9(v));
        for c in 0..3 {
            let tol = tolerance(Ktx2Format::E5B9G9R9Ufloat, v, c);
            assert!((back[c] - v[c]).abs() <= tol, "{v} -> {back}");
        }
        // The shared exponent is the smallest that holds the largest channel.
        let packed = pack_e5b9g9r9(v);
        let e = packed >> 27;
        if e > 0 {
            let maxm = (0..3).map(|i| (packed >> (9 * i)) & 0x1FF).max().unwrap();
            assert!(
                maxm >= 256 || v.max_element() < 2f32.powi(-15),
                "{v}: mantissas underused"
            );
        }
    }
    assert_eq!(
        unpack_e5b9g9r9(pack_e5b9g9r9(Vec3::new(-5.0, f32::NAN, 0.0))),
        Vec3::ZERO
    );
    for big in [1e5, f32::INFINITY] {
        assert_eq!(
            unpack_e5b9g9r9(pack_e5b9g9r9(Vec3::new(big, 1.0, 0.0))),
            Vec3::new(RGB9E5_MAX, 0.0, 0.0)
        );
    }
    assert_eq!(
        unpack_e5b9g9r9(pack_e5b9g9r9(Vec3::new(1.0, 0.5, 0.25))),
        Vec3::new(1.0, 0.5, 0.25)
    );
    // Rounding up to 512 moves to the next exponent.
    let v = Vec3::splat(1.0 - 2f32.powi(-11));
    assert_eq!(unpack_e5b9g9r9(pack_e5b9g9r9(v)), Vec3::ONE);
    assert_eq!(
        unpack_e5b9g9r9(pack_e5b9g9r9(Vec3::splat(2f32.powi(-24)))).x,
        2f32.powi(-24)
    );
}

#[test]
fn rgba16f_saturates_and_clamps() {
    let mut level = CubeMap {
        levels: vec![CubeLevel::new(1, std::array::from_fn(|_| vec![Vec3::ZERO]))],
    };
    level.levels[0].faces[0][0] = Vec3::new(-3.0, 1e6, f32::NAN);
    level.levels[0].faces[1][0] = Vec3::new(f32::INFINITY, 65519.0, 65504.0);
    let level = CubeMap {
        levels: level
            .levels
            .into_iter()
            .map(|l| CubeLevel::new(l.size, l.faces))
            .collect(),
    };
    let bytes = encode_ktx2_cube(&level, Ktx2Format::Rgba16Float, &[]).unwrap();
    let (back, _) = decode_ktx2_cube(&bytes, p()).unwrap();
    assert_eq!(back.levels[0].faces[0][0], Vec3::new(0.0, 65504.0, 0.0));
    assert_eq!(back.levels[0].faces[1][0], Vec3::splat(65504.0));
}

#[test]
fn truncated_files_fail_without_panic() {
    let cube = test_cube();
    for format in ALL {
        let bytes = encode_ktx2_cube(&cube, format, &[("lumo.x", "y")]).unwrap();
        for len in 0..bytes.len() {
            let r = decode_ktx2_cube(&bytes[..len], p());
            let e = r
                .err()
                .unwrap_or_else(|| panic!("{format:?}: {len} of {} bytes accepted", bytes.len()));
            assert!(e.to_string().starts_with("test.ktx2: "), "{e}");
            assert!(!e.to_string().contains('\n'));
        }
    }
}

#[test]
fn corrupt_headers_fail_without_panic() {
    let cube = test_cube();
    let bytes = encode_ktx2_cube(&cube, Ktx2Format::E5B9G9R9Ufloat, &[]).unwrap();
    let end = 80 + 24 * cube.mip_count() + 200;
    for at in 0..end {
        for v in [0x00u8, 0x01, 0x7F, 0xFF] {
            let mut b = bytes.clone();
            b[at] = v;
            let _ = decode_ktx2_cube(&b, p());
        }
    }
    // Absurd sizes are rejected before anything is allocated.
    let mut b = bytes.clone();
    b[20..24].copy_from_slice(&(1u32 << 30).to_le_bytes());
    b[24..28].copy_from_slice(&(1u32 << 30).to_le_bytes());
    let e = decode_ktx2_cube(&b, p()).unwrap_err();
    assert!(e.message.contains("absurd"), "{e}");
    let mut b = bytes.clone();
    b[40..44].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(decode_ktx2_cube(&b, p()).unwrap_err().message.contains("levelCount"));
    // A level offset far past the end.
    let mut b = bytes.clone();
    b[80..88].copy_from_slice(&(u64::MAX - 3).to_le_bytes());
    assert!(decode_ktx2_cube(&b, p()).unwrap_err().message.contains("mip 0"));
    // Key/value length past its section.
    let kvd_offset = u32::from_le_bytes(bytes[56..60].try_into().unwrap()) as usize;
    let mut b = bytes.clone();
    b[kvd_offset..kvd_offset + 4].copy_from_slice(&1000u32.to_le_bytes());
    assert!(decode_ktx2_cube(&b, p()).unwrap_err().message.contains("key/value"));
}

#[test]
fn non_cube_and_supercompressed_files_are_named() {
    let cube = test_cube();
    let bytes = encode_ktx2_cube(&cube, Ktx2Format::Rgba16Float, &[]).unwrap();
    let patched = |at: usize, v: u32| {
        let mut b = bytes.clone();
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        decode_ktx2_cube(&b, p()).unwrap_err().to_string()
    };
    let e = patched(36, 1);
    assert!(e.contains("not a cube map") && e.contains("faceCount is 1"), "{e}");
    for (scheme, name) in [(1, "BasisLZ"), (3, "ZLIB"), (7, "unknown")] {
        let e = patched(44, scheme);
        assert!(e.contains("supercompression") && e.contains(name), "{e}");
    }
    // Raw levels declared Zstandard: the first level read is not a frame.
    let e = patched(44, 2);
    assert!(e.contains("not a valid Zstandard frame"), "{e}");
    let e = patched(12, 37); // R8G8B8A8_UNORM
    assert!(e.contains("unsupported KTX2 vkFormat 37"), "{e}");
    let e = patched(32, 4);
    assert!(e.contains("layerCount 4"), "{e}");
    let e = patched(28, 8);
    assert!(e.contains("pixelDepth"), "{e}");
    let e = decode_ktx2_cube(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", p()).unwrap_err();
    assert!(e.message.contains("not a KTX2 file"), "{e}");
}

#[test]
fn encoder_rejects_malformed_cubes() {
    let mut cube = test_cube();
    cube.levels.swap(1, 2);
    let e = encode_ktx2_cube(&cube, Ktx2Format::Rgba16Float, &[]).unwrap_err();
    assert!(e.message.contains("mip 1"), "{e}");
    assert!(encode_ktx2_cube(&CubeMap { levels: vec![] }, Ktx2Format::Rgba16Float, &[]).is_err());
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("lumo-io-ktx2-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn write_and_read_files() {
    let dir = scratch("files");
    let path = dir.join("env.ktx2");
    let cube = test_cube();
    write_ktx2_cube(&path, &cube, Ktx2Format::B10G11R11Ufloat, &[("lumo.k", "v")]).unwrap();
    let (back, meta) = read_ktx2_cube(&path).unwrap();
    assert_close(Ktx2Format::B10G11R11Ufloat, &cube, &back);
    assert!(meta.contains(&("lumo.k".into(), "v".into())));
    let missing = dir.join("missing.ktx2");
    let e = read_ktx2_cube(&missing).unwrap_err();
    assert_eq!(e.path, missing);
    let e = write_ktx2_cube(&dir.join("no/such/dir.ktx2"), &cube, Ktx2Format::Rgba16Float, &[]).unwrap_err();
    assert!(e.to_string().contains("does not exist"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Zstandard supercompression (scheme 2): every format round-trips to the
/// same texels as the uncompressed file; the `ktx2` crate reads the header
/// and levels, and libzstd inflates each level to exactly the uncompressed
/// file's bytes; levels are unaligned and smallest first.
#[test]
fn zstd_supercompressed_files_round_trip_and_parse() {
    let cube = test_cube();
    for format in ALL {
        let plain = encode_ktx2_cube(&cube, format, &[]).unwrap();
        let enc = Ktx2Encoding {
            format,
            zstd_level: Some(DEFAULT_ZSTD_LEVEL),
        };
        let packed = encode_ktx2_cube(&cube, enc, &[("lumo.k", "v")]).unwrap();
        let (a, _) = decode_ktx2_cube(&plain, p()).unwrap();
        let (b, meta) = decode_ktx2_cube(&packed, p()).unwrap();
        assert!(meta.contains(&("lumo.k".into(), "v".into())));
        for (la, lb) in a.levels.iter().zip(&b.levels) {
            assert_eq!(la.faces, lb.faces, "{format:?}: zstd changed texels");
        }
        let plain_r = ktx2::Reader::new(&plain[..]).unwrap();
        let r = ktx2::Reader::new(&packed[..]).unwrap_or_else(|e| panic!("{format:?}: {e}"));
        assert_eq!(
            r.header().supercompression_scheme,
            Some(ktx2::SupercompressionScheme::Zstandard)
        );
        assert_eq!(r.header().format.map(|f| f.value()), Some(format.vk_format()));
        assert_eq!(r.basic_dfd(), plain_r.basic_dfd(), "{format:?}: the DFD differs");
        let mut prev = usize::MAX;
        for (i, (lz, lp)) in r.levels().zip(plain_r.levels()).enumerate() {
            assert_eq!(lz.uncompressed_byte_length, lp.data.len() as u64, "{format:?} mip {i}");
            let inflated = zstd::bulk::decompress(lz.data, lp.data.len()).unwrap();
            assert_eq!(inflated, lp.data, "{format:?} mip {i}");
            let offset = lz.data.as_ptr() as usize - packed.as_ptr() as usize;
            assert!(offset < prev, "mip {i} not stored before the larger ones");
            prev = offset;
        }
    }
}

#[test]
fn zstd_shrinks_smooth_maps() {
    // A smooth gradient (what prefiltered mips are): rgb9e5 + zstd at
    // least 3x smaller than rgb9e5 alone.
    let n = 32;
    let faces = std::array::from_fn(|f| {
        (0..n * n)
            .map(|i| Vec3::new(1.0 + f as f32, (i % n) as f32 / n as f32, 0.5))
            .collect::<Vec<_>>()
    });
    let cube = CubeMap::with_mips(CubeLevel::new(n, faces));
    let plain = encode_ktx2_cube(&cube, Ktx2Format::E5B9G9R9Ufloat, &[]).unwrap();
    let enc = Ktx2Encoding {
        format: Ktx2Format::E5B9G9R9Ufloat,
        zstd_level: Some(DEFAULT_ZSTD_LEVEL),
    };
    let packed = encode_ktx2_cube(&cube, enc, &[]).unwrap();
    assert!(
        packed.len() * 3 < plain.len(),
        "{} vs {} bytes",
        packed.len(),
        plain.len()
    );
}

/// Corrupt Zstandard input: a frame that inflates to more than the level's
/// size (a bomb), a truncated frame, a declared size that does not match
/// the dimensions — each an error line, no panic, no large allocation.
#[test]
fn corrupt_zstd_levels_fail_without_panic() {
    let level = CubeMap {
        levels: vec![CubeLevel::new(2, std::array::from_fn(|_| vec![Vec3::ONE; 4]))],
    };
    let enc = Ktx2Encoding {
        format: Ktx2Format::E5B9G9R9Ufloat,
        zstd_level: Some(3),
    };
    let good = encode_ktx2_cube(&level, enc, &[]).unwrap();
    let r = ktx2::Reader::new(&good[..]).unwrap();
    let l0 = r.levels().next().unwrap();
    let off = l0.data.as_ptr() as usize - good.as_ptr() as usize;
    let len = l0.data.len();
    // Replace the level by a frame of 1 MiB of zeros, same declared size.
    let bomb = zstd::bulk::compress(&vec![0u8; 1 << 20], 3).unwrap();
    let mut b = good[..off].to_vec();
    b.extend_from_slice(&bomb);
    let index = 80; // level 0's entry: byteOffset, byteLength, uncompressedByteLength
    b[index + 8..index + 16].copy_from_slice(&(bomb.len() as u64).to_le_bytes());
    let e = decode_ktx2_cube(&b, p()).unwrap_err().to_string();
    assert!(e.contains("mip 0") && e.contains("Zstandard"), "{e}");
    // Truncated frame.
    let mut t = good.clone();
    t[index + 8..index + 16].copy_from_slice(&((len - 3) as u64).to_le_bytes());
    let e = decode_ktx2_cube(&t, p()).unwrap_err().to_string();
    assert!(e.contains("mip 0"), "{e}");
    // Declared uncompressed size off by one texel.
    let mut d = good.clone();
    d[index + 16..index + 24].copy_from_slice(&(6 * 4 * 4 - 4u64).to_le_bytes());
    let e = decode_ktx2_cube(&d, p()).unwrap_err().to_string();
    assert!(e.contains("expected 96"), "{e}");
    // Cut anywhere: an error, never a panic.
    for cut in 0..good.len() {
        assert!(decode_ktx2_cube(&good[..cut], p()).is_err());
    }
}
