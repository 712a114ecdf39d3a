//! Fuzz target: npy_recording (see ../harness.rs for what one input goes through).
#![no_main]

// Each target uses one of the harness functions.
#[allow(dead_code)]
#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::npy_recording(data));
