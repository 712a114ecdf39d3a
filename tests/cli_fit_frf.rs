//! `swayid fit --frf FILE`: the FRF JSON `swayid frf` writes for a
//! recording, turned into points here, gives the parameters `swayid fit`
//! gives for the recording itself (same band); the gain/phase CSV of the
//! same FRF agrees to the solver's tolerance; output formats, plots,
//! `--strict` and the errors name the file's rows and the flags.

use crate::common::cli::{run, run_ok, scratch_dir, simulate_noisy_subject};
use serde_json::{json, Value};
use std::fmt::Write as _;

fn report(stdout: &[u8]) -> Value {
    serde_json::from_slice(stdout).unwrap()
}

#[test]
fn points_of_a_recordings_frf_give_the_recordings_fit() {
    let dir = scratch_dir("cli-fit-frf-same");
    let recording = simulate_noisy_subject(&dir, "7", &["--format", "json"]);
    std::fs::write(dir.join("trial.json"), &recording).unwrap();
    let frf = report(&run_ok(&dir, &["frf", "trial.json", "--format", "json"], &[]).stdout);
    let frequencies = frf["frequencies"].as_array().unwrap();
    let points: Vec<Value> = frequencies
        .iter()
        .map(|p| json!({"f_hz": p["f_hz"], "re": p["re"], "im": p["im"], "coherence": p["coherence"]}))
        .collect();
    std::fs::write(
        dir.join("points.json"),
        json!({"points": points, "label": "trial"}).to_string(),
    )
    .unwrap();
    let subject = ["--mass", "75", "--height", "1.8"];
    let fit_args = |input: &[&str]| {
        let mut args = vec!["fit"];
        args.extend(input);
        args.extend(subject);
        args.extend(["--format", "json"]);
        report(&run_ok(&dir, &args, &[]).stdout)
    };
    let of_recording = fit_args(&["trial.json"]);
    let of_points = fit_args(&["--frf", "points.json"]);
    // The same points in the same band: the same optimum, bit for bit.
    assert_eq!(of_points["parameters"], of_recording["parameters"]);
    assert_eq!(of_points["cost"], of_recording["cost"]);
    assert_eq!(of_points["band_hz"], json!([0.05, 2.05]));
    assert_eq!(of_points["band_hz"], of_recording["band_hz"]);
    assert_eq!(of_points["frequencies_used"], 21);
    assert!(of_recording["vaf_pct"].is_f64());
    assert_eq!(of_points["vaf_pct"], Value::Null);
    assert_eq!(of_points["vaf_measured_pct"], Value::Null);
    assert!(of_points["vaf_note"]
        .as_str()
        .unwrap()
        .contains("time series"));

    // The same FRF as gain and phase (degrees), in a CSV with coherence.
    let mut csv = String::from("# written from swayid frf\nf_hz,gain,phase_deg,coherence\n");
    for p in frequencies {
        writeln!(
            csv,
            "{},{},{},{}",
            p["f_hz"], p["gain"], p["phase_deg"], p["coherence"]
        )
        .unwrap();
    }
    std::fs::write(dir.join("points.csv"), csv).unwrap();
    let of_csv = fit_args(&["--frf", "points.csv"]);
    for (id, estimate) in of_recording["parameters"].as_object().unwrap() {
        let (a, b) = (
            estimate["value"].as_f64().unwrap(),
            of_csv["parameters"][id]["value"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-6 * a.abs(), "{id}: {a} against {b}");
    }
}

fn write_points(dir: &std::path::Path, name: &str, coherence: f64) {
    let mut csv = String::from("f_hz,re,im,coherence\n");
    // A smooth low-pass FRF, H = 1/(1 + i f/0.5) · e^(−i 2π f 0.15).
    for k in 0..21 {
        let f = (2 * k + 1) as f64 / 20.0;
        let h = num_complex::Complex64::new(1.0, 0.0) / num_complex::Complex64::new(1.0, f / 0.5)
            * num_complex::Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f * 0.15);
        writeln!(csv, "{f},{},{},{coherence}", h.re, h.im).unwrap();
    }
    std::fs::write(dir.join(name), csv).unwrap();
}

