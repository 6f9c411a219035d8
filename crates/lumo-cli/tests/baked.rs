//! Rendering with a baked KTX2 directly (`lumo render --env X.ktx2`): the
//! prefiltered mode uses the file's mips, its roughness mapping and the SH
//! beside it, and agrees with the render that bakes in memory; the other
//! modes take the file's level 0 as the environment; bad files are one line.

mod common;

use common::{lumo, scratch, stderr};
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use std::path::Path;
use std::process::Output;

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", stderr(o));
    stderr(o)
}

/// A failure: non-zero exit, one line on stderr naming every `needle`, and
/// no image written.
fn assert_fails(o: &Output, needles: &[&str], dir: &Path) {
    assert!(!o.status.success(), "expected failure, got success: {}", stderr(o));
    let err = stderr(o);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {err:?}");
    for n in needles {
        assert!(err.contains(n), "{err:?} should mention {n:?}");
    }
    assert!(!err.contains("panicked"), "{err}");
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("out") || n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "output left: {leftovers:?}");
}

/// A 64×32 equirect: a smooth gradient and a small bright patch (a "sun" of
/// 200), so that the rough mips and the SH both have something to hold.
fn write_input(dir: &Path) {
    let (w, h) = (64, 32);
    let mut px = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let mut c = Vec3::new(0.3 + 0.5 * u, 0.8 - 0.6 * v, 0.2 + 0.3 * (6.0 * u).sin().abs());
            if (x, y) == (40, 9) || (x, y) == (41, 9) {
                c = Vec3::new(200.0, 180.0, 150.0);
            }
            px.push(c);
        }
    }
    let img = Image::from_pixels(w, h, px).unwrap();
    lumo_io::hdr::write_hdr(&dir.join("input.hdr"), &img).unwrap();
}

/// One sphere filling the whole frame (the corners' rays hit it: the
/// sphere's half-angle asin(1/2.5) = 23.6° exceeds the corner's 20.7°), so
/// every pixel is shaded and none shows the background.
fn write_scene(dir: &Path, name: &str, preset: &str, roughness: f32) {
    let toml = format!(
        "[camera]\nposition = [0, 0, 2.5]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\nvfov = 30\n\
         [image]\nwidth = 40\nheight = 40\n\
         [[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n\
         [materials.m]\npreset = \"{preset}\"\nroughness = {roughness}\n"
    );
    std::fs::write(dir.join(name), toml).unwrap();
}

fn read(dir: &Path, name: &str) -> Image {
    lumo_io::exr::read_exr(&dir.join(name)).unwrap()
}

fn bake(dir: &Path) {
    bake_with(dir, &[]);
}

/// [`bake`] with more flags (`--no-extract`: the whole map in every mip, as
/// other tools bake).
fn bake_with(dir: &Path, extra: &[&str]) {
    write_input(dir);
    // cube_size_for(64) = 16: the in-memory bake prefilters a 16² cube with
    // the default samples; `--size 16` makes the file's chain the same one.
    let args = ["bake", "input.hdr", "-o", "b.ktx2", "--size", "16", "-q"];
    ok(&lumo(dir, &[&args[..], extra].concat()));
}

#[test]
fn render_from_the_baked_file_matches_the_in_memory_bake() {
    let d = scratch("match");
    bake(&d);
    for (scene, preset, roughness) in [
        ("gold.toml", "gold", 0.35),
        ("plastic.toml", "red-plastic", 0.6),
        ("silver.toml", "silver", 0.05),
    ] {
        write_scene(&d, scene, preset, roughness);
        for extra in [&[][..], &["--multiscatter"][..]] {
            let mut common = vec!["render", "--scene", scene, "--mode", "prefiltered", "-o"];
            let mut mem = common.clone();
            mem.extend_from_slice(&["mem.exr", "--env", "input.hdr", "-q"]);
            mem.extend_from_slice(extra);
            ok(&lumo(&d, &mem));
            common.extend_from_slice(&["file.exr", "--env", "b.ktx2"]);
            common.extend_from_slice(extra);
            let err = ok(&lumo(&d, &common));
            assert!(err.contains("by its metadata") && err.contains("SH from"), "{err}");
            assert!(!err.contains("baked the prefiltered IBL"), "no rebake: {err}");
            let (m, f) = (read(&d, "mem.exr"), read(&d, "file.exr"));
            // The same chain, SH and DFG: the only difference is the file's
            // RGBA16F rounding, ≤ 2⁻¹¹ relative per texel (11 significant
            // bits); trilinear lookups and the sum with the (exact) diffuse
            // term are convex combinations of positive values, so a pixel
            // errs by at most 2⁻¹¹ of its value (+ f32 rounding).
            for (i, (a, b)) in f.pixels.iter().zip(&m.pixels).enumerate() {
                for c in 0..3 {
                    let tol = 2f32.powi(-11) * b[c] + 1e-6;
                    assert!((a[c] - b[c]).abs() <= tol, "{scene} {extra:?} pixel {i}: {a} vs {b}");
                }
            }
        }
    }
}

