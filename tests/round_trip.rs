//! Round trip through the real pipeline: `simulate` (noise-free, prts-80,
//! 6 cycles at 100 Hz, the first skipped as transient) → `Recording` →
//! `analysis::fit_recording` (FRF → fit) recovers the simulation's
//! parameters; and the CLI (`swayid simulate --format json | swayid fit
//! --format json`) gives what the library gives.
//!
//! What limits the recovery (measured, see docs/sem-calibration.md):
//! - the hold response: the simulator drives the loop with the stimulus
//!   piecewise linear between samples (exactly the PRTS), so the sampled
//!   FRF is H·sinc²(f/fs), a gain 1.4e-3 low at 2.05 Hz with no phase
//!   error. It moves Wp, Kp, Kd, τD by 1e-4–3e-4 and τF, KF by up to 3e-3;
//! - the transient: one skipped 20 s cycle leaves part of the slow
//!   force-feedback mode (time constant of order τF) in the averaged cycles;
//!   for τF = 17.4 s this is below the hold's effect, for τF = 40 s it moves
//!   τF and KF by tens of % (they are only weakly identified: their corner
//!   1/(2πτF) lies far below the band, where only KF/τF matters);
//! - the integrator (RK4, 1 ms): a remaining O(h) smear of the torque
//!   feedback's jumps, ≲ 1e-4 in the FRF for these sets.
//!
//! Tolerances: 2e-3 relative for Wp, Kp, Kd, τD (largest measured 7e-4),
//! 1e-2 for τF and KF where τF ≤ 20 s (largest measured 2.4e-3), and for
//! τF = 40 s only KF/τF within 5 % (measured 2.6 %).

use crate::common::cli::{package_root, run_ok};
use crate::common::fixtures::{simulated_recording, IC_IDS as IDS, PASMA};
use swayid_core::app::analysis::fit_recording;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{FitOptions, FitReport};
use swayid_core::model::ic::Ic;
use swayid_core::recording::Recording;
use swayid_core::simulate::NoiseOptions;
use swayid_core::spectral::FrfOptions;
use swayid_core::units::AngleUnit;

/// Other stable sets across the bounds (the last with a slow force feedback).
const OTHERS: [[f64; 6]; 3] = [
    [0.9, 800.0, 250.0, 0.12, 5.0, 0.0030],
    [0.6, 1200.0, 380.0, 0.14, 10.0, 0.0012],
    [0.4, 1500.0, 450.0, 0.15, 40.0, 0.0008],
];

fn noise_free_recording(truth: &[f64]) -> Recording {
    simulated_recording(truth, &NoiseOptions::default())
}

fn fit_of(truth: &[f64]) -> FitReport {
    fit_recording(
        &noise_free_recording(truth),
        &FrfOptions::default(),
        &Ic,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
    .fit
}

fn relative(report: &FitReport, truth: &[f64], j: usize) -> f64 {
    (report.values()[j] - truth[j]).abs() / truth[j]
}

#[test]
fn noise_free_simulation_fits_back_to_its_parameters() {
    for truth in [PASMA, OTHERS[0], OTHERS[1], OTHERS[2]] {
        let report = fit_of(&truth);
        for (j, id) in IDS.iter().enumerate().take(4) {
            let error = relative(&report, &truth, j);
            assert!(error < 2e-3, "{truth:?} {id}: relative error {error:e}");
        }
        if truth[4] <= 20.0 {
            for (j, id) in IDS.iter().enumerate().skip(4) {
                let error = relative(&report, &truth, j);
                assert!(error < 1e-2, "{truth:?} {id}: relative error {error:e}");
            }
        } else {
            let v = report.values();
            let ratio = (v[5] / v[4]) / (truth[5] / truth[4]);
            assert!(
                (ratio - 1.0).abs() < 0.05,
                "{truth:?}: Kf/tau_f off by {ratio}"
            );
        }
        // Eq. 6 against the cycle-averaged series: the fitted model explains
        // the noise-free sway but for ~1e-5 (measured ≥ 99.9993 %).
        let vaf = report.vaf_pct.unwrap();
        assert!(vaf > 99.999, "{truth:?}: VAF {vaf} %");
        assert!(!report.parameters.0.iter().any(|p| p.at_bound));
    }
}

fn swayid(args: &[&str], stdin: Option<&[u8]>) -> Vec<u8> {
    run_ok(package_root(), args, stdin.unwrap_or_default()).stdout
}

#[test]
fn cli_simulate_piped_into_fit_gives_the_library_result() {
    let params: Vec<String> = IDS
        .iter()
        .zip(PASMA)
        .map(|(id, v)| format!("{id}={v}"))
        .collect();
    let mut args = vec![
        "simulate",
        "--preset",
        "prts-80",
        "--cycles",
        "6",
        "--sample-rate",
        "100",
        "--amplitude-pp",
        "1",
        "--m",
        "75",
        "--h",
        "0.83",
        "--J",
        "66",
        "--format",
        "json",
    ];
    for p in &params {
        args.extend(["--param", p.as_str()]);
    }
    let recording_json = swayid(&args, None);
    // A real pipe: `swayid fit` reads its recording from /dev/stdin.
    let fit_json = swayid(
        &["fit", "/dev/stdin", "--format", "json"],
        Some(&recording_json),
    );
    let cli: serde_json::Value = serde_json::from_slice(&fit_json).unwrap();

    // The library on the same recording (degrees, as the CLI writes it).
    let recording =
        Recording::from_json_str(std::str::from_utf8(&recording_json).unwrap()).unwrap();
    assert_eq!(recording.unit, AngleUnit::Deg);
    let library = fit_recording(
        &recording,
        &FrfOptions::default(),
        &Ic,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
    .fit;
    for (j, id) in IDS.iter().enumerate() {
        let value = cli["parameters"][id]["value"].as_f64().unwrap();
        // JSON floats round-trip exactly, and the fit is deterministic.
        assert_eq!(value, library.values()[j], "{id}");
        assert!(
            (value - PASMA[j]).abs() / PASMA[j] < 1e-2,
            "{id}: {value} vs {}",
            PASMA[j]
        );
    }
    assert_eq!(cli["cost"].as_f64().unwrap(), library.cost);
    // The degree recording and the radian one of the library route differ
    // only by the unit conversion's rounding: same parameters to 1e-9.
    let radians = fit_of(&PASMA);
    for j in 0..6 {
        let difference = (radians.values()[j] - library.values()[j]).abs() / PASMA[j];
        assert!(difference < 1e-9, "{}: {difference:e}", IDS[j]);
    }
}
