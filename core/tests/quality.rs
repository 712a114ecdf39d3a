//! The quality checks against trials built to trigger each one, with the
//! values they report computed here by an independent route where there is
//! one; and clean trials, which carry no entry of severity `warning`.

use prts::{PrtsSpec, SignalOptions};
use std::f64::consts::PI;
use swayid_core::anthropometrics::{BodySize, Subject};
use swayid_core::app::analysis::{fit_recording, RecordingFit};
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::cancel::Cancel;
use swayid_core::fit::FitOptions;
use swayid_core::model::model_by_name;
use swayid_core::quality::{self, Code, Severity, Warning};
use swayid_core::recording::Recording;
use swayid_core::spectral::{frequency_response, Detrend, FrfOptions};

fn subject() -> Subject {
    Subject::Size(BodySize {
        mass_kg: 75.0,
        height_m: 1.8,
    })
}

/// The README's simulated trial: prts-80, 6 cycles at 100 Hz, 1° peak to
/// peak, Kp = 950, 2 N·m of pink torque noise.
fn readme_trial() -> Recording {
    let mut request = SimulationRequest::new(subject());
    request.parameters.insert("Kp".into(), 950.0);
    request.noise_torque_rms_nm = 2.0;
    request.run(&Cancel::never()).unwrap().recording
}

fn fit_of(recording: &Recording, frf: &FrfOptions, options: &FitOptions) -> RecordingFit {
    let model = model_by_name("ic").unwrap();
    fit_recording(recording, frf, model, None, options, &Cancel::never()).unwrap()
}

fn find(warnings: &[Warning], code: Code) -> Vec<&Warning> {
    warnings.iter().filter(|w| w.code == code).collect()
}

fn only(warnings: &[Warning], code: Code) -> &Warning {
    let found = find(warnings, code);
    assert_eq!(found.len(), 1, "{code:?} in {warnings:#?}");
    found[0]
}

#[test]
fn clean_trials_carry_no_warning() {
    let trial = readme_trial();
    let result = fit_of(&trial, &FrfOptions::default(), &FitOptions::default());
    assert!(
        !quality::any_warning(&result.frf.warnings),
        "{:#?}",
        result.frf.warnings
    );
    assert!(
        !quality::any_warning(&result.fit.warnings),
        "{:#?}",
        result.fit.warnings
    );
    // A noise-free trial, and one on the 242-state PRTS.
    let mut request = SimulationRequest::new(subject());
    request.noise_torque_rms_nm = 0.5;
    request.preset = "prts-242".into();
    request.cycles = 4;
    request.amplitude_pp = 2.0;
    let trial = request.run(&Cancel::never()).unwrap().recording;
    let result = fit_of(&trial, &FrfOptions::default(), &FitOptions::default());
    assert!(
        !quality::any_warning(&result.fit.warnings),
        "{:#?}",
        result.fit.warnings
    );
}

#[test]
fn one_analysed_cycle_is_flagged() {
    let mut request = SimulationRequest::new(subject());
    request.cycles = 2;
    request.noise_torque_rms_nm = 2.0;
    let trial = request.run(&Cancel::never()).unwrap().recording;
    let frf = frequency_response(&trial, &FrfOptions::default()).unwrap();
    let w = only(&frf.warnings, Code::OneCycle);
    assert_eq!(w.severity, Severity::Warning);
    assert_eq!((w.value, w.threshold), (Some(1.0), Some(2.0)));
}

#[test]
fn heavy_noise_gives_low_coherence_and_low_vaf() {
    let mut request = SimulationRequest::new(subject());
    request.noise_torque_rms_nm = 40.0;
    request.cycles = 4;
    let trial = request.run(&Cancel::never()).unwrap().recording;
    let result = fit_of(&trial, &FrfOptions::default(), &FitOptions::default());
    let w = only(&result.fit.warnings, Code::LowCoherence);
    // The median γ² of the points up to 2.05 Hz, taken here independently.
    let mut coherences: Vec<f64> = result
        .frf
        .frequencies
        .iter()
        .filter(|p| p.f_hz <= 2.05 + 1e-9)
        .map(|p| p.coherence)
        .collect();
    coherences.sort_by(f64::total_cmp);
    let m = coherences.len();
    let median = if m % 2 == 1 {
        coherences[m / 2]
    } else {
        (coherences[m / 2 - 1] + coherences[m / 2]) / 2.0
    };
    assert_eq!(w.value, Some(median));
    assert!(median < 0.5);
    let vaf = only(&result.fit.warnings, Code::LowVaf);
    assert_eq!(vaf.value, result.fit.vaf_pct);
    assert!(result.fit.vaf_pct.unwrap() < 50.0);
    // The fit's list starts with its FRF's.
    assert_eq!(
        result.fit.warnings[..result.frf.warnings.len()],
        result.frf.warnings[..]
    );
}

