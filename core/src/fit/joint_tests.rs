//! Unit tests of the joint fit: recovery from noise-free model FRFs, the
//! reduction to a single fit (one condition, or conditions that share every
//! parameter), the stacked SEMs against their closed forms on duplicated
//! data, and the refusals.

use super::*;
use crate::fit::tests::{noisy, prts80_frequencies, synthetic};
use crate::fit::{fit, FitReport, FrfSample};
use crate::model::ic::Ic;
use crate::model::ic_passive::IcPassive;
use crate::model::REFERENCE_BODY;

const PASMA: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];

fn with_wp(wp: f64) -> Vec<f64> {
    let mut p = PASMA.to_vec();
    p[0] = wp;
    p
}

fn close(a: f64, b: f64, relative: f64) -> bool {
    (a - b).abs() <= relative * b.abs().max(f64::MIN_POSITIVE)
}

fn joint(
    conditions: &[JointCondition<'_>],
    per_condition: Option<&[String]>,
    options: &FitOptions,
) -> Result<JointFitReport, JointFitError> {
    fit_joint(
        &Ic,
        &REFERENCE_BODY,
        conditions,
        per_condition,
        options,
        &Cancel::never(),
    )
}

#[test]
fn noise_free_twins_give_back_every_parameter_and_each_wp() {
    // Four conditions of one subject, Wp falling with the amplitude.
    let body = REFERENCE_BODY;
    let wps = [0.95, 0.8, 0.65, 0.5];
    let data: Vec<FrfData> = wps
        .iter()
        .map(|&wp| synthetic(&Ic, &with_wp(wp), &body, &prts80_frequencies()))
        .collect();
    let names = ["0.5deg", "1deg", "2deg", "4deg"];
    let conditions: Vec<JointCondition<'_>> = names
        .iter()
        .zip(&data)
        .map(|(name, data)| JointCondition::frf(name, data))
        .collect();
    let report = joint(&conditions, None, &FitOptions::default()).unwrap();
    assert_eq!(report.per_condition_parameters, vec!["Wp"]);
    assert_eq!(report.conditions, names);
    assert!(report.cost < 1e-20, "cost {}", report.cost);
    for (name, &wp) in names.iter().zip(&wps) {
        let value = report.per_condition.get(name).unwrap().0[0].value;
        assert!(close(value, wp, 1e-7), "{name}: Wp {value} vs {wp}");
        assert!(close(report.parameter(name, "Wp").unwrap().value, wp, 1e-7));
    }
    for (i, spec) in Ic.parameters().iter().enumerate().skip(1) {
        let value = report
            .parameters
            .0
            .iter()
            .find(|p| p.id == spec.id)
            .unwrap()
            .value;
        assert!(close(value, PASMA[i], 1e-6), "{}: {value}", spec.id);
    }
    assert_eq!(report.frequencies_used, 4 * 21);
    assert_eq!(report.condition_fits.len(), 4);
    for fit in &report.condition_fits {
        assert!(fit.stable);
        assert_eq!(fit.frequencies_used, 21);
        assert_eq!(fit.vaf_pct, None);
        assert!(fit.vaf_note.as_deref().unwrap().contains("eq. 6"));
    }
    // 4 Wp + Kp, Kd, tau_d, tau_f, Kf.
    let names = &report.correlation.as_ref().unwrap().parameters;
    assert_eq!(names.len(), 9);
    assert_eq!(names[0], "per_condition.0.5deg.Wp");
    assert_eq!(names[4], "Kp");
    // The JSON path of a per-condition value.
    let json = serde_json::to_value(&report).unwrap();
    assert!(close(
        json["per_condition"]["2deg"]["Wp"]["value"]
            .as_f64()
            .unwrap(),
        0.65,
        1e-7
    ));
    let back: JointFitReport =
        serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert_eq!(back, report);
}

/// Values of two reports' parameters and SEMs agree to `relative`.
fn same_estimates(a: &FitReport, b: &FitReport, relative: f64) {
    for (x, y) in a.parameters.0.iter().zip(&b.parameters.0) {
        assert_eq!(x.id, y.id);
        assert!(
            close(x.value, y.value, relative),
            "{}: {} vs {}",
            x.id,
            x.value,
            y.value
        );
        if let (Some(s), Some(t)) = (x.sem, y.sem) {
            assert!(close(s, t, 1e3 * relative), "{} sem: {s} vs {t}", x.id);
        }
        let (s, t) = (x.sem_residual.unwrap(), y.sem_residual.unwrap());
        assert!(
            close(s, t, 1e3 * relative),
            "{} sem_residual: {s} vs {t}",
            x.id
        );
    }
}

#[test]
fn one_condition_is_the_single_fit() {
    let body = REFERENCE_BODY;
    for seed in [3, 4] {
        let data = noisy(&Ic, &PASMA, &body, 0.05, seed);
        let single = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
        let report = joint(
            &[JointCondition::frf("only", &data)],
            None,
            &FitOptions::default(),
        )
        .unwrap();
        assert!(
            close(report.cost, single.cost, 1e-12),
            "{} vs {}",
            report.cost,
            single.cost
        );
        let condition = report.condition_report(0).unwrap();
        assert!(close(condition.cost, single.cost, 1e-12));
        same_estimates(&condition, &single, 1e-9);
        assert_eq!(
            condition.correlation.unwrap().parameters,
            single.correlation.unwrap().parameters
        );
        assert_eq!(report.best_start, single.best_start);
    }
}

#[test]
fn duplicated_data_share_the_optimum_and_scale_the_sems_as_the_closed_forms_say() {
    // The same FRF twice, every parameter shared: the same optimum and eq. 5
    // cost as one copy; JᵀJ doubles, so eq. 7's SEM (E unchanged) falls by
    // √2 and the residual SEM, σ̂² = SSE/(2N − n) with SSE doubled and N
    // doubled, by sqrt((2N − n)/(2·(4N − n))·2) = sqrt((2N − n)/(4N − n)).
    let body = REFERENCE_BODY;
    let data = noisy(&Ic, &PASMA, &body, 0.05, 11);
    let single = fit(&Ic, &body, &data, &FitOptions::default(), &Cancel::never()).unwrap();
    let report = joint(
        &[
            JointCondition::frf("a", &data),
            JointCondition::frf("b", &data),
        ],
        Some(&[]),
        &FitOptions::default(),
    )
    .unwrap();
    assert!(report.per_condition_parameters.is_empty());
    assert!(
        close(report.cost, single.cost, 1e-9),
        "{} vs {}",
        report.cost,
        single.cost
    );
    let (n, free) = (single.frequencies_used as f64, 6.0);
    let residual_ratio = ((2.0 * n - free) / (4.0 * n - free)).sqrt();
    for (joint, one) in report.parameters.0.iter().zip(&single.parameters.0) {
        assert!(close(joint.value, one.value, 1e-6), "{}", joint.id);
        let (s, t) = (joint.sem.unwrap(), one.sem.unwrap());
        assert!(
            close(s, t / 2f64.sqrt(), 1e-4),
            "{} eq. 7: {s} vs {}",
            joint.id,
            t / 2f64.sqrt()
        );
        let (s, t) = (joint.sem_residual.unwrap(), one.sem_residual.unwrap());
        assert!(
            close(s, t * residual_ratio, 1e-4),
            "{} residual: {s} vs {}",
            joint.id,
            t * residual_ratio
        );
    }
}

#[test]
fn conditions_sharing_nothing_keep_each_their_own_single_fit_sems() {
    // Every free parameter per condition: the stacked problem falls apart
    // into the two single fits, so each condition's estimates and residual
    // SEMs are its own single fit's, whatever the other condition's noise. The
    // residual SEM takes each condition's own variance, SSE_c/(2N_c − n_c)
    // (its rows' leverage is n_c): one variance pooled over a condition with
    // 5× the noise of the other would be wrong for both.
    let body = REFERENCE_BODY;
    let quiet = noisy(&Ic, &PASMA, &body, 0.02, 5);
    let loud = noisy(&Ic, &with_wp(0.6), &body, 0.1, 6);
    let options = FitOptions {
        starts: 1,
        ..FitOptions::default()
    };
    let all: Vec<String> = Ic.parameters().iter().map(|s| s.id.to_string()).collect();
    let report = joint(
        &[
            JointCondition::frf("quiet", &quiet),
            JointCondition::frf("loud", &loud),
        ],
        Some(&all),
        &options,
    )
    .unwrap();
    assert!(report.parameters.0.is_empty());
    for (c, data) in [&quiet, &loud].into_iter().enumerate() {
        let single = fit(&Ic, &body, data, &options, &Cancel::never()).unwrap();
        let condition = report.condition_report(c).unwrap();
        // (Eq. 7's SEM is not compared: its E is the stacked cost, pooled
        // over the conditions by the paper's definition.)
        for (x, y) in condition.parameters.0.iter().zip(&single.parameters.0) {
            assert!(
                close(x.value, y.value, 1e-6),
                "{}: {} vs {}",
                x.id,
                x.value,
                y.value
            );
            let (s, t) = (x.sem_residual.unwrap(), y.sem_residual.unwrap());
            assert!(close(s, t, 1e-5), "{} sem_residual: {s} vs {t}", x.id);
        }
    }
}

#[test]
fn coherence_at_the_model_by_hand() {
    // At the model that produced the FRF, γ_m² = |H|²/(|H|² + |H|²(1 − γ²)/γ²)
    // = γ²: the weights are the measured ones. At a model of twice the gain,
    // γ_m² = 4/(4 + (1 − γ²)/γ²); a point of zero coherence keeps weight 0.
    let body = REFERENCE_BODY;
    let mut data = synthetic(&Ic, &PASMA, &body, &prts80_frequencies());
    for (k, point) in data.points.iter_mut().enumerate() {
        point.coherence = 0.2 + 0.03 * k as f64;
    }
    data.points[3].coherence = 0.0;
    let setup = setup::set_up(&Ic, &body, &FitOptions::default()).unwrap();
    let problem_of = |data: &FrfData| {
        let band: Vec<&FrfSample> = data.points.iter().collect();
        LogError::new(
            &Ic,
            body,
            &band,
            setup.template.clone(),
            setup.free.clone(),
            &setup.lower,
            &setup.upper,
        )
    };
    let same = problem_of(&data).with_coherence_at_model(&PASMA);
    for (k, point) in data.points.iter().enumerate() {
        let expected = (point.coherence / (1.0 + point.f_hz)).sqrt();
        assert!(
            (same.weights[k] - expected).abs() <= 1e-12 * expected.max(1e-300),
            "{k}"
        );
    }
    // The model at twice the data's gain: the data halved.
    for point in &mut data.points {
        point.h *= 0.5;
    }
    let halved = problem_of(&data).with_coherence_at_model(&PASMA);
    for (k, point) in data.points.iter().enumerate() {
        let g = point.coherence;
        let expected = if g == 0.0 {
            0.0
        } else {
            (4.0 / (4.0 + (1.0 - g) / g) / (1.0 + point.f_hz)).sqrt()
        };
        assert!(
            (halved.weights[k] - expected).abs() <= 1e-12 * expected.max(1e-300),
            "{k}: {} vs {expected}",
            halved.weights[k]
        );
    }
}

#[test]
fn coherence_at_the_model_keeps_the_noise_free_optimum() {
    // Noise-free FRFs: the first fit is exact, so the weights at its model
    // are the measured ones and the second search stays at the truth.
    let body = REFERENCE_BODY;
    let wps = [0.95, 0.65];
    let mut data: Vec<FrfData> = wps
        .iter()
        .map(|&wp| synthetic(&Ic, &with_wp(wp), &body, &prts80_frequencies()))
        .collect();
    for d in &mut data {
        for (k, point) in d.points.iter_mut().enumerate() {
            point.coherence = 0.9 - 0.02 * k as f64;
        }
    }
    let conditions = [
        JointCondition::frf("low", &data[0]),
        JointCondition::frf("high", &data[1]),
    ];
    let measured = joint(&conditions, None, &FitOptions::default()).unwrap();
    let at_model = fit_joint_weighted(
        &Ic,
        &body,
        &conditions,
        None,
        &FitOptions::default(),
        CoherenceWeights::AtModel,
        &Cancel::never(),
    )
    .unwrap();
    assert!(at_model.cost < 1e-20, "cost {}", at_model.cost);
    assert!(at_model.evaluations > measured.evaluations);
    for (name, &wp) in ["low", "high"].iter().zip(&wps) {
        let value = at_model.parameter(name, "Wp").unwrap().value;
        assert!(close(value, wp, 1e-7), "{name}: Wp {value}");
    }
    assert!(close(
        at_model.parameter("low", "Kp").unwrap().value,
        944.0,
        1e-6
    ));
}

#[test]
fn a_generic_family_with_its_own_sharing_spec() {
    // ic-passive, Wp and Kpas per condition, Kf fixed.
    let body = REFERENCE_BODY;
    let mut truth = vec![0.8, 944.0, 314.0, 0.097, 17.4, 0.0, 150.0, 30.0];
    let mut data = Vec::new();
    for (wp, kpas) in [(0.9, 100.0), (0.6, 250.0)] {
        truth[0] = wp;
        truth[6] = kpas;
        data.push(synthetic(&IcPassive, &truth, &body, &prts80_frequencies()));
    }
    let options = FitOptions {
        fixed: [("Kf".to_string(), 0.0)].into(),
        starts: 24,
        ..FitOptions::default()
    };
    let report = fit_joint(
        &IcPassive,
        &body,
        &[
            JointCondition::frf("a", &data[0]),
            JointCondition::frf("b", &data[1]),
        ],
        Some(&["Kpas".to_string(), "Wp".to_string()]),
        &options,
        &Cancel::never(),
    )
    .unwrap();
    assert_eq!(report.per_condition_parameters, vec!["Wp", "Kpas"]);
    assert!(report.cost < 1e-16, "cost {}", report.cost);
    assert!(close(
        report.parameter("a", "Kpas").unwrap().value,
        100.0,
        1e-5
    ));
    assert!(close(
        report.parameter("b", "Kpas").unwrap().value,
        250.0,
        1e-5
    ));
    assert!(close(report.parameter("b", "Wp").unwrap().value, 0.6, 1e-6));
    let kf = report.parameter("a", "Kf").unwrap();
    assert!(kf.fixed && kf.value == 0.0 && kf.sem.is_none());
    // Kf = 0 leaves tau_f without effect: no SEM for it, the others keep theirs.
    assert!(report.sem_note.as_deref().unwrap().contains("tau_f"));
    let condition = report.condition_report(1).unwrap();
    assert_eq!(condition.parameters.0.len(), 8);
    assert_eq!(condition.parameters.0[6].id, "Kpas");
}

#[test]
fn refusals_name_the_field() {
    let data = synthetic(&Ic, &PASMA, &REFERENCE_BODY, &prts80_frequencies());
    let a = JointCondition::frf("a", &data);
    let options = FitOptions::default();
    let e = joint(&[], None, &options).unwrap_err();
    assert_eq!(e.field(), "members");
    let e = joint(&[a, a], None, &options).unwrap_err();
    assert_eq!(e.field(), "members[1].condition");
    assert!(
        e.to_string()
            .contains("already the condition of members[0]"),
        "{e}"
    );
    let blank = JointCondition::frf(" ", &data);
    assert_eq!(
        joint(&[a, blank], None, &options).unwrap_err().field(),
        "members[1].condition"
    );
    let names: Vec<String> = (0..17).map(|k| format!("c{k}")).collect();
    let many: Vec<JointCondition<'_>> = names
        .iter()
        .map(|n| JointCondition::frf(n, &data))
        .collect();
    let e = joint(&many, None, &options).unwrap_err();
    assert_eq!(e.field(), "members");
    assert!(e.to_string().contains("at most 16"), "{e}");
    let e = joint(&[a], Some(&["Wq".to_string()]), &options).unwrap_err();
    assert_eq!(e.field(), "per_condition[0]");
    assert!(e.to_string().contains("allowed: Wp, Kp"), "{e}");
    let e = joint(&[a], Some(&["Wp".to_string(), "Wp".to_string()]), &options).unwrap_err();
    assert_eq!(e.field(), "per_condition[1]");
    let fixed = FitOptions {
        fixed: [("Wp".to_string(), 0.7)].into(),
        ..FitOptions::default()
    };
    let e = joint(&[a], Some(&["Wp".to_string()]), &fixed).unwrap_err();
    assert_eq!(e.field(), "per_condition[0]");
    // With Wp fixed, the default spec shares everything (nothing to do per condition).
    let report = joint(&[a], None, &fixed).unwrap();
    assert!(report.per_condition_parameters.is_empty());
    let mut bad = data.clone();
    bad.points[3].coherence = 1.5;
    let e = joint(&[a, JointCondition::frf("b", &bad)], None, &options).unwrap_err();
    assert_eq!(e.field(), "members[1].frf[3].coherence");
    assert!(
        e.to_string()
            .starts_with("members[1].frf[3].coherence: 1.5"),
        "{e}"
    );
    let e = joint(
        &[a],
        None,
        &FitOptions {
            starts: 0,
            ..FitOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "starts");
    let narrow = FitOptions {
        band_hz: (1.0, 1.1),
        ..FitOptions::default()
    };
    let e = joint(&[a], None, &narrow).unwrap_err();
    assert_eq!(e.field(), "members[0].frf");
}
