//! The model families against an independent computation and against their
//! own fit: every family's H(f) equals scipy.signal's frequency response of
//! the same transfer function (core/tests/data/model_families_reference.json,
//! written by bench/reference/model_families.py) within 1e-10 relative on
//! 200 frequencies, and every family's default parameters come back from a
//! noise-free FRF to 1e-6 when the fit starts elsewhere.

use num_complex::Complex64;
use std::collections::BTreeMap;
use swayid_core::anthropometrics::Body;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{fit, fit_outputs, FitOptions, FrfData, FrfSample};
use swayid_core::model::{model_by_name, Model, REFERENCE_BODY};

#[derive(serde::Deserialize)]
struct Reference {
    subject: ReferenceSubject,
    f_hz: Vec<f64>,
    cases: Vec<Case>,
}

#[derive(serde::Deserialize)]
#[allow(non_snake_case)]
struct ReferenceSubject {
    m_kg: f64,
    h_m: f64,
    J_kgm2: f64,
}

#[derive(serde::Deserialize)]
struct Case {
    model: String,
    output: String,
    parameters: BTreeMap<String, f64>,
    re: Vec<f64>,
    im: Vec<f64>,
}

/// The parameter vector of `model` from a map by identifier (every one given).
fn vector(model: &dyn Model, values: &BTreeMap<String, f64>) -> Vec<f64> {
    assert_eq!(values.len(), model.parameters().len(), "{}", model.name());
    model
        .parameters()
        .iter()
        .map(|spec| values[spec.id])
        .collect()
}

#[test]
fn every_family_matches_scipy_within_1e_10() {
    let text = include_str!("data/model_families_reference.json");
    let reference: Reference = serde_json::from_str(text).unwrap();
    let body = Body {
        m_kg: reference.subject.m_kg,
        h_m: reference.subject.h_m,
        j_kgm2: reference.subject.J_kgm2,
    };
    assert_eq!(reference.f_hz.len(), 200);
    let mut covered = Vec::new();
    for case in &reference.cases {
        let model = model_by_name(&case.model).unwrap();
        let output = model
            .outputs()
            .iter()
            .position(|o| o.id == case.output)
            .unwrap();
        let p = vector(model, &case.parameters);
        let mut worst: f64 = 0.0;
        for (k, &f) in reference.f_hz.iter().enumerate() {
            let expected = Complex64::new(case.re[k], case.im[k]);
            let h = model.output_response(output, f, &p, &body);
            let relative = (h - expected).norm() / expected.norm();
            assert!(
                relative <= 1e-10,
                "{} {} at {f} Hz: {h} vs scipy {expected} ({relative:e})",
                case.model,
                case.output
            );
            worst = worst.max(relative);
        }
        eprintln!(
            "{} {}: worst relative difference {worst:e}",
            case.model, case.output
        );
        covered.push(case.model.as_str());
    }
    for name in ["ic-pid", "ic-activation", "ic-dual", "impedance"] {
        assert!(covered.contains(&name), "{name} has no reference case");
    }
}

fn odd_harmonics() -> Vec<f64> {
    // The seed paper's prts-80: 20 s period, odd harmonics up to 2.05 Hz.
    (0..21).map(|k| (2 * k + 1) as f64 / 20.0).collect()
}

fn noise_free(model: &dyn Model, output: usize, p: &[f64], body: &Body) -> FrfData {
    FrfData {
        points: odd_harmonics()
            .into_iter()
            .map(|f| FrfSample {
                f_hz: f,
                h: model.output_response(output, f, p, body),
                coherence: 1.0,
            })
            .collect(),
    }
}

/// The defaults for `body`, and a first start 20 % away from each (a
/// default of 0 starts a fifth of the way into its bounds).
fn defaults_and_elsewhere(model: &dyn Model, body: &Body) -> (Vec<f64>, FitOptions) {
    let truth: Vec<f64> = model
        .parameters()
        .iter()
        .map(|s| s.initial_for(body))
        .collect();
    let mut options = FitOptions::default();
    for (spec, &value) in model.parameters().iter().zip(&truth) {
        let (lower, upper) = spec.bounds_for(body);
        let start = if value == 0.0 {
            0.8 * lower + 0.2 * upper
        } else {
            (1.2 * value).min(upper)
        };
        options.initial.insert(spec.id.to_owned(), start);
    }
    (truth, options)
}

