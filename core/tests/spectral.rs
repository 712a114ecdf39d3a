//! Spectral identification against independent routes: a digital
//! second-order system simulated in the time domain over a PRTS and compared
//! with its closed-form frequency response; seeded noise studies for the
//! coherence and the confidence bands; the refused inputs.

use num_complex::Complex64;
use prts::{PrtsSpec, SignalOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;
use swayid_core::recording::Recording;
use swayid_core::spectral::{
    frequency_response, Binning, Frf, FrfOptions, SpectralError, NOT_ODD_HARMONIC_MESSAGE,
};
use swayid_core::InputError;

/// A biquad b(z⁻¹)/a(z⁻¹) followed by a delay of `delay` samples: the
/// Tustin discretisation at `fs` of
/// H(s) = (s² + 2·0.5·ωz s + ωz²) / (s² + 2·0.3·ωp s + ωp²), ωz = 2π·3 Hz,
/// ωp = 2π·1 Hz — a resonant second-order system whose zeros keep the gain
/// away from zero up to Nyquist.
struct System {
    b: [f64; 3],
    a: [f64; 3],
    delay: usize,
}

impl System {
    fn new(fs: f64, delay: usize) -> Self {
        let (wz, wp) = (2.0 * PI * 3.0, 2.0 * PI * 1.0);
        let (c1, c0) = (2.0 * 0.5 * wz, wz * wz);
        let (d1, d0) = (2.0 * 0.3 * wp, wp * wp);
        let k = 2.0 * fs;
        let tustin = |p1: f64, p0: f64| {
            [
                k * k + p1 * k + p0,
                2.0 * p0 - 2.0 * k * k,
                k * k - p1 * k + p0,
            ]
        };
        let (b, a) = (tustin(c1, c0), tustin(d1, d0));
        let norm = a[0];
        System {
            b: b.map(|v| v / norm),
            a: a.map(|v| v / norm),
            delay,
        }
    }

    /// Direct-form I simulation from rest.
    fn simulate(&self, input: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; input.len()];
        for n in 0..input.len() {
            let x = |i: usize| if n >= i { input[n - i] } else { 0.0 };
            let yp = |i: usize| if n >= i { y[n - i] } else { 0.0 };
            y[n] = self.b[0] * x(0) + self.b[1] * x(1) + self.b[2] * x(2)
                - self.a[1] * yp(1)
                - self.a[2] * yp(2);
        }
        let mut delayed = vec![0.0; input.len()];
        delayed[self.delay..].copy_from_slice(&y[..input.len() - self.delay]);
        delayed
    }

    /// H(e^{jω}) at ω = 2πf/fs, closed form.
    fn response(&self, f_hz: f64, fs: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * f_hz / fs);
        let poly = |c: &[f64; 3]| c[0] + c[1] * z1 + c[2] * z1 * z1;
        poly(&self.b) / poly(&self.a) * z1.powu(self.delay as u32)
    }
}

/// A prts-80 recording at `fs` of `cycles` periods, 2° peak to peak, with the
/// response of `system` plus white noise of standard deviation `noise`.
fn recording(fs: f64, cycles: usize, system: &System, noise: f64, seed: u64) -> Recording {
    let spec = PrtsSpec::preset("prts-80").unwrap();
    let signal = spec.signal(&SignalOptions::new(fs, 2.0, cycles)).unwrap();
    let mut response = system.simulate(&signal.position);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    for v in &mut response {
        *v += noise * normal.sample(&mut rng);
    }
    let mut r = Recording::new(fs, signal.position, response);
    r.cycle_samples = Some(signal.cycle_samples);
    r
}

