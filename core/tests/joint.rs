//! The joint fit on the simulated twins (`core/benches/support/twins.rs`:
//! one subject at 0.5°, 1°, 2°, 4°, Wp falling with the amplitude).
//!
//! - Against the independent NumPy/SciPy fit of the same stacked residuals
//!   (`bench/reference/joint_reference.py`): the twins still give the FRFs
//!   the reference was run on (`bench/results/joint_twins.json`), and
//!   swayid's joint cost equals the reference's best (`joint_reference.json`)
//!   to 1e-9 relative. To regenerate both files (after a deliberate change
//!   to the simulator, the FRF or the twins), see BENCHMARKS.md, "Joint fit".
//! - Coverage of the residual SEM: Wp of each condition, Kp, Kd and τD within
//!   1, 2, 3 residual SEMs of the truth over many seeds. The short version
//!   (8 seeds) runs with the tests; the 200-seed study behind
//!   docs/joint-fit.md: `cargo test --release -p swayid-core --test tests
//!   joint_coverage_study -- --ignored --nocapture`.

#[path = "../benches/support/twins.rs"]
pub(crate) mod twins;

use serde_json::Value;
use swayid_core::app::joint::{fit_joint_members, JointFit, JointMember, MemberSource};
use swayid_core::cancel::Cancel;
use swayid_core::fit::{fit_joint_weighted, CoherenceWeights, FitOptions, FrfData, JointCondition};
use swayid_core::model::ic::Ic;
use swayid_core::spectral::{frequency_response, FrfOptions};

