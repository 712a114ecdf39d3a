//! The command line's names for the core's fields. The core names the field
//! at fault in the JSON vocabulary of documents and requests
//! (`sample_rate_hz`, `subject.mass_kg`, `parameters.Kp`); on the command line
//! the same error names the flag that sets it (`--sample-rate`, `--mass`,
//! `--param Kp`). One table, applied to the core's message, so that no
//! message is written twice.

use swayid_core::recording::RecordingError;
use swayid_core::InputError;

/// Field → flag, for fields a flag sets directly.
const FIELD_FLAGS: &[(&str, &str)] = &[
    ("sample_rate_hz", "--sample-rate"),
    ("cycle_samples", "--cycle-samples"),
    ("skip_cycles", "--skip-cycles"),
    ("cycle_starts", "--cycle-starts"),
    ("stimulus_column", "--stimulus-column"),
    ("visual_stimulus_column", "--visual-stimulus-column"),
    ("stimulus_design", "--stimulus-design"),
    ("stimulus_visual_design", "--visual-stimulus-design"),
    ("visual_design", "--visual-design"),
    ("visual_amplitude_pp", "--visual-amplitude-pp"),
    ("response_column", "--response-column"),
    ("time_column", "--time-column"),
    ("hip_column", "--hip-column"),
    ("shoulder_column", "--shoulder-column"),
    ("hip_height_m", "--hip-height"),
    ("shoulder_height_m", "--shoulder-height"),
    ("skip_rows", "--skip-rows"),
    ("comment", "--comment"),
    ("units_row", "--units-row"),
    ("time_unit", "--time-unit"),
    ("marker_unit", "--marker-unit"),
    ("resample_hz", "--resample-hz"),
    ("gaps", "--gaps"),
    ("max_gap_samples", "--max-gap-samples"),
    ("align", "--align"),
    ("variable", "--variable"),
    ("platform_markers", "--platform-markers"),
    ("ap_axis", "--ap-axis"),
    ("columns", "--columns"),
    ("start_sample", "--start-sample"),
    ("stimulus_lag_samples", "--stimulus-lag"),
    ("stimulus_amplitude_pp", "--stimulus-amplitude-pp"),
    ("prts", "--prts"),
    ("unit", "--unit"),
    ("stimulus_kind", "--stimulus-kind"),
    ("response_from_markers.hip_height_m", "--hip-height"),
    (
        "response_from_markers.shoulder_height_m",
        "--shoulder-height",
    ),
    ("response_from_markers.height_m", "--marker-body-height"),
    ("subject", "--mass/--height"),
    ("subject.mass_kg", "--mass"),
    ("subject.height_m", "--height"),
    ("subject.m_kg", "--m"),
    ("subject.h_m", "--h"),
    ("subject.J_kgm2", "--J"),
    ("binning", "--binning"),
    ("points_per_decade", "--points-per-decade"),
    ("f_max_hz", "--f-max"),
    ("band_hz", "--band"),
    ("starts", "--starts"),
    ("bootstrap", "--bootstrap"),
    ("bootstrap_seed", "--bootstrap-seed"),
    ("model", "--model"),
    ("preset", "--preset"),
    ("cycles", "--cycles"),
    ("amplitude_pp", "--amplitude-pp"),
    ("order", "--order"),
    ("state_duration_s", "--state-duration"),
    ("feedback", "--feedback"),
    ("seed", "--seed"),
    ("start_state", "--start-state"),
    ("lead_in_s", "--lead-in"),
    ("lead_out_s", "--lead-out"),
    ("noise_torque_rms_nm", "--noise-torque"),
    ("noise_sensor_rms", "--noise-sensor"),
    ("label", "--label"),
    ("period_s", "--period"),
    ("f_min_hz", "--f-min"),
    ("lines", "--lines"),
    ("amplitude_exponent", "--amplitude-exponent"),
    ("frequencies_hz", "--freqs"),
    ("amplitudes", "--amplitudes"),
    ("phases_deg", "--phases"),
    ("duration_s", "--duration"),
    ("periods", "--periods"),
    ("ramp_periods", "--ramp-periods"),
    ("max_velocity", "--max-velocity"),
    ("max_acceleration", "--max-acceleration"),
    ("steps", "--steps"),
    ("skip_periods", "--skip-periods"),
    ("start_s", "--start"),
    ("ankle", "--ankle-column"),
    ("hip", "--hip-column"),
    ("a", "--a"),
    ("b", "--b"),
    ("reference", "--reference"),
    ("permutations", "--permutations"),
    ("alpha", "--alpha"),
];

