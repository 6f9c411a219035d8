//! `lumo bake IN... -o OUTDIR`: batches of maps — folders and globs
//! expanded, a bad file named and the rest still baked (non-zero exit, a
//! summary, nothing partial), outputs newer than their input skipped and
//! `--force` redoing them, the manifest, two inputs with one name refused,
//! shards whose merged manifests equal a single run's, and GNU parallel
//! driving shards from a file list.

mod common;

use common::{lumo, scratch, stderr};
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use std::path::Path;

fn write_map(path: &Path, tint: f32) {
    let (w, h) = (32, 16);
    let px = (0..w * h)
        .map(|i| Vec3::new(0.2 + tint, 0.5 + 0.01 * (i % w) as f32, 0.3 + 0.02 * (i / w) as f32))
        .collect();
    lumo_io::hdr::write_hdr(path, &Image::from_pixels(w, h, px).unwrap()).unwrap();
}

fn maps(dir: &Path, n: usize) {
    std::fs::create_dir_all(dir.join("in")).unwrap();
    for i in 0..n {
        write_map(&dir.join(format!("in/m{i}.hdr")), i as f32 * 0.1);
    }
}

fn manifest(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn statuses(m: &serde_json::Value) -> Vec<(String, String)> {
    m["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let input = e["input"].as_str().unwrap();
            let name = Path::new(input).file_name().unwrap().to_string_lossy().into_owned();
            (name, e["status"].as_str().unwrap().to_string())
        })
        .collect()
}

const FAST: [&str; 6] = ["--size", "8", "--samples", "4", "--lut-size", "8"];

#[test]
fn a_folder_bakes_with_one_bad_file_named_and_the_rest_done() {
    let dir = scratch("folder");
    maps(&dir, 3);
    std::fs::write(
        dir.join("in/bad.hdr"),
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n",
    )
    .unwrap();
    let mut args = vec!["bake", "in", "--target", "bevy", "-o", "out"];
    args.extend_from_slice(&FAST);
    let o = lumo(&dir, &args);
    let err = stderr(&o);
    assert!(!o.status.success(), "a bad file must fail the run: {err}");
    assert!(
        err.contains("bad.hdr") && err.contains("3 baked") && err.contains("1 failed"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for i in 0..3 {
        assert!(dir.join(format!("out/m{i}_specular_rgb9e5_zstd.ktx2")).is_file());
        assert!(dir.join(format!("out/m{i}_diffuse_rgb9e5_zstd.ktx2")).is_file());
    }
    let names: Vec<String> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names.iter().any(|n| n.starts_with("bad") || n.contains(".tmp")),
        "{names:?}"
    );
    let m = manifest(&dir.join("out/lumo-manifest.json"));
    assert_eq!(m["settings"]["target"], "bevy");
    let s = statuses(&m);
    assert_eq!(s.len(), 4);
    assert!(s.contains(&("bad.hdr".into(), "failed".into())), "{s:?}");
    let bad = m["entries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["status"] == "failed")
        .unwrap();
    assert!(bad["error"].as_str().unwrap().contains("bad.hdr"));
    assert_eq!(bad["sha256"].as_str().map(|h| h.len()), Some(64));

    // Again: the three good maps are up to date, the bad one fails again.
    let o = lumo(&dir, &args);
    assert!(stderr(&o).contains("0 baked, 3 up to date, 1 failed"), "{}", stderr(&o));
    // --force redoes them.
    std::fs::remove_file(dir.join("in/bad.hdr")).unwrap();
    let mut forced = args.clone();
    forced.push("--force");
    let o = lumo(&dir, &forced);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 baked, 0 up to date, 0 failed"), "{}", stderr(&o));
}

#[test]
fn two_inputs_with_one_name_are_both_refused() {
    let dir = scratch("clash");
    maps(&dir, 1);
    std::fs::create_dir_all(dir.join("other")).unwrap();
    write_map(&dir.join("other/m0.hdr"), 0.5);
    let mut args = vec!["bake", "in/m0.hdr", "other/m0.hdr", "-o", "out"];
    args.extend_from_slice(&FAST);
    let o = lumo(&dir, &args);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("would overwrite") && err.contains("2 failed"), "{err}");
    assert!(!dir.join("out/m0.ktx2").exists());
}

#[test]
fn shards_merge_into_the_single_run_manifest() {
    let dir = scratch("shards");
    maps(&dir, 5);
    let run = |extra: &[&str], out: &str| {
        let mut a = vec!["bake", "in/*.hdr", "--target", "cesium", "-o", out];
        a.extend_from_slice(&FAST);
        a.extend_from_slice(extra);
        let o = lumo(&dir, &a);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(&[], "single");
    run(&["--shard", "1/2"], "sharded");
    run(&["--shard", "2/2"], "sharded");
    let o = lumo(&dir, &["merge-manifests", "sharded"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let strip = |mut m: serde_json::Value| {
        for e in m["entries"].as_array_mut().unwrap() {
            e["seconds"] = serde_json::Value::Null;
            for o in e["outputs"].as_array_mut().unwrap() {
                *o = o.as_str().unwrap().replace("sharded", "single").into();
            }
        }
        m
    };
    let single = strip(manifest(&dir.join("single/lumo-manifest.json")));
    let merged = strip(manifest(&dir.join("sharded/lumo-manifest.json")));
    assert_eq!(single, merged);
    assert_eq!(statuses(&single).len(), 5);
    // The two shards are disjoint and cover the list.
    let a = statuses(&manifest(&dir.join("sharded/lumo-manifest.1-of-2.json")));
    let b = statuses(&manifest(&dir.join("sharded/lumo-manifest.2-of-2.json")));
    assert_eq!((a.len(), b.len()), (3, 2));
    assert!(a.iter().all(|x| !b.contains(x)));
}

/// GNU parallel over shards (`parallel lumo bake --shard {}/3 ... ::: 1 2 3`),
/// as docs/targets.md shows; runs where Debian's `parallel` is installed
/// (`.ci/run` installs it).
#[test]
fn gnu_parallel_runs_the_shards() {
    let Ok(out) = std::process::Command::new("parallel").arg("--version").output() else {
        assert!(std::env::var("CI").is_err(), "CI must install GNU parallel");
        eprintln!("GNU parallel not installed: skipped");
        return;
    };
    assert!(out.status.success());
    let dir = scratch("parallel");
    maps(&dir, 4);
    let lumo_bin = env!("CARGO_BIN_EXE_lumo");
    let cmd = format!(
        "{lumo_bin} bake 'in/*.hdr' --target gltf -o out --size 8 --samples 4 --lut-size 8 -q --threads 1 --shard {{}}/3"
    );
    let o = std::process::Command::new("parallel")
        .args(["--will-cite", "--halt", "now,fail=1", &cmd, ":::", "1", "2", "3"])
        .current_dir(&dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = lumo(&dir, &["merge-manifests", "out"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m = manifest(&dir.join("out/lumo-manifest.json"));
    assert_eq!(statuses(&m).iter().filter(|s| s.1 == "baked").count(), 4);
    for i in 0..4 {
        assert!(dir.join(format!("out/m{i}/ggx/specular.ktx2")).is_file());
    }
}
