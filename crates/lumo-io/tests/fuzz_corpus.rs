//! The fuzz corpora on stable Rust, in every `cargo test`: each loader of
//! `lumo_io::fuzzing` over its seed inputs (fuzz/seeds/T) and over every
//! input a fuzzer ever found failing (fuzz/regressions/T, kept after the
//! fix). A seed must decode, unless its name starts with `bad_` (seeds of
//! refusals); a regression must not panic, and is expected to be refused
//! unless its name starts with `ok_`.

use lumo_io::fuzzing::TARGETS;
use std::path::{Path, PathBuf};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn starts_with(p: &Path, prefix: &str) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with(prefix))
}

#[test]
fn every_seed_decodes_unless_it_is_a_refusal() {
    let mut seen = 0;
    for t in &TARGETS {
        let seeds = files(&fuzz_dir().join("seeds").join(t.name));
        assert!(!seeds.is_empty(), "fuzz/seeds/{} is empty", t.name);
        for p in seeds {
            let bytes = std::fs::read(&p).unwrap();
            let r = (t.run)(&bytes);
            if starts_with(&p, "bad_") {
                assert!(r.is_err(), "{}: a refusal seed decoded", p.display());
            } else {
                assert!(r.is_ok(), "{}: {}", p.display(), r.unwrap_err());
            }
            seen += 1;
        }
    }
    assert!(seen >= 20, "only {seen} seeds");
}

#[test]
fn every_regression_input_is_answered_without_a_panic() {
    for t in &TARGETS {
        for p in files(&fuzz_dir().join("regressions").join(t.name)) {
            let bytes = std::fs::read(&p).unwrap();
            let r = std::panic::catch_unwind(|| (t.run)(&bytes));
            match r {
                Err(_) => panic!("{}: the {} loader panicked", p.display(), t.name),
                Ok(r) if starts_with(&p, "ok_") => assert!(r.is_ok(), "{}: {}", p.display(), r.unwrap_err()),
                Ok(r) => assert!(r.is_err(), "{}: expected a refusal", p.display()),
            }
        }
    }
}
