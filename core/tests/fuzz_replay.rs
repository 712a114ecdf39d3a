//! The fuzz targets' seed corpus and every input that once crashed them
//! (fuzz/corpus/<target>/, fuzz/regressions/<target>/), replayed through the
//! same harness the fuzzer runs (fuzz/harness.rs), so they are checked on
//! every test run without the fuzzer.

#[path = "../../fuzz/harness.rs"]
mod harness;

use std::path::PathBuf;

/// The files of `fuzz/<kind>/<target>/`, sorted by name.
fn inputs(kind: &str, target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz")
        .join(kind)
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&path).unwrap())
        })
        .filter(|(name, _)| !name.starts_with('.'))
        .collect();
    files.sort();
    files
}

fn replay(target: &str, run: fn(&[u8])) -> usize {
    let mut count = 0;
    for kind in ["corpus", "regressions"] {
        for (name, data) in inputs(kind, target) {
            let outcome = std::panic::catch_unwind(|| run(&data));
            assert!(outcome.is_ok(), "fuzz/{kind}/{target}/{name} panics");
            count += 1;
        }
    }
    count
}

#[test]
fn csv_recording_corpus_and_crashes() {
    assert!(replay("csv_recording", harness::csv_recording) >= 4);
}

#[test]
fn json_recording_corpus_and_crashes() {
    assert!(replay("json_recording", harness::json_recording) >= 3);
}

#[test]
fn mat_recording_corpus_and_crashes() {
    assert!(replay("mat_recording", harness::mat_recording) >= 4);
}

#[test]
fn c3d_recording_corpus_and_crashes() {
    assert!(replay("c3d_recording", harness::c3d_recording) >= 1);
}

#[test]
fn frf_points_corpus_and_crashes() {
    assert!(replay("frf_points", harness::frf_points) >= 3);
}

#[test]
fn study_config_corpus_and_crashes() {
    assert!(replay("study_config", harness::study_config) >= 3);
}

/// The seeds are real inputs, not noise: each parses (so the fuzzer starts
/// from inputs that reach the analysis).
#[test]
fn seeds_parse() {
    use swayid_core::app::study::StudyConfig;
    use swayid_core::recording::{Recording, RecordingFormat};
    for (name, data) in inputs("corpus", "json_recording") {
        let text = String::from_utf8(data).unwrap();
        assert!(Recording::from_json_str(&text).is_ok(), "{name}");
    }
    for (name, data) in inputs("corpus", "frf_points") {
        let text = String::from_utf8(data).unwrap();
        assert!(
            swayid_core::frf_points::FrfPoints::from_text(&text).is_ok(),
            "{name}"
        );
    }
    // Each binary seed parses with at least one of the ways the harness
    // reads it.
    for (name, data) in inputs("corpus", "mat_recording") {
        let parses = harness::mat_options()
            .iter()
            .any(|o| Recording::from_bytes(&data, RecordingFormat::Mat, o).is_ok());
        assert!(parses, "{name}");
    }
    for (name, data) in inputs("corpus", "c3d_recording") {
        let parses = harness::c3d_options()
            .iter()
            .all(|o| Recording::from_bytes(&data, RecordingFormat::C3d, o).is_ok());
        assert!(parses, "{name}");
    }
    for (name, data) in inputs("corpus", "study_config") {
        if name.ends_with(".toml") {
            let text = String::from_utf8(data).unwrap();
            assert!(StudyConfig::from_toml_str(&text).is_ok(), "{name}");
        }
    }
}

#[test]
fn npy_recording_corpus_and_crashes() {
    assert!(replay("npy_recording", harness::npy_recording) >= 4);
}

#[test]
fn f64le_recording_corpus_and_crashes() {
    assert!(replay("f64le_recording", harness::f64le_recording) >= 3);
}