#[test]
fn formats_plots_strict_and_errors() {
    let dir = scratch_dir("cli-fit-frf-flags");
    write_points(&dir, "low.csv", 0.2);
    let subject = ["--mass", "75", "--height", "1.8"];
    let with = |extra: &[&str]| {
        let mut args = vec!["fit", "--frf", "low.csv"];
        args.extend(subject);
        args.extend(extra);
        args.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run_with = |extra: &[&str]| {
        let args = with(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        run(&dir, &args, &[])
    };

    // CSV: the parameter table, one row per IC parameter.
    let out = run_with(&["--format", "csv", "--plot", "bode.svg"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let ids: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(ids, ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"]);
    let svg = std::fs::read_to_string(dir.join("bode.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("points"),
        "{}",
        &svg[..200.min(svg.len())]
    );

    // Median γ² 0.2 < 0.5: low_coherence, so --strict exits 3.
    let out = run_with(&["--format", "json", "--strict"]);
    assert_eq!(out.status.code(), Some(3));
    let fit = report(&out.stdout);
    let codes: Vec<&str> = fit["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"low_coherence"), "{codes:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("low_coherence"));

    // Recording-only flags and the time-series plot are refused with --frf.
    for extra in [
        &["--cycle-samples", "2000"][..],
        &["--binning", "peterka"],
        &["--timeseries-plot", "t.svg"],
    ] {
        let out = run_with(extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("'--frf <FILE.csv|json>' cannot be used with")
                && stderr.contains(extra[0]),
            "{stderr}"
        );
    }

    // A bad cell names its column, row and line; no subject names the flags.
    std::fs::write(
        dir.join("bad.csv"),
        "f_hz,gain,phase_deg\n0.05,1,0\n0.15,-2,0\n",
    )
    .unwrap();
    let out = run(
        &dir,
        &["fit", "--frf", "bad.csv", "--mass", "75", "--height", "1.8"],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "swayid: reading bad.csv: gain[1]: -2 on line 3 is not allowed; allowed: |H| from 0.000001 to 1000000"
    );
    let out = run(&dir, &["fit", "--frf", "low.csv"], &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("fitting low.csv: --mass/--height: the fit needs the subject's body"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A band holding fewer points than free parameters names --band.
    let out = run_with(&["--band", "0.04,0.2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("2 frequencies in the band"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The fenced block of `language` in README's section on FRF points.
fn readme_block(language: &str) -> String {
    let readme =
        std::fs::read_to_string(crate::common::cli::package_root().join("README.md")).unwrap();
    let section = readme
        .split("## Fitting FRF points directly")
        .nth(1)
        .unwrap();
    let start = section.find(&format!("```{language}\n")).unwrap() + language.len() + 4;
    section[start..start + section[start..].find("```").unwrap()].to_string()
}

#[test]
fn the_readme_examples_of_frf_points_run() {
    let dir = scratch_dir("cli-fit-frf-readme");
    std::fs::write(dir.join("normative.csv"), readme_block("csv")).unwrap();
    let shell = readme_block("sh");
    let command = shell
        .lines()
        .find(|l| l.starts_with("swayid fit --frf"))
        .unwrap();
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    let out = run_ok(&dir, &args, &[]);
    let fit = report(&out.stdout);
    assert_eq!(fit["frequencies_used"], 8);
    // The table is the IC model with Kp = 1.55 m g h (1118.9 N·m/rad for
    // this subject) rounded to 3 or 4 digits: the fit comes back close.
    assert!(fit["cost"].as_f64().unwrap() < 1e-5, "{}", fit["cost"]);
    let kp = fit["parameters"]["Kp"]["value"].as_f64().unwrap();
    assert!((kp - 1118.9).abs() < 0.05 * 1118.9, "Kp = {kp}");
    assert!(std::fs::read_to_string(dir.join("bode.svg"))
        .unwrap()
        .starts_with("<svg"));
    let points = swayid_core::frf_points::FrfPoints::from_json_str(&readme_block("json")).unwrap();
    assert_eq!(points.points.len(), 2);
    assert_eq!(points.label.as_deref(), Some("normative"));
}
