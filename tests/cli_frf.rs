//! The `swayid frf` command end to end, on the fixtures in `fixtures/`.

use crate::common::cli::{
    assert_success, csv_table, scratch_dir, simulate_noisy_subject, swayid, swayid_in,
};
use num_complex::Complex64;
use std::f64::consts::PI;

#[test]
fn csv_in_csv_out_matches_the_closed_form_of_velocity_over_position() {
    let out = swayid(&[
        "frf",
        "fixtures/prts80_20hz_3cycles.csv",
        "--stimulus-column",
        "position",
        "--response-column",
        "velocity",
        "--cycle-samples",
        "400",
        "--f-max",
        "2",
    ]);
    assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let (header, rows) = csv_table(&text);
    assert!(header.starts_with("f_hz,re,im,gain,phase_deg,coherence,"));
    // Odd harmonics of 0.05 Hz up to 2 Hz.
    assert_eq!(rows.len(), 20);
    for row in &rows {
        let (f, h) = (row[0], Complex64::new(row[1], row[2]));
        let want = 20.0 * (Complex64::from_polar(1.0, 2.0 * PI * f / 20.0) - 1.0);
        assert!(
            (h - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {h} vs {want}"
        );
        assert!((row[5] - 1.0).abs() < 1e-12);
    }
    let summary = String::from_utf8(out.stderr).unwrap();
    assert!(
        summary.contains("3 cycles of 400 samples found, 1 skipped, 2 analysed"),
        "{summary}"
    );
}

#[test]
fn json_recording_with_flag_overrides() {
    let out = swayid(&["frf", "fixtures/hand_example.json", "--format", "json"]);
    assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["periodic_power"], 2.25);
    assert!((v["remnant_power"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(v["cycles_analysed"], 2);
    assert_eq!(v["cycles"]["ignored_trailing_samples"], 1);
    // The square wave's fundamental: the response's first harmonic is
    // −1.5 × the stimulus's (worked from the averaged cycle [2,2,2,5,5,5]).
    let p = &v["frequencies"][0];
    assert!((p["re"].as_f64().unwrap() + 1.5).abs() < 1e-12);

    // --skip 0 analyses the all-zero first cycle too.
    let out = swayid(&[
        "frf",
        "fixtures/hand_example.json",
        "--format",
        "json",
        "--skip",
        "0",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["cycles_analysed"], 3);
}

#[test]
fn bad_input_exits_with_the_precise_message() {
    let out = swayid(&["frf", "fixtures/hand_example.json", "--cycle-samples", "5"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("stimulus is not an odd-harmonic periodic signal with this cycle length; check cycle_samples/start_sample"),
        "{err}"
    );
    let out = swayid(&["frf", "fixtures/prts80_20hz_3cycles.csv"]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--response-column: the file has no column \"response\"; columns found: [\"time\", \"velocity\", \"position\"]"),
        "{err}"
    );
}

#[test]
fn convert_writes_what_was_read_from_a_lab_file() {
    let dir = crate::common::cli::scratch_dir("convert");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("trial.csv");
    std::fs::write(
        &file,
        "% lab export\nT_ms;Platform;Sway\nms;deg;deg\n0;1,5;0,25\n20;-1,5;\n40;1,5;0,75\n",
    )
    .unwrap();
    let path = file.to_string_lossy().into_owned();
    let args = [
        "convert",
        &path,
        "--comment",
        "%",
        "--units-row",
        "--time-column",
        "1",
        "--stimulus-column",
        "platform",
        "--response-column",
        "SWAY",
        "--gaps",
        "interpolate",
        "--preset",
        "prts-80",
    ];
    let out = swayid(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // 20 ms steps: 50 Hz; the blank cell is the mean of its neighbours.
    assert_eq!(doc["sample_rate_hz"], 50.0);
    assert_eq!(doc["stimulus"], serde_json::json!([1.5, -1.5, 1.5]));
    assert_eq!(doc["response"], serde_json::json!([0.25, 0.5, 0.75]));
    assert_eq!(doc["input"]["gaps_filled"], 1);
    assert_eq!(doc["prts"]["order"], 4);
    let mut csv_args = args.to_vec();
    csv_args.extend(["--format", "csv"]);
    let out = swayid(&csv_args);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        "time,stimulus,response\n0.0,1.5,0.25\n0.02,-1.5,0.5\n0.04,1.5,0.75\n"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--align auto` finds the first full PRTS cycle of a simulated recording
/// given a 3.7 s lead-in at rest, so the FRF is that of the same recording
/// without the lead-in (an independent route: nothing to find there).
#[test]
fn align_auto_skips_a_lead_in_of_a_simulated_recording() {
    let dir = scratch_dir("frf-align-auto");
    let trial = simulate_noisy_subject(&dir, "11", &["--format", "json"]);
    std::fs::write(dir.join("trial.json"), &trial).unwrap();
    // 3.7 s at 100 Hz: the platform at rest, the subject still.
    let lead_in = 370;
    let mut led: serde_json::Value = serde_json::from_slice(&trial).unwrap();
    for signal in ["stimulus", "response"] {
        let samples = led[signal].as_array_mut().unwrap();
        samples.splice(0..0, std::iter::repeat_n(serde_json::json!(0.0), lead_in));
    }
    std::fs::write(dir.join("led.json"), led.to_string()).unwrap();

    let frf = |args: &[&str]| -> serde_json::Value {
        let out = swayid_in(&dir, &[&["frf", "--format", "json"], args].concat());
        assert_success(&out);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let plain = frf(&["trial.json"]);
    let aligned = frf(&["led.json", "--align", "auto"]);
    let found = &aligned["input"]["alignment"];
    assert_eq!(found["start_sample"], lead_in, "{found}");
    assert!(
        found["correlation_peak"].as_f64().unwrap() > 0.99,
        "{found}"
    );
    assert_eq!(aligned["cycles_analysed"], plain["cycles_analysed"]);
    assert_eq!(aligned["frequencies"], plain["frequencies"]);
    // Without alignment the lead-in shifts every window: a different FRF.
    let unaligned = frf(&["led.json"]);
    assert_ne!(unaligned["frequencies"], plain["frequencies"]);
}
