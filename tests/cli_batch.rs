//! `swayid batch` and `swayid group` end to end on a study folder made by
//! `swayid simulate` with fixed seeds.

use crate::common::cli::{
    assert_success, scratch_dir, simulate_noisy_subject, swayid_in as swayid,
};
use std::path::{Path, PathBuf};

fn study(name: &str) -> PathBuf {
    let dir = scratch_dir(name);
    std::fs::create_dir_all(dir.join("study")).unwrap();
    for seed in ["1", "2", "3"] {
        let recording = simulate_noisy_subject(&dir, seed, &[]);
        std::fs::write(dir.join(format!("study/s0{seed}.csv")), recording).unwrap();
    }
    std::fs::write(dir.join("study/bad.csv"), "time,stimulus,response\n0,1,x\n").unwrap();
    std::fs::write(
        dir.join("study/subjects.csv"),
        "file,mass_kg,height_m,condition\ns01.csv,75,1.8,eo\ns02.csv,75,1.8,eo\ns03.csv,75,1.8,ec\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("study/study.toml"),
        "subjects_csv = \"subjects.csv\"\ngroup_by = \"condition\"\n[defaults]\nf_max_hz = 2.5\n[defaults.recording]\nprts = \"prts-80\"\n[files.\"s03.csv\"]\nmodel = \"ic\"\n",
    )
    .unwrap();
    dir
}

