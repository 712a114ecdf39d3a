//! Unit tests of the fit (eqs. 4–7): recovery from noise-free model FRFs, the
//! SEM against finite differences, determinism, options and errors, VAF, and
//! the JSON contract of the report.

use super::*;
use crate::cancel::Cancel;
use crate::error::InputError;
use crate::model::ic::Ic;
use crate::model::ic_passive::IcPassive;
use crate::model::REFERENCE_BODY;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Odd harmonics of a 20 s period (prts-80) up to 2.05 Hz.
pub(super) fn prts80_frequencies() -> Vec<f64> {
    prts::odd_harmonics(20.0, 2.05)
}

/// A noise-free FRF from the model's closed form, coherence 1.
pub(super) fn synthetic(model: &dyn Model, p: &[f64], body: &Body, frequencies: &[f64]) -> FrfData {
    FrfData {
        points: frequencies
            .iter()
            .map(|&f| FrfSample {
                f_hz: f,
                h: model.frequency_response(f, p, body),
                coherence: 1.0,
            })
            .collect(),
    }
}

/// The noise-free FRF with multiplicative complex log-normal noise of
/// standard deviation `sigma` per real component, and coherence 0.5–0.9.
pub(super) fn noisy(model: &dyn Model, p: &[f64], body: &Body, sigma: f64, seed: u64) -> FrfData {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, sigma).unwrap();
    let mut data = synthetic(model, p, body, &prts80_frequencies());
    for (k, point) in data.points.iter_mut().enumerate() {
        let log_error = Complex64::new(normal.sample(&mut rng), normal.sample(&mut rng));
        point.h *= log_error.exp();
        point.coherence = 0.9 - 0.4 * k as f64 / 20.0;
    }
    data
}

const TRUTHS: [[f64; 6]; 4] = [
    [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018],
    [0.4, 1500.0, 450.0, 0.15, 40.0, 0.0008],
    [1.0, 700.0, 150.0, 0.18, 5.0, 0.0030],
    [0.6, 2500.0, 700.0, 0.06, 70.0, 0.0002],
];

#[test]
fn noise_free_fit_recovers_every_parameter() {
    let body = REFERENCE_BODY;
    for truth in TRUTHS {
        let data = synthetic(&Ic, &truth, &body, &prts80_frequencies());
        let report = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
        for (estimate, expected) in report.parameters.0.iter().zip(truth) {
            let relative = (estimate.value - expected).abs() / expected;
            assert!(
                relative < 1e-6,
                "{}: {} vs truth {expected} ({relative:e})",
                estimate.id,
                estimate.value
            );
            assert!(!estimate.at_bound && !estimate.fixed);
        }
        assert!(report.cost < 1e-20, "cost {}", report.cost);
        assert_eq!(report.frequencies_used, 21);
    }
}

