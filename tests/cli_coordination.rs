//! `swayid coordination` end to end on a trial written here with known
//! ankle and hip phases at every step.

use crate::common::cli::{csv_table, run_ok, scratch_dir, swayid_in};
use std::f64::consts::TAU;
use std::fmt::Write;

/// Steps 0.1:0.65:0.05 Hz, 4 periods each, at 50 Hz: ankle 2 sin(ωt + 15°)
/// and hip 3 sin(ωt − 5°) below 0.4 Hz (relative phase 20°), ankle 0.5
/// sin(ωt + 100°) and hip 4 sin(ωt − 60°) from 0.4 Hz (160°).
fn trial() -> String {
    let mut text = String::from("time,ankle,hip\n");
    for (t, ankle, hip) in trial_rows() {
        writeln!(text, "{t},{ankle},{hip}").unwrap();
    }
    text
}

/// The trial's time (s), ankle and hip angles (deg) at 50 Hz.
fn trial_rows() -> Vec<(f64, f64, f64)> {
    let frequencies: Vec<f64> = (0..12).map(|i| 0.1 + 0.05 * i as f64).collect();
    let starts: Vec<f64> = frequencies
        .iter()
        .scan(0.0, |t, f| {
            let start = *t;
            *t += 4.0 / f;
            Some(start)
        })
        .collect();
    let end = starts[11] + 4.0 / 0.65;
    let n = (end * 50.0).ceil() as usize;
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / 50.0;
        let step = starts.iter().rposition(|&s| t >= s - 1e-12).unwrap();
        let f = frequencies[step];
        let w = TAU * f * (t - starts[step]);
        let (aa, pa, ah, ph) = if step < 6 {
            (2.0, 15f64, 3.0, -5f64)
        } else {
            (0.5, 100f64, 4.0, -60f64)
        };
        let ankle = aa * (w + pa.to_radians()).sin();
        let hip = ah * (w + ph.to_radians()).sin();
        rows.push((t, ankle, hip));
    }
    rows
}

#[test]
fn relative_phase_and_transition_of_a_known_trial() {
    let dir = scratch_dir("coordination");
    std::fs::write(dir.join("trial.csv"), trial()).unwrap();
    let args = [
        "coordination",
        "trial.csv",
        "--ankle-column",
        "ankle",
        "--hip-column",
        "hip",
        "--steps",
        "0.1:0.65:0.05",
        "--periods",
        "4",
        "--skip-periods",
        "1",
    ];
    let out = run_ok(&dir, &args, &[]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let steps = doc["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 12);
    for (i, step) in steps.iter().enumerate() {
        let expected = if i < 6 { 20.0 } else { 160.0 };
        let phase = step["relative_phase_deg"].as_f64().unwrap();
        assert!((phase - expected).abs() < 1.0, "step {i}: {phase}");
        let mode = if i < 6 { "in-phase" } else { "anti-phase" };
        assert_eq!(step["mode"], mode);
        assert_eq!(step["periods_analysed"], 3);
    }
    assert_eq!(doc["transition_frequency_hz"], 0.4);

    let mut csv_args = args.to_vec();
    csv_args.extend(["--format", "csv"]);
    let out = run_ok(&dir, &csv_args, &[]);
    let text = String::from_utf8(out.stdout).unwrap();
    let (header, rows) = csv_table(&text);
    assert!(header.starts_with("frequency_hz,relative_phase_deg,relative_phase_sd_deg"));
    assert_eq!(rows.len(), 12);
    assert_eq!(rows[0][4], 1.0);
    assert_eq!(rows[11][4], 0.0);

    // The figure: one marker per step; the in-phase steps (20°) sit below
    // the anti-phase ones (160°), at increasing frequency left to right.
    let mut plot_args = args.to_vec();
    plot_args.extend(["--plot", "phase.svg"]);
    run_ok(&dir, &plot_args, &[]);
    let svg = std::fs::read_to_string(dir.join("phase.svg")).unwrap();
    let tree = roxmltree::Document::parse(&svg).unwrap();
    let marks: Vec<(f64, f64)> = tree
        .descendants()
        .filter(|n| n.has_tag_name("circle") && n.attribute("class") == Some("mean"))
        .map(|n| {
            let at = |a| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (at("cx"), at("cy"))
        })
        .collect();
    assert_eq!(marks.len(), 12);
    assert!(marks.windows(2).all(|w| w[1].0 > w[0].0));
    assert!((marks[0].1 - marks[5].1).abs() < 1.0);
    assert!(marks[6].1 < marks[5].1 - 50.0);

    // Steps beyond the recording are refused naming --steps.
    let mut long = args.to_vec();
    long[9] = "6";
    let out = swayid_in(&dir, &long);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--steps: step "), "{stderr}");
}

#[test]
fn joint_angles_from_hip_and_shoulder_markers() {
    // The same trial as markers, by forward kinematics written out here: for
    // a 1.8 m body the hip joint is 0.491 · 1.8 = 0.8838 m above the ankle
    // (Winter 1990); a hip marker 0.9 m up the legs sits at 0.9 sin θ_L
    // (in mm), a shoulder marker 1.45 m above the ankle on the trunk at
    // 0.8838 sin θ_L + (1.45 − 0.8838) sin(θ_L + θ_H). The legs' angle is
    // the ankle angle and the trunk's relative to the legs the hip angle,
    // so the analysis finds the trial's 20° and 160°.
    let dir = scratch_dir("coordination-markers");
    let mut text = String::from("time,hip_marker,shoulder_marker\n");
    for (t, ankle, hip) in trial_rows() {
        let (legs, trunk) = (ankle.to_radians(), (ankle + hip).to_radians());
        let x_hip = 0.9 * legs.sin() * 1000.0;
        let x_shoulder = (0.8838 * legs.sin() + (1.45 - 0.8838) * trunk.sin()) * 1000.0;
        writeln!(text, "{t},{x_hip},{x_shoulder}").unwrap();
    }
    std::fs::write(dir.join("markers.csv"), text).unwrap();
    let args = [
        "coordination",
        "markers.csv",
        "--hip-height",
        "0.9",
        "--shoulder-height",
        "1.45",
        "--marker-body-height",
        "1.8",
        "--marker-unit",
        "mm",
        "--steps",
        "0.1:0.65:0.05",
        "--periods",
        "4",
    ];
    let out = run_ok(&dir, &args, &[]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["unit"], "deg");
    let steps = doc["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 12);
    for (i, step) in steps.iter().enumerate() {
        let (expected, ankle) = if i < 6 { (20.0, 2.0) } else { (160.0, 0.5) };
        let phase = step["relative_phase_deg"].as_f64().unwrap();
        assert!((phase - expected).abs() < 1.0, "step {i}: {phase}");
        let amplitude = step["ankle"]["amplitude"].as_f64().unwrap();
        assert!(
            (amplitude - ankle).abs() < 0.02 * ankle,
            "step {i}: {amplitude}"
        );
    }
    assert_eq!(doc["transition_frequency_hz"], 0.4);

    // A marker column the file lacks is named by this command's flag.
    let mut missing = args.to_vec();
    missing.extend(["--shoulder-marker-column", "acromion"]);
    let out = swayid_in(&dir, &missing);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--shoulder-marker-column: the file has no column \"acromion\""),
        "{stderr}"
    );
    assert!(!stderr.contains("shoulder_column"), "{stderr}");
    // Heights without the body height are refused by the parser.
    let out = swayid_in(&dir, &args[..6]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--marker-body-height"), "{stderr}");
}