fn assert_recovered(name: &str, report: &swayid_core::fit::FitReport, truth: &[f64]) {
    for (estimate, &expected) in report.parameters.0.iter().zip(truth) {
        let error = (estimate.value - expected).abs();
        assert!(
            error <= 1e-6 * expected.abs().max(1.0),
            "{name} {}: {} vs default {expected} ({error:e})",
            estimate.id,
            estimate.value
        );
    }
    assert!(report.stable, "{name}: {:?}", report.stability_note);
    assert!(report.cost < 1e-20, "{name}: cost {}", report.cost);
}

#[test]
fn every_family_recovers_its_defaults_from_a_noise_free_frf() {
    let body = REFERENCE_BODY;
    for name in ["ic-pid", "ic-activation", "impedance"] {
        let model = model_by_name(name).unwrap();
        let (truth, options) = defaults_and_elsewhere(model, &body);
        let data = noise_free(model, 0, &truth, &body);
        let report = fit(model, &body, &data, &options, &Cancel::never()).unwrap();
        assert_recovered(name, &report, &truth);
        assert_eq!(report.model, name);
    }
    // ic-dual: both FRFs at once; each weight from its own.
    let model = model_by_name("ic-dual").unwrap();
    let (truth, options) = defaults_and_elsewhere(model, &body);
    let frfs = [
        noise_free(model, 0, &truth, &body),
        noise_free(model, 1, &truth, &body),
    ];
    let report = fit_outputs(model, &body, &frfs, &options, &Cancel::never()).unwrap();
    assert_recovered("ic-dual", &report.fit, &truth);
    assert_eq!(report.fit.frequencies_used, 42);
    assert_eq!(report.outputs.len(), 2);
    assert_eq!(report.outputs[1].id, "visual");
    assert_eq!(report.outputs[1].frequencies_used, 21);
    // The visual model FRF is Wv·G: Wv/Wp times the surface one.
    let (s, v) = (
        &report.outputs[0].frf_model[4],
        &report.outputs[1].frf_model[4],
    );
    let ratio = Complex64::new(v.re, v.im) / Complex64::new(s.re, s.im);
    assert!((ratio - Complex64::new(0.2 / 0.8, 0.0)).norm() < 1e-6);
}

#[test]
fn a_two_output_family_refuses_one_frf_and_a_wrong_count() {
    let body = REFERENCE_BODY;
    let model = model_by_name("ic-dual").unwrap();
    let (truth, options) = defaults_and_elsewhere(model, &body);
    let surface = noise_free(model, 0, &truth, &body);
    let e = fit(model, &body, &surface, &options, &Cancel::never()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "model: ic-dual predicts 2 FRFs at once (surface, visual) and one was given: it needs one FRF per stimulus, fitted together (fit_outputs in the core API)"
    );
    let e = fit_outputs(
        model,
        &body,
        std::slice::from_ref(&surface),
        &options,
        &Cancel::never(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "frfs: 1 FRFs given; model ic-dual predicts 2 (surface, visual), one FRF each in that order"
    );
    let mut bad = surface.clone();
    bad.points[3].coherence = 1.5;
    let e = fit_outputs(model, &body, &[surface, bad], &options, &Cancel::never()).unwrap_err();
    assert_eq!(
        swayid_core::error::InputError::field(&e),
        "frfs.visual[3].coherence"
    );
    assert_eq!(
        e.to_string(),
        "frfs.visual[3].coherence: 1.5 is outside [0, 1]"
    );
}

/// prts-80 at 100 Hz, six cycles, 2 N·m peak to peak: a torque stimulus.
fn torque_prts() -> (Vec<f64>, usize) {
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(100.0, 2.0, 6))
        .unwrap();
    (signal.position, signal.cycle_samples)
}

fn torque_recording(response_deg: Vec<f64>) -> swayid_core::recording::Recording {
    let (torque, cycle) = torque_prts();
    let mut text = serde_json::json!({
        "sample_rate_hz": 100.0,
        "stimulus": torque,
        "response": response_deg,
        "unit": "deg",
        "stimulus_kind": "torque",
        "cycle_samples": cycle,
        "subject": {"mass_kg": 75.0, "height_m": 1.8},
    })
    .to_string();
    text.push('\n');
    swayid_core::recording::Recording::from_json_str(&text).unwrap()
}

