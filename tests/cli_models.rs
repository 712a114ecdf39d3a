//! The model families through the command line: `--model` of `fit` and
//! `simulate` takes every family the core lists; a family without a
//! time-domain loop, or needing two FRFs, is refused naming `--model`.

use crate::common::cli::{assert_success, scratch_dir, swayid_in};

fn parameter(doc: &serde_json::Value, id: &str) -> (f64, String) {
    let p = &doc["parameters"][id];
    (
        p["value"].as_f64().unwrap(),
        p["unit"].as_str().unwrap().to_owned(),
    )
}

/// A noise-free simulation of each time-domain family, fitted back with the
/// same family: the truth comes back (within the sampled stimulus's
/// first-order-hold effect on the FRF, a few tenths of a per cent).
#[test]
fn simulate_and_fit_the_pid_and_activation_families() {
    let dir = scratch_dir("cli-models");
    for (model, extra, truth) in [
        ("ic-pid", "Ki=120", ("Ki", 120.0, "N·m/(rad·s)")),
        ("ic-activation", "tau_a=0.05", ("tau_a", 0.05, "s")),
    ] {
        let file = format!("{model}.json");
        let out = swayid_in(
            &dir,
            &[
                "simulate",
                "--model",
                model,
                "--cycles",
                "6",
                "--mass",
                "75",
                "--height",
                "1.8",
                "--param",
                "Kp=950",
                "--param",
                extra,
                "--param",
                "tau_d=0.08",
                "--format",
                "json",
            ],
        );
        assert_success(&out);
        std::fs::write(dir.join(&file), &out.stdout).unwrap();
        let recording: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(recording["truth"]["model"], model);
        let out = swayid_in(&dir, &["fit", &file, "--model", model, "--format", "json"]);
        assert_success(&out);
        let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(fit["model"], model);
        let (id, expected, unit) = truth;
        let (value, got_unit) = parameter(&fit, id);
        assert_eq!(got_unit, unit);
        assert!(
            (value - expected).abs() < 0.05 * expected,
            "{model} {id}: {value} vs truth {expected}"
        );
        let (kp, _) = parameter(&fit, "Kp");
        assert!((kp - 950.0).abs() < 0.02 * 950.0, "{model} Kp {kp}");
        assert!(
            fit["vaf_pct"].as_f64().unwrap() > 99.0,
            "{model}: {}",
            fit["vaf_pct"]
        );
    }
}

#[test]
fn families_the_command_cannot_run_are_refused_naming_the_flag() {
    let dir = scratch_dir("cli-models-refused");
    let out = swayid_in(
        &dir,
        &[
            "simulate",
            "--model",
            "impedance",
            "--cycles",
            "1",
            "--mass",
            "75",
            "--height",
            "1.8",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--model") && stderr.contains("impedance is driven by a joint torque"),
        "{stderr}"
    );
    let out = swayid_in(
        &dir,
        &[
            "simulate", "--model", "ic-dual", "--cycles", "1", "--mass", "75", "--height", "1.8",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ic-dual is driven by two stimuli"));
    let out = swayid_in(
        &dir,
        &[
            "simulate", "--cycles", "2", "--mass", "75", "--height", "1.8", "--format", "json",
        ],
    );
    assert_success(&out);
    std::fs::write(dir.join("trial.json"), &out.stdout).unwrap();
    let out = swayid_in(&dir, &["fit", "trial.json", "--model", "ic-dual"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("ic-dual predicts 2 FRFs at once"),
        "{stderr}"
    );
    // A surface-tilt recording is not a torque experiment.
    let out = swayid_in(&dir, &["fit", "trial.json", "--model", "impedance"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("impedance predicts joint angle over the applied joint torque (rad/(N·m)), but the recording's stimulus_kind is angle"),
        "{stderr}"
    );
}

/// A torque-perturbation trial as a lab's CSV (torque in N·m, angle in
/// degrees): `--stimulus-kind torque --model impedance` gives back the
/// impedance its response was made with, and the FRF is in rad/(N·m).
#[test]
fn a_torque_csv_fits_the_impedance() {
    use swayid_core::model::{model_by_name, REFERENCE_BODY};
    let dir = scratch_dir("cli-models-torque");
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(100.0, 3.0, 4))
        .unwrap();
    let (torque, cycle) = (signal.position, signal.cycle_samples);
    let truth = [0.06, 0.25, 4.5, 0.0];
    let model = model_by_name("impedance").unwrap();
    let one_cycle = swayid_core::fit::vaf::periodic_response(&torque[..cycle], 100.0, |f| {
        model.frequency_response(f, &truth, &REFERENCE_BODY)
    })
    .unwrap();
    let mut csv = String::from("time,torque_nm,angle_deg\n");
    for (i, t) in torque.iter().enumerate() {
        let angle = one_cycle[i % cycle].to_degrees();
        csv.push_str(&format!("{},{t},{angle}\n", i as f64 / 100.0));
    }
    std::fs::write(dir.join("torque.csv"), csv).unwrap();
    let common = [
        "torque.csv",
        "--stimulus-kind",
        "torque",
        "--stimulus-column",
        "torque_nm",
        "--response-column",
        "angle_deg",
        "--preset",
        "prts-80",
    ];
    let mut frf_args = vec!["frf"];
    frf_args.extend(common);
    frf_args.extend(["--format", "json"]);
    let out = swayid_in(&dir, &frf_args);
    assert_success(&out);
    let frf: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(frf["unit"], "rad/(N·m)");
    // The lowest harmonic (0.05 Hz): 1/(K − I w² + i B w), in rad/(N·m).
    let w = 2.0 * std::f64::consts::PI * 0.05;
    let expected = 1.0 / ((4.5 - 0.06 * w * w).powi(2) + (0.25 * w).powi(2)).sqrt();
    let gain = frf["frequencies"][0]["gain"].as_f64().unwrap();
    assert!(
        (gain - expected).abs() < 1e-9 * expected,
        "{gain} vs {expected}"
    );
    let mut fit_args = vec!["fit"];
    fit_args.extend(common);
    fit_args.extend([
        "--model",
        "impedance",
        "--fix",
        "tau_d=0",
        "--format",
        "json",
    ]);
    let out = swayid_in(&dir, &fit_args);
    assert_success(&out);
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (id, expected) in [("I", 0.06), ("B", 0.25), ("K", 4.5)] {
        let (value, _) = parameter(&fit, id);
        assert!((value - expected).abs() < 1e-6 * expected, "{id}: {value}");
    }
    let mut ic_args = vec!["fit"];
    ic_args.extend(common);
    let out = swayid_in(&dir, &ic_args);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("stimulus_kind is torque"));
}