#[test]
fn noise_free_passive_fit_recovers_every_parameter() {
    let body = REFERENCE_BODY;
    let truth = [0.7, 1100.0, 280.0, 0.12, 25.0, 0.0012, 300.0, 20.0];
    let data = synthetic(&IcPassive, &truth, &body, &prts80_frequencies());
    let report = fit(
        &IcPassive,
        &body,
        &data,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    for (estimate, expected) in report.parameters.0.iter().zip(truth) {
        let relative = (estimate.value - expected).abs() / expected;
        assert!(
            relative < 1e-6,
            "{}: {} vs truth {expected}",
            estimate.id,
            estimate.value
        );
    }
}

/// Eq. 4 written out, independently of `LogError`.
fn epsilon(model: &dyn Model, p: &[f64], body: &Body, data: &FrfData) -> Vec<f64> {
    data.points
        .iter()
        .map(|point| {
            let ratio = point.h / model.frequency_response(point.f_hz, p, body);
            (point.coherence / (1.0 + point.f_hz)).sqrt() * ratio.ln().norm()
        })
        .collect()
}

#[test]
fn sem_matches_finite_difference_equation_7() {
    let body = REFERENCE_BODY;
    let truth = TRUTHS[0];
    let data = noisy(&Ic, &truth, &body, 0.05, 7);
    let report = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    let p = report.values();
    let e0 = epsilon(&Ic, &p, &body, &data);
    let n = e0.len();
    let cost = e0.iter().map(|e| e * e).sum::<f64>() / n as f64;
    assert!((cost - report.cost).abs() < 1e-12 * cost);
    let mut jacobian = nalgebra::DMatrix::zeros(n, 6);
    for j in 0..6 {
        let step = 1e-6 * p[j].abs();
        let mut up = p.clone();
        up[j] += step;
        let mut down = p.clone();
        down[j] -= step;
        let (eu, ed) = (
            epsilon(&Ic, &up, &body, &data),
            epsilon(&Ic, &down, &body, &data),
        );
        for k in 0..n {
            jacobian[(k, j)] = (eu[k] - ed[k]) / (2.0 * step);
        }
    }
    let covariance = (jacobian.transpose() * &jacobian).try_inverse().unwrap() * cost;
    for (j, estimate) in report.parameters.0.iter().enumerate() {
        let expected = covariance[(j, j)].sqrt();
        let sem = estimate.sem.unwrap();
        assert!(
            (sem - expected).abs() < 1e-4 * expected,
            "{}: {sem} vs {expected}",
            estimate.id
        );
        // The noisy estimate lands near the truth, within a few SEM.
        assert!(
            (estimate.value - truth[j]).abs() < 5.0 * sem,
            "{}",
            estimate.id
        );
    }
    let correlation = report.correlation.as_ref().unwrap();
    let r01 = covariance[(0, 1)] / (covariance[(0, 0)] * covariance[(1, 1)]).sqrt();
    assert!((correlation.matrix[0][1] - r01).abs() < 1e-4);
    assert_eq!(correlation.matrix[2][2], 1.0);
}

#[test]
fn fit_is_deterministic_to_the_bit() {
    let body = REFERENCE_BODY;
    let data = noisy(&Ic, &TRUTHS[1], &body, 0.1, 3);
    let a = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    let b = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    let bits = |r: &FitReport| r.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn fixed_parameters_bounds_and_json_contract() {
    let body = REFERENCE_BODY;
    let truth = TRUTHS[0];
    let data = synthetic(&Ic, &truth, &body, &prts80_frequencies());
    let mut options = FitOptions::default();
    options.fixed.insert("Kf".into(), 0.0018);
    options.bounds.insert("Kp".into(), (950.0, 2000.0));
    let report = fit(&Ic, &body, &data, &options, &Cancel::never()).unwrap();
    let kf = report.parameter("Kf").unwrap();
    assert!(kf.fixed && kf.value == 0.0018 && kf.sem.is_none());
    // The truth Kp = 944 lies below the overridden bound: the fit stops on it.
    let kp = report.parameter("Kp").unwrap();
    assert!(kp.at_bound && kp.value == 950.0, "{kp:?}");
    let json: serde_json::Value = serde_json::to_value(&report).unwrap();
    assert_eq!(json["parameters"]["Kp"]["unit"], "N·m/rad");
    assert_eq!(json["parameters"]["Kf"]["sem"], serde_json::Value::Null);
    let keys: Vec<&String> = json["parameters"].as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 6);
    assert_eq!(
        json["correlation"]["parameters"].as_array().unwrap().len(),
        5
    );
    for key in [
        "model",
        "cost",
        "vaf_pct",
        "starts",
        "iterations",
        "evaluations",
        "termination",
        "frf_model",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    assert_eq!(json["frf_model"].as_array().unwrap().len(), 21);
}

#[test]
fn options_from_json() {
    let options: FitOptions =
        serde_json::from_str(r#"{"fixed": {"Kf": 0}, "bounds": {"Kp": [300, 3000]}, "starts": 3}"#)
            .unwrap();
    assert_eq!(options.fixed["Kf"], 0.0);
    assert_eq!(options.bounds["Kp"], (300.0, 3000.0));
    assert_eq!((options.starts, options.band_hz), (3, DEFAULT_BAND_HZ));
    assert!(serde_json::from_str::<FitOptions>(r#"{"start": 3}"#).is_err());
}

#[test]
fn bad_options_are_precise_errors() {
    let body = REFERENCE_BODY;
    let data = synthetic(&Ic, &TRUTHS[0], &body, &prts80_frequencies());
    let mut options = FitOptions::default();
    options.fixed.insert("Ki".into(), 1.0);
    let error = fit(&Ic, &body, &data, &options, &Cancel::never())
        .unwrap_err()
        .to_string();
    assert_eq!(
        error,
        "fixed: \"Ki\" is not a parameter of model ic; allowed: Wp, Kp, Kd, tau_d, tau_f, Kf"
    );
    let mut options = FitOptions::default();
    options.bounds.insert("tau_d".into(), (0.3, 0.1));
    let error = fit(&Ic, &body, &data, &options, &Cancel::never())
        .unwrap_err()
        .to_string();
    assert!(error.starts_with("bounds.tau_d: [0.3, 0.1]"), "{error}");
    let mut options = FitOptions::default();
    options.initial.insert("Wp".into(), 2.0);
    let error = fit(&Ic, &body, &data, &options, &Cancel::never())
        .unwrap_err()
        .to_string();
    assert_eq!(error, "initial.Wp: 2 is outside the bounds [0, 1.5]");
    let options = FitOptions {
        band_hz: (3.0, 4.0),
        ..FitOptions::default()
    };
    let error = fit(&Ic, &body, &data, &options, &Cancel::never())
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with("frf: 0 frequencies in the band"),
        "{error}"
    );
}

#[test]
fn vaf_of_the_exact_model_is_100_percent() {
    let body = REFERENCE_BODY;
    let truth = TRUTHS[0];
    let data = synthetic(&Ic, &truth, &body, &prts80_frequencies());
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(100.0, 0.0175, 1))
        .unwrap();
    let response = vaf::periodic_response(&signal.position, 100.0, |f| {
        Ic.frequency_response(f, &truth, &body)
    })
    .unwrap();
    let cycle = CycleAverage {
        sample_rate_hz: 100.0,
        stimulus_rad: signal.position,
        response_rad: response,
    };
    let report = fit_with_vaf(
        &Ic,
        &body,
        &data,
        &cycle,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    assert!((report.vaf_pct.unwrap() - 100.0).abs() < 1e-6);
}

/// How often a single start already reaches the best optimum of the
/// multi-start, over seeded noise-free and noisy FRFs. A study, not a check:
/// `cargo test --lib single_start_study -- --ignored --nocapture`.
#[test]
#[ignore]
fn single_start_study() {
    let body = REFERENCE_BODY;
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    // Per noise level: cases, default start at the best, single starts at the best, truth found.
    let mut tally = [[0usize; 4]; 2];
    for case in 0..60u64 {
        // Truth drawn uniformly inside the middle 80 % of the default bounds.
        let truth: Vec<f64> = Ic
            .parameters()
            .iter()
            .map(|s| {
                let (lo, hi) = s.bounds_for(&body);
                let u: f64 = rand::RngExt::random(&mut rng);
                lo + (0.1 + 0.8 * u) * (hi - lo)
            })
            .collect();
        let group = (case % 2) as usize;
        let data = if group == 0 {
            synthetic(&Ic, &truth, &body, &prts80_frequencies())
        } else {
            noisy(&Ic, &truth, &body, 0.15, case)
        };
        let best = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
        tally[group][0] += 1;
        if group == 0 && best.cost < 1e-20 {
            tally[group][3] += 1;
        }
        for start in 0..DEFAULT_STARTS {
            let mut options = FitOptions {
                starts: 1,
                ..FitOptions::default()
            };
            if start > 0 {
                // Start `start` of the default design, run alone.
                let point = &starts::halton(6, start)[start - 1];
                for (k, spec) in Ic.parameters().iter().enumerate() {
                    let (lo, hi) = spec.bounds_for(&body);
                    options
                        .initial
                        .insert(spec.id.into(), lo + point[k] * (hi - lo));
                }
            }
            let single = fit(&Ic, &body, &data, &options, &Cancel::never()).unwrap();
            // Costs below 1e-20 are the rounding floor of a noise-free fit: one optimum.
            if single.cost <= best.cost * (1.0 + 1e-6) + 1e-20 {
                tally[group][2] += 1;
                if start == 0 {
                    tally[group][1] += 1;
                }
            }
        }
    }
    for (name, t) in ["noise-free", "noisy σ = 0.15"].iter().zip(tally) {
        println!(
            "{name}: {} FRFs; default start reaches the multi-start optimum in {}; a single start (any of {DEFAULT_STARTS}) in {:.1} %; truth found (noise-free) {}",
            t[0],
            t[1],
            100.0 * t[2] as f64 / (t[0] * DEFAULT_STARTS) as f64,
            t[3]
        );
    }
}

/// Calibration of eq. 7's SEM on FRF-level noise for which eq. 7's
/// assumption holds (weighted complex log errors independent with equal
/// variance): the share of estimates within ±1, 2, 3 SEM of the truth.
/// A study, not a check: `cargo test --lib sem_calibration_study -- --ignored --nocapture`.
#[test]
#[ignore]
fn sem_calibration_study() {
    let body = REFERENCE_BODY;
    let truth = TRUTHS[0];
    let frequencies = prts80_frequencies();
    let trials = 100;
    let mut within = [[0usize; 3]; 6];
    let (mut squared_error, mut sem_sum, mut real_sem_sum) =
        ([0.0f64; 6], [0.0f64; 6], [0.0f64; 6]);
    for trial in 0..trials {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + trial);
        let mut data = synthetic(&Ic, &truth, &body, &frequencies);
        for (k, point) in data.points.iter_mut().enumerate() {
            point.coherence = 0.9 - 0.4 * k as f64 / 20.0;
            let sigma = 0.03 / (point.coherence / (1.0 + point.f_hz)).sqrt();
            let normal = Normal::new(0.0, sigma).unwrap();
            point.h *= Complex64::new(normal.sample(&mut rng), normal.sample(&mut rng)).exp();
        }
        let report = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
        // For comparison: the report's sem_residual (the 2N real residuals' covariance).
        for (j, estimate) in report.parameters.0.iter().enumerate() {
            real_sem_sum[j] += estimate.sem_residual.unwrap();
        }
        for (j, estimate) in report.parameters.0.iter().enumerate() {
            let z = (estimate.value - truth[j]).abs() / estimate.sem.unwrap();
            squared_error[j] += (estimate.value - truth[j]).powi(2);
            sem_sum[j] += estimate.sem.unwrap();
            for (m, limit) in [1.0, 2.0, 3.0].iter().enumerate() {
                if z <= *limit {
                    within[j][m] += 1;
                }
            }
        }
    }
    for (j, spec) in Ic.parameters().iter().enumerate() {
        let spread = (squared_error[j] / trials as f64).sqrt();
        let mean_sem = sem_sum[j] / trials as f64;
        println!(
            "{:>6}: within ±1 SEM {:>3} %, ±2 SEM {:>3} %, ±3 SEM {:>3} %; RMS error / mean SEM = {:.2}; RMS error / mean real-residual SEM = {:.2}",
            spec.id, within[j][0], within[j][1], within[j][2], spread / mean_sem, spread / (real_sem_sum[j] / trials as f64)
        );
    }
}

/// Every number in `value`, recursively; panics on anything but numbers,
/// strings, bools, nulls, arrays and objects (there is nothing else).
fn numbers(value: &serde_json::Value, out: &mut Vec<f64>) {
    match value {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| numbers(v, out)),
        serde_json::Value::Object(map) => map.values().for_each(|v| numbers(v, out)),
        _ => {}
    }
}

/// Fixed parameters, an unidentifiable one (Kf = 0 leaves H independent of
/// tau_f, so JᵀJ is singular) and an all-fixed fit: the report's JSON has no
/// NaN or infinity (serde_json would write them as null, so nulls are
/// checked to sit only where the contract allows them), and a null SEM
/// always comes with its reason.
#[test]
fn report_json_never_holds_nan_or_infinity() {
    let body = REFERENCE_BODY;
    let data = noisy(&Ic, &TRUTHS[0], &body, 0.05, 5);
    let mut unidentifiable = FitOptions::default();
    unidentifiable.fixed.insert("Kf".into(), 0.0);
    let mut all_fixed = FitOptions::default();
    for (spec, v) in Ic.parameters().iter().zip(TRUTHS[0]) {
        all_fixed.fixed.insert(spec.id.into(), v);
    }
    let mut one_fixed = FitOptions::default();
    one_fixed.fixed.insert("tau_d".into(), 0.1);
    let nullable = [
        "sem",
        "rel_sem",
        "sem_residual",
        "rel_sem_residual",
        "correlation",
        "sem_note",
        "sem_residual_note",
        "stability_note",
        "vaf_pct",
        "vaf_measured_pct",
    ];
    for (name, options) in [
        ("Kf fixed at 0", &unidentifiable),
        ("all fixed", &all_fixed),
        ("tau_d fixed", &one_fixed),
    ] {
        let report = fit(&Ic, &body, &data, options, &Cancel::never()).unwrap();
        let text = serde_json::to_string(&report).unwrap();
        assert!(!text.contains("NaN") && !text.contains("inf"), "{name}");
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut all = Vec::new();
        numbers(&json, &mut all);
        assert!(all.iter().all(|v| v.is_finite()), "{name}");
        let check_nulls = |map: &serde_json::Map<String, serde_json::Value>| {
            for (key, v) in map {
                assert!(
                    !v.is_null() || nullable.contains(&key.as_str()),
                    "{name}: {key} is null"
                );
            }
        };
        check_nulls(json.as_object().unwrap());
        for p in json["parameters"].as_object().unwrap().values() {
            check_nulls(p.as_object().unwrap());
        }
        for (sem, note) in [("sem", "sem_note"), ("sem_residual", "sem_residual_note")] {
            let free_null = report
                .parameters
                .0
                .iter()
                .any(|p| !p.fixed && json["parameters"][p.id.as_str()][sem].is_null());
            assert!(
                !free_null || json[note].is_string(),
                "{name}: {sem} null without reason"
            );
        }
    }
    let report = fit(&Ic, &body, &data, &unidentifiable, &Cancel::never()).unwrap();
    for note in [&report.sem_note, &report.sem_residual_note] {
        assert_eq!(
            note.as_deref(),
            Some("the error does not depend on tau_f at the optimum (zero Jacobian column): not identifiable, no SEM; the other parameters' SEMs are computed without it")
        );
    }
    assert!(report.parameter("tau_f").unwrap().sem.is_none());
    // The identifiable parameters keep their SEM, and it equals the SEM of a
    // fit with τF fixed as well (the same problem without the dead column).
    let mut both_fixed = unidentifiable.clone();
    both_fixed
        .fixed
        .insert("tau_f".into(), report.parameter("tau_f").unwrap().value);
    let reference = fit(&Ic, &body, &data, &both_fixed, &Cancel::never()).unwrap();
    assert!(reference.sem_note.is_none());
    for id in ["Wp", "Kp", "Kd", "tau_d"] {
        let (a, b) = (
            report.parameter(id).unwrap(),
            reference.parameter(id).unwrap(),
        );
        for (x, y) in [(a.sem, b.sem), (a.sem_residual, b.sem_residual)] {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!((x - y).abs() <= 1e-9 * y, "{id}: {x} vs {y}");
        }
    }
    assert_eq!(
        report.correlation.as_ref().unwrap().parameters,
        vec!["Wp", "Kp", "Kd", "tau_d"]
    );
    let report = fit(&Ic, &body, &data, &one_fixed, &Cancel::never()).unwrap();
    assert!(report.sem_note.is_none() && report.parameter("Kp").unwrap().sem_residual.is_some());
    assert!(report.parameter("tau_d").unwrap().sem_residual.is_none());
}

/// Eq. 4's complex weighted log error written out, as the 2N real residuals.
fn real_residuals(model: &dyn Model, p: &[f64], body: &Body, data: &FrfData) -> Vec<f64> {
    data.points
        .iter()
        .flat_map(|point| {
            let r = (point.coherence / (1.0 + point.f_hz)).sqrt()
                * (point.h / model.frequency_response(point.f_hz, p, body)).ln();
            [r.re, r.im]
        })
        .collect()
}

/// sem_residual is σ̂²(JᵣᵀJᵣ)⁻¹ with σ̂² = SSE/(2N − n), Jᵣ here by central
/// differences of the residuals written out independently.
#[test]
fn sem_residual_matches_finite_difference_gauss_newton() {
    let body = REFERENCE_BODY;
    let data = noisy(&Ic, &TRUTHS[0], &body, 0.05, 9);
    let report = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    let p = report.values();
    let r0 = real_residuals(&Ic, &p, &body, &data);
    let rows = r0.len();
    let mut jacobian = nalgebra::DMatrix::zeros(rows, 6);
    for j in 0..6 {
        let step = 1e-6 * p[j].abs();
        let (mut up, mut down) = (p.clone(), p.clone());
        up[j] += step;
        down[j] -= step;
        let (ru, rd) = (
            real_residuals(&Ic, &up, &body, &data),
            real_residuals(&Ic, &down, &body, &data),
        );
        for k in 0..rows {
            jacobian[(k, j)] = (ru[k] - rd[k]) / (2.0 * step);
        }
    }
    let sigma2 = r0.iter().map(|v| v * v).sum::<f64>() / (rows - 6) as f64;
    let covariance = (jacobian.transpose() * &jacobian).try_inverse().unwrap() * sigma2;
    for (j, estimate) in report.parameters.0.iter().enumerate() {
        let expected = covariance[(j, j)].sqrt();
        let got = estimate.sem_residual.unwrap();
        assert!(
            (got - expected).abs() < 1e-4 * expected,
            "{}: {got} vs {expected}",
            estimate.id
        );
        assert!((estimate.rel_sem_residual.unwrap() - got / estimate.value).abs() < 1e-15);
    }
}

#[test]
fn a_report_reads_back_from_its_json_bit_for_bit() {
    let body = REFERENCE_BODY;
    let data = synthetic(&Ic, &TRUTHS[0], &body, &prts80_frequencies());
    let mut options = FitOptions::default();
    options.fixed.insert("Kf".into(), 0.0018);
    options.starts = 2;
    let report = fit(&Ic, &body, &data, &options, &Cancel::never()).unwrap();
    let json = serde_json::to_string(&report).unwrap();
    let back: FitReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back, report);
    assert_eq!(back.parameter("Kp").unwrap().unit, "N·m/rad");
    let ids: Vec<&str> = back.parameters.0.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids, ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"]);
}

/// A noisy fit whose Kf ends on its lower bound 0 leaves τF without effect
/// (dropped from the SEMs): every at_bound flag still describes its own
/// parameter, checked against the reported value and bounds.
#[test]
fn at_bound_flags_match_values_when_a_parameter_is_unidentifiable() {
    let body = REFERENCE_BODY;
    let truth = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0];
    let data = noisy(&Ic, &truth, &body, 0.05, 4);
    let report = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    // This seed leaves both on a bound: Kf on 0, τF on its upper 100 s.
    let (kf, tau_f) = (
        report.parameter("Kf").unwrap(),
        report.parameter("tau_f").unwrap(),
    );
    assert_eq!((kf.value, tau_f.value), (0.0, 100.0));
    assert!(tau_f.sem.is_none() && kf.sem.is_some());
    assert!(kf.at_bound && tau_f.at_bound, "{kf:?} {tau_f:?}");
    for p in &report.parameters.0 {
        let span = p.upper - p.lower;
        let on_bound = p.value <= p.lower + 1e-9 * span || p.value >= p.upper - 1e-9 * span;
        assert_eq!(p.at_bound, on_bound && !p.fixed, "{}: {p:?}", p.id);
    }
}