#[test]
fn power_on_an_even_harmonic_is_nonexcited_power() {
    // Response = the stimulus + A·cos(2π·2n/N): the stimulus' power (its
    // mean square about the mean, all on odd harmonics) is excited, A²/2 is
    // not.
    let fs = 100.0;
    let spec = PrtsSpec::preset("prts-80").unwrap();
    let signal = spec.signal(&SignalOptions::new(fs, 1.0, 4)).unwrap();
    let n = signal.cycle_samples;
    let a = 0.3;
    let response: Vec<f64> = signal
        .position
        .iter()
        .enumerate()
        .map(|(i, s)| s + a * (2.0 * PI * 2.0 * i as f64 / n as f64).cos())
        .collect();
    let period = &signal.position[..n];
    let mean = period.iter().sum::<f64>() / n as f64;
    let ps = period.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
    let want = 100.0 * (a * a / 2.0) / (ps + a * a / 2.0);
    let mut trial = Recording::new(fs, signal.position.clone(), response);
    trial.cycle_samples = Some(n);
    let frf = frequency_response(&trial, &FrfOptions::default()).unwrap();
    assert!(
        (frf.nonexcited_power_pct - want).abs() < 1e-9 * want,
        "{} vs {want}",
        frf.nonexcited_power_pct
    );
    assert_eq!(frf.nonexcited_power_pct, frf.even_harmonic_power_pct);
    assert!(want > 25.0, "{want}");
    let w = only(&frf.warnings, Code::HighNonexcitedPower);
    assert_eq!((w.severity, w.threshold), (Severity::Warning, Some(25.0)));
}

/// `trial` with `deg_per_min` of sway drift added from sample 0.
fn drifting(trial: &Recording, deg_per_min: f64) -> Recording {
    let mut drifted = trial.clone();
    let per_sample = deg_per_min / 60.0 / trial.sample_rate_hz;
    for (i, v) in drifted.response.iter_mut().enumerate() {
        *v += per_sample * i as f64;
    }
    drifted
}

#[test]
fn drift_is_flagged_and_recommends_linear() {
    let trial = drifting(&readme_trial(), 2.0);
    let frf = frequency_response(&trial, &FrfOptions::default()).unwrap();
    let w = only(&frf.warnings, Code::Drift);
    assert_eq!(w.severity, Severity::Warning);
    assert!(w.message.contains("linear"), "{}", w.message);
    assert!(w.value.unwrap() > 10.0);
    // Once the line is removed it is only worth knowing.
    let options = FrfOptions {
        detrend: Detrend::Linear,
        ..FrfOptions::default()
    };
    let frf = frequency_response(&trial, &options).unwrap();
    assert_eq!(only(&frf.warnings, Code::Drift).severity, Severity::Info);
    // The slope estimate is linear in the response, so the drifted trial's
    // exceeds the drift-free one's by exactly the 2°/min added.
    let clean = frequency_response(&readme_trial(), &options).unwrap();
    let added = (frf.detrend_slope_per_s.unwrap() - clean.detrend_slope_per_s.unwrap()) * 60.0;
    assert!((added - 2.0).abs() < 1e-9, "{added} °/min");
}

