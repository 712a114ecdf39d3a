//! The cycle bootstrap through the real pipeline (simulate → recording →
//! FRF → fit → bootstrap): a closed-form case (identical cycles: every
//! resample is the recording itself), determinism, and the coverage of the
//! 95 % intervals of eq. 7, the residual SEM and the bootstrap over seeded
//! noisy recordings.
//!
//! The short coverage check (8 recordings) runs in the normal test run; the
//! 200-recording study behind docs/sem-calibration.md:
//! `cargo test --release -p swayid-core --test tests calibration_study -- --ignored --nocapture`.

use swayid_core::anthropometrics::Subject;
use swayid_core::app::analysis::{bootstrap_fit, fit_recording, AnalysisError, RecordingFit};
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::cancel::Cancel;
use swayid_core::fit::bootstrap::{bootstrap, draw, Bootstrap, Resampling};
use swayid_core::fit::{FitOptions, FitReport, FrfData};
use swayid_core::model::{ic::Ic, Model, REFERENCE_BODY};
use swayid_core::recording::Recording;
use swayid_core::spectral::{CycleSpectra, Frf, FrfOptions};
use swayid_core::units::AngleUnit;

/// Pasma et al. (2017): Wp, Kp (N·m/rad), Kd (N·m·s/rad), τD (s), τF (s),
/// KF (rad/(N·m)); the truth of docs/sem-calibration.md.
const PASMA: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];
/// The study's noise: pink, 3 N·m RMS on the ankle torque and 5e-4 rad RMS
/// on the sensed angle (human-like coherence, docs/sem-calibration.md).
const TORQUE_NOISE_NM: f64 = 3.0;
const SENSOR_NOISE_RAD: f64 = 5e-4;

/// The study's trial: 6 cycles of prts-80 (2 minutes), the first skipped.
const CYCLES: usize = 6;

/// prts-80, 1° peak to peak, [`CYCLES`] cycles at 100 Hz (a 2-minute
/// trial), the reference body, the first cycle skipped; `parameters` by id
/// (else the model's defaults), pink noise of `seed` when `noisy`.
fn simulated(parameters: Option<&[f64; 6]>, noisy: bool, seed: u64) -> Recording {
    simulated_cycles(parameters, noisy, seed, CYCLES)
}

/// [`simulated`] with `cycles` cycles.
fn simulated_cycles(
    parameters: Option<&[f64; 6]>,
    noisy: bool,
    seed: u64,
    cycles: usize,
) -> Recording {
    let mut request = SimulationRequest::new(Subject::Body(REFERENCE_BODY));
    request.cycles = cycles;
    request.unit = AngleUnit::Rad;
    request.amplitude_pp = 1f64.to_radians();
    if let Some(values) = parameters {
        for (spec, &v) in Ic.parameters().iter().zip(values) {
            request.parameters.insert(spec.id.to_owned(), v);
        }
    }
    if noisy {
        request.noise_torque_rms_nm = TORQUE_NOISE_NM;
        request.noise_sensor_rms = SENSOR_NOISE_RAD;
    }
    request.seed = seed;
    request.run(&Cancel::never()).unwrap().recording
}

