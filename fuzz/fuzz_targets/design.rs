//! cargo fuzz target `design`: the body is [`soller::fuzzing::design`] (shared with
//! tests/fuzz_targets.rs); a broken property panics so that libFuzzer keeps the input.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(v) = soller::fuzzing::design(data) {
        panic!("fuzz target design: {v}");
    }
});