fn analyse(r: &Recording, binning: Binning) -> Frf {
    frequency_response(
        r,
        &FrfOptions {
            binning,
            f_max_hz: None,
            ..FrfOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn noise_free_frf_equals_the_closed_form_response_at_every_excited_harmonic() {
    let fs = 100.0;
    let system = System::new(fs, 7);
    let r = recording(fs, 6, &system, 0.0, 0);
    let frf = analyse(&r, Binning::None);
    assert_eq!(frf.cycles_analysed, 5);
    // All odd harmonics of 0.05 Hz below 50 Hz: k = 1, 3, …, 999.
    assert_eq!(frf.frequencies.len(), 500);
    let mut previous_phase: Option<f64> = None;
    for (i, p) in frf.frequencies.iter().enumerate() {
        let k = 2 * i + 1;
        assert_eq!(p.harmonics, vec![k]);
        assert!((p.f_hz - k as f64 * 0.05).abs() < 1e-12);
        let want = system.response(p.f_hz, fs);
        let err = (p.h() - want).norm() / want.norm();
        assert!(err < 1e-9, "k = {k}: relative error {err:e}");
        assert!((p.gain - want.norm()).abs() < 1e-9 * want.norm());
        assert!(
            (1.0 - p.coherence).abs() < 1e-12,
            "k = {k}: γ² = {}",
            p.coherence
        );
        // Same angle as the closed form, and continuous.
        let wrapped = (p.phase_deg - want.arg().to_degrees()).rem_euclid(360.0);
        assert!(wrapped.min(360.0 - wrapped) < 1e-6, "k = {k}");
        if let Some(prev) = previous_phase {
            assert!((p.phase_deg - prev).abs() < 180.0);
        } else {
            assert!(p.phase_deg.abs() <= 180.0);
        }
        previous_phase = Some(p.phase_deg);
    }
    assert!(
        frf.even_harmonic_power_pct < 1e-12,
        "{}",
        frf.even_harmonic_power_pct
    );
    assert!(frf.remnant_power < 1e-20 * frf.periodic_power);
    // Parseval: the one-sided PSDs times the harmonic spacing add up to the
    // variance of the periodic response (no power on even harmonics).
    let spacing = fs / 2000.0;
    let psd_power: f64 = frf
        .frequencies
        .iter()
        .map(|p| p.response_psd * spacing)
        .sum();
    assert!((psd_power - frf.periodic_power).abs() < 1e-9 * frf.periodic_power);
    // A 20 s phase delay of 7 samples alone accounts for −1260° at 50 Hz:
    // the unwrapped phase must have gone through several turns.
    assert!(frf.frequencies.last().unwrap().phase_deg < -900.0);
}

#[test]
fn stimulus_lag_aligns_a_delayed_platform() {
    // The response is the stimulus 9 samples later: H = e^{−jω·9} unless the
    // stimulus windows are moved 9 samples earlier, which gives H = 1.
    let fs = 20.0;
    let delay = System {
        b: [1.0, 0.0, 0.0],
        a: [1.0, 0.0, 0.0],
        delay: 9,
    };
    let mut r = recording(fs, 3, &delay, 0.0, 0);
    let frf = analyse(&r, Binning::None);
    let p = &frf.frequencies[3];
    let want = Complex64::from_polar(1.0, -2.0 * PI * p.f_hz / fs * 9.0);
    assert!((p.h() - want).norm() < 1e-12);
    r.stimulus_lag_samples = -9;
    let frf = analyse(&r, Binning::None);
    for p in &frf.frequencies {
        assert!((p.h() - 1.0).norm() < 1e-12, "{p:?}");
    }
    assert_eq!(frf.cycles.stimulus_starts, vec![391, 791]);
}

#[test]
fn ideal_prts_stimulus_replaces_a_missing_recording_of_it() {
    let fs = 20.0;
    let system = System::new(fs, 0);
    let mut r = recording(fs, 4, &system, 0.0, 0);
    r.stimulus = None;
    r.prts = Some(PrtsSpec::preset("prts-80").unwrap());
    r.stimulus_amplitude_pp = Some(2.0);
    r.cycle_samples = None;
    let frf = analyse(&r, Binning::None);
    assert_eq!(frf.cycle_samples, 400);
    for p in &frf.frequencies {
        let want = system.response(p.f_hz, fs);
        assert!((p.h() - want).norm() < 1e-9 * want.norm());
    }
}

/// Mean coherence over the unbinned FRF.
fn mean_coherence(frf: &Frf) -> f64 {
    frf.frequencies.iter().map(|p| p.coherence).sum::<f64>() / frf.frequencies.len() as f64
}

#[test]
fn coherence_falls_monotonically_as_noise_rises() {
    let fs = 20.0;
    let system = System::new(fs, 0);
    let levels = [0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0];
    let coherence: Vec<f64> = levels
        .iter()
        .map(|&noise| {
            mean_coherence(&analyse(
                &recording(fs, 6, &system, noise, 42),
                Binning::None,
            ))
        })
        .collect();
    assert!((coherence[0] - 1.0).abs() < 1e-12);
    for pair in coherence.windows(2) {
        assert!(pair[1] < pair[0], "{coherence:?}");
    }
    assert!(coherence[levels.len() - 1] < 0.5, "{coherence:?}");
}

/// Whether the gain and phase bands of `p` contain `truth`.
fn covers(p: &swayid_core::spectral::FrfPoint, truth: Complex64) -> bool {
    let (Some(gain), Some(phase)) = (p.gain_ci95, p.phase_ci95_deg) else {
        return false;
    };
    let centre = (phase[0] + phase[1]) / 2.0;
    let half = (phase[1] - phase[0]) / 2.0;
    let offset = (truth.arg().to_degrees() - centre + 180.0).rem_euclid(360.0) - 180.0;
    (gain[0]..=gain[1]).contains(&truth.norm()) && offset.abs() <= half
}

#[test]
fn confidence_bands_cover_the_true_response_in_noisy_recordings() {
    let fs = 20.0;
    let system = System::new(fs, 0);
    for binning in [Binning::None, Binning::Peterka] {
        let (mut covered, mut total) = (0usize, 0usize);
        for seed in 0..50 {
            let frf = analyse(&recording(fs, 6, &system, 0.05, 1000 + seed), binning);
            for p in &frf.frequencies {
                // A group's H estimates the power-weighted mean of its members.
                let weights: f64 = p.harmonics.iter().map(|&k| stimulus_weight(k)).sum();
                let truth = p
                    .harmonics
                    .iter()
                    .map(|&k| system.response(k as f64 * 0.05, fs) * stimulus_weight(k))
                    .sum::<Complex64>()
                    / weights;
                covered += usize::from(covers(p, truth));
                total += 1;
            }
        }
        let share = covered as f64 / total as f64;
        assert!(share >= 0.90, "{binning:?}: {covered}/{total} = {share}");
        eprintln!("{binning:?}: coverage {covered}/{total} = {share}");
        assert!(
            share < 1.0,
            "{binning:?}: bands that always cover are too wide"
        );
    }
}

/// Stimulus power of prts-80 at 20 Hz on harmonic k (the weights Peterka's
/// averaging gives the members of a group), from the generated signal.
fn stimulus_weight(k: usize) -> f64 {
    thread_local! {
        static POWER: Vec<f64> = {
            let spec = PrtsSpec::preset("prts-80").unwrap();
            let x = spec.signal(&SignalOptions::new(20.0, 2.0, 1)).unwrap().position;
            // Direct DFT: an independent route to the FFT in the library.
            (0..200).map(|k| {
                let c: Complex64 = x.iter().enumerate()
                    .map(|(n, v)| v * Complex64::from_polar(1.0, -2.0 * PI * (k * n) as f64 / 400.0))
                    .sum();
                c.norm_sqr()
            }).collect()
        };
    }
    POWER.with(|p| p[k])
}

#[test]
fn log_binning_reduces_points_and_keeps_the_lowest_harmonic() {
    let r = recording(20.0, 3, &System::new(20.0, 0), 0.01, 7);
    let frf = analyse(
        &r,
        Binning::Log {
            points_per_decade: 10.0,
        },
    );
    assert_eq!(frf.binning, "log");
    assert_eq!(frf.frequencies[0].harmonics, vec![1]);
    // Odd harmonics 1 … 199 fall in bins ceil(10 log10 k): 0 (k = 1),
    // 5 (3), 7 (5), 9 (7), then every bin from 10 (k = 9) to 23 (k = 159 …
    // 199): 4 + 14 = 18 points.
    assert_eq!(frf.frequencies.len(), 18);
    assert_eq!(frf.frequencies[6].harmonics, vec![13, 15]);
    assert_eq!(
        frf.frequencies[17].harmonics,
        (159..=199).step_by(2).collect::<Vec<_>>()
    );
}

#[test]
fn frf_serialises_to_the_canonical_shape() {
    let r = recording(20.0, 3, &System::new(20.0, 0), 0.01, 7);
    let frf = analyse(&r, Binning::Peterka);
    let value = serde_json::to_value(&frf).unwrap();
    for key in [
        "frequencies",
        "cycles_analysed",
        "even_harmonic_power_pct",
        "periodic_power",
        "remnant_power",
        "binning",
    ] {
        assert!(value.get(key).is_some(), "missing {key}");
    }
    assert_eq!(value["binning"], "peterka");
    assert_eq!(value["cycles_analysed"], 2);
    assert!(value.get("cycle_average").is_none());
    let point = &value["frequencies"][0];
    for key in [
        "f_hz",
        "re",
        "im",
        "gain",
        "phase_deg",
        "coherence",
        "gain_ci95",
        "phase_ci95_deg",
    ] {
        assert!(point.get(key).is_some(), "missing {key}");
    }
    assert_eq!(point["gain_ci95"].as_array().unwrap().len(), 2);
    assert_eq!(value["frequencies"].as_array().unwrap().len(), 11);
}

#[test]
fn a_stimulus_with_power_on_even_harmonics_is_rejected_with_the_issue_message() {
    let fs = 20.0;
    let mut r = recording(fs, 4, &System::new(fs, 0), 0.0, 0);
    // Half a period too long: the cycles no longer match the PRTS.
    r.cycle_samples = Some(600);
    let e = frequency_response(&r, &FrfOptions::default()).unwrap_err();
    let message = e.to_string();
    assert!(message.starts_with(NOT_ODD_HARMONIC_MESSAGE), "{message}");
    assert_eq!(e.field(), "stimulus");
    let SpectralError::NotOddHarmonic {
        even_power_pct,
        limit_pct,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert!(even_power_pct > 1.0);
    assert_eq!(limit_pct, 1.0);
    assert!(
        message.contains(&format!("{even_power_pct:.3} %")),
        "{message}"
    );
    assert!(message.contains("limit 1 %"), "{message}");
}

#[test]
fn analysis_option_errors_are_precise() {
    let fs = 20.0;
    let r = recording(fs, 3, &System::new(fs, 0), 0.0, 0);
    let e = frequency_response(
        &r,
        &FrfOptions {
            binning: Binning::None,
            f_max_hz: Some(0.01),
            ..FrfOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "f_max_hz");
    assert!(
        e.to_string()
            .contains("below the lowest excited harmonic 0.05 Hz"),
        "{e}"
    );
    let e = frequency_response(
        &r,
        &FrfOptions {
            binning: Binning::None,
            f_max_hz: Some(-1.0),
            ..FrfOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "f_max_hz");
    let e = frequency_response(
        &r,
        &FrfOptions {
            binning: Binning::Log {
                points_per_decade: 0.5,
            },
            f_max_hz: None,
            ..FrfOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "points_per_decade");

    let flat = {
        let mut flat = r.clone();
        flat.stimulus = Some(vec![1.0; r.response.len()].into());
        flat
    };
    let e = frequency_response(&flat, &FrfOptions::default()).unwrap_err();
    assert_eq!(e, SpectralError::StimulusWithoutPower);

    // A 10-sample square wave at 30 Hz has its harmonics at 3, 9, … Hz, all
    // above Peterka's last band.
    let square: Vec<f64> = (0..30)
        .map(|i| if i % 10 < 5 { 1.0 } else { -1.0 })
        .collect();
    let mut fast = Recording::new(30.0, square.clone(), square);
    fast.cycle_samples = Some(10);
    let e = frequency_response(
        &fast,
        &FrfOptions {
            binning: Binning::Peterka,
            f_max_hz: None,
            ..FrfOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "binning");
    assert!(frequency_response(&fast, &FrfOptions::default()).is_ok());
}

#[test]
fn f_max_limits_the_band() {
    let r = recording(20.0, 3, &System::new(20.0, 0), 0.01, 3);
    let frf = frequency_response(
        &r,
        &FrfOptions {
            binning: Binning::None,
            f_max_hz: Some(1.0),
            ..FrfOptions::default()
        },
    )
    .unwrap();
    // Odd harmonics of 0.05 Hz up to 1 Hz: 0.05, 0.15, …, 0.95.
    assert_eq!(frf.frequencies.len(), 10);
    assert!((frf.f_max_hz - 1.0).abs() < 1e-12);
}

#[test]
fn every_odd_harmonic_of_a_1_khz_prts_counts_as_excited() {
    // Position power of the PRTS falls roughly as 1/f⁴: from 0.05 Hz to
    // 500 Hz by about 1e-16, still far above rounding.
    let fs = 1000.0;
    let r = recording(fs, 2, &System::new(fs, 0), 0.0, 0);
    let frf = analyse(&r, Binning::None);
    assert_eq!(frf.frequencies.len(), 5000);
    let last = frf.frequencies.last().unwrap();
    assert_eq!(last.harmonics, vec![9999]);
    let want = System::new(fs, 0).response(last.f_hz, fs);
    // Two cycles, one skipped: the transient of 20 s has decayed to about
    // e^−38; at the weakest harmonic rounding limits the match to ~1e-8.
    assert!((last.h() - want).norm() < 1e-6 * want.norm());
}
