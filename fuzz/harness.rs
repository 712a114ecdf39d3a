//! What each fuzz target does with one input, shared by the fuzz targets
//! (fuzz/fuzz_targets/) and the regression tests that replay the corpus and
//! every crash found (core/tests/fuzz_replay.rs), so both run the same code.
//!
//! Every input must give a value or an error, never a panic; inputs that
//! parse are carried on through the cycle resolution and the FRF, where a
//! hostile recording would do its damage.

use swayid_core::app::study::{StudyConfig, SubjectTable};
use swayid_core::recording::{InputOptions, Recording, RecordingFormat};
use swayid_core::spectral::{frequency_response, FrfOptions};

/// Parses CSV text (with a sample rate, markers and cycle length the first
/// bytes and the length choose) and analyses it.
pub fn csv_recording(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let given_rate = data.first().is_some_and(|b| b % 2 == 0);
    // With an odd second byte the response comes from hip and shoulder markers.
    let markers = data.get(1).is_some_and(|b| b % 2 == 1);
    let options = InputOptions {
        sample_rate_hz: given_rate.then_some(100.0),
        hip_height_m: markers.then_some(0.9),
        shoulder_height_m: markers.then_some(1.4),
        marker_body_height_m: markers.then_some(1.8),
        ..InputOptions::default()
    };
    if let Ok(mut recording) = Recording::from_csv_str(&text, &options) {
        recording.cycle_samples = Some(4 + data.len() % 13);
        recording.skip_cycles = 0;
        analyse(&recording);
    }
}

/// Parses a MATLAB level-5 file with each of [`mat_options`] (the bytes are
/// the whole file, so none of them choose the options) and analyses what
/// parses.
pub fn mat_recording(data: &[u8]) {
    for options in mat_options() {
        if let Ok(recording) = Recording::from_bytes(data, RecordingFormat::Mat, &options) {
            analyse(&recording);
        }
    }
}

/// How the MAT fixtures are read: a struct's columns by label, a matrix's
/// columns by position, and vectors by their default names.
pub fn mat_options() -> [InputOptions; 3] {
    [
        InputOptions {
            variable: Some("trial".into()),
            stimulus_column: Some("platform".into()),
            response_column: Some("SWAY".into()),
            ..InputOptions::default()
        },
        InputOptions {
            stimulus_column: Some("1".into()),
            response_column: Some("2".into()),
            sample_rate_hz: Some(100.0),
            ..InputOptions::default()
        },
        InputOptions::default(),
    ]
}

/// Parses a C3D file with each of [`c3d_options`] and analyses what parses.
pub fn c3d_recording(data: &[u8]) {
    for options in c3d_options() {
        if let Ok(recording) = Recording::from_bytes(data, RecordingFormat::C3d, &options) {
            analyse(&recording);
        }
    }
}

/// How the C3D fixture is read: both signals from analog channels, and the
/// platform angle and the sway from markers.
pub fn c3d_options() -> [InputOptions; 2] {
    [
        InputOptions {
            stimulus_column: Some("platform".into()),
            response_column: Some("sway".into()),
            ..InputOptions::default()
        },
        InputOptions {
            platform_markers: Some("PLAT_F,PLAT_B".into()),
            hip_column: Some("HIP".into()),
            shoulder_column: Some("SHO".into()),
            hip_height_m: Some(0.9),
            shoulder_height_m: Some(1.45),
            marker_body_height_m: Some(1.8),
            ..InputOptions::default()
        },
    ]
}

/// Reads raw little-endian float64 rows with each of [`array_options`]
/// (columns, a time column, markers) and analyses what reads.
pub fn f64le_recording(data: &[u8]) {
    for options in array_options(None) {
        if let Ok(recording) = Recording::from_bytes(data, RecordingFormat::F64le, &options) {
            analyse(&recording);
        }
    }
}

/// Reads a NumPy `.npy` file with each of [`array_options`] for as many
/// columns as its header claims (up to four), and analyses what reads.
pub fn npy_recording(data: &[u8]) {
    for columns in 1..=4 {
        for options in array_options(Some(columns)) {
            if let Ok(recording) = Recording::from_bytes(data, RecordingFormat::Npy, &options) {
                analyse(&recording);
            }
        }
    }
}

/// How arrays are read: stimulus and response with a given rate and a
/// cycle length; time, stimulus and response (the rate from time); the
/// response from hip and shoulder markers. `columns` keeps those with that
/// many columns.
pub fn array_options(columns: Option<usize>) -> Vec<InputOptions> {
    let all = [
        InputOptions {
            columns: Some("stimulus,response".into()),
            sample_rate_hz: Some(100.0),
            cycle_samples: Some(4),
            skip_cycles: Some(0),
            ..InputOptions::default()
        },
        InputOptions {
            columns: Some("time,stimulus,response".into()),
            cycle_samples: Some(5),
            skip_cycles: Some(0),
            gaps: Some(swayid_core::recording::options::GapPolicy::Interpolate),
            ..InputOptions::default()
        },
        InputOptions {
            columns: Some("stimulus,hip,shoulder,extra".into()),
            sample_rate_hz: Some(50.0),
            hip_height_m: Some(0.9),
            shoulder_height_m: Some(1.4),
            marker_body_height_m: Some(1.8),
            cycle_samples: Some(4),
            ..InputOptions::default()
        },
    ];
    all.into_iter()
        .filter(|o| {
            columns.is_none_or(|k| {
                o.columns
                    .as_deref()
                    .is_some_and(|c| c.split(',').count() == k)
            })
        })
        .collect()
}