#[test]
fn without_the_sh_file_the_sh_is_projected_from_level_0() {
    let d = scratch("sh");
    bake(&d);
    write_scene(&d, "plastic.toml", "red-plastic", 0.6);
    let args = [
        "render",
        "--scene",
        "plastic.toml",
        "--mode",
        "prefiltered",
        "--env",
        "b.ktx2",
    ];
    ok(&lumo(&d, &[&args[..], &["-o", "with.exr"]].concat()));
    std::fs::remove_file(d.join("b.sh.json")).unwrap();
    let err = ok(&lumo(&d, &[&args[..], &["-o", "without.exr"]].concat()));
    assert!(err.contains("projected from its level 0"), "{err}");
    // The equirect's SH against the 16² cube's: the same radiance up to the
    // cube's box resampling, which bands 0–2 barely see (measured 0.06 %) —
    // but not identical, so the fallback is really in use.
    let e = lumo_core::metrics::compare(&read(&d, "without.exr"), &read(&d, "with.exr")).unwrap();
    assert!(e.relative_rmse < 0.005 && e.max_abs > 0.0, "{e:?}");

    // A corrupt SH file is an error naming it, not a silent fallback.
    std::fs::write(d.join("b.sh.json"), "{\"radiance\": [[1, 2").unwrap();
    let o = lumo(&d, &[&args[..], &["-o", "out.exr"]].concat());
    assert_fails(&o, &["b.sh.json", "truncated"], &d);
}

#[test]
fn other_modes_use_level_0_as_the_environment() {
    let d = scratch("level0");
    ok(&lumo(&d, &["bake", "white", "-o", "w.ktx2", "--size", "16", "-q"]));
    // A white furnace read from the file: every pixel (background, and the
    // spheres' ≤ 1 albedo under radiance 1) matches the built-in `white`.
    for mode in ["mc", "reference"] {
        let base = [
            "render", "--mode", mode, "--width", "32", "--height", "16", "--spp", "8", "-q",
        ];
        ok(&lumo(&d, &[&base[..], &["--env", "white", "-o", "a.exr"]].concat()));
        ok(&lumo(&d, &[&base[..], &["--env", "w.ktx2", "-o", "b.exr"]].concat()));
        // RGBA16F holds 1.0 exactly; what is left is f32 arithmetic.
        let e = lumo_core::metrics::compare(&read(&d, "b.exr"), &read(&d, "a.exr")).unwrap();
        assert!(e.max_abs < 1e-4, "{mode}: {e:?}");
    }
    // A smooth map: the reference render from the file's level 0 (a 16²
    // cube, box-resampled from the 64×32 input) stays close to the one from
    // the input (measured: median 1.4 %; the two-texel sun is spread over
    // the cube's larger corner texels).
    bake(&d);
    write_scene(&d, "gold.toml", "gold", 0.5);
    let base = [
        "render",
        "--scene",
        "gold.toml",
        "--mode",
        "reference",
        "--spp",
        "64",
        "-q",
    ];
    ok(&lumo(&d, &[&base[..], &["--env", "input.hdr", "-o", "a.exr"]].concat()));
    ok(&lumo(&d, &[&base[..], &["--env", "b.ktx2", "-o", "b.exr"]].concat()));
    let e = lumo_core::metrics::compare(&read(&d, "b.exr"), &read(&d, "a.exr")).unwrap();
    assert!(e.median_relative < 0.03, "{e:?}");
}

