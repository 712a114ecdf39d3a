//! `swayid fit-joint` end to end: two simulated recordings of one subject
//! with different proprioceptive weights give back each Wp and the shared
//! controller of the simulation; conditions are the file stems or the
//! --condition names; the CSV is the tidy table; errors name the flag or
//! the file.

use crate::common::cli::{run, run_ok, scratch_dir, simulate_noisy_subject};
use serde_json::Value;

/// Two trials of the tests' noisy subject: Wp 0.9 at 0.5° and 0.6 at 2°.
fn trials(dir: &std::path::Path) {
    for (name, wp, amplitude, seed) in [("small", "0.9", "0.5", "5"), ("large", "0.6", "2", "6")] {
        let bytes = simulate_noisy_subject(
            dir,
            seed,
            &["--param", &format!("Wp={wp}"), "--amplitude-pp", amplitude],
        );
        std::fs::write(dir.join(format!("{name}.csv")), bytes).unwrap();
    }
}

#[test]
fn each_condition_gets_its_own_wp_and_the_controller_is_shared() {
    let dir = scratch_dir("cli-fit-joint");
    trials(&dir);
    let flags = ["--preset", "prts-80", "--mass", "75", "--height", "1.8"];
    let mut args = vec!["fit-joint", "small.csv", "large.csv", "--format", "json"];
    args.extend(flags);
    let out = run_ok(&dir, &args, &[]);
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["conditions"], serde_json::json!(["small", "large"]));
    assert_eq!(
        report["per_condition_parameters"],
        serde_json::json!(["Wp"])
    );
    // The simulation's truth: Wp per trial, the default controller of the
    // subject (Pasma et al. 2017 rescaled by m g h) shared.
    let wp = |c: &str| report["per_condition"][c]["Wp"]["value"].as_f64().unwrap();
    assert!((wp("small") - 0.9).abs() < 0.1, "small Wp {}", wp("small"));
    assert!((wp("large") - 0.6).abs() < 0.05, "large Wp {}", wp("large"));
    assert!(report["parameters"]["Wp"].is_null());
    let tau_d = report["parameters"]["tau_d"]["value"].as_f64().unwrap();
    assert!((tau_d - 0.097).abs() < 0.01, "tau_d {tau_d}");
    for fit in report["condition_fits"].as_array().unwrap() {
        assert!(fit["vaf_pct"].as_f64().unwrap() > 80.0, "{fit}");
        assert_eq!(fit["frequencies_used"], 21);
    }

    let mut args = vec![
        "fit-joint",
        "small.csv",
        "large.csv",
        "--condition",
        "0.5deg",
        "--condition",
        "2deg",
        "--format",
        "csv",
    ];
    args.extend(flags);
    let out = run_ok(&dir, &args, &[]);
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("condition,id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed")
    );
    let rows: Vec<&str> = lines.collect();
    // Kp, Kd, tau_d, tau_f, Kf shared; then Wp of each condition.
    assert_eq!(rows.len(), 7);
    assert!(rows[0].starts_with(",Kp,"), "{}", rows[0]);
    assert!(rows[5].starts_with("0.5deg,Wp,"), "{}", rows[5]);
    assert!(rows[6].starts_with("2deg,Wp,"), "{}", rows[6]);
}

#[test]
fn errors_name_the_flag_or_the_file() {
    let dir = scratch_dir("cli-fit-joint-errors");
    trials(&dir);
    let base = [
        "fit-joint",
        "small.csv",
        "large.csv",
        "--preset",
        "prts-80",
        "--mass",
        "75",
        "--height",
        "1.8",
    ];
    let stderr = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(extra);
        let out = run(&dir, &args, &[]);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8(out.stderr).unwrap()
    };
    let e = stderr(&["--condition", "a"]);
    assert!(e.contains("--condition: 1 given for 2 files"), "{e}");
    let e = stderr(&["--condition", "a", "--condition", "a"]);
    assert!(
        e.contains("--condition 2: \"a\" is already the condition of members[0]"),
        "{e}"
    );
    let e = stderr(&["--per-condition", "Wq"]);
    assert!(
        e.contains("--per-condition: \"Wq\" is not a parameter of model ic"),
        "{e}"
    );
    let e = stderr(&["--per-condition", "Wp", "--fix", "Wp=0.8"]);
    assert!(e.contains("--per-condition: Wp is fixed"), "{e}");
    let e = stderr(&["--f-max", "0.01"]);
    assert!(e.contains("small.csv: --f-max"), "{e}");
}

#[test]
fn a_study_section_fits_jointly_in_batch() {
    let dir = scratch_dir("cli-fit-joint-batch");
    trials(&dir);
    std::fs::write(
        dir.join("study.toml"),
        r#"
[defaults]
subject = { mass_kg = 75, height_m = 1.8 }
[defaults.recording]
preset = "prts-80"

[[joint]]
name = "amplitudes"
files = ["small.csv", "large.csv"]
conditions = ["0.5deg", "2deg"]

[[joint]]
name = "missing"
files = ["small.csv", "absent.csv"]
"#,
    )
    .unwrap();
    let out = run(&dir, &["batch", "."], &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The second section names a file that is not there: the run fails, the first is written.
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("joint[1].files[1]: \"absent.csv\" is not a recording of the study"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(dir.join("results/joint-amplitudes.json")).unwrap();
    let report: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(report["conditions"], serde_json::json!(["0.5deg", "2deg"]));
    let wp = |c: &str| report["per_condition"][c]["Wp"]["value"].as_f64().unwrap();
    assert!(
        (wp("0.5deg") - 0.9).abs() < 0.1 && (wp("2deg") - 0.6).abs() < 0.05,
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("results/joint-amplitudes.csv")).unwrap();
    assert!(csv.starts_with("condition,id,value,"), "{csv}");
    assert!(!dir.join("results/joint-missing.json").exists());
}
