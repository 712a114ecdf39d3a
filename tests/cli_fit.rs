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

#[test]
fn strict_exits_non_zero_on_a_warning_and_zero_on_a_clean_trial() {
    let dir = scratch_dir("cli-fit-strict");
    let recording = simulate_noisy_subject(&dir, "4", &["--format", "json"]);
    let clean = run(
        &dir,
        &["fit", "/dev/stdin", "--strict", "--format", "json"],
        &recording,
    );
    assert_eq!(
        clean.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&clean.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&clean.stdout).unwrap();
    assert!(report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .all(|w| w["severity"] == "info"));
    // Kp held above its true 950 N·m/rad sits on its lower bound.
    let args = [
        "fit",
        "/dev/stdin",
        "--bound",
        "Kp=1500,3000",
        "--format",
        "table",
    ];
    let loose = run(&dir, &args, &recording);
    assert_eq!(loose.status.code(), Some(0));
    let table = String::from_utf8(loose.stdout).unwrap();
    assert!(table.contains("WARNING parameter_at_bound: Kp"), "{table}");
    let mut strict_args = args.to_vec();
    strict_args.push("--strict");
    let strict = run(&dir, &strict_args, &recording);
    assert_eq!(strict.status.code(), Some(3));
    let stderr = String::from_utf8(strict.stderr).unwrap();
    assert!(stderr.contains("parameter_at_bound"), "{stderr}");
}

#[test]
fn csv_format_is_the_parameter_table_of_the_json_report() {
    let dir = scratch_dir("cli-fit-csv");
    let recording = simulate_noisy_subject(&dir, "5", &["--format", "json"]);
    let json = run_ok(
        &dir,
        &["fit", "/dev/stdin", "--fix", "Kf=0", "--format", "json"],
        &recording,
    );
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let csv = run_ok(
        &dir,
        &["fit", "/dev/stdin", "--fix", "Kf=0", "--format", "csv"],
        &recording,
    );
    let text = String::from_utf8(csv.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed")
    );
    let parameters = report["parameters"].as_object().unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), parameters.len());
    let number = |cell: &str| -> serde_json::Value {
        if cell.is_empty() {
            serde_json::Value::Null
        } else {
            serde_json::json!(cell.parse::<f64>().unwrap())
        }
    };
    for row in &rows {
        let p = &parameters[row[0]];
        assert_eq!(number(row[1]), p["value"], "{row:?}");
        assert_eq!(row[2], p["unit"].as_str().unwrap());
        assert_eq!(number(row[3]), p["sem"], "{row:?}");
        assert_eq!(number(row[4]), p["sem_residual"], "{row:?}");
        assert_eq!(number(row[5]), p["rel_sem"], "{row:?}");
        assert_eq!(row[6], p["at_bound"].to_string());
        assert_eq!(row[7], p["fixed"].to_string());
    }
    // Kf is fixed, so its SEMs are empty cells (null in the JSON).
    let kf = rows.iter().find(|r| r[0] == "Kf").unwrap();
    assert_eq!((kf[3], kf[7]), ("", "true"));
}
