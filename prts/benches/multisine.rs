//! Designing a crest-factor-optimised multisine of 1000 lines at 1 kHz: the
//! odd harmonics of a 20 s period up to 99.95 Hz (20 000 samples a period).
//! Target: under 50 ms in release.

use criterion::{criterion_group, criterion_main, Criterion};
use prts::{LineGrid, MultisineOptions, MultisineSpec, PhaseRule};
use std::hint::black_box;

fn design(c: &mut Criterion) {
    let spec = MultisineSpec {
        period_s: 20.0,
        f_min_hz: 0.0,
        f_max_hz: 99.95,
        lines: LineGrid::Odd,
        amplitude_exponent: 0.0,
        phases: PhaseRule::Optimised,
        seed: 0,
    };
    let options = MultisineOptions {
        sample_rate_hz: 1000.0,
        amplitude_pp: 1.0,
        cycles: 1,
    };
    let mut group = c.benchmark_group("multisine");
    group.sample_size(20);
    group.bench_function("optimised 1000 odd lines 1 kHz 20 s", |b| {
        b.iter(|| black_box(&spec).signal(black_box(&options)).expect("valid"))
    });
    group.finish();
}

criterion_group!(benches, design);
criterion_main!(benches);
