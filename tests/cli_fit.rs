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

#[test]
fn bootstrap_flags_add_intervals_and_nothing_else() {
    let dir = scratch_dir("cli-fit-bootstrap");
    let recording = simulate_noisy_subject(&dir, "6", &["--format", "json"]);
    let text = |extra: &[&str]| -> String {
        let mut args = vec!["fit", "/dev/stdin", "--starts", "2", "--format", "json"];
        args.extend(extra);
        String::from_utf8(run_ok(&dir, &args, &recording).stdout).unwrap()
    };
    let json =
        |extra: &[&str]| -> serde_json::Value { serde_json::from_str(&text(extra)).unwrap() };
    let plain = json(&[]);
    let booted_text = text(&["--bootstrap", "12", "--bootstrap-seed", "4"]);
    let booted: serde_json::Value = serde_json::from_str(&booted_text).unwrap();
    assert_eq!(
        booted["bootstrap"],
        serde_json::json!({"resamples": 12, "seed": 4, "failed": 0})
    );
    let intervals = booted["ci95_bootstrap"].as_object().unwrap();
    assert_eq!(intervals.len(), 6);
    // In model order (as written: a `Value` sorts its keys), every free
    // parameter.
    let section = &booted_text[booted_text.find("\"ci95_bootstrap\"").unwrap()..];
    let at = |id: &str| section.find(&format!("\"{id}\":")).unwrap();
    let order = ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"].map(at);
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{section}");
    for (id, interval) in intervals {
        let [lo, hi] = [interval[0].as_f64().unwrap(), interval[1].as_f64().unwrap()];
        assert!(lo < hi, "{id}: [{lo}, {hi}]");
    }
    let mut rest = booted.clone();
    let object = rest.as_object_mut().unwrap();
    for member in [
        "bootstrap",
        "ci95_bootstrap",
        "ci95_bootstrap_basic",
        "ci95_bootstrap_expanded",
        "bootstrap_bias",
    ] {
        assert!(object.remove(member).is_some(), "{member}");
    }
    assert_eq!(rest, plain);
    // The same seed, the same intervals; `--bootstrap` alone is 200 resamples
    // of seed 0.
    assert_eq!(
        json(&["--bootstrap", "12", "--bootstrap-seed", "4"]),
        booted
    );
    let default = json(&["--bootstrap"]);
    assert_eq!(
        (
            &default["bootstrap"]["resamples"],
            &default["bootstrap"]["seed"]
        ),
        (
            &serde_json::json!(swayid_core::fit::bootstrap::DEFAULT_RESAMPLES),
            &serde_json::json!(0)
        )
    );
    let table = run_ok(
        &dir,
        &["fit", "/dev/stdin", "--starts", "2", "--bootstrap", "12"],
        &recording,
    );
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains(
            "bootstrap: 12 resamples (seed 0, 0 failed); 95 % intervals (percentile, basic, expanded basic) and bias:"
        ),
        "{text}"
    );
    // Errors name the flags.
    for (args, message) in [
        (
            &["--bootstrap", "0"][..],
            "--bootstrap: 0 resamples; allowed: 1 to 2000",
        ),
        (
            &["--bootstrap-seed", "3"][..],
            "--bootstrap-seed: given without bootstrap",
        ),
    ] {
        let mut all = vec!["fit", "/dev/stdin"];
        all.extend(args);
        let out = run(&dir, &all, &recording);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{err}");
    }
    let points = dir.join("points.csv");
    std::fs::write(&points, "f_hz,re,im\n0.05,1,0\n0.15,1,0.1\n0.25,0.9,0.2\n0.35,0.8,0.3\n0.45,0.7,0.4\n0.55,0.6,0.5\n").unwrap();
    let out = run(
        &dir,
        &[
            "fit",
            "--frf",
            points.to_str().unwrap(),
            "--mass",
            "75",
            "--height",
            "1.8",
            "--bootstrap",
            "10",
        ],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--bootstrap: resamples the analysed cycles of one recording, and a fit of FRF points (--frf) has none"),
        "{err}"
    );
}
