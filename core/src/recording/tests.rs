//! Unit tests of recording parsing, validation and cycle resolution.

use super::options::{GapPolicy, TimeUnit};
use super::*;
use crate::error::{ErrorKind, InputError};
use prts::SignalOptions;

/// A square wave over `n` samples (odd harmonics only), `cycles` times.
fn square(n: usize, cycles: usize) -> Vec<f64> {
    (0..n * cycles)
        .map(|i| if i % n < n / 2 { 1.0 } else { -1.0 })
        .collect()
}

fn json(fields: &str) -> String {
    format!(
        r#"{{"sample_rate_hz": 10.0, "stimulus": [1,1,-1,-1,1,1,-1,-1,1,1], "response": [0,1,2,3,4,5,6,7,8,9], {fields}}}"#
    )
}

#[test]
fn minimal_json_resolves_cycles_and_reports_trailing_samples() {
    let r = Recording::from_json_str(&json(r#""cycle_samples": 4"#)).unwrap();
    assert_eq!(r.unit, AngleUnit::Deg);
    assert_eq!(r.skip_cycles, 1);
    let c = r.cycles().unwrap();
    // 10 samples hold 2 complete cycles of 4; the first is skipped.
    assert_eq!(c.cycles_found, 2);
    assert_eq!(c.cycles_skipped, 1);
    assert_eq!(c.cycles_analysed, 1);
    assert_eq!(c.response_starts, vec![4]);
    assert_eq!(c.stimulus_starts, vec![4]);
    assert_eq!(c.ignored_trailing_samples, 2);
    assert_eq!(c.samples, 10);
    assert!((c.duration_s - 1.0).abs() < 1e-15);
}

#[test]
fn start_sample_and_lag_shift_the_windows() {
    let r = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "start_sample": 1, "skip_cycles": 0, "stimulus_lag_samples": -1"#,
    ))
    .unwrap();
    let c = r.cycles().unwrap();
    assert_eq!(c.response_starts, vec![1, 5]);
    assert_eq!(c.stimulus_starts, vec![0, 4]);
    assert_eq!(c.ignored_trailing_samples, 1);
}

#[test]
fn explicit_cycle_starts_take_precedence_and_are_checked() {
    let r = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "cycle_starts": [0, 5], "start_sample": 3"#,
    ))
    .unwrap();
    let c = r.cycles().unwrap();
    assert_eq!(c.response_starts, vec![0, 5]);
    assert_eq!(c.cycles_skipped, 0);
    assert_eq!(c.ignored_trailing_samples, 1);
    let e = Recording::from_json_str(&json(r#""cycle_samples": 4, "cycle_starts": [0, 7]"#))
        .unwrap_err();
    assert_eq!(e.field(), "cycle_starts[1]");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("from sample 7 to 11"), "{e}");
}