#[test]
fn a_file_without_lumo_metadata_maps_roughness_linearly() {
    let d = scratch("foreign");
    // Another tool's chain holds the whole map in every mip.
    bake_with(&d, &["--no-extract"]);
    // Re-encode the chain without lumo's keys (only KTXwriter), as another
    // tool's file would be, and without the SH beside it.
    let (cube, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("b.ktx2")).unwrap();
    let bytes = lumo_io::ktx2::encode_ktx2_cube(&cube, lumo_io::ktx2::Ktx2Format::Rgba16Float, &[]).unwrap();
    std::fs::write(d.join("other.ktx2"), bytes).unwrap();
    write_scene(&d, "gold.toml", "gold", 0.35);
    let args = ["render", "--scene", "gold.toml", "--mode", "prefiltered", "-o"];
    let err = ok(&lumo(&d, &[&args[..], &["o.exr", "--env", "other.ktx2"]].concat()));
    assert!(
        err.contains("linear default") && err.contains("projected from its level 0"),
        "{err}"
    );
    // lumo's own table is that same linear m/(M − 1), and gold has no
    // diffuse lobe for the SH to change: equal up to f32 rounding of the lod.
    ok(&lumo(&d, &[&args[..], &["l.exr", "--env", "b.ktx2", "-q"]].concat()));
    let e = lumo_core::metrics::compare(&read(&d, "o.exr"), &read(&d, "l.exr")).unwrap();
    assert!(e.relative_rmse < 1e-5, "{e:?}");
    // A glTF-IBL-Sampler-like chain of 3 levels (its -mipLevelCount 3) maps
    // its own levels to 0, ½, 1.
    let three = lumo_core::environment::cube::CubeMap {
        levels: cube.levels[..3].to_vec(),
    };
    let bytes = lumo_io::ktx2::encode_ktx2_cube(&three, lumo_io::ktx2::Ktx2Format::Rgba16Float, &[]).unwrap();
    std::fs::write(d.join("three.ktx2"), bytes).unwrap();
    let err = ok(&lumo(&d, &[&args[..], &["t.exr", "--env", "three.ktx2"]].concat()));
    assert!(err.contains("3 mips, roughness 0.000/0.500/1.000"), "{err}");
}

#[test]
fn bad_ktx2_files_are_one_line_naming_the_file() {
    let d = scratch("bad");
    ok(&lumo(&d, &["bake", "white", "-o", "w.ktx2", "--size", "8", "-q"]));
    let good = std::fs::read(d.join("w.ktx2")).unwrap();
    let patched = |at: usize, v: u32| {
        let mut b = good.clone();
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        b
    };
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("trunc.ktx2", good[..good.len() / 2].to_vec(), "beyond the end"),
        ("short.ktx2", good[..40].to_vec(), "truncated"),
        ("format.ktx2", patched(12, 37), "vkFormat 37"),
        ("flat.ktx2", patched(36, 1), "not a cube map"),
        ("oblong.ktx2", patched(20, 1 << 30), "not square"),
        (
            "absurd.ktx2",
            {
                let mut b = patched(20, 1 << 20);
                b[24..28].copy_from_slice(&(1u32 << 20).to_le_bytes());
                b
            },
            "absurd dimensions",
        ),
        ("empty.ktx2", vec![], "not a KTX2 file"),
    ];
    for (name, bytes, needle) in &cases {
        std::fs::write(d.join(name), bytes).unwrap();
        for mode in ["prefiltered", "mc"] {
            let o = lumo(
                &d,
                &[
                    "render", "--env", name, "--mode", mode, "--width", "8", "--height", "8", "-o", "out.png",
                ],
            );
            assert_fails(&o, &[&format!("{name}: "), needle], &d);
        }
    }
    // A roughness table that does not fit the chain.
    let (cube, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("w.ktx2")).unwrap();
    let bytes = lumo_io::ktx2::encode_ktx2_cube(
        &cube,
        lumo_io::ktx2::Ktx2Format::Rgba16Float,
        &[("lumo.mipRoughness", "0 0.5 1")],
    )
    .unwrap();
    std::fs::write(d.join("table.ktx2"), bytes).unwrap();
    let o = lumo(
        &d,
        &[
            "render",
            "--env",
            "table.ktx2",
            "--mode",
            "prefiltered",
            "--width",
            "8",
            "--height",
            "8",
            "-o",
            "out.png",
        ],
    );
    assert_fails(&o, &["table.ktx2: ", "3 entries for 4 mips"], &d);
}