/// Member → repeatable `ID=…` flag, for fields under a map of parameters
/// (`fixed.Kp` → `--fix Kp`).
const MAP_FLAGS: [(&str, &str); 4] = [
    ("parameters", "--param"),
    ("fixed", "--fix"),
    ("bounds", "--bound"),
    ("initial", "--initial"),
];

/// The flag that sets `field`, if one does.
pub fn flag_for(field: &str) -> Option<String> {
    if let Some((_, flag)) = FIELD_FLAGS.iter().find(|(f, _)| *f == field) {
        return Some((*flag).to_string());
    }
    let (member, id) = field.split_once('.')?;
    MAP_FLAGS
        .iter()
        .find(|(m, _)| *m == member)
        .map(|(_, flag)| format!("{flag} {id}"))
}

/// The core's message with its leading field named by its flag instead:
/// `sample_rate_hz: 0 is not allowed; …` → `--sample-rate: 0 is not
/// allowed; …`. Messages about fields no flag sets (a series in the file,
/// `response[17]`) stay as they are.
pub fn flag_message(error: &dyn InputError) -> String {
    let message = error.to_string();
    let field = error.field();
    match (flag_for(&field), message.strip_prefix(field.as_ref())) {
        (Some(flag), Some(rest)) if rest.starts_with(':') => format!("{flag}{rest}"),
        _ => message,
    }
}

/// An input error of the core as a command-line error (for `map_err`).
pub fn flagged<E: InputError>(error: E) -> anyhow::Error {
    anyhow::Error::msg(flag_message(&error))
}

/// A recording error as a command-line error: an error in the file's text
/// (its JSON or CSV) names the file's own field; any other names the flag
/// that sets or overrides the field.
pub fn flagged_recording(error: RecordingError) -> anyhow::Error {
    use RecordingError::*;
    match error {
        JsonSyntax { .. }
        | JsonShape { .. }
        | CsvSyntax { .. }
        | CsvNotNumber { .. }
        | CsvEmpty
        | Gap { .. }
        | GapTooLong { .. }
        | GapAtEdge { .. }
        | TimeJitter { .. }
        | TimeNotIncreasing { .. } => anyhow::Error::new(error),
        _ => flagged(error),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swayid_core::app::analysis::AnalysisError;

    #[test]
    fn fields_become_flags() {
        assert_eq!(
            flag_for("cycle_samples").as_deref(),
            Some("--cycle-samples")
        );
        assert_eq!(flag_for("subject.mass_kg").as_deref(), Some("--mass"));
        assert_eq!(flag_for("fixed.tau_d").as_deref(), Some("--fix tau_d"));
        assert_eq!(flag_for("response[3]"), None);
        assert_eq!(flag_for("stimulus"), None);
    }

    #[test]
    fn messages_name_the_flag_once() {
        let e = RecordingError::CycleTooShort { value: 2, min: 4 };
        assert_eq!(
            flag_message(&e),
            "--cycle-samples: 2 is too short; a cycle needs at least 4 samples"
        );
        let e = AnalysisError::from(
            swayid_core::anthropometrics::MASS_KG
                .check(-1.0)
                .unwrap_err(),
        );
        assert_eq!(
            flag_message(&e),
            "--mass: -1 kg is outside the human range 10 to 300 kg"
        );
        let e = RecordingError::NotFinite {
            series: "response",
            index: 3,
            value: f64::NAN,
        };
        assert_eq!(flag_message(&e), e.to_string());
    }

    #[test]
    fn errors_in_the_file_name_the_file_field() {
        let shape = RecordingError::JsonShape {
            field: "subject".into(),
            message: "unknown key".into(),
        };
        assert_eq!(flagged_recording(shape).to_string(), "subject: unknown key");
        let short = RecordingError::CycleTooShort { value: 2, min: 4 };
        assert!(flagged_recording(short)
            .to_string()
            .starts_with("--cycle-samples: "));
    }
}
