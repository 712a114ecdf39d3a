//! Benchmarks of the science core: FRF of a 2-minute 1 kHz recording (and
//! of the same with a PRTS or a multisine design named), one IC
//! fit of 40 frequencies, the default fit of simulated recordings at 100 Hz
//! and 1 kHz (with SEM and VAF), a 200-resample cycle bootstrap, and model
//! evaluation with its Jacobian.

use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex64;
use swayid_core::cancel::Cancel;
#[path = "support/synthetic.rs"]
mod synthetic;

use std::hint::black_box;
use swayid_core::recording::StimulusDesign;
use swayid_core::spectral::{frequency_response, Binning, FrfOptions};
use synthetic::{damped_response_recording, damped_response_to, noisy_ic_frf, PASMA};

fn spectral(c: &mut Criterion) {
    // 2 minutes at 1 kHz: six 20 s cycles of 20 000 samples.
    let recording = damped_response_recording(1000.0, 6);
    let mut group = c.benchmark_group("frequency_response 2 min at 1 kHz");
    for binning in [Binning::None, Binning::Peterka] {
        let options = FrfOptions {
            binning,
            f_max_hz: None,
            ..FrfOptions::default()
        };
        group.bench_function(binning.name(), |b| {
            b.iter(|| frequency_response(black_box(&recording), &options).unwrap())
        });
    }
    group.finish();

    // The same recursion driven by a stimulus named by its design: prts-80
    // (`prts`) against a 20 s multisine on every odd line below Nyquist
    // (`stimulus_design`), the same number of FRF points.
    let mut group = c.benchmark_group("frequency_response 2 min at 1 kHz by design");
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let mut by_prts = damped_response_recording(1000.0, 6);
    by_prts.prts = Some(spec);
    let multisine = prts::MultisineSpec {
        period_s: 20.0,
        f_min_hz: 0.0,
        f_max_hz: 499.0,
        lines: prts::LineGrid::Odd,
        amplitude_exponent: 0.0,
        phases: prts::PhaseRule::Schroeder,
        seed: 0,
    };
    let position = multisine
        .signal(&prts::MultisineOptions {
            sample_rate_hz: 1000.0,
            amplitude_pp: 2.0,
            cycles: 6,
        })
        .unwrap()
        .0
        .position;
    let mut by_multisine = damped_response_to(1000.0, position);
    by_multisine.stimulus_design = Some(StimulusDesign::Multisine(multisine));
    let options = FrfOptions {
        binning: Binning::None,
        f_max_hz: None,
        ..FrfOptions::default()
    };
    for (name, recording) in [("prts", &by_prts), ("multisine", &by_multisine)] {
        group.bench_function(name, |b| {
            b.iter(|| frequency_response(black_box(recording), &options).unwrap())
        });
    }
    group.finish();
}

use swayid_core::fit::{fit, fit_with_vaf, CycleAverage, FitOptions, FrfData};
use swayid_core::model::ic::Ic;
use swayid_core::model::{Model, REFERENCE_BODY};
use swayid_core::recording::Recording;
use swayid_core::simulate::{simulate, LoopParameters, NoiseOptions, Stimulus};

fn fit_ic(c: &mut Criterion) {
    // 40 frequencies 0.05–2.0 Hz, coherence falling from 0.89 to 0.5.
    let data = noisy_ic_frf((1..=40).map(|k| (0.05 * k as f64, 0.9 - 0.01 * k as f64)));
    let defaults = FitOptions::default();
    c.bench_function("fit ic, 40 frequencies, default multi-start", |b| {
        b.iter(|| {
            fit(
                &Ic,
                &REFERENCE_BODY,
                black_box(&data),
                &defaults,
                &Cancel::never(),
            )
            .unwrap()
        })
    });
    let single = FitOptions {
        starts: 1,
        ..FitOptions::default()
    };
    c.bench_function("fit ic, 40 frequencies, one start", |b| {
        b.iter(|| {
            fit(
                &Ic,
                &REFERENCE_BODY,
                black_box(&data),
                &single,
                &Cancel::never(),
            )
            .unwrap()
        })
    });
}

