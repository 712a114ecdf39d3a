//! Fuzz target: c3d_recording (see ../harness.rs for what one input goes through).
#![no_main]

// Each target uses one of the harness functions.
#[allow(dead_code)]
#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(
    // The reader catches the panics of the `c3dio` parser on files that
    // contradict themselves and turns them into errors (see
    // core/src/recording/c3d.rs); libfuzzer's own hook would abort at the
    // panic before that catch. Without it a caught panic is no finding,
    // and one that escapes the reader still aborts (libfuzzer-sys treats a
    // panic out of the target as a crash); replay the saved input with
    // `cargo test -p swayid-core --test tests fuzz_replay` for its message.
    init: std::panic::set_hook(Box::new(|_| {})),
    |data: &[u8]| harness::c3d_recording(data)
);
