//! `swayid fit`: the independent-channel model (or another family) fitted to
//! a recording's FRF, with SEM and VAF, or to FRF points given directly
//! (`--frf FILE`, without VAF), to stdout.

use super::figure::FigureArgs;
use super::flags::flagged;
use super::input::{FitOptionArgs, FrfOptionArgs, RecordingFieldArgs, SubjectArgs};
use super::output::{file_label, write_json, write_stdout};
use anyhow::Context;
use clap::{Args, ValueEnum};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::analysis::{bootstrap_fit, fit_recording};
use swayid_core::app::frf_points::fit_frf_points;
use swayid_core::cancel::Cancel;
use swayid_core::export::write_parameter_table;
use swayid_core::fit::bootstrap::{Bootstrap, BootstrapError, BootstrapRequest};
use swayid_core::fit::FitReport;
use swayid_core::frf_points::FrfPoints;
use swayid_core::plot::{bode_svg, timeseries_svg, Bode, BodeSeries, Figure};
use swayid_core::quality::{any_warning, codes, Severity};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitFormat {
    /// The fit report (parameters with SEM, correlation, cost, VAF, model FRF).
    Json,
    /// A table for people.
    Table,
    /// The parameter table only, tidy: id, value, unit, sem, sem_residual,
    /// rel_sem, at_bound, fixed (one row per parameter).
    Csv,
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FitArgs {
    /// Recording file, in any format `swayid frf` reads (CSV with a header
    /// row, the canonical JSON recording, MAT, C3D); the flags below
    /// override its fields. Or --frf FILE instead.
    #[arg(required_unless_present = "frf_points")]
    pub recording: Option<PathBuf>,
    #[command(flatten)]
    pub fields: RecordingFieldArgs,
    /// FRF points to fit instead of a recording: CSV with the header
    /// f_hz,re,im[,coherence] or f_hz,gain,phase_deg[,coherence] (gain
    /// unitless, phase in degrees; coherence 1 when absent), or JSON
    /// {"points": [{"f_hz", "re", "im" | "gain", "phase_deg", "coherence"?}],
    /// "subject"?, "label"?}. No VAF (no time series).
    #[arg(
        long = "frf",
        value_name = "FILE.csv|json",
        conflicts_with_all = ["recording", "RecordingFieldArgs", "FrfOptionArgs", "timeseries_plot"]
    )]
    pub frf_points: Option<PathBuf>,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub fit: FitOptionArgs,
    /// Cycle bootstrap: draw the analysed cycles with replacement N times
    /// (200 when no N is given), refit each resample's FRF from the optimum
    /// and report percentile, basic and expanded basic 95 % intervals per
    /// parameter (`ci95_bootstrap`, `ci95_bootstrap_basic`,
    /// `ci95_bootstrap_expanded`: the basic one widened for the few cycles
    /// resampled, the one calibrated on 2-minute trials) and the bias
    /// estimate (`bootstrap_bias`). A recording only: FRF points have no
    /// cycles.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = DEFAULT_RESAMPLES_TEXT)]
    pub bootstrap: Option<usize>,
    /// Seed of the bootstrap's draws (default 0): the same seed gives the
    /// same intervals.
    #[arg(long = "bootstrap-seed", value_name = "SEED")]
    pub bootstrap_seed: Option<u64>,
    #[arg(long, value_enum, default_value_t = FitFormat::Table)]
    pub format: FitFormat,
    /// Also write the Bode plot with the fitted model and its parameters to
    /// this file (SVG, PNG or PDF by its extension), over the fit band.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub plot: Option<PathBuf>,
    /// Also write the cycle-averaged stimulus and response with the fitted
    /// model's response (the VAF comparison) to this file (SVG, PNG or PDF).
    #[arg(long = "timeseries-plot", value_name = "FILE.svg|png|pdf")]
    pub timeseries_plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// Exit with status 3 when any quality check gives a `warning`-severity
    /// entry (the result is still written), for pipelines.
    #[arg(long)]
    pub strict: bool,
}

/// [`swayid_core::fit::bootstrap::DEFAULT_RESAMPLES`] as clap's default text.
const DEFAULT_RESAMPLES_TEXT: &str = "200";

/// Exit status of `--strict` when a `warning`-severity entry was found.
pub const STRICT_EXIT_CODE: u8 = 3;