/// The work a fit may ask for is bounded before anything is allocated, and
/// fixed values stay inside their domain and bounds.
#[test]
fn work_limits_and_fixed_values_are_refused_precisely() {
    let body = REFERENCE_BODY;
    let data = synthetic(&Ic, &TRUTHS[0], &body, &prts80_frequencies());
    let error = |options: &FitOptions| {
        let e = fit(&Ic, &body, &data, options, &Cancel::never()).unwrap_err();
        (e.field().into_owned(), e.to_string())
    };
    for starts in [0, MAX_STARTS + 1, usize::MAX] {
        let options = FitOptions {
            starts,
            ..FitOptions::default()
        };
        assert_eq!(
            error(&options),
            (
                "starts".into(),
                format!("starts: {starts}; allowed: 1 to 1000 starts")
            )
        );
    }
    for max_iterations in [0, MAX_ITERATIONS + 1, u64::MAX] {
        let options = FitOptions {
            max_iterations,
            ..FitOptions::default()
        };
        assert_eq!(
            error(&options),
            (
                "max_iterations".into(),
                format!(
                    "max_iterations: {max_iterations}; allowed: 1 to 10000 iterations per start"
                )
            )
        );
    }
    let fixed = |id: &str, v: f64| {
        let mut options = FitOptions::default();
        options.fixed.insert(id.into(), v);
        error(&options)
    };
    assert_eq!(
        fixed("tau_d", 0.0),
        (
            "fixed.tau_d".into(),
            "fixed.tau_d: 0 s; tau_d must be > 0".into()
        )
    );
    assert_eq!(fixed("Kf", -1e-3).0, "fixed.Kf",);
    // Kp's default bounds are 0.5–5 mgh (mgh = 610.6725 N·m/rad here).
    let (field, message) = fixed("Kp", 1e6);
    assert_eq!(field, "fixed.Kp");
    assert!(message.contains("outside the bounds [305.33"), "{message}");
    let mut options = FitOptions::default();
    options.bounds.insert("tau_d".into(), (-0.1, 0.2));
    assert_eq!(error(&options).0, "bounds.tau_d");
}

