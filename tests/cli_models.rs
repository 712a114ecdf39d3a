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