pub fn run(args: FitArgs) -> anyhow::Result<ExitCode> {
    let bode_figure = args.figure.figure(Figure::BODE)?;
    let time_figure = args.figure.figure(Figure::TIMESERIES)?;
    if let Some(path) = &args.plot {
        args.figure.check(path, "--plot")?;
    }
    if let Some(path) = &args.timeseries_plot {
        args.figure.check(path, "--timeseries-plot")?;
    }
    // The recording is read before the fit flags are checked, as it always
    // was: a recording piped on stdin is consumed whatever the flags.
    let recording = match (&args.frf_points, &args.recording) {
        (None, Some(path)) => Some((path, args.fields.load(path, args.subject.height)?)),
        (None, None) => anyhow::bail!("give a recording file, or --frf FILE"),
        (Some(_), _) => None,
    };
    let model = args.fit.model()?;
    let options = args.fit.options(model)?;
    let bootstrap = BootstrapRequest {
        bootstrap: args.bootstrap,
        bootstrap_seed: args.bootstrap_seed,
    }
    .checked()
    .map_err(flagged)?;
    let subject = args.subject.subject();
    let report = match (&args.frf_points, recording) {
        (Some(path), _) => {
            if bootstrap.is_some() {
                return Err(flagged(BootstrapError::NoCycles {
                    what: "a fit of FRF points (--frf)",
                }));
            }
            fit_points_file(&args, path, model, subject.as_ref(), &options, bode_figure)?
        }
        (None, Some((path, recording))) => fit_recording_file(
            &args,
            path,
            &recording,
            model,
            subject.as_ref(),
            (&options, bootstrap.as_ref()),
            (bode_figure, time_figure),
        )?,
        (None, None) => anyhow::bail!("give a recording file, or --frf FILE"),
    };
    match args.format {
        FitFormat::Json => write_json(&report)?,
        FitFormat::Table => print!("{}", table(&report)),
        FitFormat::Csv => write_stdout(|out| write_parameter_table(out, &report))?,
    }
    if args.strict && any_warning(&report.warnings) {
        eprintln!(
            "swayid fit --strict: the result has warnings: {}",
            codes(&report.warnings)
        );
        return Ok(ExitCode::from(STRICT_EXIT_CODE));
    }
    Ok(ExitCode::SUCCESS)
}

/// The fit of the FRF points in `path`, with its Bode plot when asked.
fn fit_points_file(
    args: &FitArgs,
    path: &std::path::Path,
    model: &dyn swayid_core::model::Model,
    subject: Option<&swayid_core::anthropometrics::Subject>,
    options: &swayid_core::fit::FitOptions,
    bode_figure: Figure,
) -> anyhow::Result<FitReport> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    // Errors in the file's text name the file's own fields.
    let points = FrfPoints::from_text(&text)
        .map_err(anyhow::Error::new)
        .with_context(|| format!("reading {}", path.display()))?;
    let report = fit_frf_points(&points, model, subject, options, &Cancel::never())
        .map_err(flagged)
        .with_context(|| format!("fitting {}", path.display()))?;
    if let Some(plot) = &args.plot {
        let bode = Bode {
            figure: bode_figure,
            ..Bode::new(
                format!("Fit of {}", file_label(path)),
                vec![BodeSeries::frf("points", points.spectral_points()).with_fit(&report)],
            )
        };
        args.figure.write(plot, &bode_svg(&bode)?, "--plot")?;
    }
    Ok(report)
}