#[test]
fn stimulus_window_outside_the_series_names_the_cycle() {
    let e = Recording::from_json_str(&json(r#""cycle_samples": 4, "stimulus_lag_samples": 3"#))
        .unwrap_err();
    assert_eq!(e.field(), "stimulus_lag_samples");
    assert!(e.to_string().contains("cycle 0 (samples 7 to 11)"), "{e}");
    // Extreme values are errors, not overflows.
    for lag in [i64::MIN, i64::MAX] {
        let e = Recording::from_json_str(&json(&format!(
            r#""cycle_samples": 4, "stimulus_lag_samples": {lag}"#
        )))
        .unwrap_err();
        assert_eq!(e.field(), "stimulus_lag_samples");
    }
    let e = Recording::from_json_str(&json(&format!(
        r#""cycle_samples": 4, "start_sample": {}"#,
        usize::MAX
    )))
    .unwrap_err();
    assert_eq!(e.field(), "response");
    let e = Recording::from_json_str(&json(&format!(r#""cycle_samples": {}"#, usize::MAX)))
        .unwrap_err();
    assert_eq!(e.field(), "response");
}

#[test]
fn json_keeps_values_exactly_and_round_trips() {
    let values = [0.1, -1e-300, 123456.789, 2.0f64.sqrt(), f64::MIN_POSITIVE];
    let mut r = Recording::new(
        100.0,
        values.to_vec(),
        values.iter().map(|v| -v).collect::<Vec<f64>>(),
    );
    r.cycle_samples = Some(4);
    r.skip_cycles = 0;
    r.subject = Some(Subject::Body(Body {
        m_kg: 73.0,
        h_m: 0.9,
        j_kgm2: 70.0,
    }));
    r.metadata = Some(serde_json::from_str(r#"{"lab": "x", "n": [1, 2]}"#).unwrap());
    let text = serde_json::to_string(&r).unwrap();
    assert!(text.contains(r#""J_kgm2":70.0"#), "{text}");
    let back = Recording::from_json_str(&text).unwrap();
    assert_eq!(back, r);
    for (a, b) in back.stimulus.unwrap().iter().zip(values) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

#[test]
fn subject_has_two_forms_and_rejects_mixtures() {
    let r = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "subject": {"mass_kg": 75, "height_m": 1.8}"#,
    ))
    .unwrap();
    assert_eq!(
        r.subject,
        Some(Subject::Size(BodySize {
            mass_kg: 75.0,
            height_m: 1.8
        }))
    );
    let e = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "subject": {"mass_kg": 75, "h_m": 1.8}"#,
    ))
    .unwrap_err();
    assert_eq!(e.field(), "subject");
    assert_eq!(e.kind(), ErrorKind::Invalid);
}

#[test]
fn json_errors_name_their_field_and_kind() {
    let e = Recording::from_json_str(r#"{"sample_rate_hz": 10, "stimulus": [1, 2,"#).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Malformed);
    let e = Recording::from_json_str(r#"{"sample_rate_hz": 10, "stimulus": [1]}"#).unwrap_err();
    assert_eq!(e.field(), "response");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    let e = Recording::from_json_str(&json(r#""cycle_samples": 4, "colour": "red""#)).unwrap_err();
    assert_eq!(e.field(), "colour");
    assert!(e.to_string().contains("unknown field"), "{e}");
    let text =
        r#"{"sample_rate_hz": 10, "stimulus": [1,2,3], "response": [1,"x",3], "cycle_samples": 3}"#;
    let e = Recording::from_json_str(text).unwrap_err();
    assert_eq!(e.field(), "response[1]");
    let e = Recording::from_json_str(&json(r#""cycle_samples": -4"#)).unwrap_err();
    assert_eq!(e.field(), "cycle_samples");
    let e = Recording::from_json_str(&json(r#""cycle_samples": 4, "unit": "grad""#)).unwrap_err();
    assert_eq!(e.field(), "unit");
    let e = Recording::from_json_str(&(json(r#""cycle_samples": 4"#) + "x")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Malformed);
}

#[test]
fn lengths_non_finite_values_and_sample_rate_are_checked() {
    let mut r = Recording::new(10.0, vec![0.0; 8], vec![0.0; 9]);
    r.cycle_samples = Some(4);
    let e = r.validate().unwrap_err();
    assert_eq!(
        e,
        RecordingError::LengthMismatch {
            stimulus: 8,
            response: 9
        }
    );
    assert_eq!(e.field(), "response");

    let mut r = Recording::new(10.0, square(4, 3), vec![0.0; 12]);
    r.cycle_samples = Some(4);
    r.validate().unwrap();
    r.response[7] = f64::NAN;
    assert_eq!(r.validate().unwrap_err().field(), "response[7]");
    r.response[7] = 0.0;
    r.stimulus.as_mut().unwrap()[3] = f64::INFINITY;
    let e = r.validate().unwrap_err();
    assert_eq!(e.field(), "stimulus[3]");
    assert!(e.to_string().contains("inf is not a finite number"), "{e}");
    r.stimulus = Some(square(4, 3).into());
    for rate in [0.0, -100.0, f64::NAN] {
        r.sample_rate_hz = rate;
        assert_eq!(r.validate().unwrap_err().field(), "sample_rate_hz");
    }
}

#[test]
fn too_few_cycles_says_how_many_samples_were_needed() {
    let mut r = Recording::new(10.0, square(6, 1), vec![0.0; 6]);
    r.cycle_samples = Some(5);
    r.start_sample = 1;
    let e = r.validate().unwrap_err();
    assert_eq!(e.field(), "response");
    // start 1 + (skip 1 + 1) × 5 = 11 samples.
    assert!(
        e.to_string()
            .starts_with("response: 6 samples are fewer than the 11 needed"),
        "{e}"
    );
    r.cycle_samples = None;
    assert_eq!(
        r.validate().unwrap_err(),
        RecordingError::MissingCycleLength
    );
    r.cycle_samples = Some(3);
    assert_eq!(r.validate().unwrap_err().field(), "cycle_samples");
}

#[test]
fn cycle_samples_must_match_the_prts_period() {
    // prts-80 at 20 Hz: 80 states × 5 samples = 400 samples.
    let mut r = Recording::new(20.0, vec![0.0; 1200], vec![0.0; 1200]);
    r.prts = Some(PrtsSpec::preset("prts-80").unwrap());
    assert_eq!(r.resolved_cycle_samples().unwrap(), 400);
    r.cycle_samples = Some(399);
    let e = r.validate().unwrap_err();
    assert_eq!(
        e,
        RecordingError::CycleMismatchPrts {
            cycle_samples: 399,
            prts_cycle_samples: 400,
            period_s: 20.0,
            sample_rate_hz: 20.0
        }
    );
    assert_eq!(e.field(), "cycle_samples");
}

#[test]
fn missing_stimulus_needs_a_prts_spec_and_amplitude_and_uses_the_ideal_signal() {
    let mut r = Recording::new(20.0, vec![], vec![0.0; 1200]);
    r.stimulus = None;
    assert_eq!(r.validate().unwrap_err().field(), "stimulus");
    let spec = PrtsSpec::preset("prts-80").unwrap();
    r.prts = Some(spec.clone());
    assert_eq!(r.validate().unwrap_err().field(), "stimulus_amplitude_pp");
    r.stimulus_amplitude_pp = Some(2.0);
    r.start_sample = 100;
    r.skip_cycles = 0;
    r.validate().unwrap();
    let ideal = r.stimulus_series().unwrap();
    let period = spec
        .signal(&SignalOptions::new(20.0, 2.0, 1))
        .unwrap()
        .position;
    // A period starts at start_sample and repeats in both directions.
    assert_eq!(ideal.len(), 1200);
    assert_eq!(ideal[100..500], period[..]);
    assert_eq!(ideal[500..900], period[..]);
    assert_eq!(ideal[..100], period[300..]);
}

fn rate(hz: f64) -> InputOptions {
    InputOptions {
        sample_rate_hz: Some(hz),
        ..InputOptions::default()
    }
}

#[test]
fn csv_with_commas_time_column_and_default_names() {
    let text = "time,stimulus,response\n0.00,1,0.5\n0.01,-1,0.25\n0.02,2,1e-3\n";
    let r = Recording::from_csv_str(text, &InputOptions::default()).unwrap();
    assert!((r.sample_rate_hz - 100.0).abs() < 1e-9);
    assert_eq!(
        r.stimulus.clone().map(Vec::from),
        Some(vec![1.0, -1.0, 2.0])
    );
    assert_eq!(r.response, vec![0.5, 0.25, 1e-3]);
}

#[test]
fn csv_semicolons_with_decimal_commas_and_tabs_are_recognised() {
    let text = "Time ; Stimulus ; Response\n0 ; 1,5 ; -0,25\n0,5 ; 2 ; 3\n";
    let r = Recording::from_csv_str(text, &InputOptions::default()).unwrap();
    assert_eq!(r.sample_rate_hz, 2.0);
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(vec![1.5, 2.0]));
    assert_eq!(r.response, vec![-0.25, 3.0]);
    let text = "stimulus\tresponse\n1\t2\n3\t4\n";
    let r = Recording::from_csv_str(text, &rate(50.0)).unwrap();
    assert_eq!(r.sample_rate_hz, 50.0);
    assert_eq!(r.response, vec![2.0, 4.0]);
    // A decimal comma in a tab-separated file, when asked for.
    let text = "stimulus\tresponse\n1,5\t2\n3\t4,25\n";
    let options = InputOptions {
        decimal_comma: Some(true),
        ..rate(50.0)
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(vec![1.5, 3.0]));
    assert_eq!(r.response, vec![2.0, 4.25]);
}

#[test]
fn csv_named_columns_and_unit() {
    let text = "t,ss_deg,bs_deg,extra\n0,1,2,x\n0.1,3,4,y\n";
    let options = InputOptions {
        time_column: Some("t".into()),
        stimulus_column: Some("ss_deg".into()),
        response_column: Some("BS_DEG".into()),
        unit: Some(AngleUnit::Rad),
        ..InputOptions::default()
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert!((r.sample_rate_hz - 10.0).abs() < 1e-9);
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(vec![1.0, 3.0]));
    assert_eq!(r.response, vec![2.0, 4.0]);
    assert_eq!(r.unit, AngleUnit::Rad);
}

#[test]
fn csv_columns_by_position_with_comments_skipped_rows_and_a_units_row() {
    let text = "exported by LabTool 3.1\n# subject s01\ntime,platform_deg,cog_deg\ns,rad,rad\n# calibration ok\n0,1,2\n0.1,3,4\n";
    let options = InputOptions {
        skip_rows: Some(1),
        comment: Some("#".into()),
        units_row: Some(true),
        time_column: Some("1".into()),
        stimulus_column: Some("2".into()),
        response_column: Some("cog_deg".into()),
        ..InputOptions::default()
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert!((r.sample_rate_hz - 10.0).abs() < 1e-9);
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(vec![1.0, 3.0]));
    assert_eq!(r.response, vec![2.0, 4.0]);
    // The units row's rad is used unless the unit option says otherwise.
    assert_eq!(r.unit, AngleUnit::Rad);
    let deg = InputOptions {
        unit: Some(AngleUnit::Deg),
        ..options.clone()
    };
    assert_eq!(
        Recording::from_csv_str(text, &deg).unwrap().unit,
        AngleUnit::Deg
    );
    // An unknown unit in the units row names the column.
    let bad = text.replace("s,rad,rad", "s,rad,furlong");
    let e = Recording::from_csv_str(&bad, &options).unwrap_err();
    assert_eq!(e.field(), "cog_deg");
    assert!(e.to_string().contains("\"furlong\""), "{e}");
    // Position 4 of three columns lists what is there.
    let e = Recording::from_csv_str(
        text,
        &InputOptions {
            response_column: Some("4".into()),
            ..options
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "response_column");
    assert!(
        e.to_string()
            .contains(r#"["time", "platform_deg", "cog_deg"]"#),
        "{e}"
    );
}

#[test]
fn csv_time_in_ms_and_markers_in_mm_are_converted() {
    // 10 ms steps: 100 Hz. Markers 9 mm and 14.5 mm at heights 0.9 and
    // 1.45 m: both segments tilt by 0.01 rad (sin⁻¹ of 9/900), so does the CoM.
    let text = "time,stimulus,hip,shoulder\n0,1,0,0\n10,-1,9,14.5\n";
    let options = InputOptions {
        time_unit: Some(TimeUnit::Ms),
        marker_unit: Some(options::LengthUnit::Mm),
        hip_height_m: Some(0.9),
        shoulder_height_m: Some(1.45),
        marker_body_height_m: Some(1.8),
        unit: Some(AngleUnit::Rad),
        ..InputOptions::default()
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert!((r.sample_rate_hz - 100.0).abs() < 1e-9);
    assert!(
        (r.response[1] - (0.01f64).asin()).abs() < 1e-12,
        "{}",
        r.response[1]
    );
    // The same file with time read as seconds: the median step of 10
    // looks like milliseconds and is refused with the hint.
    let e = Recording::from_csv_str(
        text,
        &InputOptions {
            time_unit: None,
            ..options
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "time_unit");
    assert!(e.to_string().contains("looks like milliseconds"), "{e}");
}

#[test]
fn a_time_column_must_agree_with_the_given_rate() {
    let text = "time,stimulus,response\n0,0,0\n0.01,0,0\n0.02,0,0\n0.03,0,0\n";
    // 100 Hz from the time column; 100.05 Hz given is within 0.1 %.
    assert_eq!(
        Recording::from_csv_str(text, &rate(100.05))
            .unwrap()
            .sample_rate_hz,
        100.05
    );
    let e = Recording::from_csv_str(text, &rate(100.2)).unwrap_err();
    assert_eq!(e.field(), "sample_rate_hz");
    assert!(e.to_string().contains("100.2 Hz is given"), "{e}");
    assert!(e.to_string().contains("gives 100"), "{e}");
    // Time stamps in ms against a rate in Hz: the hint says so.
    let ms = "time,stimulus,response\n0,0,0\n10,0,0\n20,0,0\n";
    let e = Recording::from_csv_str(
        ms,
        &InputOptions {
            time_unit: Some(TimeUnit::S),
            ..rate(100.0)
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("looks like milliseconds"), "{e}");
}

#[test]
fn irregular_time_is_refused_naming_resample_hz_or_resampled() {
    // Steps 10, 13, 7, 10 ms: 30 % jitter.
    let text = "time,stimulus,response\n0,0,0\n0.010,1,10\n0.023,2.3,23\n0.030,3,30\n0.040,4,40\n";
    let e = Recording::from_csv_str(text, &InputOptions::default()).unwrap_err();
    assert_eq!(e.field(), "time[2]");
    assert!(e.to_string().contains("line 4"), "{e}");
    assert!(e.to_string().contains("resample_hz"), "{e}");
    let options = InputOptions {
        resample_hz: Some(100.0),
        ..InputOptions::default()
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert_eq!(r.sample_rate_hz, 100.0);
    // Stimulus = 100 t, response = 1000 t: linear, so exact on the grid.
    let want: Vec<f64> = (0..5).map(|k| k as f64).collect();
    for (got, want) in r.stimulus.as_ref().unwrap().iter().zip(&want) {
        assert!((got - want).abs() < 1e-12, "{got} {want}");
    }
    assert!((r.response[4] - 40.0).abs() < 1e-12);
    let report = r.input.as_ref().unwrap().resampled.as_ref().unwrap();
    assert_eq!(report.original_samples, 5);
    assert!((report.largest_original_step_s - 0.013).abs() < 1e-12);
    assert_eq!(report.method, "linear");
    // Time going backwards is refused with its line.
    let back = text.replace("0.023", "0.005");
    let e = Recording::from_csv_str(&back, &options).unwrap_err();
    assert_eq!(e.field(), "time[2]");
    assert!(e.to_string().contains("line 4"), "{e}");
}

#[test]
fn gaps_are_refused_by_default_and_short_ones_interpolated() {
    let text = "stimulus,response\n0,0\n1,\n2,NaN\n3,6\n4,8\n";
    let e = Recording::from_csv_str(text, &rate(10.0)).unwrap_err();
    assert_eq!(e.field(), "response[1]");
    assert!(e.to_string().contains("line 3"), "{e}");
    assert!(e.to_string().contains("gaps = \"interpolate\""), "{e}");
    let options = InputOptions {
        gaps: Some(GapPolicy::Interpolate),
        ..rate(10.0)
    };
    let r = Recording::from_csv_str(text, &options).unwrap();
    assert_eq!(r.response, vec![0.0, 2.0, 4.0, 6.0, 8.0]);
    assert_eq!(r.input.as_ref().unwrap().gaps_filled, 2);
    let e = Recording::from_csv_str(
        text,
        &InputOptions {
            max_gap_samples: Some(1),
            ..options.clone()
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "response[1]");
    assert!(
        e.to_string().contains("2 missing samples from line 3"),
        "{e}"
    );
    let e = Recording::from_csv_str("stimulus,response\n0,\n1,2\n", &options).unwrap_err();
    assert!(e.to_string().contains("start of the series"), "{e}");
}

#[test]
fn csv_errors_are_precise() {
    let defaults = InputOptions::default();
    // A dropped sample: the step to data row 3 is 0.02 s.
    let text = "time,stimulus,response\n0,0,0\n0.01,0,0\n0.02,0,0\n0.04,0,0\n0.05,0,0\n";
    let e = Recording::from_csv_str(text, &defaults).unwrap_err();
    assert_eq!(e.field(), "time[3]");
    assert!(e.to_string().contains("line 5"), "{e}");
    // ... also with a given rate: the time column is checked against it.
    let e = Recording::from_csv_str(text, &rate(100.0)).unwrap_err();
    assert_eq!(e.field(), "time[3]");

    let e = Recording::from_csv_str("stimulus,sway\n1,2\n", &defaults).unwrap_err();
    assert_eq!(e.field(), "response_column");
    assert!(e.to_string().contains(r#"["stimulus", "sway"]"#), "{e}");

    let e = Recording::from_csv_str("stimulus,response\n1,2\n1,abc\n", &rate(1.0)).unwrap_err();
    assert_eq!(e.field(), "response[1]");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("line 3"), "{e}");

    let e = Recording::from_csv_str("stimulus,response\n1,2\n", &defaults).unwrap_err();
    assert_eq!(e, RecordingError::NoSampleRate);

    let e = Recording::from_csv_str("stimulus,response\n1,2\n1,2,3\n", &defaults).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Malformed);
    assert_eq!(e.field(), "csv");

    let e = Recording::from_csv_str("stimulus,response\n1,inf\n", &rate(1.0)).unwrap_err();
    assert_eq!(e.field(), "response[0]");
    assert_eq!(e.kind(), ErrorKind::Invalid);

    let e = Recording::from_csv_str("stimulus,response\n", &defaults).unwrap_err();
    assert_eq!(e, RecordingError::CsvEmpty);

    let e = Recording::from_csv_str(
        "stimulus,response\n1,2\n",
        &InputOptions {
            comment: Some("//".into()),
            ..rate(1.0)
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "comment");
}

#[test]
fn subject_values_are_checked_and_named() {
    let e = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "subject": {"mass_kg": -75, "height_m": 1.8}"#,
    ))
    .unwrap_err();
    assert_eq!(e.field(), "subject.mass_kg");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(
        e.to_string()
            .starts_with("subject.mass_kg: -75 kg is outside the human range 10 to 300 kg"),
        "{e}"
    );
    let e = Recording::from_json_str(&json(
        r#""cycle_samples": 4, "subject": {"m_kg": 73, "h_m": 0.9, "J_kgm2": 0}"#,
    ))
    .unwrap_err();
    assert_eq!(e.field(), "subject.J_kgm2");
}

#[test]
fn response_from_markers_replaces_the_response_in_the_recording_unit() {
    // Rigid one-segment sway (leg and trunk at the same angle θ): the CoM
    // angle is θ itself, so the response must be θ in degrees.
    let thetas = [0.0f64, 0.02, -0.01, 0.03, 0.0, -0.02];
    let hip: Vec<f64> = thetas.iter().map(|t| 0.9 * t.sin()).collect();
    let shoulder: Vec<f64> = thetas.iter().map(|t| 1.45 * t.sin()).collect();
    let text = serde_json::json!({
        "sample_rate_hz": 10.0,
        "stimulus": [1, 1, -1, -1, 1, 1],
        "cycle_samples": 4, "skip_cycles": 0,
        "subject": {"mass_kg": 70, "height_m": 1.8},
        "response_from_markers": {
            "hip_ap_m": hip, "shoulder_ap_m": shoulder,
            "hip_height_m": 0.9, "shoulder_height_m": 1.45
        }
    })
    .to_string();
    let recording = Recording::from_json_str(&text).unwrap();
    for (got, theta) in recording.response.iter().zip(thetas) {
        assert!((got - theta.to_degrees()).abs() < 1e-10, "{got} vs {theta}");
    }
    assert!(recording.response_from_markers.is_none());
    // Written back, the recording has the response and no markers.
    let back = serde_json::to_value(&recording).unwrap();
    assert!(back.get("response_from_markers").is_none());
    assert_eq!(back["response"].as_array().unwrap().len(), 6);
}

#[test]
fn response_from_markers_errors_name_their_field() {
    let base = |markers: &str, extra: &str| {
        format!(
            r#"{{"sample_rate_hz": 10, "stimulus": [1, -1], "cycle_samples": 4, "skip_cycles": 0, {extra} "response_from_markers": {markers}}}"#
        )
    };
    let good = r#"{"hip_ap_m": [0, 0.01], "shoulder_ap_m": [0, 0.02], "hip_height_m": 0.9, "shoulder_height_m": 1.45}"#;
    let e = Recording::from_json_str(&base(good, "")).unwrap_err();
    assert_eq!(e.field(), "response_from_markers.height_m");
    let e = Recording::from_json_str(&base(good, r#""response": [1, 2],"#)).unwrap_err();
    assert_eq!(e.field(), "response_from_markers");
    let far = r#"{"hip_ap_m": [0, 2.0], "shoulder_ap_m": [0, 0.02], "hip_height_m": 0.9, "shoulder_height_m": 1.45, "height_m": 1.8}"#;
    let e = Recording::from_json_str(&base(far, "")).unwrap_err();
    assert_eq!(e.field(), "response_from_markers.hip_ap_m[1]");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    let unknown = r#"{"hip_ap_m": [0], "shoulder_ap_m": [0], "hip_height_m": 0.9, "shoulder_height_m": 1.45, "hips": 1}"#;
    let e = Recording::from_json_str(&base(unknown, "")).unwrap_err();
    assert!(
        e.field().starts_with("response_from_markers"),
        "{}",
        e.field()
    );
    let e = Recording::from_json_str(r#"{"sample_rate_hz": 10, "stimulus": [1]}"#).unwrap_err();
    assert!(e.to_string().contains("response_from_markers"), "{e}");
}

#[test]
fn csv_hip_and_shoulder_columns_give_the_response() {
    let t = 0.01f64;
    let text = format!(
        "time,stimulus,hip,shoulder\n0,1,0,0\n0.1,-1,{},{}\n",
        0.9 * t.sin(),
        1.45 * t.sin()
    );
    let options = InputOptions {
        hip_height_m: Some(0.9),
        shoulder_height_m: Some(1.45),
        marker_body_height_m: Some(1.8),
        unit: Some(AngleUnit::Rad),
        ..InputOptions::default()
    };
    let recording = Recording::from_csv_str(&text, &options).unwrap();
    assert_eq!(recording.response[0], 0.0);
    assert!((recording.response[1] - t).abs() < 1e-12);
    let missing = "time,stimulus,hip\n0,1,0\n";
    let e = Recording::from_csv_str(missing, &options).unwrap_err();
    assert_eq!(e.field(), "shoulder_column");
}

#[test]
fn cycle_starts_must_strictly_increase() {
    // 40 samples, cycles of 10: starts 0, 5 (overlapping windows) are fine.
    let base = r#""cycle_samples": 10, "cycle_starts": "#;
    let series: Vec<String> = (0..40)
        .map(|i| ((i % 10) as f64 - 4.5).to_string())
        .collect();
    let doc = |starts: &str| {
        format!(
            r#"{{"sample_rate_hz": 10, "stimulus": [{s}], "response": [{s}], {base}{starts}}}"#,
            s = series.join(",")
        )
    };
    let cycles = Recording::from_json_str(&doc("[0, 5, 20]"))
        .unwrap()
        .cycles()
        .unwrap();
    assert_eq!(cycles.response_starts, vec![0, 5, 20]);
    let e = Recording::from_json_str(&doc("[0, 10, 10]")).unwrap_err();
    assert_eq!(e.field(), "cycle_starts[2]");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert_eq!(
        e.to_string(),
        "cycle_starts[2]: 10 does not come after cycle_starts[1] = 10; the starts must be strictly increasing (no repeats; overlapping windows are allowed)"
    );
    let e = Recording::from_json_str(&doc("[20, 0]")).unwrap_err();
    assert_eq!(e.field(), "cycle_starts[1]");
}

#[test]
fn angles_beyond_the_bound_are_refused_by_index() {
    // The bound is 1e6 deg, or 1e6·π/180 rad.
    let doc = |unit: &str, value: &str| {
        format!(
            r#"{{"sample_rate_hz": 10, "unit": "{unit}", "cycle_samples": 4, "skip_cycles": 0,
                "stimulus": [1, 0, -1, 0], "response": [0, {value}, 0, 0]}}"#
        )
    };
    assert!(Recording::from_json_str(&doc("deg", "1e6")).is_ok());
    let e = Recording::from_json_str(&doc("deg", "-1.0000001e6")).unwrap_err();
    assert_eq!(e.field(), "response[1]");
    assert_eq!(
        e.to_string(),
        "response[1]: -1000000.1 deg is out of range; allowed: magnitudes up to 1000000 deg (1000000 deg)"
    );
    let e = Recording::from_json_str(&doc("rad", "1e308")).unwrap_err();
    assert_eq!(e.field(), "response[1]");
    assert!(Recording::from_json_str(&doc("rad", "17453")).is_ok());
    assert!(Recording::from_json_str(&doc("rad", "17454")).is_err());
}

#[test]
fn labels_metadata_and_rates_are_bounded() {
    let doc = |extra: &str| {
        format!(
            r#"{{"sample_rate_hz": 10, "cycle_samples": 4, "skip_cycles": 0,
                "stimulus": [1, 0, -1, 0], "response": [0, 1, 0, 0]{extra}}}"#
        )
    };
    let label = "x".repeat(256);
    assert!(Recording::from_json_str(&doc(&format!(r#", "label": "{label}""#))).is_ok());
    let e = Recording::from_json_str(&doc(&format!(r#", "label": "{label}y""#))).unwrap_err();
    assert_eq!(e.field(), "label");
    let e = Recording::from_json_str(&doc(&format!(r#", "condition": "{label}y""#))).unwrap_err();
    assert_eq!(e.field(), "condition");
    // {"k":"…"}: 8 bytes of JSON around the value.
    let note = "n".repeat(65_536 - 8);
    assert!(Recording::from_json_str(&doc(&format!(r#", "metadata": {{"k": "{note}"}}"#))).is_ok());
    let e = Recording::from_json_str(&doc(&format!(r#", "metadata": {{"k": "{note}n"}}"#)))
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "metadata: 65537 bytes of JSON is too large; allowed: at most 65536 bytes"
    );
    let e = Recording::from_json_str(
        &doc("").replace("\"sample_rate_hz\": 10", "\"sample_rate_hz\": 2e6"),
    )
    .unwrap_err();
    assert_eq!(e.field(), "sample_rate_hz");
}

/// A MAT fixture written by scipy.io.savemat (fixtures/make_mat.py).
fn mat_fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/../fixtures/mat/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The fixtures' contents in closed form (see fixtures/make_mat.py).
fn mat_expected() -> (Vec<f64>, Vec<f64>) {
    let stimulus: Vec<f64> = (0..16)
        .map(|i| if i % 8 < 4 { 1.0 } else { -1.0 })
        .collect();
    let response = stimulus
        .iter()
        .enumerate()
        .map(|(i, s)| 0.5 * s + i as f64 / 1000.0)
        .collect();
    (stimulus, response)
}

#[test]
fn mat_structs_with_padded_labels_and_info_are_read_by_label() {
    let (stimulus, response) = mat_expected();
    let options = InputOptions {
        variable: Some("trial".into()),
        stimulus_column: Some("platform".into()),
        response_column: Some("SWAY".into()),
        ..InputOptions::default()
    };
    for file in ["comtest_struct.mat", "comtest_char_labels.mat"] {
        let bytes = mat_fixture(file);
        assert_eq!(RecordingFormat::detect(file, &bytes), RecordingFormat::Mat);
        let r = Recording::from_bytes(&bytes, RecordingFormat::Mat, &options).unwrap();
        assert!((r.sample_rate_hz - 100.0).abs() < 1e-9, "{file}");
        assert_eq!(r.stimulus.as_deref(), Some(&stimulus[..]), "{file}");
        assert_eq!(r.response, response, "{file}");
        assert_eq!(
            r.subject,
            Some(Subject::Size(BodySize {
                mass_kg: 75.0,
                height_m: 1.8
            })),
            "{file}"
        );
    }
    // Two variables and none chosen: the error lists them.
    let bytes = mat_fixture("comtest_struct.mat");
    let e =
        Recording::from_bytes(&bytes, RecordingFormat::Mat, &InputOptions::default()).unwrap_err();
    assert_eq!(e.field(), "variable");
    assert!(e.to_string().contains(r#"["trial", "note"]"#), "{e}");
    // A label that is not there lists the labels, trimmed.
    let e = Recording::from_bytes(
        &bytes,
        RecordingFormat::Mat,
        &InputOptions {
            response_column: Some("cog".into()),
            ..options
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "response_column");
    assert!(
        e.to_string().contains(r#"["time", "platform", "sway"]"#),
        "{e}"
    );
}

#[test]
fn mat_matrices_by_position_and_vectors_by_name() {
    let (stimulus, response) = mat_expected();
    let r = Recording::from_bytes(
        &mat_fixture("matrix.mat"),
        RecordingFormat::Mat,
        &InputOptions {
            stimulus_column: Some("1".into()),
            response_column: Some("2".into()),
            ..rate(100.0)
        },
    )
    .unwrap();
    assert_eq!(r.stimulus.as_deref(), Some(&stimulus[..]));
    // Single precision: the response values are float32-rounded.
    for (got, want) in r.response.iter().zip(&response) {
        assert_eq!(*got, *want as f32 as f64);
    }
    let r = Recording::from_bytes(
        &mat_fixture("vectors.mat"),
        RecordingFormat::Mat,
        &InputOptions::default(),
    )
    .unwrap();
    assert!((r.sample_rate_hz - 100.0).abs() < 1e-9);
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(stimulus));
    assert_eq!(r.response, response);
}

#[test]
fn broken_mat_files_are_refused_precisely_without_panicking() {
    let bytes = mat_fixture("comtest_struct.mat");
    let e = Recording::from_bytes(
        &bytes[..100],
        RecordingFormat::Mat,
        &InputOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.field(), "file");
    // Every truncation and a byte flipped anywhere: an error, never a panic.
    for file in [
        "comtest_struct.mat",
        "comtest_char_labels.mat",
        "matrix.mat",
    ] {
        let bytes = mat_fixture(file);
        for end in (0..bytes.len()).step_by(7) {
            let _ = Recording::from_bytes(
                &bytes[..end],
                RecordingFormat::Mat,
                &InputOptions::default(),
            );
        }
        for at in 128..bytes.len() {
            let mut broken = bytes.clone();
            broken[at] ^= 0xa5;
            let _ = Recording::from_bytes(&broken, RecordingFormat::Mat, &InputOptions::default());
        }
    }
    let e = Recording::from_bytes(
        &bytes[..200],
        RecordingFormat::Mat,
        &InputOptions {
            variable: Some("trial".into()),
            ..InputOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Malformed, "{e}");
}

/// The C3D fixture written by the `c3d` package (fixtures/make_c3d.py).
fn c3d_fixture() -> Vec<u8> {
    let path = format!("{}/../fixtures/c3d/trial.c3d", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn c3d_analog_channels_give_both_signals_at_the_analog_rate() {
    let options = InputOptions {
        stimulus_column: Some("platform".into()),
        response_column: Some("SWAY".into()),
        ..InputOptions::default()
    };
    assert_eq!(
        RecordingFormat::detect("trial.C3D", &c3d_fixture()),
        RecordingFormat::C3d
    );
    let r = Recording::from_bytes(&c3d_fixture(), RecordingFormat::C3d, &options).unwrap();
    // (raw − offset) × 0.25 × 2 gives back exactly what the writer was given.
    assert_eq!(r.sample_rate_hz, 200.0);
    let platform: Vec<f64> = (0..32)
        .map(|k| if k % 16 < 8 { 1.0 } else { -1.0 })
        .collect();
    let sway: Vec<f64> = platform
        .iter()
        .enumerate()
        .map(|(k, p)| 0.5 * p + 0.5 * (k % 4) as f64)
        .collect();
    assert_eq!(r.stimulus.clone().map(Vec::from), Some(platform));
    assert_eq!(r.response, sway);
    let e = Recording::from_bytes(
        &c3d_fixture(),
        RecordingFormat::C3d,
        &InputOptions {
            response_column: Some("cop".into()),
            ..options
        },
    )
    .unwrap_err();
    assert_eq!(e.field(), "response_column");
    assert!(e.to_string().contains(r#"["platform", "sway"]"#), "{e}");
}

#[test]
fn c3d_analog_channels_beyond_the_header_are_refused_before_the_parser_allocates() {
    // The fixture: 2 channels (ANALOG:USED), 2 samples per channel per
    // frame, 4 analog samples per frame in the header (fixtures/make_c3d.py).
    let fixture = c3d_fixture();
    let word = |bytes: &[u8], i: usize| u16::from_le_bytes([bytes[2 * i - 2], bytes[2 * i - 1]]);
    assert_eq!((word(&fixture, 3), word(&fixture, 10)), (4, 2));
    // Ten times the samples per channel: 2 × 20 = 40 announced against 4.
    let mut lying = fixture.clone();
    lying[18..20].copy_from_slice(&20u16.to_le_bytes());
    let e =
        Recording::from_bytes(&lying, RecordingFormat::C3d, &InputOptions::default()).unwrap_err();
    assert_eq!(e.field(), "file", "{e}");
    assert!(
        e.to_string().contains(
            "ANALOG:USED (2 channels) times the header's 20 samples per channel is more than the 4 analog samples per frame"
        ),
        "{e}"
    );
    // A parameter section whose first record's offset runs off the file.
    let mut cut = fixture;
    let section = 512 * (usize::from(cut[0]) - 1);
    let name_length = usize::from((cut[section + 4] as i8).unsigned_abs());
    let offset = section + 6 + name_length;
    cut[offset..offset + 2].copy_from_slice(&u16::MAX.to_le_bytes());
    let e =
        Recording::from_bytes(&cut, RecordingFormat::C3d, &InputOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("parameter section cannot be read to its end"),
        "{e}"
    );
}

#[test]
fn c3d_markers_give_the_platform_angle_and_the_sway_at_the_frame_rate() {
    let options = InputOptions {
        platform_markers: Some("PLAT_F,PLAT_B".into()),
        hip_column: Some("HIP".into()),
        shoulder_column: Some("sho".into()),
        hip_height_m: Some(0.9),
        shoulder_height_m: Some(1.45),
        marker_body_height_m: Some(1.8),
        unit: Some(AngleUnit::Rad),
        ..InputOptions::default()
    };
    let r = Recording::from_bytes(&c3d_fixture(), RecordingFormat::C3d, &options).unwrap();
    assert_eq!(r.sample_rate_hz, 100.0);
    let stimulus = r.stimulus.as_ref().unwrap();
    assert_eq!(stimulus.len(), 16);
    for (f, s) in stimulus.iter().enumerate() {
        let sign = if f % 8 < 4 { 1.0 } else { -1.0 };
        assert!(
            (s - (7.0 * sign / 400.0f64).atan()).abs() < 1e-15,
            "{f}: {s}"
        );
    }
    // Hip and shoulder alternate 0 / 9 mm and 0 / 14.5 mm: about their means
    // ±4.5 mm and ±7.25 mm, the same tilt asin(0.005) of both segments.
    for (f, r) in r.response.iter().enumerate() {
        let sign = if f % 2 == 1 { 1.0 } else { -1.0 };
        assert!((r - sign * 0.005f64.asin()).abs() < 1e-12, "{f}: {r}");
    }
    // The analog channels averaged over each frame's two samples.
    let mixed = Recording::from_bytes(
        &c3d_fixture(),
        RecordingFormat::C3d,
        &InputOptions {
            response_column: Some("sway".into()),
            hip_height_m: None,
            shoulder_height_m: None,
            ..options
        },
    )
    .unwrap();
    assert_eq!(mixed.sample_rate_hz, 100.0);
    // Frame 0 holds analog samples 0 and 1: sway 0.5 and 1.0, mean 0.75.
    assert_eq!(mixed.response[0], 0.75);
    assert_eq!(mixed.response.len(), 16);
}

#[test]
fn broken_c3d_files_are_refused_without_panicking() {
    let bytes = c3d_fixture();
    let options = InputOptions {
        stimulus_column: Some("platform".into()),
        response_column: Some("sway".into()),
        ..InputOptions::default()
    };
    let e = Recording::from_bytes(&bytes[..600], RecordingFormat::C3d, &options).unwrap_err();
    assert_eq!(e.field(), "file");
    assert_eq!(e.kind(), ErrorKind::Malformed);
    for end in (0..bytes.len()).step_by(64) {
        let _ = Recording::from_bytes(&bytes[..end], RecordingFormat::C3d, &options);
    }
}

#[test]
fn csv_visual_stimulus_column_and_designs_as_options() {
    // One 1 s period at 8 Hz: the columns chosen by name, the scene's gap
    // interpolated, and the designs read from their JSON text (the support
    // on harmonic 1, the scene on harmonic 2, below Nyquist's 4).
    let text = "time,ss,vs,bs\n0,1,0.5,0\n0.125,1,,0\n0.25,1,0.5,0\n0.375,1,0,0\n0.5,-1,0,0\n0.625,-1,0,0\n0.75,-1,0,0\n0.875,-1,0,0\n";
    let options = InputOptions {
        stimulus_column: Some("ss".into()),
        response_column: Some("bs".into()),
        visual_stimulus_column: Some("vs".into()),
        gaps: Some(GapPolicy::Interpolate),
        stimulus_design: Some(r#"{"kind":"lines","period_s":1,"harmonics":[1]}"#.into()),
        stimulus_visual_design: Some(r#"{"kind":"lines","period_s":1,"harmonics":[2]}"#.into()),
        ..InputOptions::default()
    };
    let mut r = Recording::from_csv_str(text, &options).unwrap();
    options.apply(&mut r).unwrap();
    assert_eq!(
        r.stimulus_visual.clone().map(Vec::from),
        Some(vec![0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
    assert_eq!(r.resolved_cycle_samples().unwrap(), 8);
    assert!(matches!(
        r.stimulus_visual_design,
        Some(StimulusDesign::Lines(LineDesign { ref harmonics, .. })) if harmonics == &[2]
    ));
    // A column that is not there is named by its option; a design that is
    // not JSON by its own.
    let missing = InputOptions {
        visual_stimulus_column: Some("scene".into()),
        ..options.clone()
    };
    let e = Recording::from_csv_str(text, &missing).unwrap_err();
    assert_eq!(e.field(), "visual_stimulus_column");
    let bad = InputOptions {
        stimulus_design: Some("{\"kind\":\"square\"}".into()),
        ..options
    };
    let e = bad.apply(&mut r).unwrap_err();
    assert_eq!(e.field(), "stimulus_design");
    assert!(e.to_string().contains("unknown variant"), "{e}");
}

/// The block-wise search finds what a sample-by-sample search finds, at the
/// first and last sample of a block, across blocks, at the end, and not at
/// all; and the range check refuses NaN, ±∞ and a value just past the bound.
#[test]
fn the_first_bad_sample_is_found_wherever_it_is() {
    for len in [0, 1, 63, 64, 65, 200] {
        for bad_at in [None, Some(0), Some(63), Some(64), Some(129), Some(199)] {
            let mut values = vec![0.5; len];
            if let Some(i) = bad_at.filter(|&i| i < len) {
                values[i] = f64::NAN;
                if i + 1 < len {
                    values[i + 1] = f64::NAN;
                }
            }
            let expected = values.iter().position(|v| v.is_nan());
            assert_eq!(
                super::first_where(&values, f64::is_nan),
                expected,
                "{len} {bad_at:?}"
            );
        }
    }
    let max = 10.0;
    for (value, bad) in [
        (f64::NAN, true),
        (f64::INFINITY, true),
        (f64::NEG_INFINITY, true),
        (10.000000000000002, true),
        (-10.000000000000002, true),
        (10.0, false),
        (-10.0, false),
    ] {
        let mut values = vec![1.0; 100];
        values[70] = value;
        let found = super::within("x", &values, max, |index, value| {
            RecordingError::TorqueOutOfRange { index, value, max }
        });
        let index = match found {
            Ok(()) => None,
            Err(RecordingError::NotFinite { index, .. }) => {
                assert!(!value.is_finite(), "{value}");
                Some(index)
            }
            Err(RecordingError::TorqueOutOfRange { index, .. }) => {
                assert!(value.is_finite(), "{value}");
                Some(index)
            }
            Err(other) => panic!("{other}"),
        };
        assert_eq!(index, bad.then_some(70), "{value}");
    }
}
