//! `swayid convert`: read a recording file with the input options and write
//! the canonical recording that would be analysed and stored, so that a lab
//! can check what was read (columns, units, rate, filled gaps, resampling).

use super::input::RecordingArgs;
use super::output::{write_csv_columns, write_json};
use super::Format;
use clap::Args;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    pub input: RecordingArgs,
    /// json: the canonical recording document (as POST /v1/recordings
    /// stores it); csv: `time,stimulus,response` (time in s from the sample
    /// rate; the ideal PRTS stimulus when none was recorded and a preset
    /// and amplitude are given; `time,response` otherwise).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
}

pub fn run(args: ConvertArgs) -> anyhow::Result<ExitCode> {
    let recording = args.input.load()?;
    // The series and the rate are checked; the cycle definition need not be
    // complete yet (a lab may convert before it knows the design).
    recording.validate_series()?;
    match args.format {
        Format::Json => write_json(&recording)?,
        Format::Csv => {
            let fs = recording.sample_rate_hz;
            let time: Vec<f64> = (0..recording.response.len())
                .map(|i| i as f64 / fs)
                .collect();
            match recording.stimulus_series() {
                Ok(stimulus) => write_csv_columns(
                    &["time", "stimulus", "response"],
                    &[&time, &stimulus, &recording.response],
                )?,
                Err(_) => write_csv_columns(&["time", "response"], &[&time, &recording.response])?,
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
