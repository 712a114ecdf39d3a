//! `swayid stimulus …` end to end: the real binary, its stdout and its
//! errors, checked against closed forms and a DFT written out here.

use crate::common::cli::{assert_success, csv_table, swayid};
use std::f64::consts::{PI, TAU};

/// |X_k|² of `values` at bins `0..bins`, by the DFT's definition.
fn power(values: &[f64], bins: usize) -> Vec<f64> {
    let n = values.len() as f64;
    (0..bins)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (i, v) in values.iter().enumerate() {
                let angle = TAU * k as f64 * i as f64 / n;
                re += v * angle.cos();
                im -= v * angle.sin();
            }
            re * re + im * im
        })
        .collect()
}

#[test]
fn optimised_odd_multisine_has_its_power_on_the_odd_lines_and_a_low_crest_factor() {
    let out = swayid(&[
        "stimulus",
        "multisine",
        "--period",
        "20",
        "--sample-rate",
        "50",
        "--lines",
        "odd",
        "--f-max",
        "3.05",
        "--phases",
        "optimised",
        "--amplitude-pp",
        "2",
        "--format",
        "json",
    ]);
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let position: Vec<f64> = serde_json::from_value(doc["position"].clone()).unwrap();
    assert_eq!(position.len(), 1000);
    assert_eq!(doc["samples"], 1000);
    assert_eq!(doc["period_s"], 20.0);
    let excited: Vec<f64> = serde_json::from_value(doc["excited_frequencies_hz"].clone()).unwrap();
    let expected: Vec<f64> = (0..31).map(|m| (2 * m + 1) as f64 / 20.0).collect();
    assert_eq!(excited, expected);
    // Crest factor recomputed from the samples, and the document's.
    let peak = position.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (position.iter().map(|v| v * v).sum::<f64>() / 1000.0).sqrt();
    assert!(peak / rms <= 1.5, "crest factor {}", peak / rms);
    assert!((doc["crest_factor"].as_f64().unwrap() - peak / rms).abs() < 1e-12);
    let (low, high) = position
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
    assert!((high - low - 2.0).abs() < 1e-12);
    // Power on the 31 odd harmonics only; harmonics 0…499 cover the band.
    let p = power(&position, 500);
    let total: f64 = p.iter().sum();
    let off: f64 = p
        .iter()
        .enumerate()
        .filter(|&(k, _)| !(k % 2 == 1 && k <= 61))
        .map(|(_, p)| p)
        .sum();
    assert!(off < 1e-12 * total, "{}", off / total);
    // Peak velocity of the samples, the exact derivative: no larger than
    // Σ a_i ω_i.
    let a = doc["lines"]["amplitudes"][0].as_f64().unwrap();
    let bound: f64 = (0..31).map(|m| a * TAU * (2 * m + 1) as f64 / 20.0).sum();
    let peak_velocity = doc["peak_velocity"].as_f64().unwrap();
    assert!(peak_velocity > 0.0 && peak_velocity <= bound);
}

#[test]
fn stepped_sine_csv_spans_the_papers_twelve_steps() {
    let out = swayid(&[
        "stimulus",
        "stepped-sine",
        "--freqs",
        "0.1:0.65:0.05",
        "--periods",
        "10",
        "--sample-rate",
        "20",
        "--amplitude-pp",
        "4",
    ]);
    assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let (header, rows) = csv_table(&text);
    assert_eq!(header, "time,velocity,position");
    // Σ 10 / f over 0.1, 0.15, …, 0.65 Hz, sampled at 20 Hz.
    let duration: f64 = (0..12).map(|i| 10.0 / (0.1 + 0.05 * i as f64)).sum();
    assert_eq!(rows.len(), (duration * 20.0).ceil() as usize);
    // The first step: 2 sin(2π 0.1 t).
    for row in &rows[..2000] {
        let t = row[0];
        assert!((row[2] - 2.0 * (TAU * 0.1 * t).sin()).abs() < 1e-12);
        assert!((row[1] - 2.0 * TAU * 0.1 * (TAU * 0.1 * t).cos()).abs() < 1e-12);
    }
}

#[test]
fn a_design_beyond_the_platform_is_refused_naming_the_limit() {
    // 2 sin(2π t): peak velocity 4π = 12.566 deg/s at the samples t = 0, 1, ….
    let args = |limit: &'static str| {
        vec![
            "stimulus",
            "sum-of-sines",
            "--freqs",
            "1",
            "--amplitudes",
            "2",
            "--duration",
            "2",
            "--sample-rate",
            "100",
            "--max-velocity",
            limit,
        ]
    };
    let out = swayid(&args("12"));
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "--max-velocity: the design's peak velocity is {} deg/s, above the platform's limit; allowed: at most 12 deg/s",
            4.0 * PI
        )),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
    assert_success(&swayid(&args("12.6")));

    for (flags, message) in [
        (
            vec!["multisine", "--period", "20", "--sample-rate", "100"],
            "--f-max: required with --lines odd",
        ),
        (
            vec![
                "multisine",
                "--period",
                "20",
                "--sample-rate",
                "100",
                "--f-max",
                "50",
            ],
            "--f-max: 50 Hz is not below the Nyquist frequency 50 Hz",
        ),
        (
            vec![
                "stepped-sine",
                "--freqs",
                "0.1:0.65",
                "--sample-rate",
                "100",
            ],
            "--freqs: \"0.1:0.65\" is not",
        ),
    ] {
        let mut all = vec!["stimulus"];
        all.extend(flags);
        let out = swayid(&all);
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{all:?}: {stderr}");
    }
}