#[test]
fn a_stimulus_played_late_is_not_ideal() {
    // The recorded stimulus is the PRTS rotated by a quarter period against
    // the cycles `prts` describes.
    let trial = readme_trial();
    let n = trial.cycle_samples.unwrap();
    let mut shifted = trial.clone();
    let stimulus = trial.stimulus.clone().unwrap();
    let len = stimulus.len();
    shifted.stimulus = Some((0..len).map(|i| stimulus[(i + n / 4) % len]).collect());
    let frf = frequency_response(&shifted, &FrfOptions::default()).unwrap();
    let w = only(&frf.warnings, Code::StimulusNotIdeal);
    // 100·(1 − ρ²) of the ideal period and its quarter-period rotation.
    let ideal = PrtsSpec::preset("prts-80")
        .unwrap()
        .signal(&SignalOptions::new(100.0, 1.0, 1))
        .unwrap()
        .position;
    let centred = |v: Vec<f64>| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.into_iter().map(|x| x - m).collect::<Vec<f64>>()
    };
    let a = centred((0..n).map(|i| ideal[(i + n / 4) % n]).collect());
    let b = centred(ideal.clone());
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let want = 100.0 * (1.0 - dot(&a, &b).powi(2) / (dot(&a, &a) * dot(&b, &b)));
    assert!(
        (w.value.unwrap() - want).abs() < 1e-6,
        "{:?} vs {want}",
        w.value
    );
    assert!(frequency_response(&trial, &FrfOptions::default())
        .unwrap()
        .warnings
        .iter()
        .all(|w| w.code != Code::StimulusNotIdeal));
}

#[test]
fn overlapping_cycle_windows_are_flagged() {
    let mut trial = readme_trial();
    trial.cycle_starts = Some(vec![2000, 3000, 5000, 8000]);
    let frf = frequency_response(&trial, &FrfOptions::default()).unwrap();
    let w = only(&frf.warnings, Code::OverlappingWindows);
    assert_eq!((w.value, w.threshold), (Some(1000.0), Some(2000.0)));
}

#[test]
fn a_band_above_nyquist_is_flagged() {
    let trial = readme_trial();
    let frf_options = FrfOptions {
        f_max_hz: Some(60.0),
        ..FrfOptions::default()
    };
    let options = FitOptions {
        band_hz: (0.05, 70.0),
        ..FitOptions::default()
    };
    let result = fit_of(&trial, &frf_options, &options);
    let found = find(&result.fit.warnings, Code::BandAboveNyquist);
    let pairs: Vec<(Option<f64>, Option<f64>)> =
        found.iter().map(|w| (w.value, w.threshold)).collect();
    assert_eq!(
        pairs,
        vec![(Some(60.0), Some(50.0)), (Some(70.0), Some(50.0))]
    );
}

#[test]
fn a_parameter_held_on_its_bound_is_flagged() {
    // True Kp 950: with Kp bounded to [1500, 3000] the optimum sits on 1500.
    let trial = readme_trial();
    let mut options = FitOptions::default();
    options.bounds.insert("Kp".into(), (1500.0, 3000.0));
    let result = fit_of(&trial, &FrfOptions::default(), &options);
    let found = find(&result.fit.warnings, Code::ParameterAtBound);
    let on_bound: Vec<&str> = result
        .fit
        .parameters
        .0
        .iter()
        .filter(|p| p.at_bound)
        .map(|p| p.id.as_str())
        .collect();
    assert_eq!(found.len(), on_bound.len(), "{found:#?}");
    let w = found
        .iter()
        .find(|w| w.message.starts_with("Kp "))
        .expect("Kp on its bound");
    assert_eq!(w.severity, Severity::Warning);
    assert_eq!(w.threshold, Some(1500.0));
    assert!((w.value.unwrap() - 1500.0).abs() < 1e-6);
}

#[test]
fn poorly_identified_is_info_for_tau_f_and_kf_only() {
    let mut request = SimulationRequest::new(subject());
    request.noise_torque_rms_nm = 20.0;
    request.cycles = 4;
    let trial = request.run(&Cancel::never()).unwrap().recording;
    let result = fit_of(&trial, &FrfOptions::default(), &FitOptions::default());
    let flagged: Vec<&str> = result
        .fit
        .parameters
        .0
        .iter()
        .filter(|p| !p.fixed && p.rel_sem_residual.is_some_and(|r| r > 1.0))
        .map(|p| p.id.as_str())
        .collect();
    let found = find(&result.fit.warnings, Code::PoorlyIdentified);
    assert_eq!(found.len(), flagged.len());
    assert!(!flagged.is_empty(), "{:#?}", result.fit.parameters);
    for (w, id) in found.iter().zip(&flagged) {
        assert!(w.message.starts_with(id), "{} vs {id}", w.message);
        let want = if ["tau_f", "Kf"].contains(id) {
            Severity::Info
        } else {
            Severity::Warning
        };
        assert_eq!(w.severity, want, "{id}");
        assert_eq!(w.threshold, Some(1.0));
    }
}

