//! Synthetic inputs shared by the criterion benches (`benches/science.rs`)
//! and the `bench_stages` timing example, so that both time the same data.

// Each includer uses its own part of it.
#![allow(dead_code)]

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use swayid_core::fit::{FrfData, FrfSample};
use swayid_core::model::ic::Ic;
use swayid_core::model::{Model, REFERENCE_BODY};
use swayid_core::recording::Recording;

/// Pasma et al. (2017): Wp, Kp, Kd, τD, τF, KF at the reference subject.
pub const PASMA: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];

/// `cycles` periods of prts-80 (2 deg peak to peak) at `fs`, and a response
/// from a damped second-order recursion with a deterministic wobble
/// standing in for remnant sway.
pub fn damped_response_recording(fs: f64, cycles: usize) -> Recording {
    let spec = prts::PrtsSpec::preset("prts-80").expect("preset exists");
    let signal = spec
        .signal(&prts::SignalOptions::new(fs, 2.0, cycles))
        .expect("a whole number of samples per state");
    let mut recording = damped_response_to(fs, signal.position);
    recording.cycle_samples = Some(signal.cycle_samples);
    recording
}

/// The recording of [`damped_response_recording`]'s damped recursion driven
/// by the stimulus `x`, sampled at `fs`; the cycle still to be set.
pub fn damped_response_to(fs: f64, x: Vec<f64>) -> Recording {
    let mut y = vec![0.0; x.len()];
    for n in 2..x.len() {
        y[n] = 0.002 * x[n] + 1.99 * y[n - 1] - 0.9902 * y[n - 2];
    }
    for (n, v) in y.iter_mut().enumerate() {
        *v += 0.01 * ((n as f64 * 0.7).sin() * (n as f64 * 0.013).cos());
    }
    Recording::new(fs, x, y)
}

/// The IC model at [`PASMA`] at each (frequency in Hz, coherence), times
/// seeded multiplicative log-normal noise (σ = 0.05).
pub fn noisy_ic_frf(points: impl Iterator<Item = (f64, f64)>) -> FrfData {
    noisy_ic_frf_at(&PASMA, 11, points)
}

/// The IC model at `p` at each (frequency in Hz, coherence), times
/// multiplicative log-normal noise (σ = 0.05) from `seed`.
pub fn noisy_ic_frf_at(p: &[f64], seed: u64, points: impl Iterator<Item = (f64, f64)>) -> FrfData {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 0.05).expect("valid σ");
    FrfData {
        points: points
            .map(|(f, coherence)| {
                let noise = Complex64::new(normal.sample(&mut rng), normal.sample(&mut rng)).exp();
                FrfSample {
                    f_hz: f,
                    h: Ic.frequency_response(f, p, &REFERENCE_BODY) * noise,
                    coherence,
                }
            })
            .collect(),
    }
}