fn fitted(recording: &Recording) -> RecordingFit {
    fit_recording(
        recording,
        &FrfOptions::default(),
        &Ic,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
}

/// The app's cycle bootstrap of `fit` (the IC fit of `frf`, `recording`'s
/// FRF, with default options): `resamples` draws seeded by `seed`. Its
/// error is `bootstrap_fit`'s own, passed on as it is.
#[allow(clippy::result_large_err)]
fn ic_bootstrap(
    recording: &Recording,
    frf: &Frf,
    fit: &mut FitReport,
    resamples: usize,
    seed: u64,
) -> Result<(), AnalysisError> {
    bootstrap_fit(
        recording,
        frf,
        fit,
        &Ic,
        &FitOptions::default(),
        &Bootstrap { resamples, seed },
        &Cancel::never(),
    )
}

#[test]
fn identical_cycles_give_zero_width_intervals_at_the_optimum() {
    // Every analysed cycle the same samples: each resample's cross and auto
    // spectra are the recording's own, so every refit starts at the optimum
    // of the same FRF and stays there.
    let simulation = simulated(None, false, 1);
    let frf = fitted(&simulation).frf;
    let n = frf.cycle_samples;
    let last = *frf.cycles.response_starts.last().unwrap();
    let stimulus = simulation.stimulus_series().unwrap();
    let s: Vec<f64> = stimulus[last..last + n].repeat(4);
    let r: Vec<f64> = simulation.response[last..last + n].repeat(4);
    let mut recording = Recording::new(100.0, s, r);
    recording.unit = AngleUnit::Rad;
    recording.cycle_samples = Some(n);
    recording.skip_cycles = 0;
    recording.subject = simulation.subject;
    let RecordingFit { frf, mut fit } = fitted(&recording);
    assert_eq!(frf.cycles_analysed, 4);
    ic_bootstrap(&recording, &frf, &mut fit, 12, 3).unwrap();
    let summary = fit.bootstrap.unwrap();
    assert_eq!(
        (summary.resamples, summary.seed, summary.failed),
        (12, 3, 0)
    );
    let intervals = fit.ci95_bootstrap.as_ref().unwrap();
    let basic = fit.ci95_bootstrap_basic.as_ref().unwrap();
    let expanded = fit.ci95_bootstrap_expanded.as_ref().unwrap();
    let bias = fit.bootstrap_bias.as_ref().unwrap();
    assert_eq!(
        (
            intervals.0.len(),
            basic.0.len(),
            expanded.0.len(),
            bias.0.len()
        ),
        (6, 6, 6, 6)
    );
    for p in &fit.parameters.0 {
        let tolerance = 1e-6 * p.value.abs();
        for [lo, hi] in [
            intervals.get(&p.id).unwrap(),
            basic.get(&p.id).unwrap(),
            expanded.get(&p.id).unwrap(),
        ] {
            assert!(
                (lo - p.value).abs() <= tolerance && (hi - p.value).abs() <= tolerance,
                "{}: [{lo}, {hi}] vs {}",
                p.id,
                p.value
            );
        }
        assert!(bias.get(&p.id).unwrap().abs() <= tolerance, "{}", p.id);
    }
}

#[test]
fn a_bootstrap_is_deterministic_for_a_seed_whatever_the_threads() {
    let recording = simulated(Some(&PASMA), true, 11);
    let RecordingFit { frf, fit } = fitted(&recording);
    let stimulus = recording.stimulus_series().unwrap();
    let spectra = CycleSpectra::of_frf(&recording, &stimulus, &frf);
    let frf_of = |picks: &[usize]| FrfData::from_points(&spectra.frf_points(picks));
    let run = |seed: u64, threads: usize| {
        bootstrap(
            &Ic,
            &fit,
            &FitOptions::default(),
            &Resampling {
                cycles: spectra.cycles(),
                frf_of: &frf_of,
                threads,
            },
            &Bootstrap {
                resamples: 16,
                seed,
            },
            &Cancel::never(),
        )
        .unwrap()
    };
    let one = run(5, 1);
    assert_eq!(one, run(5, 3));
    assert_eq!(one, run(5, 1));
    assert_ne!(one.0, run(6, 2).0);
    assert_eq!(one.1.resamples, 16);
    // A resample draws as many cycles as were analysed, each in range.
    assert_eq!(draw(5, 0, spectra.cycles()).len(), frf.cycles_analysed);
    // The app's call gives the same intervals.
    let mut report = fit.clone();
    ic_bootstrap(&recording, &frf, &mut report, 16, 5).unwrap();
    assert_eq!(report.ci95_bootstrap.as_ref(), Some(&one.0.percentile));
    assert_eq!(report.ci95_bootstrap_basic.as_ref(), Some(&one.0.basic));
    assert_eq!(
        report.ci95_bootstrap_expanded.as_ref(),
        Some(&one.0.expanded)
    );
    assert_eq!(report.bootstrap_bias.as_ref(), Some(&one.0.bias));
    // The basic interval is the percentile interval reflected about the
    // estimate; the expanded one is the basic one with its ends' distances
    // from the estimate times sqrt(5/4)·t₄(0.975)/z(0.975) = 1.5837842021560775
    // (scipy.stats) for the 5 analysed cycles.
    assert_eq!(frf.cycles_analysed, 5);
    for p in &report.parameters.0 {
        let [lo, hi] = one.0.percentile.get(&p.id).unwrap();
        let [basic_lo, basic_hi] = one.0.basic.get(&p.id).unwrap();
        let [expanded_lo, expanded_hi] = one.0.expanded.get(&p.id).unwrap();
        let tolerance = 1e-9 * p.value.abs();
        for (expanded, basic) in [(expanded_lo, basic_lo), (expanded_hi, basic_hi)] {
            assert!(
                (expanded - (p.value + 1.5837842021560775 * (basic - p.value))).abs() <= tolerance,
                "{}",
                p.id
            );
        }
        assert!(
            (basic_lo - (2.0 * p.value - hi)).abs() <= tolerance,
            "{}",
            p.id
        );
        assert!(
            (basic_hi - (2.0 * p.value - lo)).abs() <= tolerance,
            "{}",
            p.id
        );
        assert!(one.0.bias.get(&p.id).unwrap().is_finite(), "{}", p.id);
    }
    // Without a bootstrap nothing in the report changes; with one, only
    // the five new members are added.
    let json = serde_json::to_value(&report).unwrap();
    let mut plain = json.clone();
    let object = plain.as_object_mut().unwrap();
    for member in [
        "ci95_bootstrap",
        "ci95_bootstrap_basic",
        "ci95_bootstrap_expanded",
        "bootstrap_bias",
        "bootstrap",
    ] {
        assert!(object.remove(member).is_some(), "{member}");
    }
    assert_eq!(plain, serde_json::to_value(&fit).unwrap());
    assert_eq!(json["bootstrap"]["seed"], 5);
    // The report reads back from its text with its intervals (a `Value`
    // would sort the parameters' keys).
    let text = serde_json::to_string(&report).unwrap();
    let back: swayid_core::fit::FitReport = serde_json::from_str(&text).unwrap();
    assert_eq!(back, report);
}

#[test]
fn a_single_analysed_cycle_cannot_be_resampled() {
    let mut recording = simulated(None, true, 2);
    recording.skip_cycles = 5;
    let RecordingFit { frf, mut fit } = fitted(&recording);
    let e = ic_bootstrap(&recording, &frf, &mut fit, 10, 0).unwrap_err();
    assert_eq!(swayid_core::InputError::field(&e), "bootstrap");
    assert!(e.to_string().contains("1 analysed cycle"), "{e}");
}

/// Per method ([`METHODS`]), per parameter: how many 95 % intervals held
/// the truth, and how many were missing.
#[derive(Default)]
struct Coverage {
    covered: [[usize; 6]; METHODS.len()],
    missing: [[usize; 6]; METHODS.len()],
    recordings: usize,
    failed_resamples: usize,
    /// Relative width of the bootstrap interval over 2 × 1.96 `sem_residual`.
    width_ratios: [Vec<f64>; 6],
    bootstrap_seconds: Vec<f64>,
}

/// The intervals compared: eq. 7 and `sem_residual` as θ̂ ± 1.96·SEM; the
/// bootstrap's percentile, basic and expanded basic intervals as reported;
/// and the percentile and basic intervals with their deviations from θ̂
/// scaled by sqrt(m/(m − 1)) alone for m analysed cycles (resampling m
/// units gives the plug-in variance, (m − 1)/m of the unbiased one;
/// Davison & Hinkley 1997, §5.2 and §3.2.1), the reported expanded
/// interval's first factor without its second, t_{m−1}/z.
const METHODS: [&str; 7] = [
    "eq. 7 `sem`",
    "`sem_residual`",
    "bootstrap percentile (`ci95_bootstrap`)",
    "bootstrap basic (`ci95_bootstrap_basic`)",
    "bootstrap expanded basic (`ci95_bootstrap_expanded`)",
    "percentile, sqrt(m/(m − 1)) only",
    "basic, sqrt(m/(m − 1)) only",
];
/// Index of the percentile interval in [`METHODS`].
const PERCENTILE: usize = 2;
/// The two-sided 95 % normal quantile.
const Z95: f64 = 1.959963984540054;

fn coverage(seeds: std::ops::RangeInclusive<u64>, resamples: usize, cycles: usize) -> Coverage {
    let mut c = Coverage::default();
    for seed in seeds {
        if seed % 25 == 0 {
            eprintln!(
                "seed {seed}: percentile covered {:?}, basic {:?}",
                c.covered[PERCENTILE],
                c.covered[PERCENTILE + 1]
            );
        }
        let recording = simulated_cycles(Some(&PASMA), true, seed, cycles);
        let RecordingFit { frf, mut fit } = fitted(&recording);
        let started = std::time::Instant::now();
        ic_bootstrap(&recording, &frf, &mut fit, resamples, seed).unwrap();
        c.bootstrap_seconds.push(started.elapsed().as_secs_f64());
        c.recordings += 1;
        c.failed_resamples += fit.bootstrap.unwrap().failed;
        let intervals = fit.ci95_bootstrap.as_ref().unwrap();
        let basic = fit.ci95_bootstrap_basic.as_ref().unwrap();
        let reported_expanded = fit.ci95_bootstrap_expanded.as_ref().unwrap();
        let m = frf.cycles_analysed as f64;
        let expansion = (m / (m - 1.0)).sqrt();
        for (i, (p, truth)) in fit.parameters.0.iter().zip(PASMA).enumerate() {
            let normal = |sem: Option<f64>| sem.map(|s| [p.value - Z95 * s, p.value + Z95 * s]);
            let expanded = |interval: Option<[f64; 2]>| {
                interval.map(|ends| ends.map(|e| p.value + expansion * (e - p.value)))
            };
            let found = [
                normal(p.sem),
                normal(p.sem_residual),
                intervals.get(&p.id),
                basic.get(&p.id),
                reported_expanded.get(&p.id),
                expanded(intervals.get(&p.id)),
                expanded(basic.get(&p.id)),
            ];
            for (m, interval) in found.iter().enumerate() {
                match interval {
                    Some([lo, hi]) => c.covered[m][i] += usize::from(*lo <= truth && truth <= *hi),
                    None => c.missing[m][i] += 1,
                }
            }
            if let (Some([lo, hi]), Some(s)) = (found[PERCENTILE], p.sem_residual) {
                c.width_ratios[i].push((hi - lo) / (2.0 * Z95 * s));
            }
        }
    }
    c
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let m = sorted.len();
    if m % 2 == 1 {
        sorted[m / 2]
    } else {
        (sorted[m / 2 - 1] + sorted[m / 2]) / 2.0
    }
}

#[test]
fn short_coverage_check_bootstrap_intervals_mostly_hold_the_truth() {
    // 8 recordings, 40 resamples. The bootstrap is misplaced here (69–92 %
    // over 200 recordings, docs/sem-calibration.md), so this guards against
    // collapsed or misplaced intervals, not calibration: 24 of the four
    // well-identified parameters' 32 intervals must hold the truth (a
    // zero-width interval never does). Eq. 7's intervals (2–4× too wide)
    // hold the truth every time.
    let c = coverage(1..=8, 40, CYCLES);
    let well: usize = c.covered[PERCENTILE][..4].iter().sum();
    assert!(
        well >= 24,
        "bootstrap covered {well} of 32: {:?}",
        c.covered
    );
    assert_eq!(c.covered[0][..4], [8, 8, 8, 8], "eq. 7: {:?}", c.covered[0]);
    assert_eq!(c.missing, [[0; 6]; METHODS.len()]);
    assert!(c.failed_resamples < 8 * 40 / 10, "{}", c.failed_resamples);
}

/// A count from the environment variable `name`, else `default`.
fn count_from_env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore = "the study behind docs/sem-calibration.md: 200 recordings × 200 resamples (~minutes in release)"]
fn calibration_study() {
    // SWAYID_STUDY_SEEDS and SWAYID_STUDY_RESAMPLES change the size,
    // SWAYID_STUDY_FIRST the first seed (another set of recordings),
    // SWAYID_STUDY_CYCLES the trial (cycles recorded, the first skipped).
    let count = count_from_env("SWAYID_STUDY_SEEDS", 200).max(1);
    let first = count_from_env("SWAYID_STUDY_FIRST", 1);
    let last = first + count - 1;
    let resamples = count_from_env("SWAYID_STUDY_RESAMPLES", 200) as usize;
    let cycles = count_from_env("SWAYID_STUDY_CYCLES", CYCLES as u64) as usize;
    let seeds = first..=last;
    let n = seeds.clone().count() as f64;
    let c = coverage(seeds, resamples, cycles);
    println!(
        "{} recordings (seeds {first}–{last}) of {cycles} cycles, {resamples} resamples each; failed resamples: {}",
        c.recordings, c.failed_resamples
    );
    println!(
        "| method | {} |",
        Ic.parameters()
            .iter()
            .map(|p| p.id)
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|---|---|---|---|---|---|");
    for (m, name) in METHODS.iter().enumerate() {
        let cells: Vec<String> = (0..6)
            .map(|i| {
                let p = c.covered[m][i] as f64 / n;
                let se = (p * (1.0 - p) / n).sqrt();
                let missing = match c.missing[m][i] {
                    0 => String::new(),
                    k => format!(" ({k} null)"),
                };
                format!("{:.1} ± {:.1}{missing}", 100.0 * p, 100.0 * se)
            })
            .collect();
        println!("| {name} | {} |", cells.join(" | "));
    }
    let ratios: Vec<String> = c
        .width_ratios
        .iter()
        .map(|r| format!("{:.2}", median(r)))
        .collect();
    println!(
        "median bootstrap width / (2·1.96·sem_residual): {}",
        ratios.join(" | ")
    );
    let mut seconds = c.bootstrap_seconds.clone();
    seconds.sort_by(f64::total_cmp);
    println!(
        "bootstrap wall time per recording : median {:.3} s, max {:.3} s",
        median(&seconds),
        seconds[seconds.len() - 1]
    );
}