fn relative_change(a: &swayid_core::spectral::Frf, b: &swayid_core::spectral::Frf) -> Vec<f64> {
    assert_eq!(a.frequencies.len(), b.frequencies.len());
    a.frequencies
        .iter()
        .zip(&b.frequencies)
        .map(|(p, q)| (p.h() - q.h()).norm() / q.h().norm())
        .collect()
}

#[test]
fn linear_detrend_undoes_a_two_degree_per_minute_drift() {
    // The README's subject without torque noise, so that the trial has no
    // trend of its own (pink noise has one, which `linear` removes as well:
    // with the README's 2 N·m that moves the FRF by up to 2.4 % at 0.85 Hz
    // against the `mean` FRF; see the last check for the noisy case).
    let mut request = SimulationRequest::new(subject());
    request.parameters.insert("Kp".into(), 950.0);
    let clean = request.run(&Cancel::never()).unwrap().recording;
    let drifted = drifting(&clean, 2.0);
    let linear = FrfOptions {
        detrend: Detrend::Linear,
        f_max_hz: Some(2.05),
        ..FrfOptions::default()
    };
    let mean = FrfOptions {
        f_max_hz: Some(2.05),
        ..FrfOptions::default()
    };
    let reference = frequency_response(&clean, &mean).unwrap();
    let biased = relative_change(&frequency_response(&drifted, &mean).unwrap(), &reference);
    let restored = relative_change(&frequency_response(&drifted, &linear).unwrap(), &reference);
    assert!(
        biased.iter().cloned().fold(0.0, f64::max) > 0.1,
        "{biased:?}"
    );
    for (f, change) in reference.frequencies.iter().zip(&restored) {
        assert!(*change < 0.02, "{} Hz: {change}", f.f_hz);
    }
    // Against the drift-free trial detrended the same way the drift is gone
    // to rounding: the slope estimate is linear in the response.
    let noisy = readme_trial();
    let same = relative_change(
        &frequency_response(&drifting(&noisy, 2.0), &linear).unwrap(),
        &frequency_response(&noisy, &linear).unwrap(),
    );
    assert!(same.iter().all(|&c| c < 1e-9), "{same:?}");
}

#[test]
fn linear_detrend_leaves_a_drift_free_periodic_trial_alone() {
    // Exactly periodic response: the stimulus' period through a gain and a
    // quarter-cycle shift.
    let fs = 100.0;
    let spec = PrtsSpec::preset("prts-80").unwrap();
    let signal = spec.signal(&SignalOptions::new(fs, 1.0, 5)).unwrap();
    let n = signal.cycle_samples;
    let s = &signal.position;
    let response: Vec<f64> = (0..s.len())
        .map(|i| 0.7 * s[(i + s.len() - n / 4) % s.len()] + 0.2)
        .collect();
    let mut trial = Recording::new(fs, s.clone(), response);
    trial.cycle_samples = Some(n);
    let mean = frequency_response(&trial, &FrfOptions::default()).unwrap();
    let linear = FrfOptions {
        detrend: Detrend::Linear,
        ..FrfOptions::default()
    };
    let detrended = frequency_response(&trial, &linear).unwrap();
    let worst = relative_change(&detrended, &mean)
        .into_iter()
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
    assert!(detrended.warnings.iter().all(|w| w.code != Code::Drift));
}

