//! Seeded noisy-recording study through the real pipeline (simulate with
//! pink torque and sensor noise → `Recording` → FRF → fit): bias of each
//! estimate against its spread, and how well the two SEMs of the report
//! (eq. 7 `sem` and the residual `sem_residual`) are calibrated.
//!
//! `short_study_recovers_the_parameters` runs in the normal test run (8
//! recordings). The 100-recording study behind docs/sem-calibration.md:
//! `cargo test -p swayid --test tests sem_study -- --ignored --nocapture`.

use crate::common::fixtures::{simulated_recording, PASMA};
use swayid_core::app::analysis::fit_recording;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{starts, FitOptions, FitReport, DEFAULT_STARTS};
use swayid_core::model::ic::Ic;
use swayid_core::model::{Model, REFERENCE_BODY};
use swayid_core::recording::Recording;
use swayid_core::simulate::NoiseOptions;
use swayid_core::spectral::FrfOptions;

/// Pink noise on the ankle torque (N·m RMS) and on the sensed angle (rad RMS):
/// with a 1° peak-to-peak prts-80 this gives human-like coherence (see the table).
const TORQUE_NOISE_NM: f64 = 3.0;
const SENSOR_NOISE_RAD: f64 = 5e-4;
const FIRST_SEED: u64 = 1;
const PARAMETERS: usize = 6;

/// A noisy simulated recording: prts-80, 1° peak to peak, 6 cycles at 100 Hz.
fn recording(truth: &[f64], seed: u64) -> Recording {
    simulated_recording(
        truth,
        &NoiseOptions {
            torque_rms_nm: TORQUE_NOISE_NM,
            sensor_rms_rad: SENSOR_NOISE_RAD,
            seed,
        },
    )
}

/// Per recording: the report, the coherences in the band, and (optionally)
/// how many of the default starts, each run alone, reach the multi-start's optimum.
struct Trial {
    report: FitReport,
    coherence: Vec<f64>,
    single_starts_at_best: Option<(bool, usize)>,
}

fn trial(seed: u64, single_starts: bool) -> Trial {
    let recording = recording(&PASMA, seed);
    let options = FitOptions::default();
    let result = fit_recording(
        &recording,
        &FrfOptions::default(),
        &Ic,
        None,
        &options,
        &Cancel::never(),
    )
    .unwrap();
    let (lo, hi) = options.band_hz;
    let coherence = result
        .frf
        .frequencies
        .iter()
        .filter(|p| p.f_hz >= lo - 1e-9 && p.f_hz <= hi + 1e-9)
        .map(|p| p.coherence)
        .collect();
    let best = result.fit.cost;
    let single_starts_at_best = single_starts.then(|| {
        let body = REFERENCE_BODY;
        let design = starts::halton(PARAMETERS, DEFAULT_STARTS - 1);
        let mut default_at_best = false;
        let mut count = 0;
        for start in 0..DEFAULT_STARTS {
            let mut alone = FitOptions {
                starts: 1,
                ..FitOptions::default()
            };
            if start > 0 {
                for (k, spec) in Ic.parameters().iter().enumerate() {
                    let (lo, hi) = spec.bounds_for(&body);
                    alone
                        .initial
                        .insert(spec.id.into(), lo + design[start - 1][k] * (hi - lo));
                }
            }
            let single = fit_recording(
                &recording,
                &FrfOptions::default(),
                &Ic,
                None,
                &alone,
                &Cancel::never(),
            )
            .unwrap();
            if single.fit.cost <= best * (1.0 + 1e-6) {
                count += 1;
                default_at_best |= start == 0;
            }
        }
        (default_at_best, count)
    });
    Trial {
        report: result.fit,
        coherence,
        single_starts_at_best,
    }
}

/// Summary of one parameter over the trials.
struct Row {
    id: &'static str,
    mean: f64,
    /// Sample standard deviation of the estimates.
    spread: f64,
    bias_over_spread: f64,
    /// Median of |estimate − truth| / SEM over 0.674 (the median of |z| for
    /// a standard normal): 1 = calibrated, > 1 SEM too small, < 1 too large.
    /// Medians, because τF and KF have heavy tails.
    median_z_sem: f64,
    median_z_sem_residual: f64,
    /// % of estimates within ±1, ±2, ±3 SEM of the truth, over the
    /// recordings where that SEM is given.
    within_sem: [f64; 3],
    within_sem_residual: [f64; 3],
    /// Recordings without a SEM (null, with a reason).
    no_sem: usize,
    at_bound: usize,
}

