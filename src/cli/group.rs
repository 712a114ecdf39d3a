//! `swayid group`: the averaged FRF of several recordings (complex mean of H,
//! mean coherence, spread across subjects) and, with --fit, the model fitted
//! to it with the subjects' mean body; to stdout as one JSON document or as
//! a tidy CSV table.

use super::figure::FigureArgs;
use super::flags::flagged;
use super::input::{FitOptionArgs, FrfOptionArgs, RecordingFieldArgs, SubjectArgs};
use super::output::{file_label, write_json, write_stdout};
use super::Format;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::anthropometrics::Subject;
use swayid_core::app::analysis::fit_group_frf;
use swayid_core::cancel::Cancel;
use swayid_core::export::{write_group_frf_table, write_parameter_table};
use swayid_core::group::{check_group_size, group_average};
use swayid_core::plot::{bode_svg, timeseries_svg, Bode, BodeSeries, Figure, SpreadKind};
use swayid_core::spectral::frequency_response;

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct GroupArgs {
    /// Recording files (CSV or JSON), all on the same frequency grid.
    #[arg(required = true)]
    pub recordings: Vec<PathBuf>,
    /// Name of the group (e.g. the condition).
    #[arg(long, default_value = "group")]
    pub label: String,
    #[command(flatten)]
    pub fields: RecordingFieldArgs,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
    /// Fit the model to the averaged FRF (needs every subject's body).
    #[arg(long)]
    pub fit: bool,
    /// The subject of every recording, when the files do not say.
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub fit_options: FitOptionArgs,
    /// Also write the group's Bode plot (with the fit, if any, and the
    /// members' spread as a band) to this file: SVG, PNG or PDF by its extension.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub plot: Option<PathBuf>,
    /// With --fit: also write the mean cycle average with the model's response (SVG, PNG or PDF).
    #[arg(
        long = "timeseries-plot",
        value_name = "FILE.svg|png|pdf",
        requires = "fit"
    )]
    pub timeseries_plot: Option<PathBuf>,
    /// The between-subject spread drawn as a band: `sd` (±1 SD) or `ci95` (95 % CI of the mean).
    #[arg(long, default_value = "sd", value_parser = ["sd", "ci95"])]
    pub spread: String,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// json: `{"group": …, "fit": …}` on one line; csv: without --fit the
    /// averaged FRF's long table (the columns of `swayid frf --format csv`,
    /// then gain_sd, phase_sd_deg, coherence_sd), with --fit the fit's
    /// parameter table (as `swayid fit --format csv`).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
}

pub fn run(args: GroupArgs) -> anyhow::Result<ExitCode> {
    check_group_size(&args.label, args.recordings.len())?;
    refuse_repeated_files(&args.recordings)?;
    let bode_figure = args.figure.figure(Figure::BODE)?;
    let time_figure = args.figure.figure(Figure::TIMESERIES)?;
    if let Some(path) = &args.plot {
        args.figure.check(path, "--plot")?;
    }
    if let Some(path) = &args.timeseries_plot {
        args.figure.check(path, "--timeseries-plot")?;
    }
    let options = args.frf.options()?;
    let mut recordings = Vec::with_capacity(args.recordings.len());
    let mut frfs = Vec::with_capacity(args.recordings.len());
    for path in &args.recordings {
        let recording = args.fields.load(path, args.subject.height)?;
        frfs.push(
            frequency_response(&recording, &options)
                .map_err(flagged)
                .with_context(|| format!("analysing {}", path.display()))?,
        );
        recordings.push((file_label(path), recording));
    }
    let names: Vec<&str> = recordings.iter().map(|(name, _)| name.as_str()).collect();
    let members: Vec<(&str, &swayid_core::spectral::Frf)> =
        names.iter().copied().zip(frfs.iter()).collect();
    let group = group_average(&args.label, &members)?;
    let fit = match args.fit {
        true => {
            let model = args.fit_options.model()?;
            let member_subjects: Vec<(&str, Option<&Subject>)> = recordings
                .iter()
                .map(|(name, recording)| (name.as_str(), recording.subject.as_ref()))
                .collect();
            Some(
                fit_group_frf(
                    &group,
                    &member_subjects,
                    args.subject.subject().as_ref(),
                    model,
                    &args.fit_options.options(model)?,
                    &Cancel::never(),
                )
                .map_err(flagged)?,
            )
        }
        false => None,
    };
    let title = format!("Group {} (n = {})", args.label, names.len());
    if let Some(path) = &args.plot {
        let kind = SpreadKind::parse(&args.spread).unwrap_or(SpreadKind::Sd);
        let mut series = BodeSeries::group("group mean", &group, kind);
        if let Some(fit) = &fit {
            series = series.with_fit(fit);
        }
        let bode = Bode {
            figure: bode_figure,
            ..Bode::new(title.clone(), vec![series])
        };
        args.figure.write(path, &bode_svg(&bode)?, "--plot")?;
    }
    if let (Some(path), Some(fit)) = (&args.timeseries_plot, &fit) {
        let svg = timeseries_svg(&group.cycle_average, Some(fit), &title, time_figure)?;
        args.figure.write(path, &svg, "--timeseries-plot")?;
    }
    match (args.format, &fit) {
        (Format::Json, _) => write_json(&serde_json::json!({ "group": group, "fit": fit }))?,
        (Format::Csv, None) => write_stdout(|out| write_group_frf_table(out, &group))?,
        (Format::Csv, Some(fit)) => write_stdout(|out| write_parameter_table(out, fit))?,
    }
    Ok(ExitCode::SUCCESS)
}

/// A group has each recording once (as `POST /v1/groups` requires): the same
/// file named twice, also through another path to it, is refused.
fn refuse_repeated_files(paths: &[PathBuf]) -> anyhow::Result<()> {
    let identity = |path: &PathBuf| std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
    let seen: Vec<PathBuf> = paths.iter().map(identity).collect();
    for (k, path) in seen.iter().enumerate() {
        if let Some(first) = seen[..k].iter().position(|other| other == path) {
            anyhow::bail!(
                "RECORDINGS[{k}]: {} is the same file as RECORDINGS[{first}] ({}); a group has each recording once",
                paths[k].display(),
                paths[first].display()
            );
        }
    }
    Ok(())
}