#[test]
fn bake_check_reads_ktx2_and_cmgen_faces_alike() {
    let d = scratch("check");
    bake(&d);
    let o = lumo(
        &d,
        &["bake-check", "b.ktx2", "--texels", "64", "--brute-samples", "4096"],
    );
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    // 16² input: five mips, four filtered rows.
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| mip"))
            .count(),
        4,
        "{table}"
    );
    let worst: f64 = table
        .lines()
        .find_map(|l| l.split("worst ").nth(1))
        .and_then(|w| w.trim_end_matches(" %").trim().parse().ok())
        .unwrap_or(f64::NAN);
    // A smooth 64×32 map with a 2-texel sun: the sun is extracted (its
    // filtered share added back to mips 1.., `b.lights.json`), the taps
    // see a smooth rest; the truths agree to a few percent at 16².
    assert!(table.contains("1 extracted light(s) added"), "{table}");
    assert!(worst < 10.0, "{table}");
    // A face folder has no lights file: compare the readers on a chain
    // that holds the whole map in every mip (the bright texels exact).
    let d = scratch("check-whole");
    bake_with(&d, &["--no-extract"]);
    let o = lumo(
        &d,
        &["bake-check", "b.ktx2", "--texels", "64", "--brute-samples", "4096"],
    );
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success() && !table.contains("extracted"), "{table}");
    // The same chain as cmgen's face images: m{M}_{px,nx,py,ny,pz,nz}.exr.
    let (cube, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("b.ktx2")).unwrap();
    let faces = d.join("faces");
    std::fs::create_dir_all(&faces).unwrap();
    for (m, level) in cube.levels.iter().enumerate() {
        for (f, name) in lumo_io::faces::FACE_NAMES.iter().enumerate() {
            let img = Image::from_pixels(level.size, level.size, level.faces[f].clone()).unwrap();
            lumo_io::exr::write_exr(&faces.join(format!("m{m}_{name}.exr")), &img).unwrap();
        }
    }
    let o = lumo(
        &d,
        &[
            "bake-check",
            "faces",
            "--mapping",
            "linear",
            "--texels",
            "64",
            "--brute-samples",
            "4096",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = |t: &str| -> Vec<String> { t.lines().filter(|l| l.starts_with("| ")).map(String::from).collect() };
    assert_eq!(
        rows(&String::from_utf8_lossy(&o.stdout)),
        rows(&table),
        "faces read as the KTX2"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("seam ratio"));
    // A missing face is one line naming it.
    std::fs::remove_file(faces.join("m1_nz.exr")).unwrap();
    let o = lumo(&d, &["bake-check", "faces", "--mapping", "linear"]);
    assert_fails(&o, &["m1_nz.exr", "no such file"], &d);
    let o = lumo(&d, &["bake-check", "b.ktx2", "--mapping", "cubic"]);
    assert_fails(&o, &["cubic"], &d);
}

#[test]
fn irradiance_cube_is_the_cosine_convolution() {
    let d = scratch("irradiance");
    write_input(&d);
    ok(&lumo(
        &d,
        &[
            "bake",
            "input.hdr",
            "-o",
            "b.ktx2",
            "--size",
            "16",
            "--irradiance-cube",
            "--irradiance-size",
            "8",
            // The convolution of the whole map (an extracting bake
            // convolves the rest, as its SH).
            "--no-extract",
            "-q",
        ],
    ));
    let (irr, meta) = lumo_io::ktx2::read_ktx2_cube(&d.join("b.irradiance.ktx2")).unwrap();
    assert_eq!((irr.size(), irr.mip_count()), (8, 1));
    assert!(meta
        .iter()
        .any(|(k, v)| k == "lumo.irradiance" && v.starts_with("E/pi")));
    // Against the convolution of the chain's mip 0 (the 16² source, which
    // is also what the bake convolves: sources above 32² use their 32² box
    // mip, held by lumo-core's tests), read back in half floats: within 1 %.
    let (chain, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("b.ktx2")).unwrap();
    let fine = lumo_core::bake::irradiance::CosineQuadrature::new(&chain.levels[0]);
    let sh = lumo_io::sh_json::read_sh_json(&d.join("b.sh.json")).unwrap();
    let mut sh_worst = 0.0f32;
    for face in 0..6 {
        for (x, y) in [(0, 0), (3, 4), (7, 7), (5, 1)] {
            let n = lumo_core::environment::cube::texel_dir(face, x, y, 8);
            let (got, want) = (irr.levels[0].faces[face][y * 8 + x], fine.apply(n));
            assert!(
                ((got - want) / want).abs().max_element() < 0.01,
                "face {face} ({x},{y}): {got} vs {want}"
            );
            let s = sh.irradiance(n) * std::f32::consts::FRAC_1_PI;
            sh_worst = sh_worst.max(((s - want) / want).abs().max_element());
        }
    }
    // The nine SH terms cannot hold the sun's 200× peak as exactly.
    assert!(sh_worst > 0.01, "{sh_worst}");
    let o = lumo(
        &d,
        &[
            "bake",
            "input.hdr",
            "-o",
            "c.ktx2",
            "--irradiance-cube",
            "--irradiance-size",
            "0",
        ],
    );
    assert_fails(&o, &["--irradiance-size 0"], &d);
}

#[test]
fn an_extracting_bake_writes_its_lights_and_keeps_the_energy() {
    let d = scratch("lights");
    bake(&d);
    // The 2-texel sun of the input: one light, in JSON and in glTF.
    let lights = lumo_io::lights_json::read_lights_json(&d.join("b.lights.json")).unwrap();
    assert_eq!(lights.len(), 1, "{lights:?}");
    let sun = lights[0];
    // Texels (40, 9) and (41, 9) of 64 × 32: u = 41/64, v = 9.5/32.
    let want = lumo_core::environment::equirect::uv_to_dir(lumo_core::glam::Vec2::new(41.0 / 64.0, 9.5 / 32.0));
    assert!(sun.direction.dot(want) > 0.999, "{} vs {want}", sun.direction);
    let gltf: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("b.lights.gltf")).unwrap()).unwrap();
    assert_eq!(
        gltf["extensions"]["KHR_lights_punctual"]["lights"][0]["type"],
        "directional"
    );
    // The SH holds the rest: with the sun's exact projection added back it
    // is the whole map's SH, as a --no-extract bake writes it.
    let rest = lumo_io::sh_json::read_sh_json(&d.join("b.sh.json")).unwrap();
    let plain = scratch("lights-plain");
    bake_with(&plain, &["--no-extract"]);
    let whole = lumo_io::sh_json::read_sh_json(&plain.join("b.sh.json")).unwrap();
    let back = rest.add(
        &lumo_core::bake::sh::Sh9::cap(sun.direction, sun.one_minus_cos, sun.radiance),
        1.0,
    );
    for i in 0..9 {
        let e = (back.coeffs[i] - whole.coeffs[i]).abs().max_element();
        assert!(
            e < 2e-3 * whole.coeffs[0].max_element(),
            "{i}: {} vs {}",
            back.coeffs[i],
            whole.coeffs[i]
        );
    }
    // Mip 0 is the whole map in both bakes; mip 1 lacks the sun with extraction.
    let (a, _) = lumo_io::ktx2::read_ktx2_cube(&d.join("b.ktx2")).unwrap();
    let (b, _) = lumo_io::ktx2::read_ktx2_cube(&plain.join("b.ktx2")).unwrap();
    assert_eq!(a.levels[0].faces, b.levels[0].faces);
    let peak = |c: &lumo_core::environment::cube::CubeMap| {
        c.levels[1]
            .faces
            .iter()
            .flatten()
            .map(|p| p.max_element())
            .fold(0.0f32, f32::max)
    };
    assert!(peak(&a) * 3.0 < peak(&b), "{} vs {}", peak(&a), peak(&b));
    // --no-extract writes an empty list (no stale lights from an earlier bake).
    let empty = lumo_io::lights_json::read_lights_json(&plain.join("b.lights.json")).unwrap();
    assert!(empty.is_empty());
}