fn read(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn batch_writes_a_row_per_file_groups_by_condition_and_is_reproducible() {
    let dir = study("batch");
    let out = swayid(&dir, &["batch", "study", "--jobs", "2", "--out", "r1"]);
    // The bad file fails, the run goes on, the exit code says so.
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains("4 recordings, 3 ok, 1 failed"), "{log}");

    let mut reader = csv::Reader::from_path(dir.join("r1/results.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let files: Vec<&str> = rows.iter().map(|r| &r[col("file")]).collect();
    assert_eq!(files, ["bad.csv", "s01.csv", "s02.csv", "s03.csv"]);
    assert_eq!(&rows[0][col("status")], "error");
    assert_eq!(&rows[0][col("error_field")], "response[0]");
    for row in &rows[1..] {
        assert_eq!(&row[col("status")], "ok");
        // simulate's loop uses the model's default start, tau_d = 0.1 s; the
        // noise is small, so the estimate lies within 3 SEM of it.
        let tau: f64 = row[col("tau_d")].parse().unwrap();
        let sem: f64 = row[col("tau_d_sem")].parse().unwrap();
        assert!((tau - 0.1).abs() < 3.0 * sem + 1e-3, "tau_d {tau} ± {sem}");
        let vaf: f64 = row[col("vaf_pct")].parse().unwrap();
        assert!(vaf > 90.0, "{vaf}");
        // 3 of the 4 simulated cycles analysed; odd harmonics up to 2.05 Hz: 21.
        assert_eq!(&row[col("cycles_analysed")], "3");
        assert_eq!(&row[col("frequencies_used")], "21");
    }
    assert_eq!(&rows[1][col("condition")], "eo");
    assert_eq!(&rows[3][col("condition")], "ec");

    let groups = std::fs::read_to_string(dir.join("r1/groups.csv")).unwrap();
    let lines: Vec<&str> = groups.lines().collect();
    assert!(lines[1].starts_with("ec,1,s03.csv,ok,"), "{groups}");
    assert!(lines[2].starts_with("eo,2,s01.csv;s02.csv,ok,"), "{groups}");
    let group: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("r1/group-eo.json")).unwrap()).unwrap();
    assert_eq!(
        group["group"]["members"],
        serde_json::json!(["s01.csv", "s02.csv"])
    );
    assert_eq!(group["group"]["frequencies"].as_array().unwrap().len(), 25);

    // Same study, one worker, plots on: the shared outputs are byte-identical.
    let again = swayid(
        &dir,
        &["batch", "study", "--jobs", "1", "--out", "r2", "--plots"],
    );
    assert_eq!(again.status.code(), Some(1));
    let first = read(&dir.join("r1"));
    let second: Vec<_> = read(&dir.join("r2"))
        .into_iter()
        .filter(|(n, _)| !n.ends_with(".svg"))
        .collect();
    assert_eq!(first, second);
    assert!(
        dir.join("r2/s01.csv.bode.svg").exists() && dir.join("r2/group-eo.timeseries.svg").exists()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn group_command_averages_and_refuses_a_different_grid() {
    let dir = study("group");
    let out = swayid(
        &dir,
        &[
            "group",
            "study/s01.csv",
            "study/s02.csv",
            "--prts",
            "prts-80",
            "--f-max",
            "2.5",
            "--fit",
            "--mass",
            "75",
            "--height",
            "1.8",
        ],
    );
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = doc["group"]["frequencies"].as_array().unwrap();
    assert_eq!(points.len(), 25);
    assert!(points[0]["gain_sd"].as_f64().unwrap() >= 0.0);
    assert!(doc["fit"]["vaf_pct"].as_f64().unwrap() > 90.0);
    // A recording at 40 Hz has the same frequencies but cycles of 800
    // samples: its cycle average cannot join, and the error names it.
    let out = swayid(
        &dir,
        &[
            "simulate",
            "--mass",
            "75",
            "--height",
            "1.8",
            "--cycles",
            "3",
            "--sample-rate",
            "40",
            "--seed",
            "4",
        ],
    );
    std::fs::write(dir.join("slow.csv"), out.stdout).unwrap();
    let out = swayid(
        &dir,
        &[
            "group",
            "study/s01.csv",
            "slow.csv",
            "--prts",
            "prts-80",
            "--f-max",
            "2.5",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("recording_ids: [\"slow.csv\"]") && err.contains("800 samples at 40 Hz"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn batch_fits_a_group_with_the_study_defaults_not_its_first_member_settings() {
    let dir = study("batch-group-rule");
    // The defaults fix Kf = 0; the first member of group "eo" (s01) has a
    // fit table of its own that frees it. The group follows the defaults,
    // as `POST /v1/groups/{id}/fits` and `swayid group` follow the fit
    // options given for the group.
    std::fs::write(
        dir.join("study/study.toml"),
        "subjects_csv = \"subjects.csv\"\ngroup_by = \"condition\"\n[defaults.recording]\nprts = \"prts-80\"\n\
         [defaults.fit]\nfixed = { Kf = 0 }\n[files.\"s01.csv\".fit]\nstarts = 2\n",
    )
    .unwrap();
    swayid(&dir, &["batch", "study", "--jobs", "1", "--out", "r"]);
    let read_json = |name: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join("r").join(name)).unwrap()).unwrap()
    };
    let member = read_json("s01.csv.json");
    let kf = |doc: &serde_json::Value| doc["parameters"]["Kf"]["fixed"].as_bool().unwrap();
    assert!(
        !kf(&member["fit"]),
        "s01's own fit frees Kf: {}",
        member["fit"]["parameters"]["Kf"]
    );
    let group = read_json("group-eo.json");
    assert!(kf(&group["fit"]), "the group fit follows the defaults");
    assert_eq!(
        group["fit"]["parameters"]["Kf"]["value"].as_f64(),
        Some(0.0)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The simulated recording as a lab exports it: a comment, a header
/// `time,platform_deg,cog_deg` with a units row, time in ms.
fn lab_export(plain: &[u8]) -> String {
    let text = String::from_utf8_lossy(plain);
    let mut out =
        String::from("# exported by the lab's tool\ntime,platform_deg,cog_deg\nms,deg,deg\n");
    for line in text.lines().skip(1) {
        let mut cells = line.split(',');
        let t: f64 = cells.next().unwrap().parse().unwrap();
        let rest: Vec<&str> = cells.collect();
        out.push_str(&format!("{},{}\n", t * 1000.0, rest.join(",")));
    }
    out
}

#[test]
fn batch_reads_lab_headed_files_with_the_configs_input_options() {
    let dir = scratch_dir("batch-lab");
    std::fs::create_dir_all(dir.join("plain")).unwrap();
    std::fs::create_dir_all(dir.join("lab")).unwrap();
    let plain = simulate_noisy_subject(&dir, "5", &[]);
    std::fs::write(dir.join("plain/s05.csv"), &plain).unwrap();
    std::fs::write(dir.join("lab/s05.csv"), lab_export(&plain)).unwrap();
    let common = "[defaults]\nf_max_hz = 2.5\nsubject = { mass_kg = 75, height_m = 1.8 }\n";
    std::fs::write(
        dir.join("plain/study.toml"),
        format!("{common}[defaults.recording]\npreset = \"prts-80\"\n"),
    )
    .unwrap();
    // The response by position (3), the old `prts` spelling still accepted.
    std::fs::write(
        dir.join("lab/study.toml"),
        format!("{common}[defaults.recording]\nprts = \"prts-80\"\nstimulus_column = \"platform_deg\"\nresponse_column = \"3\"\ncomment = \"#\"\nunits_row = true\n"),
    )
    .unwrap();
    for study in ["plain", "lab"] {
        let out = swayid(&dir, &["batch", study, "--jobs", "1"]);
        assert_success(&out);
    }
    // The same samples, read either way, give the same fit (the rate from
    // the time column in ms × 1e-3 is the same double here).
    let plain = std::fs::read_to_string(dir.join("plain/results/results.csv")).unwrap();
    let lab = std::fs::read_to_string(dir.join("lab/results/results.csv")).unwrap();
    let fields = |text: &str| -> Vec<String> {
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        header
            .iter()
            .zip(row)
            .filter(|(h, _)| {
                ["status", "tau_d", "Kp", "vaf_pct", "cycles_analysed"].contains(&h.as_str())
            })
            .map(|(h, v)| format!("{h}={v}"))
            .collect()
    };
    assert_eq!(fields(&lab), fields(&plain));
    assert!(fields(&lab).contains(&"status=ok".to_string()), "{lab}");
    // Without the options the lab's file fails, and the error names the
    // option and the columns found.
    std::fs::write(
        dir.join("lab/study.toml"),
        format!("{common}[defaults.recording]\npreset = \"prts-80\"\n"),
    )
    .unwrap();
    let out = swayid(&dir, &["batch", "lab", "--jobs", "1"]);
    assert_eq!(out.status.code(), Some(1));
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        log.contains("stimulus_column") || log.contains("response_column"),
        "{log}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_example_study_runs_as_the_readme_says_and_init_writes_a_valid_template() {
    let dir = scratch_dir("example-study");
    let study = dir.join("study");
    std::fs::create_dir_all(&study).unwrap();
    let example = crate::common::cli::package_root().join("examples/study");
    for file in ["make.sh", "study.toml", "subjects.csv"] {
        std::fs::copy(example.join(file), study.join(file)).unwrap();
    }
    let status = std::process::Command::new("bash")
        .arg(study.join("make.sh"))
        .env("SWAYID", env!("CARGO_BIN_EXE_swayid"))
        .status()
        .unwrap();
    assert!(status.success());
    let out = swayid(&dir, &["batch", "study"]);
    assert_success(&out);
    let results = std::fs::read_to_string(study.join("results/results.csv")).unwrap();
    assert_eq!(results.lines().count(), 5, "{results}");
    let groups = std::fs::read_to_string(study.join("results/groups.csv")).unwrap();
    assert!(
        groups.contains("eyes-closed") && groups.contains("eyes-open"),
        "{groups}"
    );
    // --init writes the template once and refuses to overwrite it.
    let out = swayid(&dir, &["batch", "--init", "new"]);
    assert_success(&out);
    let template = std::fs::read_to_string(dir.join("new/study.toml")).unwrap();
    assert!(template.contains("[defaults.recording]"));
    let out = swayid(&dir, &["batch", "--init", "new"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
