//! Fuzz target: lumo_io::fuzzing::ktx2 (see crates/lumo-io/src/fuzzing.rs).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = lumo_io::fuzzing::ktx2(data);
});
