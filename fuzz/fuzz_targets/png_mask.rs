//! Fuzz target: lumo_io::fuzzing::png_mask (see crates/lumo-io/src/fuzzing.rs).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = lumo_io::fuzzing::png_mask(data);
});