/// The fit of `recording`, read from `path`, with its plots (Bode, time
/// series) when asked.
fn fit_recording_file(
    args: &FitArgs,
    path: &std::path::Path,
    recording: &swayid_core::recording::Recording,
    model: &dyn swayid_core::model::Model,
    subject: Option<&swayid_core::anthropometrics::Subject>,
    (options, bootstrap): (&swayid_core::fit::FitOptions, Option<&Bootstrap>),
    (bode_figure, time_figure): (Figure, Figure),
) -> anyhow::Result<FitReport> {
    let mut result = fit_recording(
        recording,
        &args.frf.options()?,
        model,
        subject,
        options,
        &Cancel::never(),
    )
    .map_err(flagged)
    .with_context(|| format!("fitting {}", path.display()))?;
    if let Some(bootstrap) = bootstrap {
        bootstrap_fit(
            recording,
            &result.frf,
            &mut result.fit,
            model,
            options,
            bootstrap,
            &Cancel::never(),
        )
        .map_err(flagged)
        .with_context(|| format!("bootstrapping the fit of {}", path.display()))?;
    }
    let name = file_label(path);
    if let Some(plot) = &args.plot {
        let bode = Bode {
            figure: bode_figure,
            ..Bode::new(
                format!("Fit of {name}"),
                vec![BodeSeries::frf("measured", result.frf.frequencies.clone())
                    .with_fit(&result.fit)],
            )
        };
        args.figure.write(plot, &bode_svg(&bode)?, "--plot")?;
    }
    if let Some(plot) = &args.timeseries_plot {
        let svg = timeseries_svg(
            &result.frf.cycle_average,
            Some(&result.fit),
            &format!("Cycle average of {name}"),
            time_figure,
        )?;
        args.figure.write(plot, &svg, "--timeseries-plot")?;
    }
    Ok(result.fit)
}

/// The report as aligned text: one parameter per row, then the fit quality.
fn table(report: &FitReport) -> String {
    let mut out = String::new();
    let number = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.6}"));
    let _ = writeln!(
        out,
        "model {}  (m = {} kg, h = {} m, J = {} kg·m²)",
        report.model, report.subject.m_kg, report.subject.h_m, report.subject.j_kgm2
    );
    let _ = writeln!(
        out,
        "{:<8} {:>14} {:>14} {:>9} {:>14}  {:<12} note",
        "param", "value", "sem (eq. 7)", "rel_sem", "sem_residual", "unit"
    );
    for p in &report.parameters.0 {
        let note = match (p.fixed, p.at_bound) {
            (true, _) => "fixed",
            (false, true) => "at bound",
            _ => "",
        };
        let _ = writeln!(
            out,
            "{:<8} {:>14.6} {:>14} {:>9} {:>14}  {:<12} {}",
            p.id,
            p.value,
            number(p.sem),
            p.rel_sem
                .map_or_else(|| "—".to_string(), |r| format!("{:.1} %", 100.0 * r)),
            number(p.sem_residual),
            if p.unit.is_empty() { "1" } else { &p.unit },
            note
        );
    }
    if let Some(note) = &report.sem_note {
        let _ = writeln!(out, "sem: {note}");
    }
    if let (Some(intervals), Some(b)) = (&report.ci95_bootstrap, &report.bootstrap) {
        let _ = writeln!(
            out,
            "bootstrap: {} resamples (seed {}, {} failed); 95 % intervals (percentile, basic, expanded basic) and bias:",
            b.resamples, b.seed, b.failed
        );
        let interval_text = |interval: Option<[f64; 2]>| {
            interval.map_or_else(|| "—".to_string(), |[lo, hi]| format!("[{lo:.6}, {hi:.6}]"))
        };
        for (id, interval) in &intervals.0 {
            let basic = report.ci95_bootstrap_basic.as_ref().and_then(|b| b.get(id));
            let expanded = report
                .ci95_bootstrap_expanded
                .as_ref()
                .and_then(|b| b.get(id));
            let bias = report.bootstrap_bias.as_ref().and_then(|b| b.get(id));
            let _ = writeln!(
                out,
                "  {id:<8} {}  basic {}  expanded {}  bias {}",
                interval_text(*interval),
                interval_text(basic),
                interval_text(expanded),
                number(bias)
            );
        }
    }
    let _ = writeln!(
        out,
        "cost E = {:.6e} over {} frequencies in [{}, {}] Hz",
        report.cost, report.frequencies_used, report.band_hz[0], report.band_hz[1]
    );
    let _ = writeln!(out, "VAF = {} %", number(report.vaf_pct));
    let _ = writeln!(
        out,
        "{} starts (best: {}), {} iterations, {} evaluations; {}",
        report.starts, report.best_start, report.iterations, report.evaluations, report.termination
    );
    if report.warnings.is_empty() {
        let _ = writeln!(out, "warnings: none");
    }
    for w in &report.warnings {
        let severity = match w.severity {
            Severity::Warning => "WARNING",
            Severity::Info => "info",
        };
        let _ = writeln!(out, "{severity} {}: {}", w.code.as_str(), w.message);
    }
    out
}
