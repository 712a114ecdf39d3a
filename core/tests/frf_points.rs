//! FRF points fitted directly, against the seed paper's eqs. 3–5 written out
//! here on their own (Pasma et al. 2018): the model's H term by term, the
//! weighted complex log error ε(f) = sqrt(γ²/(1 + f))·|log(H_exp/H_est)| and
//! E = εᵀε/N, computed at the reported optimum without any of the fit's
//! code, and eq. 7's SEM from a finite-difference Jacobian of that ε;
//! noise-free points recover the parameters they were made from, in both
//! CSV forms; the two forms of the same points give the same fit.

use num_complex::Complex64;
use std::f64::consts::PI;
use std::fmt::Write as _;
use swayid_core::anthropometrics::{Body, Subject};
use swayid_core::app::frf_points::fit_frf_points;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{FitOptions, FitReport};
use swayid_core::frf_points::FrfPoints;
use swayid_core::model::model_by_name;
use swayid_core::quality::{Code, Severity};

/// The pendulum: m without feet 70 kg, CoM 0.9 m above the ankle, J 70 kg·m².
const BODY: Body = Body {
    m_kg: 70.0,
    h_m: 0.9,
    j_kgm2: 70.0,
};

/// Wp, Kp (N·m/rad), Kd (N·m·s/rad), τD (s), τF (s), KF (rad/(N·m)): a
/// stable loop inside the default bounds (mgh = 618.03 N·m/rad).
const TRUTH: [f64; 6] = [0.75, 1100.0, 300.0, 0.12, 15.0, 0.002];

/// Eq. 3 term by term: BD = 1/(J s² − m g h), NC = Kp + Kd s,
/// TD = e^(−s τD), FF = KF/(τF s + 1), H = Wp·NC·TD·BD/(1 − FF·NC·TD + NC·TD·BD),
/// s = 2πi f, g = 9.81 m/s².
fn eq3(f_hz: f64, p: &[f64]) -> Complex64 {
    let (wp, kp, kd, tau_d, tau_f, kf) = (p[0], p[1], p[2], p[3], p[4], p[5]);
    let s = Complex64::new(0.0, 2.0 * PI * f_hz);
    let bd = Complex64::new(1.0, 0.0) / (BODY.j_kgm2 * s * s - BODY.m_kg * 9.81 * BODY.h_m);
    let nc = kp + kd * s;
    let td = (-s * tau_d).exp();
    let ff = kf / (tau_f * s + 1.0);
    wp * nc * td * bd / (1.0 - ff * nc * td + nc * td * bd)
}

/// The odd harmonics of a 20 s cycle up to 2.05 Hz: 0.05, 0.15, …, 2.05 Hz.
fn frequencies() -> Vec<f64> {
    (0..21).map(|i| (2 * i + 1) as f64 / 20.0).collect()
}

fn subject() -> Subject {
    Subject::Body(BODY)
}

fn fit(points: &FrfPoints) -> FitReport {
    let model = model_by_name("ic").unwrap();
    fit_frf_points(
        points,
        model,
        Some(&subject()),
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
}

/// CSV in re/im form of `h` at `f`, with a coherence column when given.
fn re_im_csv(f: &[f64], h: &[Complex64], coherence: Option<&[f64]>) -> String {
    let mut text = String::from(if coherence.is_some() {
        "f_hz,re,im,coherence\n"
    } else {
        "f_hz,re,im\n"
    });
    for (i, (f, h)) in f.iter().zip(h).enumerate() {
        write!(text, "{f},{},{}", h.re, h.im).unwrap();
        if let Some(c) = coherence {
            write!(text, ",{}", c[i]).unwrap();
        }
        text.push('\n');
    }
    text
}

/// CSV in gain/phase form: |H| and arg H in degrees.
fn gain_phase_csv(f: &[f64], gain: &[f64], phase_deg: &[f64]) -> String {
    let mut text = String::from("f_hz,gain,phase_deg\n");
    for ((f, g), p) in f.iter().zip(gain).zip(phase_deg) {
        writeln!(text, "{f},{g},{p}").unwrap();
    }
    text
}

fn assert_recovers_truth(report: &FitReport, what: &str) {
    for (estimate, truth) in report.parameters.0.iter().zip(TRUTH) {
        let relative = (estimate.value - truth).abs() / truth.abs();
        assert!(
            relative < 1e-6,
            "{what}: {} = {} against {truth} (relative {relative:e})",
            estimate.id,
            estimate.value
        );
    }
}

#[test]
fn noise_free_points_recover_the_parameters_in_both_csv_forms() {
    let f = frequencies();
    let h: Vec<Complex64> = f.iter().map(|&f| eq3(f, &TRUTH)).collect();
    // Weights change the cost but not a noise-free optimum.
    let coherence: Vec<f64> = (0..f.len()).map(|i| 0.95 - 0.02 * i as f64).collect();
    let re_im = FrfPoints::from_csv_str(&re_im_csv(&f, &h, Some(&coherence))).unwrap();
    let report = fit(&re_im);
    assert_recovers_truth(&report, "re/im");
    assert!(report.cost < 1e-20, "cost {}", report.cost);
    assert_eq!(report.frequencies_used, 21);
    assert_eq!(report.band_hz, [0.05, 2.05]);

    let gain: Vec<f64> = h.iter().map(|h| h.re.hypot(h.im)).collect();
    let phase: Vec<f64> = h.iter().map(|h| h.im.atan2(h.re) * 180.0 / PI).collect();
    let gain_phase = FrfPoints::from_csv_str(&gain_phase_csv(&f, &gain, &phase)).unwrap();
    let report = fit(&gain_phase);
    assert_recovers_truth(&report, "gain/phase");

    // No time series: no VAF, and it says why; no quality warning on a
    // noise-free fit.
    assert_eq!((report.vaf_pct, report.vaf_measured_pct), (None, None));
    assert!(report.vaf_note.as_deref().unwrap().contains("eq. 6"));
    assert!(report.stable);
    assert!(
        report
            .warnings
            .iter()
            .all(|w| w.severity != Severity::Warning),
        "{:?}",
        report.warnings
    );
}

/// Points off the model (gain scaled and phase shifted by a few per cent,
/// deterministically), with coherences, so that the optimum's cost is not 0.
fn perturbed() -> (Vec<f64>, Vec<Complex64>, Vec<f64>) {
    let f = frequencies();
    let h = f
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            let wobble = (1.7 * i as f64).sin();
            eq3(f, &TRUTH)
                * Complex64::from_polar(1.0 + 0.08 * wobble, 0.05 * (0.9 * i as f64).cos())
        })
        .collect();
    let coherence = (0..f.len())
        .map(|i| 0.6 + 0.35 * (0.4 * i as f64).cos().abs())
        .collect();
    (f, h, coherence)
}

