//! `swayid prts` end to end: the real binary, its stdout and its errors.

use crate::common::cli::{assert_success, csv_table, swayid};

#[test]
fn csv_has_one_row_per_sample_and_the_seed_papers_signal() {
    let out = swayid(&[
        "prts",
        "--preset",
        "prts-80",
        "--sample-rate",
        "100",
        "--amplitude-pp",
        "1",
        "--cycles",
        "6",
    ]);
    assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let (header, rows) = csv_table(&text);
    assert_eq!(header, "time,velocity,position");
    assert_eq!(rows.len(), 6 * 2000);
    assert_eq!(rows[1][0], 0.01);
    assert_eq!(rows[2000][0], 20.0);
    // Position starts at 0 and is back at 0 at the start of every cycle.
    for cycle in 0..6 {
        assert_eq!(rows[cycle * 2000][2], 0.0);
    }
    let (low, high) = rows[..2000]
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(r[2]), h.max(r[2])));
    assert!((high - low - 1.0).abs() < 1e-12);
    // The first state of the seed paper's sequence is +1, the second 0.
    assert!(rows[0][1] > 0.0);
    assert_eq!(rows[25][1], 0.0);
}

#[test]
fn json_carries_period_fundamental_and_excited_frequencies() {
    let out = swayid(&[
        "prts",
        "--order",
        "5",
        "--state-duration",
        "0.25",
        "--sample-rate",
        "20",
        "--amplitude-pp",
        "2",
        "--format",
        "json",
    ]);
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["period_s"], 60.5);
    assert_eq!(doc["states_in_period"], 242);
    assert_eq!(doc["cycle_samples"], 1210);
    assert_eq!(doc["samples"], 1210);
    assert_eq!(doc["unit"], "deg");
    let f = doc["excited_frequencies_hz"].as_array().unwrap();
    assert!((f[0].as_f64().unwrap() - 1.0 / 60.5).abs() < 1e-15);
    assert!((f[1].as_f64().unwrap() - 3.0 / 60.5).abs() < 1e-15);
    // Odd harmonics below the 10 Hz Nyquist frequency: 2k+1 < 605, k = 0..=301.
    assert_eq!(f.len(), 302);
    assert_eq!(doc["position"].as_array().unwrap().len(), 1210);
}

#[test]
fn bad_parameters_fail_with_the_parameter_named() {
    let out = swayid(&[
        "prts",
        "--order",
        "9",
        "--state-duration",
        "0.25",
        "--sample-rate",
        "100",
        "--amplitude-pp",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--order: 9 is out of range; allowed: 2 to 7"),
        "{err}"
    );

    let out = swayid(&[
        "prts",
        "--preset",
        "prts-80",
        "--sample-rate",
        "100",
        "--amplitude-pp",
        "-1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--amplitude-pp: -1"));
    assert!(out.stdout.is_empty(), "nothing is written on error");
}

#[test]
fn help_documents_every_option_with_units() {
    let out = swayid(&["prts", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "--sample-rate <HZ>",
        "--state-duration <SECONDS>",
        "--amplitude-pp <ANGLE>",
        "in Hz",
        "in seconds",
        "--feedback",
        "--seed",
    ] {
        assert!(help.contains(needle), "help lacks {needle:?}:\n{help}");
    }
}

#[test]
fn a_reader_that_stops_early_is_not_an_error() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    // About 1.2 M rows: far more than the pipe holds, so writing must meet
    // the closed pipe after the reader has gone (as with `| head -1`).
    let mut child = Command::new(env!("CARGO_BIN_EXE_swayid"))
        .args([
            "prts",
            "--preset",
            "prts-80",
            "--sample-rate",
            "1000",
            "--amplitude-pp",
            "1",
            "--cycles",
            "60",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert_eq!(first, "time,velocity,position\n");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
}
