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
        "model: ic-dual predicts 2 FRFs at once (surface, visual) and one was given; fit them together with fit_outputs"
    );
    let e = fit_outputs(model, &body, &[surface.clone()], &options, &Cancel::never()).unwrap_err();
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
