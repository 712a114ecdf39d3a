//! `swayid coordination`: the postural coordination of a stepped-sine trial
//! (ankle and hip angles, or hip and shoulder markers), per frequency step,
//! as JSON or a CSV table.

use super::flags::{flagged, flagged_recording};
use super::output::{write_csv_columns, write_json};
use super::Format;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::coordination::{
    coordination_of, read_trial, TrialError, COORDINATION_CSV_HEADERS,
};
use swayid_core::app::stimulus::parse_frequencies;
use swayid_core::coordination::CoordinationOptions;
use swayid_core::plot::{coordination_svg, Figure};
use swayid_core::recording::options::LengthUnit;
use swayid_core::recording::{InputOptions, RecordingFormat};
use swayid_core::units::AngleUnit;

#[derive(Debug, Args)]
pub struct CoordinationArgs {
    /// The trial: CSV with a header row (or JSON, MAT, C3D as for `frf`),
    /// holding the ankle and hip angles.
    pub recording: PathBuf,
    /// The ankle-angle column, by name or 1-based position.
    #[arg(long = "ankle-column", default_value = "ankle")]
    pub ankle_column: String,
    /// The hip-angle column, by name or 1-based position.
    #[arg(long = "hip-column", default_value = "hip")]
    pub hip_column: String,
    /// Compute the ankle angle (legs from the vertical) and the hip angle
    /// (trunk relative to the legs) from hip and shoulder marker columns
    /// (AP displacement from the ankle vertical, in --marker-unit) instead:
    /// the hip marker's height above the ankle axis, in m (with
    /// --shoulder-height and --marker-body-height).
    #[arg(
        long = "hip-height",
        value_name = "M",
        requires_all = ["shoulder_height", "marker_body_height"]
    )]
    pub hip_height: Option<f64>,
    /// Height of the shoulder marker above the ankle axis, in m.
    #[arg(long = "shoulder-height", value_name = "M", requires = "hip_height")]
    pub shoulder_height: Option<f64>,
    /// Body height for the marker geometry (Winter's joint positions), in m.
    #[arg(long = "marker-body-height", value_name = "M", requires = "hip_height")]
    pub marker_body_height: Option<f64>,
    /// Column holding the hip marker displacement [hip_marker].
    #[arg(
        long = "hip-marker-column",
        value_name = "NAME|N",
        requires = "hip_height"
    )]
    pub hip_marker_column: Option<String>,
    /// Column holding the shoulder marker displacement [shoulder_marker].
    #[arg(
        long = "shoulder-marker-column",
        value_name = "NAME|N",
        requires = "hip_height"
    )]
    pub shoulder_marker_column: Option<String>,
    /// Unit of the marker columns: m or mm [m].
    #[arg(long = "marker-unit", value_name = "m|mm", requires = "hip_height")]
    pub marker_unit: Option<LengthUnit>,
    /// The time column (s), by name or position [default: `time` if present].
    #[arg(long = "time-column")]
    pub time_column: Option<String>,
    /// Sample rate, in Hz [default: from the time column].
    #[arg(long = "sample-rate", value_name = "HZ")]
    pub sample_rate: Option<f64>,
    /// Angle unit of the columns (deg or rad).
    #[arg(long)]
    pub unit: Option<AngleUnit>,
    /// Step frequencies as played, in Hz: start:stop:step or comma separated.
    #[arg(long, value_name = "HZ")]
    pub steps: String,
    /// Whole periods played at each step.
    #[arg(long, default_value_t = 10)]
    pub periods: u32,
    /// Periods of the frequency ramp between steps, as played (0: none).
    #[arg(long = "ramp-periods", default_value_t = 0.0)]
    pub ramp_periods: f64,
    /// Leading periods of each step left out as transient.
    #[arg(long = "skip-periods", default_value_t = 1)]
    pub skip_periods: u32,
    /// When the first step starts in the recording, in s.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub start: f64,
    /// json: the document (steps with both joints, relative phase mean and
    /// circular SD, mode, transition frequency); csv: one row per step.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Also draw the relative phase against step frequency, with ± circular
    /// SD error bars, as SVG, PNG or PDF by the extension.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: super::figure::FigureArgs,
}

pub fn run(args: CoordinationArgs) -> anyhow::Result<ExitCode> {
    if let Some(path) = &args.plot {
        args.figure.check(path, "--plot")?;
    }
    let bytes = std::fs::read(&args.recording)
        .with_context(|| format!("reading {}", args.recording.display()))?;
    let format = RecordingFormat::detect(&args.recording.to_string_lossy(), &bytes);
    let options = InputOptions {
        sample_rate_hz: args.sample_rate,
        unit: args.unit,
        stimulus_column: Some(args.ankle_column.clone()),
        response_column: Some(args.hip_column.clone()),
        time_column: args.time_column.clone(),
        hip_height_m: args.hip_height,
        shoulder_height_m: args.shoulder_height,
        marker_body_height_m: args.marker_body_height,
        hip_column: Some(
            args.hip_marker_column
                .clone()
                .unwrap_or_else(|| "hip_marker".into()),
        ),
        shoulder_column: Some(
            args.shoulder_marker_column
                .clone()
                .unwrap_or_else(|| "shoulder_marker".into()),
        ),
        marker_unit: args.marker_unit,
        ..InputOptions::default()
    };
    let recording = read_trial(&bytes, format, &options)
        .map_err(trial_error)
        .with_context(|| format!("reading {}", args.recording.display()))?;
    let steps = prts::SteppedSineSpec {
        frequencies_hz: parse_frequencies("steps", &args.steps).map_err(flagged)?,
        periods: args.periods,
        ramp_periods: args.ramp_periods,
    };
    let options = CoordinationOptions {
        steps,
        skip_periods: args.skip_periods,
        start_s: args.start,
    };
    let document = coordination_of(&recording, &options).map_err(flagged)?;
    if let Some(path) = &args.plot {
        let figure = args.figure.figure(Figure::TIMESERIES)?;
        let title = format!(
            "Relative phase of {}",
            super::output::file_label(&args.recording)
        );
        let svg = coordination_svg(&document.steps, &title, figure)?;
        args.figure.write(path, &svg, "--plot")?;
    }
    match args.format {
        Format::Json => write_json(&document)?,
        Format::Csv => {
            let columns = document.csv_columns();
            let columns: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            write_csv_columns(&COORDINATION_CSV_HEADERS, &columns)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A trial-reading error naming this command's flags: the recording reader
/// names the angle columns as the stimulus and response columns it reads
/// them in place of, and the marker columns as body sway's `hip_column` and
/// `shoulder_column`, which here are `--hip-marker-column` and
/// `--shoulder-marker-column` (`--hip-column` is the hip angle's).
fn trial_error(error: TrialError) -> anyhow::Error {
    let renames: &[(&str, &str)] = &[
        ("stimulus_column", "--ankle-column"),
        ("response_column", "--hip-column"),
        ("hip_column", "--hip-marker-column"),
        ("shoulder_column", "--shoulder-marker-column"),
    ];
    let field = swayid_core::InputError::field(&error).into_owned();
    match renames.iter().find(|(option, _)| *option == field) {
        Some((option, flag)) => {
            // The option is named twice (leading, and "choose … with").
            let message = error.to_string().replace(option, flag);
            anyhow::Error::msg(message)
        }
        None => match error {
            TrialError::Recording(e) => flagged_recording(e),
            e => flagged(e),
        },
    }
}
