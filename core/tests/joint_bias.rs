//! Where the bias of Wp at 0.5° in the joint coverage study comes from
//! (docs/joint-fit.md, "The bias of Wp at 0.5°"): the same twins fitted
//! jointly with different coherence weights, and the FRF estimator checked
//! against the noise-free twins. `cargo test --release -p swayid-core --test
//! tests joint_bias_experiments -- --ignored --nocapture`.

use crate::joint::twins;
use num_complex::Complex64;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{fit_joint, FitOptions, FrfData, JointCondition, JointFitReport};
use swayid_core::model::ic::Ic;
use swayid_core::model::Model;
use swayid_core::spectral::{frequency_response, FrfOptions};

/// The FRFs of twin set `seed`, one per condition.
fn frfs(recordings: &[swayid_core::recording::Recording]) -> Vec<FrfData> {
    recordings
        .iter()
        .map(|r| FrfData::from_frf(&frequency_response(r, &FrfOptions::default()).unwrap()))
        .collect()
}

/// `data` with its coherence replaced by `coherence(k, point)`.
fn with_coherence(data: &FrfData, coherence: impl Fn(usize) -> f64) -> FrfData {
    let mut out = data.clone();
    for (k, point) in out.points.iter_mut().enumerate() {
        point.coherence = coherence(k);
    }
    out
}

