//! cargo fuzz target `glb`: the body is [`soller::fuzzing::glb`] (shared with
//! tests/fuzz_targets.rs); a broken property panics so that libFuzzer keeps the input.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(v) = soller::fuzzing::glb(data) {
        panic!("fuzz target glb: {v}");
    }
});