/// A cancelled fit stops with its own error, not a result.
#[test]
fn a_cancelled_fit_says_so() {
    let body = REFERENCE_BODY;
    let data = synthetic(&Ic, &TRUTHS[0], &body, &prts80_frequencies());
    let cancel = Cancel::new();
    cancel.cancel();
    let e = fit(&Ic, &body, &data, &FitOptions::default(), &cancel).unwrap_err();
    assert!(e.is_cancelled(), "{e}");
    assert_eq!(e.field(), "fit");
}

/// An FRF of an unstable loop (Kp = 400 N·m/rad below mgh = 610.7 with no
/// force feedback: J s² + Kd s + Kp − mgh has one positive real root): by
/// default the report holds a stable optimum or says there is none (VAF
/// null with its reason); with allow_unstable the exact, unstable truth
/// comes back with its VAF.
#[test]
fn the_reported_optimum_is_stable_unless_allowed_otherwise() {
    use crate::simulate::{unstable_roots, LoopParameters};
    let body = REFERENCE_BODY;
    let truth = [0.8, 400.0, 314.0, 0.097, 17.4, 0.0];
    let data = synthetic(&Ic, &truth, &body, &prts80_frequencies());
    let signal = prts::PrtsSpec::preset("prts-80")
        .unwrap()
        .signal(&prts::SignalOptions::new(100.0, 0.0175, 1))
        .unwrap();
    let response = vaf::periodic_response(&signal.position, 100.0, |f| {
        Ic.frequency_response(f, &truth, &body)
    })
    .unwrap();
    let cycle = CycleAverage {
        sample_rate_hz: 100.0,
        stimulus_rad: signal.position,
        response_rad: response,
    };
    let roots = |report: &FitReport| {
        unstable_roots(
            &LoopParameters::from_model(&Ic, &report.values()).unwrap(),
            &body,
        )
        .unwrap()
    };
    let allowed = FitOptions {
        allow_unstable: true,
        ..FitOptions::default()
    };
    let report = fit_with_vaf(&Ic, &body, &data, &cycle, &allowed, &Cancel::never()).unwrap();
    assert!((report.parameter("Kp").unwrap().value - 400.0).abs() < 1e-6);
    assert_eq!(roots(&report), 1);
    assert!(!report.stable && report.stability_note.is_some());
    let unstable: Vec<_> = report
        .warnings
        .iter()
        .filter(|w| w.code.as_str() == "unstable_optimum")
        .collect();
    assert_eq!(unstable.len(), 1, "{:?}", report.warnings);
    assert_eq!(unstable[0].severity, crate::quality::Severity::Warning);
    assert!((report.vaf_pct.unwrap() - 100.0).abs() < 1e-6);
    assert!((report.vaf_measured_pct.unwrap() - 100.0).abs() < 1e-6);

    let report = fit_with_vaf(
        &Ic,
        &body,
        &data,
        &cycle,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    assert_eq!(report.stable, roots(&report) == 0, "{report:?}");
    let flagged = report
        .warnings
        .iter()
        .any(|w| w.code.as_str() == "unstable_optimum");
    assert_eq!(flagged, !report.stable);
    if report.stable {
        assert!(report.vaf_pct.is_some() && report.stability_note.is_none());
    } else {
        assert_eq!((report.vaf_pct, report.vaf_measured_pct), (None, None));
        assert!(report
            .vaf_note
            .as_deref()
            .unwrap()
            .starts_with("no start reached a stable optimum"));
    }
}

/// Each refused input comes back as a variant carrying the values at fault,
/// naming its field, with the message the caller reads (written out here by
/// hand).
#[test]
fn refused_inputs_carry_their_values() {
    use crate::error::ErrorKind;
    let body = REFERENCE_BODY;
    let good = synthetic(&Ic, &TRUTHS[0], &body, &prts80_frequencies());
    let refuse = |data: &FrfData, options: &FitOptions| {
        let e = fit(&Ic, &body, data, options, &Cancel::never()).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Invalid, "{e}");
        (e.field().into_owned(), e.to_string(), e)
    };
    let band = |low: f64, high: f64| FitOptions {
        band_hz: (low, high),
        ..FitOptions::default()
    };

    let (field, message, e) = refuse(&good, &band(2.0, 1.0));
    assert_eq!(field, "band_hz");
    assert_eq!(message, "band_hz: [2, 1] must satisfy 0 ≤ low < high");
    assert_eq!(
        e,
        FitError::BandInvalid {
            low_hz: 2.0,
            high_hz: 1.0
        }
    );

    // prts-80's odd harmonics are 0.05 Hz apart from 0.05 Hz: 0.05 and
    // 0.15 Hz fall in [0, 0.2] Hz, fewer than Ic's 6 free parameters.
    let (field, message, e) = refuse(&good, &band(0.0, 0.2));
    assert_eq!(field, "frf");
    assert_eq!(
        message,
        "frf: 2 frequencies in the band [0, 0.2] Hz; at least 6 are needed for 6 free parameters"
    );
    assert_eq!(
        e,
        FitError::BandTooFewFrequencies {
            low_hz: 0.0,
            high_hz: 0.2,
            found: 2,
            needed: 6,
            free: 6
        }
    );

    let defaults = FitOptions::default();
    let mut bad = good.clone();
    bad.points[3].f_hz = -1.0;
    let (field, message, e) = refuse(&bad, &defaults);
    assert_eq!(field, "frf[3].f_hz");
    assert_eq!(message, "frf[3].f_hz: -1 is not a positive frequency");
    assert_eq!(
        e,
        FitError::FrfFrequency {
            index: 3,
            f_hz: -1.0
        }
    );
    let mut bad = good.clone();
    bad.points[4].h = Complex64::new(0.0, 0.0);
    let (field, message, e) = refuse(&bad, &defaults);
    assert_eq!(field, "frf[4].h");
    assert_eq!(
        message,
        "frf[4].h: must be finite and non-zero (its logarithm is fitted)"
    );
    assert_eq!(e, FitError::FrfResponse { index: 4 });
    let mut bad = good.clone();
    bad.points[5].coherence = 1.5;
    let (field, message, e) = refuse(&bad, &defaults);
    assert_eq!(field, "frf[5].coherence");
    assert_eq!(message, "frf[5].coherence: 1.5 is outside [0, 1]");
    assert_eq!(
        e,
        FitError::FrfCoherence {
            index: 5,
            coherence: 1.5
        }
    );
    let mut bad = good.clone();
    for p in &mut bad.points {
        p.coherence = 0.0;
    }
    let (field, message, e) = refuse(&bad, &defaults);
    assert_eq!(field, "frf");
    assert_eq!(
        message,
        "frf: every coherence in the band is 0, so every residual has zero weight"
    );
    assert_eq!(e, FitError::ZeroWeights);

    let mut options = FitOptions::default();
    options.bounds.insert("tau_d".into(), (0.3, 0.1));
    let (field, message, e) = refuse(&good, &options);
    assert_eq!(field, "bounds.tau_d");
    assert_eq!(
        message,
        "bounds.tau_d: [0.3, 0.1] must be finite with lower < upper"
    );
    assert_eq!(
        e,
        FitError::BoundsNotOrdered {
            id: "tau_d",
            lower: 0.3,
            upper: 0.1
        }
    );
    let mut options = FitOptions::default();
    options.bounds.insert("Kp".into(), (-10.0, 100.0));
    let (field, message, e) = refuse(&good, &options);
    assert_eq!(field, "bounds.Kp");
    assert_eq!(message, "bounds.Kp: -10 N·m/rad; Kp must be > 0");
    assert_eq!(
        e,
        FitError::OutsideDomain {
            field: "bounds",
            id: "Kp",
            value: -10.0,
            unit: "N·m/rad",
            rule: "> 0"
        }
    );
    let mut options = FitOptions::default();
    options.initial.insert("Wp".into(), 2.0);
    let (field, _, e) = refuse(&good, &options);
    assert_eq!(field, "initial.Wp");
    assert_eq!(
        e,
        FitError::InitialOutOfBounds {
            id: "Wp",
            value: 2.0,
            lower: 0.0,
            upper: 1.5
        }
    );
    let mut options = FitOptions::default();
    options.fixed.insert("Kd".into(), f64::NAN);
    let (field, message, _) = refuse(&good, &options);
    assert_eq!(field, "fixed.Kd");
    assert_eq!(message, "fixed.Kd: NaN is not a finite number");
    let mut options = FitOptions::default();
    options.bounds.insert("Kd".into(), (100.0, 500.0));
    options.fixed.insert("Kd".into(), 600.0);
    let (field, message, e) = refuse(&good, &options);
    assert_eq!(field, "fixed.Kd");
    assert_eq!(
        message,
        "fixed.Kd: 600 is outside the bounds [100, 500] N·m·s/rad"
    );
    assert_eq!(
        e,
        FitError::FixedOutOfBounds {
            id: "Kd",
            value: 600.0,
            lower: 100.0,
            upper: 500.0,
            unit: "N·m·s/rad"
        }
    );
}

