//! The `swayid` command: a thin shell over the library. Each subcommand lives
//! in its own module under `cli/`, parses its flags, reads its input, calls the
//! science core and writes the result; none of them computes anything itself.

mod cli;

use clap::Parser;
use std::process::ExitCode;

/// jemalloc rather than the system's allocator: it keeps freed pages for
/// reuse instead of returning and faulting them in on every request
/// (Cargo.toml gives the measurements).
#[global_allocator]
static ALLOCATOR: tikv_jemallocator::Jemalloc = tikv_jemallocator::Jemalloc;

/// jemalloc's options, which it reads from this symbol when it starts: one
/// arena for every thread. A request's buffers are allocated on one thread
/// (the body on an async worker, the columns and the FRF on a heavy-work
/// thread) and freed on another; with an arena per thread the freed pages
/// wait in one arena while the next request faults in fresh ones in
/// another. Side by side: the 1 kHz binary upload 5.0–5.8 ms -> 4.6–5.1 ms
/// (p50, five rounds each), the JSON upload 0.5 ms slower, the 100 Hz rates
/// unchanged within their spread. Small allocations still come from each
/// thread's own cache.
#[export_name = "_rjem_malloc_conf"]
static JEMALLOC_OPTIONS: &[u8; 10] = b"narenas:1\0";

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        // A reader that stops early (`swayid prts … | head`) is not an error.
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("swayid: {error:#}");
            ExitCode::from(2)
        }
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            || cause
                .downcast_ref::<csv::Error>()
                .is_some_and(|e| matches!(e.kind(), csv::ErrorKind::Io(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
    })
}
