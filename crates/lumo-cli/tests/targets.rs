//! `lumo bake --target T`: each consumer's files read back by readers that
//! are not lumo's — the `ktx2` crate for KTX2 containers, libzstd for the
//! supercompressed levels, the specification's formulas for the packed
//! texels, a KTX 1.1 parser written here from the specification, the
//! `image` crate for PNG and Radiance HDR — and held to what the consumer
//! expects: formats, level counts, names, the z-reflection of Bevy's
//! cubes, the quarter turn of three.js' panorama, Filament's and Cesium's
//! pre-scaled SH against lumo's own E/π.

mod common;

use common::{ktx1, ktx2_levels, lumo, ok, scratch, stderr, write_input};
use lumo_core::bake::sh::Sh9;
use lumo_core::environment::cube::{texel_dir, CubeMap};
use lumo_core::glam::Vec3;
use std::path::Path;

/// The E5B9G9R9 texel decoded by the formula of the Vulkan/KTX
/// specification (EXT_texture_shared_exponent): c = m · 2^(e − 15 − 9).
fn rgb9e5(bits: u32) -> Vec3 {
    let e = (bits >> 27) as i32 - 24;
    let m = |s: u32| ((bits >> s) & 0x1FF) as f32 * 2f32.powi(e);
    Vec3::new(m(0), m(9), m(18))
}

fn bake(dir: &Path, args: &[&str]) -> String {
    let mut a = vec!["bake", "env.hdr", "--size", "32", "--samples", "64", "-q"];
    a.extend_from_slice(args);
    let o = lumo(dir, &a);
    ok(&o);
    stderr(&o)
}

/// lumo's own bake of the same map (its cube, read by lumo).
fn lumo_bundle(dir: &Path) -> (CubeMap, Sh9) {
    bake(dir, &["-o", "ref/env.ktx2", "--no-extract", "--format", "rgba32f"]);
    let (cube, _) = lumo_io::ktx2::read_ktx2_cube(&dir.join("ref/env.ktx2")).unwrap();
    let sh = lumo_io::sh_json::read_sh_json(&dir.join("ref/env.sh.json")).unwrap();
    (cube, sh)
}

#[test]
fn bevy_pair_is_rgb9e5_zstd_and_z_reflected() {
    let dir = scratch("bevy");
    write_input(&dir);
    std::fs::create_dir_all(dir.join("ref")).unwrap();
    let (reference, sh) = lumo_bundle(&dir);
    bake(&dir, &["--target", "bevy", "-o", "assets"]);
    let spec = dir.join("assets/env_specular_rgb9e5_zstd.ktx2");
    let diff = dir.join("assets/env_diffuse_rgb9e5_zstd.ktx2");
    let (h, levels) = ktx2_levels(&spec);
    assert_eq!(h.format.map(|f| f.value()), Some(123));
    assert_eq!(h.supercompression_scheme, Some(ktx2::SupercompressionScheme::Zstandard));
    assert_eq!((h.pixel_width, h.face_count, h.level_count), (32, 6, 6));
    // Mip 0 texel at direction c holds lumo's radiance from (c.x, c.y, −c.z).
    let n = 32;
    let mut worst = 0.0f32;
    for f in 0..6 {
        for i in (0..n * n).step_by(7) {
            let at = 4 * (f * n * n + i);
            let bits = u32::from_le_bytes(levels[0][at..at + 4].try_into().unwrap());
            let c = texel_dir(f, i % n, i / n, n);
            let want = reference.levels[0].bilinear(Vec3::new(c.x, c.y, -c.z));
            let got = rgb9e5(bits);
            worst = worst.max(((got - want).abs() / want.max_element()).max_element());
        }
    }
    // rgb9e5: 2⁻⁹ of the largest channel, and the texel centres coincide.
    assert!(worst < 4e-3, "bevy mip 0 vs lumo reflected: {worst}");

    let (h, levels) = ktx2_levels(&diff);
    assert_eq!(h.format.map(|f| f.value()), Some(123));
    assert_eq!((h.pixel_width, h.face_count, h.level_count), (32, 6, 1));
    // The diffuse cube is E/π (Bevy multiplies by the diffuse colour alone),
    // reflected: within SH9's truncation of lumo's E/π on this smooth map.
    let mut worst = 0.0f32;
    for f in 0..6 {
        for i in (0..n * n).step_by(11) {
            let at = 4 * (f * n * n + i);
            let got = rgb9e5(u32::from_le_bytes(levels[0][at..at + 4].try_into().unwrap()));
            let c = texel_dir(f, i % n, i / n, n);
            let want = sh.irradiance(Vec3::new(c.x, c.y, -c.z)) / std::f32::consts::PI;
            worst = worst.max(((got - want).abs() / want).max_element());
        }
    }
    assert!(worst < 0.03, "bevy diffuse vs lumo's E/pi: {worst}");
}