/// The solver's own failures name the fit as a whole, with fixed messages.
#[test]
fn solver_failures_name_the_fit() {
    for (e, message) in [
        (FitError::NoResult, "fit: no result"),
        (
            FitError::NotFiniteAtAnyStart,
            "fit: the log error is not finite at any start",
        ),
        (
            FitError::NotFiniteAtOptimum,
            "fit: the log error is not finite at the optimum",
        ),
    ] {
        assert_eq!(
            (e.field().into_owned(), e.to_string()),
            ("fit".into(), message.into())
        );
    }
    let e = FitError::CycleLengths {
        stimulus: 2000,
        response: 1999,
    };
    assert_eq!(e.field(), "cycle");
    assert_eq!(
        e.to_string(),
        "cycle: stimulus has 2000 samples and response 1999; they must be equal"
    );
}

/// The IC model on the VAF's harmonic grid (one division, the delay by
/// rotation) against eq. 3 point by point, over 10 000 harmonics of a 20 s
/// period at 1 kHz and parameters from across the bounds.
#[test]
fn ic_on_the_harmonic_grid_equals_eq_3_point_by_point() {
    use crate::model::Model;
    let body = crate::model::REFERENCE_BODY;
    let defaults: Vec<f64> = Ic
        .parameters()
        .iter()
        .map(|s| s.initial_for(&body))
        .collect();
    let mut long_delay = defaults.clone();
    long_delay[3] = 0.4;
    long_delay[5] = 0.0;
    for p in [defaults, long_delay] {
        let (fs, n) = (1000.0, 20_000);
        let grid = Ic.harmonic_responses(fs, n, n / 2, &p, &body);
        assert_eq!(grid.len(), 10_000);
        let mut worst: f64 = 0.0;
        for (k, h) in grid.iter().enumerate() {
            let exact = Ic.frequency_response((k + 1) as f64 * fs / n as f64, &p, &body);
            // Both are eq. 3 rounded differently; where |H| is small the
            // point-by-point form's 1 − FF·Q + BD·Q loses a few digits, so
            // the two agree to ~1e-13 (seen: up to 4.1e-13), not to 1 ulp.
            let relative = (h - exact).norm() / exact.norm();
            assert!(relative <= 1e-12, "harmonic {}: {h} vs {exact}", k + 1);
            worst = worst.max(relative);
        }
        eprintln!("largest relative difference {worst:e}");
    }
}

