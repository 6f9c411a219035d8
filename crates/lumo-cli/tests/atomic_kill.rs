//! Every writer is atomic: a render killed at any moment (SIGKILL, so no
//! handler of lumo's runs), inside its write included, leaves no partial output — the file is either
//! absent or complete — and the next run removes the dead process's
//! temporary file (lumo_io::atomic).

mod common;
use common::{lumo, ok, scratch};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A render whose output is large enough (a 1024² float EXR, 12 MB) that
/// its write takes a measurable share of the run.
const ARGS: [&str; 12] = [
    "render",
    "--width",
    "1024",
    "--height",
    "1024",
    "--spp",
    "1",
    "--mode",
    "prefiltered",
    "-q",
    "-o",
    "out.exr",
];

#[derive(Clone, Copy, Debug)]
enum Kill {
    /// At this fraction of an uninterrupted run's time.
    At(f64),
    /// This many microseconds after the temporary output file appears.
    AfterTemporary(u64),
}

/// lumo's temporaries of `out.exr` in `d`.
fn temporaries(d: &std::path::Path) -> usize {
    std::fs::read_dir(d)
        .map(|r| {
            r.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(".out.exr.tmp-"))
                .count()
        })
        .unwrap_or(0)
}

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

    // Kill at fractions of that time, and — the moments that matter — as
    // soon as the temporary file appears (the write under way), then a
    // little later (between the write, the fsync and the rename).
    let mut outcomes = Vec::new();
    let mut mid_write = 0;
    let plans = [
        Kill::At(0.3),
        Kill::At(0.8),
        Kill::At(1.0),
        Kill::AfterTemporary(0),
        Kill::AfterTemporary(0),
        Kill::AfterTemporary(300),
        Kill::AfterTemporary(1000),
        Kill::AfterTemporary(3000),
    ];
    for plan in plans {
        let _ = std::fs::remove_file(d.join("out.exr"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_lumo"))
            .args(ARGS)
            .current_dir(&d)
            .env("XDG_RUNTIME_DIR", "/tmp")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        match plan {
            Kill::At(f) => std::thread::sleep(whole.mul_f64(f)),
            Kill::AfterTemporary(us) => {
                let deadline = Instant::now() + whole * 20;
                while temporaries(&d) == 0 && Instant::now() < deadline {
                    if child.try_wait().unwrap().is_some() {
                        break;
                    }
                    std::thread::sleep(Duration::from_micros(100));
                }
                std::thread::sleep(Duration::from_micros(us));
            }
        }
        let _ = child.kill();
        let _ = child.wait();
        if temporaries(&d) > 0 {
            mid_write += 1;
        }
        let out = d.join("out.exr");
        match std::fs::read(&out) {
            Err(_) => outcomes.push("absent"),
            Ok(bytes) => {
                assert_eq!(bytes.len(), complete.len(), "{plan:?}: a partial {}", out.display());
                assert!(lumo_io::exr::decode_exr(&bytes, &out).is_ok(), "{plan:?}: unreadable");
                outcomes.push("complete");
            }
        }
        // Only lumo's temporaries may remain, never under the output's name.
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            assert!(name == "out.exr" || name.starts_with(".out.exr.tmp-"), "stray {name}");
        }
    }
    eprintln!("outcomes: {outcomes:?}; {mid_write} kills left a temporary (killed mid-write); whole run {whole:?}");
    // The test only means something if some kills landed inside a write.
    assert!(mid_write >= 1, "no kill landed inside a write: {outcomes:?}");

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