fn results_file(name: &str) -> Value {
    let path = format!("{}/../bench/results/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn joint_fit(seed: u64) -> JointFit {
    let recordings = twins::twins(seed);
    let members: Vec<JointMember<'_>> = twins::CONDITIONS
        .iter()
        .zip(&recordings)
        .map(|(name, recording)| JointMember {
            condition: name,
            source: MemberSource::Recording(recording),
        })
        .collect();
    fit_joint_members(
        &members,
        &FrfOptions::default(),
        &Ic,
        None,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
}

#[test]
fn joint_cost_equals_the_scipy_reference_on_the_twins() {
    let input = results_file("joint_twins.json");
    let reference = results_file("joint_reference.json");
    let sets = input["sets"].as_array().unwrap();
    assert_eq!(sets.len(), reference["sets"].as_array().unwrap().len());
    for (set, expected) in sets.iter().zip(reference["sets"].as_array().unwrap()) {
        let seed = set["seed"].as_u64().unwrap();
        assert_eq!(expected["seed"].as_u64(), Some(seed));
        // The reference was run on these twins' FRFs.
        let recordings = twins::twins(seed);
        for (condition, recording) in set["conditions"]
            .as_array()
            .unwrap()
            .iter()
            .zip(&recordings)
        {
            let frf = frequency_response(recording, &FrfOptions::default()).unwrap();
            let f = numbers(&condition["f_hz"]);
            let (re, im, coherence) = (
                numbers(&condition["re"]),
                numbers(&condition["im"]),
                numbers(&condition["coherence"]),
            );
            for (k, point) in frf.frequencies.iter().take(f.len()).enumerate() {
                let h = point.h();
                let written = num_complex::Complex64::new(re[k], im[k]);
                assert_eq!(point.f_hz, f[k], "seed {seed}, point {k}");
                assert!(
                    (h - written).norm() <= 1e-12 * h.norm(),
                    "seed {seed}, H at {} Hz",
                    f[k]
                );
                assert!((point.coherence - coherence[k]).abs() <= 1e-12 * coherence[k]);
            }
        }
        let report = joint_fit(seed).report;
        let scipy = expected["best"]["cost"].as_f64().unwrap();
        let relative = (report.cost - scipy) / scipy;
        assert!(
            relative.abs() <= 1e-9,
            "seed {seed}: swayid E = {}, SciPy E = {scipy}, relative {relative:e}",
            report.cost
        );
        // The same optimum: each coordinate within 1e-3 of its residual SEM.
        let coordinates = input["coordinates"].as_array().unwrap();
        let values = numbers(&expected["best"]["values"]);
        for (coordinate, value) in coordinates.iter().zip(values) {
            let id = coordinate["id"].as_str().unwrap();
            let condition = coordinate["condition"]
                .as_str()
                .unwrap_or(twins::CONDITIONS[0]);
            let estimate = report.parameter(condition, id).unwrap();
            let sem = estimate.sem_residual.unwrap();
            assert!(
                (estimate.value - value).abs() <= 1e-3 * sem,
                "seed {seed} {condition} {id}: swayid {} SciPy {value} (SEM {sem})",
                estimate.value
            );
        }
    }
}

/// Counts of |estimate − truth| within 1, 2, 3 residual SEMs, per checked
/// parameter (Wp of each condition, Kp, Kd, τD), over `seeds`.
struct Coverage {
    names: Vec<String>,
    truths: Vec<f64>,
    within: Vec<[usize; 3]>,
    without_sem: Vec<usize>,
    /// Per parameter, the estimates and their residual SEMs.
    estimates: Vec<Vec<(f64, f64)>>,
    fits: usize,
}

/// The joint fit of twin set `seed` with eq. 4's coherence at the model
/// ([`CoherenceWeights::AtModel`]), over the options' band.
fn joint_fit_at_model(seed: u64) -> swayid_core::fit::JointFitReport {
    let data: Vec<FrfData> = twins::twins(seed)
        .iter()
        .map(|r| FrfData::from_frf(&frequency_response(r, &FrfOptions::default()).unwrap()))
        .collect();
    let conditions: Vec<JointCondition<'_>> = twins::CONDITIONS
        .iter()
        .zip(&data)
        .map(|(name, d)| JointCondition::frf(name, d))
        .collect();
    fit_joint_weighted(
        &Ic,
        &twins::BODY,
        &conditions,
        None,
        &FitOptions::default(),
        CoherenceWeights::AtModel,
        &Cancel::never(),
    )
    .unwrap()
}

fn coverage(
    seeds: impl Iterator<Item = u64>,
    fit: impl Fn(u64) -> swayid_core::fit::JointFitReport,
) -> Coverage {
    let mut names: Vec<String> = twins::CONDITIONS
        .iter()
        .map(|c| format!("Wp {c}"))
        .collect();
    names.extend(["Kp", "Kd", "tau_d"].map(String::from));
    let mut within = vec![[0; 3]; names.len()];
    let mut without_sem = vec![0; names.len()];
    let mut estimates = vec![Vec::new(); names.len()];
    let mut truths = vec![0.0; names.len()];
    let mut fits = 0;
    for seed in seeds {
        let report = fit(seed);
        fits += 1;
        let checked = twins::CONDITIONS
            .iter()
            .enumerate()
            .map(|(k, c)| (*c, "Wp", twins::WP[k]))
            .chain(["Kp", "Kd", "tau_d"].map(|id| (twins::CONDITIONS[0], id, twins::truth(0, id))));
        for (j, (condition, id, truth)) in checked.enumerate() {
            let estimate = report.parameter(condition, id).unwrap();
            truths[j] = truth;
            match estimate.sem_residual {
                Some(sem) => {
                    estimates[j].push((estimate.value, sem));
                    let z = (estimate.value - truth).abs() / sem;
                    for (m, count) in within[j].iter_mut().enumerate() {
                        if z <= (m + 1) as f64 {
                            *count += 1;
                        }
                    }
                }
                None => without_sem[j] += 1,
            }
        }
    }
    Coverage {
        names,
        truths,
        within,
        without_sem,
        estimates,
        fits,
    }
}

impl Coverage {
    fn table(&self) -> String {
        let mut out = String::from(
            "| parameter | truth | mean | spread (SD) | bias/spread | median residual SEM | SD / median SEM | within 1 SEM | within 2 SEM | within 3 SEM | no SEM |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for (j, name) in self.names.iter().enumerate() {
            let pct = |m: usize| 100.0 * self.within[j][m] as f64 / self.fits as f64;
            let values: Vec<f64> = self.estimates[j].iter().map(|e| e.0).collect();
            let n = values.len().max(2) as f64;
            let mean = values.iter().sum::<f64>() / n;
            let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let mut sems: Vec<f64> = self.estimates[j].iter().map(|e| e.1).collect();
            sems.sort_by(f64::total_cmp);
            let median = sems.get(sems.len() / 2).copied().unwrap_or(f64::NAN);
            out += &format!(
                "| {name} | {} | {mean:.4} | {sd:.4} | {:+.2} | {median:.4} | {:.2} | {:.1} % | {:.1} % | {:.1} % | {} |\n",
                self.truths[j],
                (mean - self.truths[j]) / sd,
                sd / median,
                pct(0),
                pct(1),
                pct(2),
                self.without_sem[j]
            );
        }
        out
    }
}

#[test]
fn short_coverage_study_keeps_the_truth_within_three_residual_sems() {
    // 8 seeds: a parameter outside 3 residual SEMs in more than 2 of them
    // (> 25 %; the 200-seed study finds 4.5 % at most) fails.
    let found = coverage(1000..1008, |seed| joint_fit(seed).report);
    eprintln!("{}", found.table());
    for (j, name) in found.names.iter().enumerate() {
        assert_eq!(found.without_sem[j], 0, "{name}: no SEM");
        assert!(
            found.within[j][2] >= 6,
            "{name}: {} of 8 within 3 SEM",
            found.within[j][2]
        );
    }
}

#[test]
#[ignore = "the 200-seed study behind docs/joint-fit.md (~5 min in release on the shared machine)"]
fn joint_coverage_study() {
    let found = coverage(1..201, |seed| joint_fit(seed).report);
    println!(
        "{} twin sets (seeds 1–200), measured coherence\n\n{}",
        found.fits,
        found.table()
    );
    found.assert_target();
}

#[test]
#[ignore = "the 200-seed study of the coherence at the model (docs/joint-fit.md)"]
fn joint_coverage_study_coherence_at_model() {
    let found = coverage(1..201, joint_fit_at_model);
    println!(
        "{} twin sets (seeds 1–200), coherence at the model\n\n{}",
        found.fits,
        found.table()
    );
    found.assert_target();
}

impl Coverage {
    /// The target: ≥ 95 % of the fits within 3 residual SEMs, every
    /// checked parameter.
    fn assert_target(&self) {
        for (j, name) in self.names.iter().enumerate() {
            assert!(
                self.within[j][2] * 100 >= 95 * self.fits,
                "{name}: {} of {} within 3 residual SEMs",
                self.within[j][2],
                self.fits
            );
        }
    }
}
