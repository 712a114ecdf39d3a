//! `swayid simulate` end to end: flags → recording on stdout.

use crate::common::cli::{assert_success, csv_table, swayid};

#[test]
fn csv_recording_has_every_sample_in_degrees() {
    let out = swayid(&[
        "simulate", "--cycles", "2", "--mass", "75", "--height", "1.8", "--param", "Kp=950",
    ]);
    assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let (header, rows) = csv_table(&text);
    assert_eq!(header, "time,stimulus,response");
    // 2 periods of 20 s at 100 Hz.
    assert_eq!(rows.len(), 4000);
    // prts-80 at 1° peak to peak.
    let (lo, hi) = rows.iter().fold((f64::MAX, f64::MIN), |(lo, hi), r| {
        (lo.min(r[1]), hi.max(r[1]))
    });
    assert!((hi - lo - 1.0).abs() < 1e-9, "stimulus range {}", hi - lo);
    // The body sways, by less than a few times the tilt.
    let sway = rows.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    assert!(sway > 0.05 && sway < 2.0, "sway {sway}");
}

#[test]
fn json_recording_and_errors() {
    let out = swayid(&[
        "simulate",
        "--cycles",
        "1",
        "--m",
        "75",
        "--h",
        "0.83",
        "--J",
        "66",
        "--format",
        "json",
        "--unit",
        "rad",
        "--amplitude-pp",
        "0.0175",
    ]);
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["cycle_samples"], 2000);
    assert_eq!(doc["unit"], "rad");
    assert_eq!(doc["subject"]["J_kgm2"], 66.0);
    assert_eq!(doc["response"].as_array().unwrap().len(), 2000);
    let out = swayid(&[
        "simulate", "--cycles", "1", "--mass", "75", "--height", "1.8", "--param", "Kp=400",
        "--param", "Kf=0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unstable closed loop"));
}

#[test]
fn simulate_keeps_the_truth_in_json_and_in_a_side_file_for_csv() {
    let dir = crate::common::cli::scratch_dir("truth");
    std::fs::create_dir_all(&dir).unwrap();
    let base = [
        "simulate",
        "--mass",
        "75",
        "--height",
        "1.8",
        "--cycles",
        "2",
        "--param",
        "Kp=950",
        "--noise-torque",
        "1.5",
        "--seed",
        "7",
    ];
    let mut json_args = base.to_vec();
    json_args.extend(["--format", "json"]);
    let out = crate::common::cli::run_ok(&dir, &json_args, &[]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth = &doc["truth"];
    assert_eq!(truth["model"], "ic");
    assert_eq!(truth["parameters"]["Kp"], 950.0);
    assert_eq!(truth["seed"], 7);
    assert_eq!(truth["noise_torque_rms_nm"], 1.5);
    assert_eq!(
        truth["subject"],
        serde_json::json!({"mass_kg": 75.0, "height_m": 1.8})
    );
    let mut csv_args = base.to_vec();
    csv_args.extend(["--truth-out", "truth.json"]);
    let out = crate::common::cli::run_ok(&dir, &csv_args, &[]);
    // The CSV itself stays a plain table.
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("time,stimulus,response\n"));
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("truth.json")).unwrap()).unwrap();
    assert_eq!(&side, truth);
    std::fs::remove_dir_all(&dir).unwrap();
}