#[test]
fn reported_cost_is_equation_5_at_the_reported_optimum() {
    let (f, h, coherence) = perturbed();
    let points = FrfPoints::from_csv_str(&re_im_csv(&f, &h, Some(&coherence))).unwrap();
    let report = fit(&points);
    let p = report.values();
    // Eq. 4 at every point, eq. 5 over the N = 21 points.
    let n = f.len() as f64;
    let cost: f64 = (0..f.len())
        .map(|i| {
            let ratio = h[i] / eq3(f[i], &p);
            let log = Complex64::new(ratio.norm().ln(), ratio.im.atan2(ratio.re));
            let epsilon = (coherence[i] / (1.0 + f[i])).sqrt() * log.norm();
            epsilon * epsilon
        })
        .sum::<f64>()
        / n;
    assert!(cost > 1e-4, "the points are off the model: E = {cost}");
    let relative = (report.cost - cost).abs() / cost;
    assert!(
        relative <= 1e-12,
        "reported E = {} against eq. 5 here {cost} (relative {relative:e})",
        report.cost
    );
    // The model FRF it reports is eq. 3 at those parameters.
    for (point, &f) in report.frf_model.iter().zip(&f) {
        let expected = eq3(f, &p);
        assert!((Complex64::new(point.re, point.im) - expected).norm() <= 1e-12 * expected.norm());
    }
}

#[test]
fn gain_phase_and_re_im_forms_of_the_same_points_give_the_same_fit() {
    let (f, h, _) = perturbed();
    let gain: Vec<f64> = h.iter().map(|h| h.norm()).collect();
    let phase: Vec<f64> = h.iter().map(|h| h.arg().to_degrees()).collect();
    let gain_phase = FrfPoints::from_csv_str(&gain_phase_csv(&f, &gain, &phase)).unwrap();
    // The re/im the documented conversion gives, re = gain·cos(phase·π/180),
    // im = gain·sin(phase·π/180): the same H bit for bit, so the same fit
    // bit for bit.
    let exact: Vec<Complex64> = gain
        .iter()
        .zip(&phase)
        .map(|(g, p)| {
            let phi = p * (PI / 180.0);
            Complex64::new(g * phi.cos(), g * phi.sin())
        })
        .collect();
    let re_im = FrfPoints::from_csv_str(&re_im_csv(&f, &exact, None)).unwrap();
    let (a, b) = (fit(&gain_phase), fit(&re_im));
    assert_eq!(a, b);
    // The original re/im differ from those in the last bits only: the
    // optimum's cost agrees to rounding, the parameters within the solver's
    // stopping tolerance (τF, the least identified, moves most).
    let original = fit(&FrfPoints::from_csv_str(&re_im_csv(&f, &h, None)).unwrap());
    assert!((original.cost - a.cost).abs() <= 1e-12 * a.cost);
    for (x, y) in original.parameters.0.iter().zip(&a.parameters.0) {
        assert!(
            (x.value - y.value).abs() <= 1e-6 * y.value.abs(),
            "{}: {} against {}",
            x.id,
            x.value,
            y.value
        );
    }
}

