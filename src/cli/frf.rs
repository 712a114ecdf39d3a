//! `swayid frf`: the frequency response of a recording (CSV or JSON file),
//! with coherence, 95 % bands and the nonlinearity check, to stdout.

use super::figure::FigureArgs;
use super::flags::flagged;
use super::input::{FrfOptionArgs, RecordingArgs};
use super::output::{file_label, write_csv_columns, write_json};
use super::Format;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::plot::{bode_svg, Bode, BodeSeries, Figure, FrequencyRange};
use swayid_core::spectral::frequency_response;

#[derive(Debug, Args)]
pub struct FrfArgs {
    #[command(flatten)]
    pub input: RecordingArgs,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
    /// csv: one row per frequency (f_hz, re, im, gain, phase_deg, coherence,
    /// bands, PSDs); json: the canonical FRF document.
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
        Format::Csv => {
            let column = |f: &dyn Fn(&swayid_core::spectral::FrfPoint) -> f64| -> Vec<f64> {
                frf.frequencies.iter().map(f).collect()
            };
            let band = |b: Option<[f64; 2]>, i: usize| b.map_or(f64::NAN, |b| b[i]);
            let columns = [
                column(&|p| p.f_hz),
                column(&|p| p.re),
                column(&|p| p.im),
                column(&|p| p.gain),
                column(&|p| p.phase_deg),
                column(&|p| p.coherence),
                column(&|p| band(p.gain_ci95, 0)),
                column(&|p| band(p.gain_ci95, 1)),
                column(&|p| band(p.phase_ci95_deg, 0)),
                column(&|p| band(p.phase_ci95_deg, 1)),
                column(&|p| p.stimulus_psd),
                column(&|p| p.response_psd),
                column(&|p| p.harmonics.len() as f64),
            ];
            let refs: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            write_csv_columns(
                &[
                    "f_hz",
                    "re",
                    "im",
                    "gain",
                    "phase_deg",
                    "coherence",
                    "gain_ci95_lo",
                    "gain_ci95_hi",
                    "phase_ci95_lo_deg",
                    "phase_ci95_hi_deg",
                    "stimulus_psd",
                    "response_psd",
                    "harmonics_merged",
                ],
                &refs,
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