fn summarise(trials: &[Trial]) -> Vec<Row> {
    let n = trials.len() as f64;
    Ic.parameters()
        .iter()
        .enumerate()
        .map(|(j, spec)| {
            let values: Vec<f64> = trials.iter().map(|t| t.report.values()[j]).collect();
            let mean = values.iter().sum::<f64>() / n;
            let spread =
                (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let sems =
                |pick: fn(&swayid_core::fit::ParameterEstimate) -> Option<f64>| -> Vec<(f64, f64)> {
                    trials
                        .iter()
                        .filter_map(|t| {
                            let p = &t.report.parameters.0[j];
                            pick(p).map(|s| (p.value, s))
                        })
                        .collect()
                };
            let sem = sems(|p| p.sem);
            let sem_residual = sems(|p| p.sem_residual);
            let median_z = |s: &[(f64, f64)]| {
                let mut z: Vec<f64> = s.iter().map(|(v, s)| (v - PASMA[j]).abs() / s).collect();
                z.sort_by(f64::total_cmp);
                z[z.len() / 2] / 0.6745
            };
            let within = |s: &[(f64, f64)]| {
                [1.0, 2.0, 3.0].map(|k| {
                    100.0
                        * s.iter()
                            .filter(|(v, s)| (*v - PASMA[j]).abs() <= k * *s)
                            .count() as f64
                        / s.len() as f64
                })
            };
            Row {
                id: spec.id,
                mean,
                spread,
                bias_over_spread: (mean - PASMA[j]) / spread,
                median_z_sem: median_z(&sem),
                median_z_sem_residual: median_z(&sem_residual),
                within_sem: within(&sem),
                within_sem_residual: within(&sem_residual),
                no_sem: trials.len() - sem.len().min(sem_residual.len()),
                at_bound: trials
                    .iter()
                    .filter(|t| t.report.parameters.0[j].at_bound)
                    .count(),
            }
        })
        .collect()
}

/// Recovery on 8 seeded recordings (about 2 s in debug). Wp, Kp, Kd and
/// τD: every estimate within 4 of its residual SEMs of the truth (the
/// 100-recording study finds that SEM calibrated within 0.9–1.3, so 4 SEM
/// holds all but ~1e-4 of estimates), and the mean within 3 standard errors
/// of the mean (spread/√8) of the truth (the study's largest bias is 0.44
/// spread, 1.2 standard errors at n = 8). τF and KF are only weakly
/// identified by a 0.05–2 Hz band (their low-pass corner lies near 0.01 Hz;
/// the study finds heavy tails and KF on its bound in a quarter of the fits),
/// so for them: inside the bounds, and the median within a factor 2.
#[test]
fn short_study_recovers_the_parameters() {
    let trials: Vec<Trial> = (FIRST_SEED..FIRST_SEED + 8)
        .map(|seed| trial(seed, false))
        .collect();
    for t in &trials {
        for (estimate, truth) in t.report.parameters.0.iter().zip(PASMA).take(4) {
            let sem = estimate.sem_residual.unwrap();
            assert!(
                (estimate.value - truth).abs() < 4.0 * sem,
                "{}: {} vs truth {truth}, residual SEM {sem}",
                estimate.id,
                estimate.value
            );
        }
    }
    for row in summarise(&trials).iter().take(4) {
        assert!(
            row.bias_over_spread.abs() * (trials.len() as f64).sqrt() < 3.0,
            "{}: mean {} vs truth, spread {}",
            row.id,
            row.mean,
            row.spread
        );
    }
    for (j, truth) in PASMA.iter().enumerate().skip(4) {
        let mut values: Vec<f64> = trials.iter().map(|t| t.report.values()[j]).collect();
        values.sort_by(f64::total_cmp);
        let median = 0.5 * (values[3] + values[4]);
        assert!(
            median > 0.5 * truth && median < 2.0 * truth,
            "parameter {j}: median {median} vs truth {truth}"
        );
    }
}

/// The 100-recording study; prints the table of docs/sem-calibration.md.
#[test]
#[ignore]
fn sem_calibration_study_100_recordings() {
    let count = 100;
    let trials: Vec<Trial> = (FIRST_SEED..FIRST_SEED + count)
        .map(|seed| trial(seed, true))
        .collect();
    let mut coherence: Vec<f64> = trials.iter().flat_map(|t| t.coherence.clone()).collect();
    coherence.sort_by(f64::total_cmp);
    let quantile = |q: f64| coherence[((coherence.len() - 1) as f64 * q).round() as usize];
    let mean_coherence = coherence.iter().sum::<f64>() / coherence.len() as f64;
    println!(
        "{count} recordings, seeds {FIRST_SEED}–{}, torque noise {TORQUE_NOISE_NM} N·m RMS, sensor noise {SENSOR_NOISE_RAD} rad RMS",
        FIRST_SEED + count - 1
    );
    println!(
        "coherence over 0.05–2.05 Hz ({} points): min {:.2}, 5 % {:.2}, median {:.2}, mean {:.2}, 95 % {:.2}, max {:.2}",
        coherence.len(),
        quantile(0.0),
        quantile(0.05),
        quantile(0.5),
        mean_coherence,
        quantile(0.95),
        quantile(1.0)
    );
    println!(
        "| param | truth | mean | spread (SD) | bias/spread | median z ratio, sem (eq. 7) | within ±1/±2/±3 sem (%) | median z ratio, sem_residual | within ±1/±2/±3 sem_residual (%) | at bound | no SEM |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (row, truth) in summarise(&trials).iter().zip(PASMA) {
        println!(
            "| {} | {truth} | {:.5} | {:.4} | {:+.2} | {:.2} | {:.0} / {:.0} / {:.0} | {:.2} | {:.0} / {:.0} / {:.0} | {} | {} |",
            row.id,
            row.mean,
            row.spread,
            row.bias_over_spread,
            row.median_z_sem,
            row.within_sem[0],
            row.within_sem[1],
            row.within_sem[2],
            row.median_z_sem_residual,
            row.within_sem_residual[0],
            row.within_sem_residual[1],
            row.within_sem_residual[2],
            row.at_bound,
            row.no_sem
        );
    }
    let singles: Vec<(bool, usize)> = trials
        .iter()
        .filter_map(|t| t.single_starts_at_best)
        .collect();
    let default_hits = singles.iter().filter(|(d, _)| *d).count();
    let start_hits: usize = singles.iter().map(|(_, c)| c).sum();
    let best_start_zero = trials.iter().filter(|t| t.report.best_start == 0).count();
    println!(
        "single start: the default start alone reaches the {DEFAULT_STARTS}-start optimum in {default_hits}/{count} recordings; a start drawn from the {DEFAULT_STARTS} (each run alone) in {:.1} % ({start_hits}/{}); the multi-start's best start was the default in {best_start_zero}/{count}",
        100.0 * start_hits as f64 / (count as usize * DEFAULT_STARTS) as f64,
        count as usize * DEFAULT_STARTS
    );
}