/// A response of c degrees per N·m, in phase: the FRF is c·π/180 rad/(N·m)
/// at every point (the degrees go to radians; the torque is not converted),
/// and the FRF document says its unit.
#[test]
fn a_torque_stimulus_gives_an_frf_in_rad_per_newton_metre() {
    use swayid_core::spectral::{frequency_response, FrfOptions};
    let (torque, _) = torque_prts();
    let c = 0.3;
    let recording = torque_recording(torque.iter().map(|t| c * t).collect());
    let frf = frequency_response(&recording, &FrfOptions::default()).unwrap();
    let expected = c * std::f64::consts::PI / 180.0;
    for point in &frf.frequencies {
        assert!(
            (point.re - expected).abs() < 1e-9 * expected,
            "{}",
            point.re
        );
        assert!(point.im.abs() < 1e-9 * expected);
    }
    let document = serde_json::to_value(&frf).unwrap();
    assert_eq!(document["unit"], "rad/(N·m)");
    assert_eq!(document["stimulus_kind"], "torque");
    assert_eq!(document["power_unit"], "rad^2");
    // The recording keeps its kind when written out and read back.
    let written = serde_json::to_value(&recording).unwrap();
    assert_eq!(written["stimulus_kind"], "torque");
    // An angle recording's documents do not mention it.
    let mut angle = recording.clone();
    angle.stimulus_kind = swayid_core::units::StimulusKind::Angle;
    let frf = frequency_response(&angle, &FrfOptions::default()).unwrap();
    let document = serde_json::to_value(&frf).unwrap();
    assert!(document.get("unit").is_none() && document.get("stimulus_kind").is_none());
    assert!((frf.frequencies[0].re - c).abs() < 1e-9 * c);
}

/// Torques are bounded in N·m, not as angles: 5 × 10⁴ N·m is a valid torque
/// (and would be a valid angle too), 2 × 10⁵ N·m is not.
#[test]
fn torque_samples_are_bounded_in_newton_metres() {
    let (torque, cycle) = torque_prts();
    let mut big = torque.clone();
    big[7] = 2e5;
    let text = serde_json::json!({
        "sample_rate_hz": 100.0,
        "stimulus": big,
        "response": torque,
        "stimulus_kind": "torque",
        "cycle_samples": cycle,
    })
    .to_string();
    let e = swayid_core::recording::Recording::from_json_str(&text).unwrap_err();
    assert_eq!(swayid_core::error::InputError::field(&e), "stimulus[7]");
    assert_eq!(
        e.to_string(),
        "stimulus[7]: 200000 N·m is out of range; allowed: torques up to 100000 N·m in magnitude (stimulus_kind = torque: the stimulus is in N·m, not in unit)"
    );
}

/// A torque recording's FRF fitted with `impedance` gives back the
/// impedance its response was made with (the periodic steady state, exact
/// per harmonic); a balance family is refused by name before any work.
#[test]
fn a_torque_recording_fits_the_impedance_and_refuses_balance_families() {
    use swayid_core::app::analysis::fit_recording;
    use swayid_core::spectral::FrfOptions;
    let model = model_by_name("impedance").unwrap();
    let truth = [0.07, 0.3, 5.0, 0.012];
    let (torque, cycle) = torque_prts();
    let one_cycle = swayid_core::fit::vaf::periodic_response(&torque[..cycle], 100.0, |f| {
        model.frequency_response(f, &truth, &REFERENCE_BODY)
    })
    .unwrap();
    let response_deg: Vec<f64> = (0..torque.len())
        .map(|i| one_cycle[i % cycle].to_degrees())
        .collect();
    let recording = torque_recording(response_deg);
    let fitted = fit_recording(
        &recording,
        &FrfOptions::default(),
        model,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    for (estimate, expected) in fitted.fit.parameters.0.iter().zip(truth) {
        assert!(
            (estimate.value - expected).abs() < 1e-6 * expected,
            "{}: {} vs {expected}",
            estimate.id,
            estimate.value
        );
    }
    assert!(fitted.fit.vaf_pct.unwrap() > 99.9999);
    let ic = model_by_name("ic").unwrap();
    let e = fit_recording(
        &recording,
        &FrfOptions::default(),
        ic,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap_err();
    assert_eq!(swayid_core::error::InputError::field(&e), "model");
    assert_eq!(
        e.to_string(),
        "model: ic predicts body sway angle BS over support-surface tilt SS (1), but the recording's stimulus_kind is torque; models for that stimulus: impedance"
    );
}