/// `--format bc6h`: the pair as Bevy loads it on desktop GPUs — BC6H
/// blocks (Vulkan 143) under Zstandard, whole 4×4 blocks per face down to
/// the 1² mip — decoded by `bcdec_rs` within BC6H's precision of lumo's
/// own chain (reflected like the rgb9e5 pair), at a quarter of its bytes.
#[test]
fn bevy_pair_in_bc6h() {
    let dir = scratch("bevy_bc6h");
    write_input(&dir);
    std::fs::create_dir_all(dir.join("ref")).unwrap();
    let (reference, _) = lumo_bundle(&dir);
    bake(&dir, &["--target", "bevy", "-o", "rgb9e5"]);
    bake(&dir, &["--target", "bevy", "--format", "bc6h", "-o", "bc6h"]);
    let spec = dir.join("bc6h/env_specular_bc6h_zstd.ktx2");
    let diff = dir.join("bc6h/env_diffuse_bc6h_zstd.ktx2");
    let (h, levels) = ktx2_levels(&spec);
    assert_eq!(h.format, Some(ktx2::Format::BC6H_UFLOAT_BLOCK));
    assert_eq!(h.supercompression_scheme, Some(ktx2::SupercompressionScheme::Zstandard));
    assert_eq!((h.pixel_width, h.face_count, h.level_count), (32, 6, 6));
    for (m, level) in levels.iter().enumerate() {
        assert_eq!(level.len(), 6 * 16 * (32usize >> m).div_ceil(4).pow(2), "mip {m}");
    }
    // Mip 0, every texel: relative RMSE against lumo's chain reflected in z.
    let (n, blocks) = (32, 8);
    let (mut se, mut sum) = (0.0f64, 0.0f64);
    for f in 0..6 {
        for b in 0..blocks * blocks {
            let at = 16 * (f * blocks * blocks + b);
            let mut t = [0f32; 48];
            bcdec_rs::bc6h_float(&levels[0][at..at + 16], &mut t, 12, false);
            for i in 0..16 {
                let (x, y) = ((b % blocks) * 4 + i % 4, (b / blocks) * 4 + i / 4);
                let c = texel_dir(f, x, y, n);
                let want = reference.levels[0].bilinear(Vec3::new(c.x, c.y, -c.z));
                let got = Vec3::new(
                    t[i / 4 * 12 + i % 4 * 3],
                    t[i / 4 * 12 + i % 4 * 3 + 1],
                    t[i / 4 * 12 + i % 4 * 3 + 2],
                );
                se += (got - want).length_squared() as f64;
                sum += want.length_squared() as f64;
            }
        }
    }
    // This smooth sky varies by < 1 octave per block: BC6H's 16 weights
    // per endpoint pair give ~1 % there (tests/ktx2_bc6h.rs in lumo-io).
    let e = (se / sum).sqrt();
    eprintln!("bevy bc6h mip 0: relative RMSE {:.2} %", 100.0 * e);
    assert!(e < 0.02, "bevy bc6h mip 0 vs lumo reflected: relative RMSE {e}");
    let (h, _) = ktx2_levels(&diff);
    assert_eq!(h.format, Some(ktx2::Format::BC6H_UFLOAT_BLOCK));
    assert_eq!((h.pixel_width, h.level_count), (32, 1));
    // A quarter of rgb9e5's bytes before Zstandard: well under half after.
    let size = |p: &str| std::fs::metadata(dir.join(p)).unwrap().len();
    let (small, big) = (
        size("bc6h/env_specular_bc6h_zstd.ktx2") + size("bc6h/env_diffuse_bc6h_zstd.ktx2"),
        size("rgb9e5/env_specular_rgb9e5_zstd.ktx2") + size("rgb9e5/env_diffuse_rgb9e5_zstd.ktx2"),
    );
    eprintln!("bevy pair: bc6h {small} B, rgb9e5 {big} B");
    assert!(2 * small < big, "bc6h pair {small} B vs rgb9e5 pair {big} B");
}

