//! `swayid coordination`: the postural coordination of a stepped-sine trial
//! (ankle and hip angles), per frequency step, as JSON or a CSV table.

use super::flags::{flagged, flagged_recording};
use super::output::{write_csv_columns, write_json};
use super::Format;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::coordination::{coordination_of, COORDINATION_CSV_HEADERS};
use swayid_core::app::stimulus::parse_frequencies;
use swayid_core::coordination::CoordinationOptions;
use swayid_core::plot::{coordination_svg, Figure};
use swayid_core::recording::{InputOptions, Recording, RecordingFormat};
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
        ..InputOptions::default()
    };
    let recording = Recording::from_bytes(&bytes, format, &options)
        .map_err(flagged_recording)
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