#[test]
fn the_default_band_starts_at_the_lowest_excited_harmonic() {
    // 242-state PRTS, 60.5 s period: f0 = 1/60.5 Hz; harmonics 1 and 3
    // (0.0165, 0.0496 Hz) lie below 0.05 Hz.
    let mut request = SimulationRequest::new(subject());
    request.preset = "prts-242".into();
    request.cycles = 3;
    request.amplitude_pp = 2.0;
    request.noise_torque_rms_nm = 1.0;
    let trial = request.run(&Cancel::never()).unwrap().recording;
    let result = fit_of(&trial, &FrfOptions::default(), &FitOptions::default());
    let f0 = 1.0 / 60.5;
    let below: Vec<&[usize]> = result
        .frf
        .frequencies
        .iter()
        .filter(|p| p.harmonics[0] as f64 * f0 <= 2.05)
        .map(|p| p.harmonics.as_slice())
        .collect();
    assert_eq!(below[0], [1]);
    assert_eq!(below[1], [3]);
    assert_eq!(result.fit.frequencies_used, below.len());
    assert_eq!(result.fit.band_hz, [result.frf.frequencies[0].f_hz, 2.05]);
    // The seed paper's 0.05 Hz start drops exactly those two.
    let options = FitOptions {
        band_hz: (0.05, 2.05),
        ..FitOptions::default()
    };
    let narrow = fit_of(&trial, &FrfOptions::default(), &options);
    assert_eq!(narrow.fit.frequencies_used, below.len() - 2);
    // A band whose edges are harmonics computed in floating point keeps them
    // (k·f0 may round either way of the point's own frequency).
    let options = FitOptions {
        band_hz: (3.0 * f0, 123.0 * f0),
        ..FitOptions::default()
    };
    let edged = fit_of(&trial, &FrfOptions::default(), &options);
    assert_eq!(edged.fit.frequencies_used, below.len() - 1);
}

#[test]
fn a_measured_stimulus_with_ten_percent_noise_passes_and_keeps_its_frf() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    // Noise-free loop driven by the ideal prts-80 (1° peak to peak); the
    // "measured" stimulus adds white sensor noise of σ = 10 % of that.
    let mut request = SimulationRequest::new(subject());
    request.parameters.insert("Kp".into(), 950.0);
    let ideal = request.run(&Cancel::never()).unwrap().recording;
    let sigma = 0.1;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let normal = Normal::new(0.0, sigma).unwrap();
    let mut measured = ideal.clone();
    for v in measured.stimulus.as_mut().unwrap().iter_mut() {
        *v += normal.sample(&mut rng);
    }
    let band = FrfOptions {
        f_max_hz: Some(2.05),
        ..FrfOptions::default()
    };
    let reference = frequency_response(&ideal, &band).unwrap();
    let noisy = frequency_response(&measured, &band).unwrap();
    assert!(noisy.stimulus_even_harmonic_power_pct < 1.0);
    // With the default options (every harmonic analysed) the check still
    // looks only up to 2.05 Hz.
    assert!(frequency_response(&measured, &FrfOptions::default()).is_ok());
    // Expected effect at harmonic k, with X_k the ideal period's DFT, N
    // samples per cycle and M cycles: r = N σ² / |X_k|² (noise-to-signal
    // power at k). Ĥ/H = (1 + a) / (1 + 2 Re a + q) with E|a|² = r/M and
    // E q = r: a bias of about −r and a scatter of about sqrt(r/M). Bound:
    // 2r + 5 sqrt(r/M) + 25 r/M (five standard deviations).
    let n = ideal.cycle_samples.unwrap();
    let m = reference.cycles_analysed as f64;
    let period = &ideal.stimulus.as_ref().unwrap()[..n];
    for (p, q) in noisy.frequencies.iter().zip(&reference.frequencies) {
        let k = q.harmonics[0] as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, x) in period.iter().enumerate() {
            let phase = -2.0 * PI * k * i as f64 / n as f64;
            re += x * phase.cos();
            im += x * phase.sin();
        }
        let r = n as f64 * sigma * sigma / (re * re + im * im);
        let bound = 2.0 * r + 5.0 * (r / m).sqrt() + 25.0 * r / m;
        let change = (p.h() / q.h() - 1.0).norm();
        assert!(
            change <= bound,
            "{} Hz: {change} > {bound} (r = {r})",
            q.f_hz
        );
    }
    // Checked up to Nyquist, the noise on the even harmonics up there fails
    // the check, and the message says by how much and what to look at.
    let all = FrfOptions {
        f_max_hz: Some(49.0),
        ..FrfOptions::default()
    };
    let e = frequency_response(&measured, &all).unwrap_err().to_string();
    assert!(e.contains("limit 1 %") && e.contains("f_max_hz"), "{e}");
}
