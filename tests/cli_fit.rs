//! `swayid fit` flags end to end: the band, fixed parameters, bounds and
//! start count reach the fit, and a reader that stops early is no error.

use crate::common::cli::{run, run_ok, scratch_dir, simulate_noisy_subject};

#[test]
fn band_fix_bound_and_starts_flags_reach_the_fit() {
    let dir = scratch_dir("cli-fit-flags");
    let recording = simulate_noisy_subject(&dir, "4", &["--format", "json"]);
    let out = run_ok(
        &dir,
        &[
            "fit",
            "/dev/stdin",
            "--band",
            "0.05,1.05",
            "--fix",
            "Kf=0",
            "--bound",
            "Kp=300,3000",
            "--starts",
            "3",
            "--format",
            "json",
        ],
        &recording,
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["band_hz"], serde_json::json!([0.05, 1.05]));
    // Odd harmonics of a 20 s period in [0.05, 1.05] Hz: 0.05, 0.15, …, 1.05.
    assert_eq!(report["frequencies_used"], 11);
    assert_eq!(report["starts"], 3);
    let kf = &report["parameters"]["Kf"];
    assert_eq!(
        (kf["value"].as_f64(), kf["fixed"].as_bool()),
        (Some(0.0), Some(true))
    );
    let kp = &report["parameters"]["Kp"];
    assert_eq!(
        (kp["lower"].as_f64(), kp["upper"].as_f64()),
        (Some(300.0), Some(3000.0))
    );
    assert!((300.0..=3000.0).contains(&kp["value"].as_f64().unwrap()));
    // τF has no effect once KF = 0: it alone has no SEM, the others keep theirs.
    assert!(report["parameters"]["tau_f"]["sem"].is_null());
    assert!(report["parameters"]["Kd"]["sem"].as_f64().unwrap() > 0.0);
}

#[test]
fn malformed_band_and_unknown_parameter_are_named() {
    let dir = scratch_dir("cli-fit-errors");
    let recording = simulate_noisy_subject(&dir, "5", &["--format", "json"]);
    let out = run(&dir, &["fit", "/dev/stdin", "--band", "0.05"], &recording);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(r#"--band: "0.05" is not LOW,HIGH"#), "{err}");
    let out = run(
        &dir,
        &["fit", "/dev/stdin", "--bound", "Kq=1,2"],
        &recording,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--bound Kq: not a parameter of ic; allowed: Wp, Kp, Kd, tau_d, tau_f, Kf"),
        "{err}"
    );
}