#[test]
fn gltf_layout_is_what_the_ibl_sampler_writes() {
    let dir = scratch("gltf");
    write_input(&dir);
    let log = bake(&dir, &["--target", "gltf", "-o", "out", "--timings"]);
    // --timings lists the target's own stage after the bake's (for gltf
    // the sheen set, most of its time).
    let stages: Vec<&str> = log
        .lines()
        .filter_map(|l| l.strip_prefix("lumo: "))
        .map(|l| l.trim_start())
        .collect();
    let at = |name: &str| stages.iter().position(|l| l.starts_with(&format!("{name}:")));
    assert!(at("gltf files").is_some() && at("gltf files") < at("write"), "{log}");
    let (h, levels) = ktx2_levels(&dir.join("out/env/ggx/specular.ktx2"));
    assert_eq!(h.format.map(|f| f.value()), Some(97));
    assert!(h.supercompression_scheme.is_none());
    // ⌊log2 32⌋ = 5 levels: 32² down to 2².
    assert_eq!((h.pixel_width, h.level_count), (32, 5));
    assert_eq!(levels[4].len(), 6 * 2 * 2 * 8);
    let (h, _) = ktx2_levels(&dir.join("out/env/lambertian/diffuse.ktx2"));
    assert_eq!(
        (h.format.map(|f| f.value()), h.pixel_width, h.level_count),
        (Some(97), 64, 1)
    );
    let lut = image::open(dir.join("out/env/lut_ggx.png")).unwrap().to_rgb8();
    assert_eq!(lut.dimensions(), (128, 128));
    // Row 0 = roughness 0: scale + bias = 1 at every n·v (no loss at α = 0);
    // the last row (α ≈ 1) at normal view reflects E = 0.307 (GGX with
    // height-correlated Smith, by direct quadrature of the BRDF).
    for x in [10, 64, 120] {
        let p = lut.get_pixel(x, 0);
        let sum = p[0] as i32 + p[1] as i32;
        assert!((sum - 255).abs() <= 3, "row 0, column {x}: {p:?}");
        assert_eq!(p[2], 0);
    }
    let rough = lut.get_pixel(127, 127);
    let e = (rough[0] as f32 + rough[1] as f32) / 255.0;
    assert!((e - 0.307).abs() < 0.02, "{rough:?}: E = {e}");

    // Sheen: the Charlie cube (min(32, 64)², 5 levels) and its LUTs.
    let (h, levels) = ktx2_levels(&dir.join("out/env/charlie/sheen.ktx2"));
    assert_eq!(
        (h.format.map(|f| f.value()), h.pixel_width, h.level_count),
        (Some(97), 32, 5)
    );
    assert_eq!(levels[4].len(), 6 * 2 * 2 * 8);
    let charlie = image::open(dir.join("out/env/lut_charlie.png")).unwrap().to_rgb8();
    let sheen_e = image::open(dir.join("out/env/lut_sheen_E.png")).unwrap().to_rgb8();
    assert_eq!(charlie.dimensions(), (128, 128));
    for (x, y) in [(5, 5), (64, 64), (120, 100)] {
        let (c, e) = (charlie.get_pixel(x, y), sheen_e.get_pixel(x, y));
        assert_eq!((c[0], c[1], e[1], e[2]), (0, 0, 0, 0));
        assert_eq!(c[2], e[0], "the same albedo in both");
        // E(μ, r) by an independent rule over the hemisphere (lumo-core's
        // own quadrature is checked against a cube rule in sheen.rs).
        // The PNG saturates at 1: with Ashikhmin's visibility E exceeds 1 at
        // grazing view and low roughness (sheen.rs).
        let want = lumo_core::bake::sheen::albedo((x as f32 + 0.5) / 128.0, (y as f32 + 0.5) / 128.0, 64).min(1.0);
        assert!(
            (c[2] as f32 / 255.0 - want).abs() < 2.0 / 255.0 + 2e-3,
            "({x}, {y}): {c:?} vs {want}"
        );
    }
}

