//! The `lumo` binary as a user runs it: outputs, and one clear line with a
//! non-zero exit and no output file for every kind of bad input.

mod common;

use common::{lumo, scratch, stderr};
use std::path::Path;
use std::process::Output;

/// A failure: non-zero exit, exactly one line on stderr containing every
/// `needle`, and nothing but the listed files in the folder.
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
        .filter(|n| n.ends_with(".png") || n.ends_with(".exr") || n.ends_with(".hdr") || n.contains(".tmp"))
        .filter(|n| !n.starts_with("input"))
        .collect();
    assert!(leftovers.is_empty(), "partial output left: {leftovers:?}");
}

#[test]
fn render_defaults_write_spheres_png() {
    let d = scratch("default");
    // The defaults, shrunk: no --scene/--env/-o, so the built-in scene on the
    // built-in sky goes to spheres.png.
    let o = lumo(&d, &["render", "--width", "48", "--height", "48", "--spp", "2", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image_dims(&d.join("spheres.png"));
    assert_eq!(img, (48, 48));
}

fn image_dims(p: &Path) -> (u32, u32) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn linear_outputs_round_trip_and_match_each_other() {
    let d = scratch("linear");
    for name in ["a.exr", "a.hdr"] {
        let o = lumo(
            &d,
            &[
                "render", "--width", "24", "--height", "16", "--spp", "2", "-q", "-o", name,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let exr = lumo_io::exr::read_exr(&d.join("a.exr")).unwrap();
    let hdr = lumo_io::hdr::read_hdr(&d.join("a.hdr")).unwrap();
    assert_eq!((exr.width, exr.height), (24, 16));
    // Same seed, same image: RGBE keeps 8 mantissa bits (relative error < 1/128).
    for (a, b) in exr.pixels.iter().zip(&hdr.pixels) {
        let tol = a.max_element() / 128.0 + 1e-6;
        assert!((*a - *b).abs().max_element() <= tol, "{a} vs {b}");
    }
}

#[test]
fn unknown_option_is_one_line() {
    let d = scratch("unknown");
    let o = lumo(&d, &["render", "--frobnicate"]);
    assert_fails(&o, &["--frobnicate"], &d);
    assert_eq!(o.status.code(), Some(2));
    let o = lumo(&d, &["render", "--mode", "bogus"]);
    assert_fails(&o, &["bogus"], &d);
    let o = lumo(&d, &["render", "--brdf", "phong"]);
    assert_fails(&o, &["phong"], &d);
}

#[test]
fn missing_environment_file() {
    let d = scratch("missing");
    let o = lumo(&d, &["render", "--env", "nope.hdr", "-o", "x.png"]);
    assert_fails(&o, &["nope.hdr", "no such file"], &d);
    let o = lumo(&d, &["info", "nope.exr"]);
    assert_fails(&o, &["nope.exr", "no such file"], &d);
}

#[test]
fn truncated_and_absurd_hdr_files() {
    let d = scratch("badhdr");
    // A valid 16×8 map, then cut.
    let img = lumo_core::image::Image::filled(16, 8, lumo_core::glam::Vec3::splat(0.5));
    let bytes = lumo_io::hdr::encode_hdr(&img);
    std::fs::write(d.join("input-cut.hdr"), &bytes[..bytes.len() - 20]).unwrap();
    let o = lumo(
        &d,
        &[
            "render",
            "--env",
            "input-cut.hdr",
            "--width",
            "8",
            "--height",
            "8",
            "-o",
            "x.png",
        ],
    );
    assert_fails(&o, &["input-cut.hdr", "truncated"], &d);
    std::fs::write(
        d.join("input-huge.hdr"),
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n",
    )
    .unwrap();
    let o = lumo(&d, &["info", "input-huge.hdr"]);
    assert_fails(&o, &["input-huge.hdr", "100000"], &d);
    std::fs::write(d.join("input-garbage.exr"), b"not an exr at all").unwrap();
    let o = lumo(&d, &["info", "input-garbage.exr"]);
    assert_fails(&o, &["input-garbage.exr"], &d);
}

#[test]
fn nan_texels_are_counted_and_replaced() {
    let d = scratch("nan");
    let mut img = lumo_core::image::Image::filled(16, 8, lumo_core::glam::Vec3::splat(0.5));
    img.pixels[3] = lumo_core::glam::Vec3::new(f32::NAN, 1.0, 1.0);
    img.pixels[4] = lumo_core::glam::Vec3::new(f32::INFINITY, 1.0, 1.0);
    img.pixels[5] = lumo_core::glam::Vec3::new(-1.0, 1.0, 1.0);
    lumo_io::exr::write_exr(&d.join("input-nan.exr"), &img).unwrap();
    let o = lumo(&d, &["info", "input-nan.exr"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("bad texels      3"), "{out}");
    let o = lumo(
        &d,
        &[
            "render",
            "--env",
            "input-nan.exr",
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "-o",
            "r.exr",
        ],
    );
    assert!(o.status.success());
    assert!(stderr(&o).contains("3 texel(s)"), "{}", stderr(&o));
    let r = lumo_io::exr::read_exr(&d.join("r.exr")).unwrap();
    assert!(r.pixels.iter().all(|p| p.is_finite()));
}

#[test]
fn bad_scene_files() {
    let d = scratch("scene");
    std::fs::write(
        d.join("broken.toml"),
        "[camera]\nposition = [0, 0, 5]\ntarget = [0, 0\n",
    )
    .unwrap();
    let o = lumo(&d, &["render", "--scene", "broken.toml", "-o", "x.png"]);
    assert_fails(&o, &["broken.toml", "line"], &d);
    std::fs::write(
        d.join("unknown.toml"),
        "[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\nfov = 3\n",
    )
    .unwrap();
    let o = lumo(&d, &["render", "--scene", "unknown.toml", "-o", "x.png"]);
    assert_fails(&o, &["unknown.toml", "fov"], &d);
    std::fs::write(
        d.join("mat.toml"),
        "[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"unobtainium\"\n",
    )
    .unwrap();
    let o = lumo(&d, &["render", "--scene", "mat.toml", "-o", "x.png"]);
    assert_fails(&o, &["mat.toml", "unobtainium"], &d);
    let o = lumo(&d, &["render", "--scene", "absent.toml", "-o", "x.png"]);
    assert_fails(&o, &["absent.toml", "no such file"], &d);
}

#[test]
fn scene_file_renders_with_relative_paths() {
    let d = scratch("scenefile");
    std::fs::create_dir_all(d.join("maps")).unwrap();
    let env = lumo_core::image::Image::filled(32, 16, lumo_core::glam::Vec3::splat(1.0));
    lumo_io::hdr::write_hdr(&d.join("maps/white.hdr"), &env).unwrap();
    std::fs::write(
        d.join("furnace.toml"),
        r#"
[camera]
position = [0, 0, 5]
target = [0, 0, 0]
vfov = 20
[image]
width = 16
height = 16
[environment]
file = "maps/white.hdr"
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "white"
[materials.white]
base_color = 1.0
specular = 0.0
"#,
    )
    .unwrap();
    // Run from another folder: the env path resolves against the scene's.
    // Cosine-weighted diffuse samples: f·cos/pdf = 1 for each sample.
    let args = [
        "render",
        "--scene",
        "../furnace.toml",
        "--spp",
        "16",
        "--cosine",
        "-o",
        "../f.exr",
        "-q",
    ];
    let o = lumo(&d.join("maps"), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = lumo_io::exr::read_exr(&d.join("f.exr")).unwrap();
    // White furnace: a white Lambert sphere in a white world is invisible.
    for p in &img.pixels {
        assert!(
            (p.max_element() - 1.0).abs() < 1e-4 && (p.min_element() - 1.0).abs() < 1e-4,
            "{p}"
        );
    }
    // The lecture's uniform hemisphere sampling: each sample is 2 cos θ, so
    // single pixels are noisy (up to ±1/16 with 16 stratified samples, more
    // on silhouettes where only some samples hit) but the mean is 1: 256
    // pixels average the spread to well under 1 %.
    let args = [
        "render",
        "--scene",
        "../furnace.toml",
        "--spp",
        "16",
        "-o",
        "../u.exr",
        "-q",
    ];
    let o = lumo(&d.join("maps"), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = lumo_io::exr::read_exr(&d.join("u.exr")).unwrap();
    let mean = img.pixels.iter().map(|p| p.x as f64).sum::<f64>() / img.pixels.len() as f64;
    assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
}

#[test]
fn bad_output_and_numbers() {
    let d = scratch("badout");
    let o = lumo(&d, &["render", "-o", "x.jpg"]);
    assert_fails(&o, &["x.jpg", "unsupported output format"], &d);
    let o = lumo(&d, &["render", "-o", "no/such/dir/x.png"]);
    assert_fails(&o, &["no/such/dir", "does not exist"], &d);
    let o = lumo(&d, &["render", "--width", "0", "-o", "x.png"]);
    assert_fails(&o, &["0x"], &d);
    let o = lumo(&d, &["render", "--width", "100000", "-o", "x.png"]);
    assert_fails(&o, &["100000"], &d);
    let o = lumo(
        &d,
        &[
            "render",
            "--threads",
            "0",
            "--width",
            "8",
            "--height",
            "8",
            "-o",
            "x.png",
        ],
    );
    assert_fails(&o, &["--threads"], &d);
}

#[test]
fn bench_reference_refuses_a_bad_maps_folder_in_one_line() {
    let d = scratch("benchref");
    let o = lumo(&d, &["bench", "--reference", "no/such/maps"]);
    assert_fails(&o, &["no/such/maps", "not a folder"], &d);
    // A folder without the cases' maps: named before anything renders.
    std::fs::create_dir_all(d.join("maps")).unwrap();
    let o = lumo(&d, &["bench", "--reference", "maps"]);
    assert_fails(&o, &["maps", "interior.exr"], &d);
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
    let o = lumo(&d, &["bench", "--reference", "maps", "--reference-spp", "0"]);
    assert_fails(&o, &["--reference-spp"], &d);
}

#[test]
fn info_reads_the_dwab_map() {
    let d = scratch("info");
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../lumo-io/tests/data/studio_dwab.exr");
    let o = lumo(&d, &["info", map.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("1024 x 512"), "{out}");
    assert!(out.contains("brightest"), "{out}");
}

#[test]
fn furnace_table_has_no_energy_gain() {
    let d = scratch("furnace");
    let o = lumo(&d, &["furnace", "--samples", "4096"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("0 cell(s) above 1"), "{out}");
    for m in ["cook-torrance", "ue4", "frostbite", "tri-ace"] {
        assert!(out.contains(m), "{out}");
    }
    // The white diffuse row (Lambert under cook-torrance) is exactly 1 in every column.
    let row = out.lines().find(|l| l.starts_with("white-diffuse")).unwrap();
    assert_eq!(row.matches("1.0000").count(), 8, "{row}");
}

#[test]
fn scene_with_png_masks_and_a_missing_mask() {
    let d = scratch("masks");
    // A 4×2 mask: left half 0, right half 1 (first channel is the value).
    let mut rgb = Vec::new();
    for _y in 0..2 {
        for x in 0..4 {
            let v = if x < 2 { 0u8 } else { 255 };
            rgb.extend_from_slice(&[v, v, v]);
        }
    }
    lumo_io::png::write_png_srgb8(&d.join("input-mask.png"), 4, 2, &rgb).unwrap();
    let scene = |mask: &str| {
        format!(
            r#"
[camera]
position = [0, 0, 5]
target = [0, 0, 0]
vfov = 30
[image]
width = 24
height = 24
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "m"
[materials.m]
preset = "gold"
roughness_mask = "{mask}"
clearcoat_mask = "checker:4"
"#
        )
    };
    std::fs::write(d.join("ok.toml"), scene("input-mask.png")).unwrap();
    let o = lumo(
        &d,
        &["render", "--scene", "ok.toml", "--spp", "4", "-o", "ok.exr", "-q"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("ok.exr").exists());
    std::fs::remove_file(d.join("ok.exr")).unwrap();
    std::fs::write(d.join("bad.toml"), scene("absent-mask.png")).unwrap();
    let o = lumo(&d, &["render", "--scene", "bad.toml", "-o", "bad.png"]);
    assert_fails(&o, &["absent-mask.png", "no such file"], &d);
}

#[test]
fn compare_reports_relative_rmse() {
    let d = scratch("compare");
    let a = lumo_core::image::Image::filled(8, 4, lumo_core::glam::Vec3::splat(2.0));
    let b = lumo_core::image::Image::filled(8, 4, lumo_core::glam::Vec3::splat(2.2));
    lumo_io::exr::write_exr(&d.join("input-a.exr"), &a).unwrap();
    lumo_io::exr::write_exr(&d.join("input-b.exr"), &b).unwrap();
    let o = lumo(&d, &["compare", "input-b.exr", "input-a.exr"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("relative RMSE          10.0000 %"), "{out}");
    let small = lumo_core::image::Image::filled(4, 4, lumo_core::glam::Vec3::ONE);
    lumo_io::exr::write_exr(&d.join("input-c.exr"), &small).unwrap();
    let o = lumo(&d, &["compare", "input-c.exr", "input-a.exr"]);
    assert_fails(&o, &["input-c.exr", "differs"], &d);
}

#[test]
fn scene_lights_parse_render_and_fail_clearly() {
    let d = scratch("lights");
    let base = r#"
[camera]
position = [0, 0, 5]
target = [0, 0, 0]
[image]
width = 16
height = 16
[environment]
builtin = "white"
nits = 683
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "gold"
"#;
    let good = format!(
        "{base}{}",
        r#"
[[light]]
type = "directional"
direction = [0, -1, 0]
illuminance = 100000
[[light]]
type = "point"
position = [0, 3, 3]
lumens = 800
color = [1, 0.9, 0.8]
[[light]]
type = "spot"
position = [0, 3, 3]
direction = [0, -1, -1]
flux = 50
inner_angle = 15
outer_angle = 25
"#
    );
    std::fs::write(d.join("good.toml"), good).unwrap();
    let o = lumo(
        &d,
        &["render", "--scene", "good.toml", "--spp", "2", "-o", "good.exr", "-q"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let img = lumo_io::exr::read_exr(&d.join("good.exr")).unwrap();
    assert!(img.pixels.iter().all(|p| p.is_finite()));
    std::fs::remove_file(d.join("good.exr")).unwrap();
    for (name, light, needle) in [
        ("two.toml", "type = \"point\"\nposition = [0, 1, 0]\nflux = 1\nlumens = 2\n", "exactly one"),
        ("kind.toml", "type = \"area\"\nposition = [0, 1, 0]\nflux = 1\n", "area"),
        ("nopos.toml", "type = \"point\"\nflux = 1\n", "position"),
        ("angles.toml", "type = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nflux = 1\ninner_angle = 40\nouter_angle = 20\n", "angles"),
        ("neg.toml", "type = \"directional\"\ndirection = [0, -1, 0]\nirradiance = -3\n", "irradiance"),
    ] {
        std::fs::write(d.join(name), format!("{base}[[light]]\n{light}")).unwrap();
        let o = lumo(&d, &["render", "--scene", name, "-o", "bad.png"]);
        assert_fails(&o, &[name, "light 1", needle], &d);
    }
}

#[test]
fn physical_camera_and_agx() {
    let d = scratch("camera");
    // A white furnace of 1 W/(m²·sr) ≈ 683 nits: f/16, 1/100 s, ISO 100
    // saturates at 1.2 · 2^14.64 = 30720 nits, so the signal is 683/30720
    // = 0.02223 and a clamp tone map writes sRGB(0.02223) = 0.1611 → 41/255;
    // +2 stops of compensation: 0.08893 → 0.3299 → 84/255.
    let run = |extra: &[&str], name: &str| {
        let mut args = vec![
            "render", "--env", "white", "--width", "64", "--height", "64", "--spp", "2", "-q",
        ];
        args.extend_from_slice(&[
            "--aperture",
            "16",
            "--shutter",
            "0.01",
            "--iso",
            "100",
            "--tonemap",
            "clamp",
            "-o",
            name,
        ]);
        args.extend_from_slice(extra);
        let o = lumo(&d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let img = image::open(d.join(name)).unwrap().to_rgb8();
        std::fs::remove_file(d.join(name)).unwrap();
        // The corner pixel sees only the furnace (the sphere grid leaves a
        // margin of a few pixels at 64²).
        img.get_pixel(0, 0).0
    };
    assert_eq!(run(&[], "a.png"), [41, 41, 41]);
    assert_eq!(run(&["--exposure", "2"], "b.png"), [84, 84, 84]);
    let o = lumo(&d, &["render", "--iso=-5", "-o", "x.png"]);
    assert_fails(&o, &["ISO"], &d);
    let o = lumo(
        &d,
        &[
            "render",
            "--env",
            "white",
            "--width",
            "8",
            "--height",
            "8",
            "--tonemap",
            "agx",
            "-o",
            "agx.png",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(d.join("agx.png")).unwrap();
    std::fs::write(
        d.join("partial.toml"),
        "[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\naperture = 8\n",
    )
    .unwrap();
    let o = lumo(&d, &["render", "--scene", "partial.toml", "-o", "x.png"]);
    assert_fails(&o, &["partial.toml", "aperture, shutter and iso"], &d);
}

#[test]
fn depth_of_field_scene() {
    let d = scratch("dof");
    let cam = |extra: &str| {
        format!("[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\n{extra}\n[image]\nwidth = 16\nheight = 16\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gold\"\n")
    };
    std::fs::write(
        d.join("dof.toml"),
        cam("aperture = 2\nfocal_length = 50\nfocus_distance = 5"),
    )
    .unwrap();
    let o = lumo(
        &d,
        &["render", "--scene", "dof.toml", "--spp", "4", "-o", "dof.exr", "-q"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(d.join("dof.exr")).unwrap();
    std::fs::write(d.join("half.toml"), cam("aperture = 2\nfocal_length = 50")).unwrap();
    let o = lumo(&d, &["render", "--scene", "half.toml", "-o", "x.png"]);
    assert_fails(&o, &["half.toml", "focus_distance"], &d);
    std::fs::write(d.join("noap.toml"), cam("focal_length = 50\nfocus_distance = 5")).unwrap();
    let o = lumo(&d, &["render", "--scene", "noap.toml", "-o", "x.png"]);
    assert_fails(&o, &["noap.toml", "aperture"], &d);
}

#[test]
fn prefiltered_mode_renders() {
    let d = scratch("prefiltered");
    for extra in [&[][..], &["--multiscatter"][..]] {
        let mut args = vec![
            "render",
            "--mode",
            "prefiltered",
            "--width",
            "24",
            "--height",
            "24",
            "-o",
            "p.exr",
            "-q",
        ];
        args.extend_from_slice(extra);
        let o = lumo(&d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let img = lumo_io::exr::read_exr(&d.join("p.exr")).unwrap();
        assert!(img.pixels.iter().all(|p| p.is_finite() && p.min_element() >= 0.0));
    }
}

#[test]
fn bake_writes_ktx2_sh_and_lut() {
    let d = scratch("bake");
    let o = lumo(
        &d,
        &["bake", "white", "-o", "w.ktx2", "--size", "16", "--lut-size", "8", "-q"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (cube, meta) = lumo_io::ktx2::read_ktx2_cube(&d.join("w.ktx2")).unwrap();
    assert_eq!((cube.size(), cube.mip_count()), (16, 5));
    // A white furnace stays white at every roughness (half-float precision).
    for level in &cube.levels {
        for face in &level.faces {
            assert!(face
                .iter()
                .all(|t| (t.max_element() - 1.0).abs() < 2e-3 && (t.min_element() - 1.0).abs() < 2e-3));
        }
    }
    assert!(
        meta.iter()
            .any(|(k, v)| k == "lumo.roughnessMapping" && v.contains("m/4")),
        "{meta:?}"
    );
    let json = std::fs::read_to_string(d.join("w.sh.json")).unwrap();
    // L00 of a constant 1 is 0.282095 · 4π = 3.5449.
    assert!(json.contains("[3.54"), "{json}");
    let lut = lumo_io::exr::read_exr(&d.join("w.dfg.exr")).unwrap();
    assert_eq!((lut.width, lut.height), (8, 8));
    for f in ["w.ktx2", "w.sh.json", "w.dfg.exr"] {
        std::fs::remove_file(d.join(f)).unwrap();
    }
    let o = lumo(&d, &["bake", "white", "-o", "w.png"]);
    assert_fails(&o, &["w.png", ".ktx2"], &d);
    let o = lumo(&d, &["bake", "white", "-o", "w.ktx2", "--format", "bc7"]);
    assert_fails(&o, &["bc7"], &d);
    let o = lumo(&d, &["bake", "white", "-o", "w.ktx2", "--size", "100"]);
    assert_fails(&o, &["--size 100"], &d);
}

#[test]
fn gpu_device_renders_on_the_software_adapter() {
    // CI has Mesa's lavapipe: `--device gpu` takes it when no hardware GPU exists.
    let d = scratch("gpu");
    let o = lumo(
        &d,
        &[
            "render", "--device", "gpu", "--env", "white", "--width", "16", "--height", "16", "--spp", "4", "--cosine",
            "-o", "g.exr",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("rendering on"), "says which device: {}", stderr(&o));
    // The default scene's spheres are plastics and metals: all finite, positive.
    let img = lumo_io::exr::read_exr(&d.join("g.exr")).unwrap();
    assert!(img.pixels.iter().all(|p| p.is_finite() && p.min_element() >= 0.0));
    std::fs::remove_file(d.join("g.exr")).unwrap();
    // Depth of field is a CPU renderer feature: the GPU refuses it in one line.
    std::fs::write(
        d.join("dof.toml"),
        "[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\naperture = 2\nfocal_length = 50\nfocus_distance = 5\n\
         [image]\nwidth = 16\nheight = 16\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gold\"\n",
    )
    .unwrap();
    let o = lumo(&d, &["render", "--device", "gpu", "--scene", "dof.toml", "-o", "x.png"]);
    assert_fails(&o, &["--device gpu", "depth of field"], &d);
    std::fs::remove_file(d.join("dof.toml")).unwrap();
    let o = lumo(&d, &["render", "--device", "tpu", "-o", "x.png"]);
    assert_fails(&o, &["tpu"], &d);
}
