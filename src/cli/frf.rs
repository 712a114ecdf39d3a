//! `swayid frf`: the frequency response of a recording (CSV or JSON file),
//! with coherence, 95 % bands and the nonlinearity check, to stdout.

use super::figure::FigureArgs;
use super::flags::flagged;
use super::input::{FrfOptionArgs, RecordingArgs};
use super::output::{file_label, write_json, write_stdout};
use super::Format;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::export::write_frf_table;
use swayid_core::plot::{bode_svg, Bode, BodeSeries, Figure, FrequencyRange};
use swayid_core::spectral::frequency_response;

#[derive(Debug, Args)]
pub struct FrfArgs {
    #[command(flatten)]
    pub input: RecordingArgs,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
    /// csv: the long FRF table, one row per frequency (f_hz, re, im, gain,
    /// phase_deg, coherence, 95 % bands, PSDs, harmonics merged; the table of
    /// `GET /v1/recordings/{id}/frf` with `Accept: text/csv`); json: the
    /// canonical FRF document.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Also write the Bode plot (gain, phase, coherence) to this file, as
    /// SVG, PNG or PDF by its extension; up to --f-max when given, else the
    /// default fit band.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: FrfArgs) -> anyhow::Result<ExitCode> {
    let figure = args.figure.figure(Figure::BODE)?;
    if let Some(path) = &args.plot {
        args.figure.check(path, "--plot")?;
    }
    let recording = args.input.load()?;
    let frf = frequency_response(&recording, &args.frf.options()?)
        .map_err(flagged)
        .with_context(|| format!("analysing {}", args.input.recording.display()))?;
    let c = &frf.cycles;
    eprintln!(
        "swayid frf: {} samples ({} s), {} cycles of {} samples found, {} skipped, {} analysed, {} trailing samples ignored; even-harmonic response power {:.2} %",
        c.samples,
        c.duration_s,
        c.cycles_found,
        c.cycle_samples,
        c.cycles_skipped,
        c.cycles_analysed,
        c.ignored_trailing_samples,
        frf.even_harmonic_power_pct
    );
    if let Some(path) = &args.plot {
        let title = format!("FRF of {}", file_label(&args.input.recording));
        let options = args.frf.options()?;
        let bode = Bode {
            range: options
                .f_max_hz
                .map_or(FrequencyRange::Default, FrequencyRange::UpTo),
            figure,
            ..Bode::new(
                title,
                vec![BodeSeries::frf("measured", frf.frequencies.clone())],
            )
        };
        args.figure.write(path, &bode_svg(&bode)?, "--plot")?;
    }
    match args.format {
        Format::Json => write_json(&frf)?,
        Format::Csv => write_stdout(|out| write_frf_table(out, &frf))?,
    }
    Ok(ExitCode::SUCCESS)
}