fn sh_polynomial(c: &[Vec3], n: Vec3) -> Vec3 {
    let (x, y, z) = (n.x, n.y, n.z);
    c[0] + c[1] * y
        + c[2] * z
        + c[3] * x
        + c[4] * x * y
        + c[5] * y * z
        + c[6] * (3.0 * z * z - 1.0)
        + c[7] * x * z
        + c[8] * (x * x - y * y)
}

#[test]
fn filament_files_follow_cmgen() {
    let dir = scratch("filament");
    write_input(&dir);
    std::fs::create_dir_all(dir.join("ref")).unwrap();
    let (_, sh) = lumo_bundle(&dir);
    bake(&dir, &["--target", "filament", "-o", "out"]);
    let (h, kv, levels) = ktx1(&dir.join("out/env/env_ibl.ktx"));
    // glType = glInternalFormat = glBaseInternalFormat = R11F_G11F_B10F,
    // glFormat RGB, glTypeSize 1, 32², 6 faces, log2(32) − 3 = 2 levels.
    assert_eq!(
        [h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[10], h[11]],
        [0x8C3A, 1, 0x1907, 0x8C3A, 0x8C3A, 32, 32, 6, 2]
    );
    assert_eq!(levels[1].len(), 6 * 16 * 16 * 4);
    let (_, value) = kv.iter().find(|(k, _)| k == "sh").expect("sh key");
    let text = String::from_utf8_lossy(value);
    let nums: Vec<f32> = text
        .trim_end_matches('\0')
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(nums.len(), 27);
    let c: Vec<Vec3> = nums.chunks(3).map(|t| Vec3::new(t[0], t[1], t[2])).collect();
    // The pre-scaled polynomial is lumo's E/π (same world frame).
    for i in 0..40 {
        let t = i as f32 * 0.37;
        let n = Vec3::new(t.cos() * t.sin(), (0.7 * t).cos(), t.sin()).normalize();
        let want = sh.irradiance(n) / std::f32::consts::PI;
        let got = sh_polynomial(&c, n);
        assert!(((got - want).abs() / want).max_element() < 1e-4, "{n}: {got} vs {want}");
    }
    // sh.txt holds the same numbers, cmgen's layout.
    let txt = std::fs::read_to_string(dir.join("out/env/sh.txt")).unwrap();
    let lines: Vec<&str> = txt.lines().collect();
    assert_eq!(lines.len(), 9);
    assert!(lines[0].starts_with('(') && lines[0].ends_with("// L00, irradiance, pre-scaled base"));
    let first: Vec<f32> = lines[0][1..lines[0].find(')').unwrap()]
        .split(',')
        .map(|t| t.trim().parse().unwrap())
        .collect();
    assert!((first[0] - c[0].x).abs() < 1e-5);
    let (h, kv, levels) = ktx1(&dir.join("out/env/env_skybox.ktx"));
    assert_eq!((h[11], kv.len(), levels.len()), (1, 0, 1));
    // lumo reads the KTX 1.1 chain back on Filament's mapping: bake-check
    // finds mip 1 (roughness 1 of a 2-level chain) close to its filter.
    let o = lumo(
        &dir,
        &[
            "bake-check",
            "out/env/env_ibl.ktx",
            "--texels",
            "96",
            "--brute-samples",
            "4096",
        ],
    );
    ok(&o);
    let table = String::from_utf8_lossy(&o.stdout).into_owned() + &stderr(&o);
    assert!(table.contains("| 1 | 16 | 1.000 |"), "{table}");
}

