//! Every writer is atomic: a render killed at any moment (SIGKILL, so no
//! handler of lumo's runs) leaves no partial output — the file is either
//! absent or complete — and the next run removes the dead process's
//! temporary file (lumo_io::atomic).

mod common;
use common::{lumo, ok, scratch};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A render whose output is large enough (a 1024² float EXR, 12 MB) that
/// its write takes a measurable share of the run.
const ARGS: [&str; 12] = [
    "render", "--width", "1024", "--height", "1024", "--spp", "1", "--mode", "prefiltered", "-q", "-o", "out.exr",
];

#[test]
fn a_render_killed_at_any_moment_leaves_no_partial_file() {
    let d = scratch("atomic-kill");
    // An uninterrupted run: how long one takes, and the complete file.
    let t0 = Instant::now();
    ok(&lumo(&d, &ARGS));
    let whole = t0.elapsed();
    let complete = std::fs::read(d.join("out.exr")).unwrap();
    assert!(lumo_io::exr::decode_exr(&complete, &d.join("out.exr")).is_ok());
    std::fs::remove_file(d.join("out.exr")).unwrap();

    // Kill at fractions of that time, the last ones inside the write.
    let mut outcomes = Vec::new();
    for f in [0.3, 0.6, 0.8, 0.9, 0.95, 0.98, 1.0, 1.02] {
        let _ = std::fs::remove_file(d.join("out.exr"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_lumo"))
            .args(ARGS)
            .current_dir(&d)
            .env("XDG_RUNTIME_DIR", "/tmp")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(whole.mul_f64(f));
        let _ = child.kill();
        let _ = child.wait();
        let out = d.join("out.exr");
        match std::fs::read(&out) {
            Err(_) => outcomes.push("absent"),
            Ok(bytes) => {
                assert_eq!(bytes.len(), complete.len(), "killed at {f}: a partial {}", out.display());
                assert!(lumo_io::exr::decode_exr(&bytes, &out).is_ok(), "killed at {f}: unreadable");
                outcomes.push("complete");
            }
        }
        // Only lumo's temporaries may remain, never under the output's name.
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            assert!(name == "out.exr" || name.starts_with(".out.exr.tmp-"), "stray {name}");
        }
    }
    eprintln!("outcomes by kill time: {outcomes:?} (whole run {whole:?})");

    // The next complete run leaves nothing behind.
    std::thread::sleep(Duration::from_millis(10));
    ok(&lumo(&d, &ARGS));
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, vec!["out.exr".to_string()], "temporaries of killed runs remain");
}