/// Parses a canonical JSON recording and analyses it. The reader's fast
/// path (the number arrays parsed where they stand) must read exactly
/// what serde reads: the same values bit for bit, and an error wherever
/// serde has one.
pub fn json_recording(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    // A recording is only ever an object (serde also reads a struct from an
    // array of its fields).
    if !text.trim_start().starts_with('[') {
        let parsed = Recording::parse_json_str(&text);
        match serde_json::from_str::<Recording>(&text) {
            Err(_) => assert!(parsed.is_err(), "serde refuses what was read: {text:?}"),
            Ok(slow) if slow.response_from_markers.is_none() && !slow.response.is_empty() => {
                let fast = parsed.expect("serde reads it");
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast.response), bits(&slow.response));
                assert_eq!(
                    fast.stimulus.as_deref().map(bits),
                    slow.stimulus.as_deref().map(bits)
                );
                assert_eq!(fast, slow);
            }
            Ok(_) => {}
        }
    }
    if let Ok(recording) = Recording::from_json_str(&text) {
        analyse(&recording);
    }
}

/// Parses FRF points (CSV or JSON, by the first character) and fits what
/// parses, with few starts and iterations: the log error of hostile points
/// (tiny or huge |H|, frequencies at the bounds) must stay an answer or an
/// error.
pub fn frf_points(data: &[u8]) {
    use swayid_core::anthropometrics::{Body, Subject};
    let text = String::from_utf8_lossy(data);
    if let Ok(points) = swayid_core::frf_points::FrfPoints::from_text(&text) {
        let subject = Subject::Body(Body {
            m_kg: 75.0,
            h_m: 0.9,
            j_kgm2: 70.0,
        });
        let options = swayid_core::fit::FitOptions {
            starts: 2,
            max_iterations: 5,
            ..Default::default()
        };
        let _ = swayid_core::app::frf_points::fit_frf_points(
            &points,
            swayid_core::model::model_by_name("ic").expect("ic is registered"),
            Some(&subject),
            &options,
            &swayid_core::cancel::Cancel::never(),
        );
        let _ = points.spectral_points();
        let _ = serde_json::to_string(&points);
    }
}

/// Parses a batch study's config (and, from the same bytes, a subjects
/// table) and resolves the settings of every file it names.
pub fn study_config(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let subjects = SubjectTable::from_csv_str(&text).unwrap_or_default();
    if let Ok(config) = StudyConfig::from_toml_str(&text) {
        let files: Vec<String> = config.files.keys().cloned().collect();
        for file in files
            .iter()
            .chain(std::iter::once(&"other.csv".to_string()))
        {
            let _ = config.settings_for(file, &subjects);
        }
        let _ = config.unmatched_entries(&files);
    }
}

fn analyse(recording: &Recording) {
    // Bounded by the parsers' own limits; a crash here is a finding.
    if recording.response.len() > 200_000 {
        return;
    }
    let _ = recording.cycles();
    let _ = recording.stimulus_series();
    if let Ok(frf) = frequency_response(recording, &FrfOptions::default()) {
        // Every number the answer carries is finite: serde_json writes a
        // non-finite f64 as null, so the only nulls allowed are the
        // documented optional ones: the bands (none from a single cycle),
        // the detrend slope (only with `detrend = linear`) and a warning's
        // value and threshold (not every check has one).
        let value = serde_json::to_value(&frf).expect("an FRF serialises");
        if let Some(path) = unexplained_null(&value, "frf") {
            panic!("null (a non-finite number) at {path}");
        }
    }
}

/// The path of the first null outside the fields documented as nullable.
fn unexplained_null(value: &serde_json::Value, path: &str) -> Option<String> {
    const NULLABLE: [&str; 5] = [
        "gain_ci95",
        "phase_ci95_deg",
        "detrend_slope_per_s",
        "value",
        "threshold",
    ];
    match value {
        serde_json::Value::Null => Some(path.to_string()),
        serde_json::Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, item)| unexplained_null(item, &format!("{path}[{i}]"))),
        serde_json::Value::Object(fields) => fields.iter().find_map(|(key, item)| {
            if NULLABLE.contains(&key.as_str()) && item.is_null() {
                return None;
            }
            unexplained_null(item, &format!("{path}.{key}"))
        }),
        _ => None,
    }
}