#[test]
fn cesium_options_carry_the_cube_and_prescaled_sh() {
    let dir = scratch("cesium");
    write_input(&dir);
    bake(&dir, &["--target", "cesium", "-o", "out"]);
    let (h, levels) = ktx2_levels(&dir.join("out/env.ktx2"));
    assert_eq!((h.format.map(|f| f.value()), h.level_count), (Some(97), 6));
    assert!(h.supercompression_scheme.is_none());
    assert_eq!(levels[5].len(), 6 * 8);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/env.cesium.json")).unwrap()).unwrap();
    assert_eq!(json["specularEnvironmentMaps"], "env.ktx2");
    let c = json["sphericalHarmonicCoefficients"].as_array().unwrap();
    assert_eq!(c.len(), 9);
    assert!(c.iter().all(|t| t.as_array().map(|a| a.len()) == Some(3)));
    // L00 is the map's average E/π: between its darkest and brightest texel.
    let l00 = c[0][1].as_f64().unwrap();
    assert!((0.4..2.0).contains(&l00), "{l00}");
    // Cesium's loader does not inflate Zstandard: refused with one line.
    let o = lumo(
        &dir,
        &["bake", "env.hdr", "--target", "cesium", "--zstd", "19", "-o", "out2"],
    );
    assert!(
        !o.status.success() && stderr(&o).contains("uncompressed"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn three_gets_the_map_turned_to_its_panorama() {
    let dir = scratch("three");
    write_input(&dir);
    bake(&dir, &["--target", "three", "-o", "out"]);
    let src = image::open(dir.join("env.hdr")).unwrap().to_rgb32f();
    let out = image::open(dir.join("out/env.hdr")).unwrap().to_rgb32f();
    assert_eq!(src.dimensions(), out.dimensions());
    let w = src.width();
    // three's column x holds lumo's column x + w/4 (see reorient.rs), exactly.
    for y in [0, 17, 63] {
        for x in [0, 5, 100, 127] {
            assert_eq!(out.get_pixel(x, y), src.get_pixel((x + w / 4) % w, y), "({x}, {y})");
        }
    }
}

#[test]
fn targets_refuse_what_their_consumer_cannot_load() {
    let dir = scratch("refusals");
    write_input(&dir);
    for (args, needle) in [
        (vec!["--target", "bevy", "-o", "x.ktx2"], "give -o a folder"),
        (
            vec!["--target", "filament", "--format", "rgba16f", "-o", "f"],
            "--format is fixed",
        ),
        (
            vec!["--target", "filament", "--mapping", "linear", "-o", "f"],
            "--mapping is fixed",
        ),
        (vec!["--zstd", "40", "-o", "z.ktx2"], "--zstd 40"),
    ] {
        let mut a = vec!["bake", "env.hdr"];
        a.extend_from_slice(&args);
        let o = lumo(&dir, &a);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle) && err.lines().count() == 1, "{args:?}: {err}");
    }
    assert!(!dir.join("f").exists() && !dir.join("x.ktx2").exists());
}