/// The VAFs of a fit to a simulated 1 kHz recording against today's
/// evaluation, done here independently of the fit's: the time-domain
/// periodic response (inverse FFT of H·X with H point by point) and eq. 6
/// over the samples. They may differ by rounding only (≤ 1e-12 relative).
#[test]
fn vaf_at_1_khz_equals_the_time_domain_evaluation() {
    use crate::anthropometrics::{BodySize, Subject};
    use crate::app::simulation::SimulationRequest;
    use crate::model::Model;
    let mut request = SimulationRequest::new(Subject::Size(BodySize {
        mass_kg: 75.0,
        height_m: 1.8,
    }));
    request.sample_rate_hz = 1000.0;
    request.cycles = 2;
    request.noise_torque_rms_nm = 2.0;
    request.seed = 7;
    let recording = request.run(&Cancel::never()).unwrap().recording;
    let frf = crate::spectral::frequency_response(&recording, &Default::default()).unwrap();
    let body = recording.subject.as_ref().unwrap().body().unwrap();
    let report = fit_with_vaf(
        &Ic,
        &body,
        &FrfData::from_frf(&frf),
        &frf.cycle_average,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    let p: Vec<f64> = report.parameters.0.iter().map(|e| e.value).collect();
    let cycle = &frf.cycle_average;
    assert_eq!(cycle.stimulus_rad.len(), 20_000);
    let estimated = vaf::periodic_response(&cycle.stimulus_rad, 1000.0, |f| {
        Ic.frequency_response(f, &p, &body)
    })
    .unwrap();
    let eq6 = vaf::variance_accounted_for(&cycle.response_rad, &estimated).unwrap();
    let measured = vaf::variance_accounted_for_measured(&cycle.response_rad, &estimated).unwrap();
    let (vaf_pct, vaf_measured_pct) = (report.vaf_pct.unwrap(), report.vaf_measured_pct.unwrap());
    eprintln!(
        "VAF {vaf_pct} vs {eq6} ({:e} relative), measured {vaf_measured_pct} vs {measured} ({:e})",
        (vaf_pct - eq6).abs() / eq6,
        (vaf_measured_pct - measured).abs() / measured
    );
    assert!(
        (vaf_pct - eq6).abs() <= 1e-12 * eq6.abs(),
        "{vaf_pct} vs {eq6}"
    );
    assert!(
        (vaf_measured_pct - measured).abs() <= 1e-12 * measured.abs(),
        "{vaf_measured_pct} vs {measured}"
    );
    // A fit worth the name, so that the comparison is not of two zeros.
    assert!(eq6 > 50.0, "{eq6}");
}