#[test]
fn json_points_carry_their_subject_and_give_the_csv_fit() {
    let (f, h, coherence) = perturbed();
    let csv = FrfPoints::from_csv_str(&re_im_csv(&f, &h, Some(&coherence))).unwrap();
    let points: Vec<serde_json::Value> = (0..f.len())
        .map(|i| serde_json::json!({"f_hz": f[i], "re": h[i].re, "im": h[i].im, "coherence": coherence[i]}))
        .collect();
    let document = serde_json::json!({
        "points": points,
        "subject": {"m_kg": BODY.m_kg, "h_m": BODY.h_m, "J_kgm2": BODY.j_kgm2},
        "label": "perturbed",
    });
    let json = FrfPoints::from_json_str(&document.to_string()).unwrap();
    assert_eq!(json.points, csv.points);
    let model = model_by_name("ic").unwrap();
    let own_subject =
        fit_frf_points(&json, model, None, &FitOptions::default(), &Cancel::never()).unwrap();
    assert_eq!(own_subject, fit(&csv));
    // Without a subject anywhere the fit says what it needs.
    let error =
        fit_frf_points(&csv, model, None, &FitOptions::default(), &Cancel::never()).unwrap_err();
    assert_eq!(swayid_core::InputError::field(&error), "subject");
}

#[test]
fn warnings_apply_to_points_as_to_any_fit() {
    let f = frequencies();
    let h: Vec<Complex64> = f.iter().map(|&f| eq3(f, &TRUTH)).collect();
    // Median of 0.2, 0.3, 0.4 repeated: 0.3 (11th of 21 sorted values).
    let coherence: Vec<f64> = (0..f.len()).map(|i| [0.2, 0.3, 0.4][i % 3]).collect();
    let points = FrfPoints::from_csv_str(&re_im_csv(&f, &h, Some(&coherence))).unwrap();
    let model = model_by_name("ic").unwrap();
    let options = FitOptions {
        bounds: [("Kp".to_string(), (400.0, 800.0))].into(),
        ..FitOptions::default()
    };
    let report =
        fit_frf_points(&points, model, Some(&subject()), &options, &Cancel::never()).unwrap();
    let low = report
        .warnings
        .iter()
        .find(|w| w.code == Code::LowCoherence)
        .expect("low_coherence");
    assert_eq!((low.value, low.threshold), (Some(0.3), Some(0.5)));
    // Kp = 1100 N·m/rad lies above the bounds given: the estimate sits on 800.
    let at_bound = report
        .warnings
        .iter()
        .find(|w| w.code == Code::ParameterAtBound)
        .expect("parameter_at_bound");
    assert_eq!(
        (at_bound.value, at_bound.threshold),
        (Some(800.0), Some(800.0))
    );
    // Without coherences (γ² = 1) there is no coherence warning.
    let clean = fit(&FrfPoints::from_csv_str(&re_im_csv(&f, &h, None)).unwrap());
    assert!(clean.warnings.iter().all(|w| w.code != Code::LowCoherence));
}

#[test]
fn reported_sem_is_equation_7_at_the_reported_optimum() {
    let (f, h, coherence) = perturbed();
    let points = FrfPoints::from_csv_str(&re_im_csv(&f, &h, Some(&coherence))).unwrap();
    let report = fit(&points);
    let p = report.values();
    // ε of eq. 4 at every point for parameters q.
    let epsilon = |q: &[f64]| -> Vec<f64> {
        (0..f.len())
            .map(|i| {
                let ratio = h[i] / eq3(f[i], q);
                let log = Complex64::new(ratio.norm().ln(), ratio.im.atan2(ratio.re));
                (coherence[i] / (1.0 + f[i])).sqrt() * log.norm()
            })
            .collect()
    };
    let e0 = epsilon(&p);
    let cost = e0.iter().map(|e| e * e).sum::<f64>() / f.len() as f64;
    // J by central differences, then P = E·(JᵀJ)⁻¹ (eq. 7).
    let n = p.len();
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(f.len(), n);
    for j in 0..n {
        let step = 1e-6 * p[j].abs();
        let (mut up, mut down) = (p.clone(), p.clone());
        up[j] += step;
        down[j] -= step;
        let (eu, ed) = (epsilon(&up), epsilon(&down));
        for i in 0..f.len() {
            jacobian[(i, j)] = (eu[i] - ed[i]) / (2.0 * step);
        }
    }
    let covariance = (jacobian.transpose() * &jacobian).try_inverse().unwrap() * cost;
    for (j, estimate) in report.parameters.0.iter().enumerate() {
        let expected = covariance[(j, j)].sqrt();
        let sem = estimate.sem.unwrap();
        assert!(
            (sem - expected).abs() <= 1e-5 * expected,
            "{}: SEM {sem} against eq. 7 here {expected}",
            estimate.id
        );
    }
}