fn fit(data: &[FrfData]) -> JointFitReport {
    let conditions: Vec<JointCondition<'_>> = twins::CONDITIONS
        .iter()
        .zip(data)
        .map(|(name, d)| JointCondition::frf(name, d))
        .collect();
    fit_joint(
        &Ic,
        &twins::BODY,
        &conditions,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
}

/// The condition `c`'s parameter vector of a joint report, in model order.
fn condition_parameters(report: &JointFitReport, c: usize) -> Vec<f64> {
    Ic.parameters()
        .iter()
        .map(|spec| {
            report
                .parameter(twins::CONDITIONS[c], spec.id)
                .unwrap()
                .value
        })
        .collect()
}

/// Estimates of Wp per condition and of Kp, Kd, τD, with their residual SEMs.
fn estimates(report: &JointFitReport) -> Vec<(f64, f64)> {
    twins::CONDITIONS
        .iter()
        .map(|c| report.parameter(c, "Wp").unwrap())
        .chain(["Kp", "Kd", "tau_d"].map(|id| report.parameter(twins::CONDITIONS[0], id).unwrap()))
        .map(|e| (e.value, e.sem_residual.unwrap_or(f64::NAN)))
        .collect()
}

fn truths() -> Vec<f64> {
    let mut t = twins::WP.to_vec();
    t.extend(["Kp", "Kd", "tau_d"].map(|id| twins::truth(0, id)));
    t
}

fn summary(name: &str, rows: &[Vec<(f64, f64)>]) {
    let labels = ["Wp 0.5°", "Wp 1°", "Wp 2°", "Wp 4°", "Kp", "Kd", "tau_d"];
    println!("\n{name} ({} seeds)", rows.len());
    println!("| parameter | truth | mean | SD | bias/SD | median SEM | SD/SEM | ≤1 | ≤2 | ≤3 |");
    for (j, truth) in truths().iter().enumerate() {
        let v: Vec<f64> = rows.iter().map(|r| r[j].0).collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let mut sems: Vec<f64> = rows.iter().map(|r| r[j].1).collect();
        sems.sort_by(f64::total_cmp);
        let median = sems[sems.len() / 2];
        let within = |k: f64| {
            100.0
                * rows
                    .iter()
                    .filter(|r| (r[j].0 - truth).abs() <= k * r[j].1)
                    .count() as f64
                / n
        };
        println!(
            "| {} | {truth} | {mean:.4} | {sd:.4} | {:+.2} | {median:.4} | {:.2} | {:.1} | {:.1} | {:.1} |",
            labels[j],
            (mean - truth) / sd,
            sd / median,
            within(1.0),
            within(2.0),
            within(3.0)
        );
    }
}

#[test]
#[ignore = "the experiments behind docs/joint-fit.md's account of the Wp bias at 0.5°"]
fn joint_bias_experiments() {
    let seeds: u64 = std::env::var("SWAYID_BIAS_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let clean_recordings = twins::twins_with_noise(0, 0.0, 0.0);
    let clean = frfs(&clean_recordings);
    let cycles = frequency_response(&clean_recordings[0], &FrfOptions::default())
        .unwrap()
        .cycles_analysed as f64;

    // (b) The stimulus of the noisy twins is the noise-free one, sample for sample.
    let noisy = twins::twins(1);
    for (a, b) in noisy.iter().zip(&clean_recordings) {
        assert_eq!(a.stimulus.as_deref(), b.stimulus.as_deref());
    }
    println!("stimulus: identical to the noise-free twins' (noise on the response only)");

    // The true noise-to-stimulus ratio per point, q = M·E|H − H₀|², from an
    // ensemble of other seeds (10 001 …): with a noise-free periodic
    // stimulus H = H₀ + N̄/X, so E|H − H₀|² = E|N|²/(M|X|²).
    let ensemble = 200u64;
    let mut q = vec![vec![0.0; clean[0].points.len()]; 4];
    let mut mean_rel = vec![vec![Complex64::new(0.0, 0.0); clean[0].points.len()]; 4];
    let mut mean_log_gain = vec![vec![0.0; clean[0].points.len()]; 4];
    let mut weighted_log_gain = [(0.0, 0.0); 4];
    let mut sd_log_gain = vec![vec![0.0; clean[0].points.len()]; 4];
    for seed in 10_001..10_001 + ensemble {
        let data = frfs(&twins::twins(seed));
        for c in 0..4 {
            for (i, (p, p0)) in data[c].points.iter().zip(&clean[c].points).enumerate() {
                let d = p.h - p0.h;
                q[c][i] += cycles * d.norm_sqr() / ensemble as f64;
                mean_rel[c][i] += d / p0.h / ensemble as f64;
                let lg = (p.h.norm() / p0.h.norm()).ln();
                mean_log_gain[c][i] += lg / ensemble as f64;
                sd_log_gain[c][i] += lg * lg / ensemble as f64;
                if (0.05..=2.05).contains(&p.f_hz) {
                    let w = p.coherence / (1.0 + p.f_hz);
                    weighted_log_gain[c].0 += w * lg;
                    weighted_log_gain[c].1 += w;
                }
            }
        }
    }
    for c in 0..4 {
        let in_band: Vec<usize> = (0..clean[c].points.len())
            .filter(|&i| (0.05..=2.05).contains(&clean[c].points[i].f_hz))
            .collect();
        let m = in_band.len() as f64;
        let rel = in_band.iter().map(|&i| mean_rel[c][i]).sum::<Complex64>() / m;
        let lg = in_band.iter().map(|&i| mean_log_gain[c][i]).sum::<f64>() / m;
        let sd = (in_band
            .iter()
            .map(|&i| sd_log_gain[c][i] - mean_log_gain[c][i].powi(2))
            .sum::<f64>()
            / m)
            .sqrt();
        let true_coh = in_band
            .iter()
            .map(|&i| {
                let h2 = clean[c].points[i].h.norm_sqr();
                h2 / (h2 + q[c][i])
            })
            .sum::<f64>()
            / m;
        println!(
            "{}: over {ensemble} seeds and the band's {m} points: mean (H − H₀)/H₀ = {:.4}{:+.4}i (SE of one point's mean ≈ {:.4}); mean ln|H/H₀| = {lg:+.4} (per-point SD {sd:.3}); coherence-weighted mean ln|H/H₀| = {:+.4}; mean true coherence {true_coh:.3}",
            twins::CONDITIONS[c],
            rel.re,
            rel.im,
            sd / (ensemble as f64).sqrt(),
            weighted_log_gain[c].0 / weighted_log_gain[c].1,
        );
    }

    let mut rows: Vec<Vec<Vec<(f64, f64)>>> = vec![Vec::new(); 5];
    for seed in 1..=seeds {
        let data = frfs(&twins::twins(seed));
        // (A) The paper's weights: the coherence estimated from the same cycles.
        let a = fit(&data);
        // (B) The true coherence, |H₀|²/(|H₀|² + q).
        let b: Vec<FrfData> = (0..4)
            .map(|c| {
                with_coherence(&data[c], |i| {
                    let h2 = clean[c].points[i].h.norm_sqr();
                    h2 / (h2 + q[c][i])
                })
            })
            .collect();
        // (D) No coherence weight: every point γ² = 1.
        let d: Vec<FrfData> = data.iter().map(|x| with_coherence(x, |_| 1.0)).collect();
        // (C) The coherence at the model: the point's own noise-to-stimulus
        // ratio q̂ = |H|²(1 − γ̂²)/γ̂² (the cycle-to-cycle scatter, independent of
        // the cycle mean for Gaussian noise) against the fitted model's
        // |H_m|², from fit A, then once more from that fit.
        let at_model = |report: &JointFitReport| -> Vec<FrfData> {
            (0..4)
                .map(|c| {
                    let p = condition_parameters(report, c);
                    with_coherence(&data[c], |i| {
                        let point = &data[c].points[i];
                        if point.coherence <= 0.0 {
                            return 0.0;
                        }
                        let q_hat = point.h.norm_sqr() * (1.0 - point.coherence) / point.coherence;
                        let hm2 = Ic
                            .frequency_response(point.f_hz, &p, &twins::BODY)
                            .norm_sqr();
                        hm2 / (hm2 + q_hat)
                    })
                })
                .collect()
        };
        let c1 = fit(&at_model(&a));
        let c2 = fit(&at_model(&c1));
        for (k, report) in [&a, &fit(&b), &c1, &c2, &fit(&d)].into_iter().enumerate() {
            rows[k].push(estimates(report));
        }
    }
    for (k, name) in [
        "(A) estimated coherence (the paper's eq. 4)",
        "(B) true coherence |H₀|²/(|H₀|² + q)",
        "(C1) coherence at the model, from (A)",
        "(C2) coherence at the model, from (C1)",
        "(D) no coherence weight (γ² = 1)",
    ]
    .iter()
    .enumerate()
    {
        summary(name, &rows[k]);
    }
}