/// A simulated 2-minute recording at `fs`: prts-80 (1° peak to peak, 6
/// cycles), the IC loop at Pasma et al.'s values for the reference body,
/// with seeded pink torque noise.
fn simulated_recording(fs: f64) -> Recording {
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(fs, 1f64.to_radians(), 6))
        .unwrap();
    let stimulus = Stimulus {
        samples_rad: &signal.position,
        sample_rate_hz: fs,
        cycle_samples: Some(signal.cycle_samples),
    };
    let noise = NoiseOptions {
        torque_rms_nm: 4.0,
        sensor_rms_rad: 0.0,
        seed: 3,
    };
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let run = simulate(
        &stimulus,
        &params,
        &REFERENCE_BODY,
        &noise,
        &Cancel::never(),
    )
    .unwrap();
    let mut recording = Recording::new(fs, run.stimulus_rad, run.response_rad);
    recording.cycle_samples = Some(signal.cycle_samples);
    recording.subject = Some(swayid_core::anthropometrics::Subject::Body(REFERENCE_BODY));
    recording
}

/// The FRF and cycle average of [`simulated_recording`] at `fs`.
fn simulated_frf(fs: f64) -> (FrfData, CycleAverage) {
    let frf = frequency_response(&simulated_recording(fs), &FrfOptions::default()).unwrap();
    (FrfData::from_frf(&frf), frf.cycle_average)
}

/// A 200-resample cycle bootstrap of the default fit of a 2-minute 100 Hz
/// recording, on every core the process may use (each resample: the re-sum
/// of the cycles drawn and a one-start refit).
fn bootstrap_ic(c: &mut Criterion) {
    use swayid_core::app::analysis::{bootstrap_fit, fit_recording};
    use swayid_core::fit::bootstrap::Bootstrap;
    let recording = simulated_recording(100.0);
    let defaults = FitOptions::default();
    let fitted = fit_recording(
        &recording,
        &FrfOptions::default(),
        &Ic,
        None,
        &defaults,
        &Cancel::never(),
    )
    .unwrap();
    let asked = Bootstrap {
        resamples: 200,
        seed: 0,
    };
    let mut group = c.benchmark_group("bootstrap ic, 2-minute 100 Hz recording");
    group.sample_size(10);
    group.bench_function("200 resamples", |b| {
        b.iter(|| {
            let mut report = fitted.fit.clone();
            bootstrap_fit(
                black_box(&recording),
                &fitted.frf,
                &mut report,
                &Ic,
                &defaults,
                &asked,
                &Cancel::never(),
            )
            .unwrap();
            report
        })
    });
    group.finish();
}

fn fit_recording_ic(c: &mut Criterion) {
    let defaults = FitOptions::default();
    let mut group = c.benchmark_group("fit ic, simulated 2-minute recording, default (SEM, VAF)");
    for fs in [100.0, 1000.0] {
        let (data, cycle) = simulated_frf(fs);
        group.bench_function(format!("{fs} Hz"), |b| {
            b.iter(|| {
                fit_with_vaf(
                    &Ic,
                    &REFERENCE_BODY,
                    black_box(&data),
                    &cycle,
                    &defaults,
                    &Cancel::never(),
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

fn model_evaluation(c: &mut Criterion) {
    let frequencies: Vec<f64> = (1..=40).map(|k| 0.05 * k as f64).collect();
    let mut gradient = [Complex64::new(0.0, 0.0); 6];
    c.bench_function("ic H and dH/dp at 40 frequencies", |b| {
        b.iter(|| {
            let mut sum = Complex64::new(0.0, 0.0);
            for &f in &frequencies {
                sum += Ic.frequency_response_gradient(
                    black_box(f),
                    &PASMA,
                    &REFERENCE_BODY,
                    &mut gradient,
                );
                sum += gradient[5];
            }
            sum
        })
    });
}

criterion_group!(
    benches,
    spectral,
    fit_ic,
    fit_recording_ic,
    bootstrap_ic,
    model_evaluation
);
criterion_main!(benches);
