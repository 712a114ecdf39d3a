//! Designs the benchmark's multisine (1000 odd lines of a 20 s period up to
//! 99.95 Hz, at 1 kHz, crest-factor optimised) N times, for timing with
//! `/usr/bin/time` when the machine is too loaded for criterion's wall clock
//! to mean much: `cargo run --release -p prts --example design_time -- 20`.
//! Prints the crest factors reached for 31, 100 and 1000 flat odd lines.

use prts::{LineGrid, MultisineOptions, MultisineSpec, PhaseRule};

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let design = |f_max_hz: f64| MultisineSpec {
        period_s: 20.0,
        f_min_hz: 0.0,
        f_max_hz,
        lines: LineGrid::Odd,
        amplitude_exponent: 0.0,
        phases: PhaseRule::Optimised,
        seed: 0,
    };
    let options = |sample_rate_hz: f64| MultisineOptions {
        sample_rate_hz,
        amplitude_pp: 1.0,
        cycles: 1,
    };
    for (f_max_hz, fs) in [(3.05, 100.0), (9.95, 100.0), (99.95, 1000.0)] {
        match design(f_max_hz).signal(&options(fs)) {
            Ok((signal, lines)) => println!(
                "{} lines: crest factor {:.4} (Schroeder {:.4})",
                lines.harmonics.len(),
                signal.crest_factor,
                lines.schroeder_crest_factor
            ),
            Err(e) => eprintln!("{e}"),
        }
    }
    let spec = design(99.95);
    let start = std::time::Instant::now();
    for _ in 0..reps {
        std::hint::black_box(spec.signal(&options(1000.0)).ok());
    }
    println!(
        "{reps} designs of 1000 lines: {:.1} ms each (wall clock)",
        start.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
