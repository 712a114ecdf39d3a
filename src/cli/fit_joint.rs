//! `swayid fit-joint`: one model family fitted jointly to several recordings
//! of one subject, one condition each (stimulus amplitudes, sensory
//! conditions): the parameters of `--per-condition` once per condition, the
//! rest shared, with SEMs, and the cost, VAF and warnings per condition; to
//! stdout as JSON, a table or the tidy parameter CSV.

use super::figure::FigureArgs;
use super::fit::{FitFormat, STRICT_EXIT_CODE};
use super::flags::flag_message;
use super::input::{FitOptionArgs, FrfOptionArgs, RecordingFieldArgs, SubjectArgs};
use super::output::{file_label, write_json};
use anyhow::bail;
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::joint::{fit_joint_members, JointError, JointMember, MemberSource};
use swayid_core::cancel::Cancel;
use swayid_core::fit::JointFitReport;
use swayid_core::plot::{bode_svg, Bode, BodeSeries, Figure};
use swayid_core::quality::{any_warning, codes, Severity};
use swayid_core::InputError;

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FitJointArgs {
    /// Recording files of one subject, one condition each (the formats of
    /// `swayid fit`; the input flags below apply to every file).
    #[arg(required = true, value_name = "FILE")]
    pub recordings: Vec<PathBuf>,
    /// The condition of each file, in the order of the files: one
    /// --condition per file [default: each file's name without extension].
    #[arg(long = "condition", value_name = "NAME")]
    pub conditions: Vec<String>,
    /// Parameters estimated per condition, the others shared by all
    /// conditions; comma-separated or repeated, `none` to share every one
    /// [the model's default: Wp].
    #[arg(long = "per-condition", value_name = "ID", value_delimiter = ',')]
    pub per_condition: Vec<String>,
    #[command(flatten)]
    pub fields: RecordingFieldArgs,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
    /// The one subject [default: the files' own, which must agree].
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub fit: FitOptionArgs,
    #[arg(long, value_enum, default_value_t = FitFormat::Table)]
    pub format: FitFormat,
    /// Also write one Bode plot of every condition with its fitted model
    /// (SVG, PNG or PDF by the extension), over the fit band.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// Exit with status 3 when any condition's quality checks give a
    /// `warning`-severity entry (the result is still written).
    #[arg(long)]
    pub strict: bool,
}

/// The condition names: one --condition per file, or the files' stems.
fn condition_names(args: &FitJointArgs) -> anyhow::Result<Vec<String>> {
    if !args.conditions.is_empty() {
        if args.conditions.len() != args.recordings.len() {
            bail!(
                "--condition: {} given for {} files; give one per file, in the order of the files, or none (each file's name without extension)",
                args.conditions.len(),
                args.recordings.len()
            );
        }
        return Ok(args.conditions.clone());
    }
    Ok(args
        .recordings
        .iter()
        .map(|path| {
            path.file_stem()
                .map_or_else(|| file_label(path), |s| s.to_string_lossy().into_owned())
        })
        .collect())
}

/// The joint fit's error with fields named as on the command line: a
/// member is its file, `per_condition` the --per-condition flag.
fn command_line_error(error: &JointError, files: &[PathBuf], named: bool) -> anyhow::Error {
    let field = error.field();
    let message = flag_message(error);
    let file = |k: usize| {
        files
            .get(k)
            .map_or_else(|| format!("FILE {k}"), |p| p.display().to_string())
    };
    if let JointError::Member { index, error, .. } = error {
        return anyhow::anyhow!("{}: {}", file(*index), flag_message(error.as_ref()));
    }
    if let Some(rest) = field.strip_prefix("members[") {
        if let Some((k, inner)) = rest.split_once(']') {
            if let Ok(k) = k.parse::<usize>() {
                let body = message.strip_prefix(field.as_ref()).unwrap_or(&message);
                let flag = match (inner, named) {
                    (".condition", true) => format!("--condition {}", k + 1),
                    (".condition", false) => format!(
                        "{} (its name without extension is the condition; give --condition)",
                        file(k)
                    ),
                    _ => format!("{}{inner}", file(k)),
                };
                return anyhow::anyhow!("{flag}{body}");
            }
        }
    }
    if field == "members" {
        return anyhow::anyhow!(
            "FILE…{}",
            message.strip_prefix("members").unwrap_or(&message)
        );
    }
    if field.starts_with("per_condition[") {
        let body = message.strip_prefix(field.as_ref()).unwrap_or(&message);
        return anyhow::anyhow!("--per-condition{body}");
    }
    anyhow::anyhow!(message)
}

pub fn run(args: FitJointArgs) -> anyhow::Result<ExitCode> {
    let bode_figure = args.figure.figure(Figure::BODE)?;
    if let Some(path) = &args.plot {
        args.figure.check(path, "--plot")?;
    }
    let names = condition_names(&args)?;
    let model = args.fit.model()?;
    let options = args.fit.options(model)?;
    let per_condition: Option<Vec<String>> = match args.per_condition.as_slice() {
        [] => None,
        [none] if none == "none" => Some(Vec::new()),
        ids => Some(ids.iter().map(|id| id.trim().to_string()).collect()),
    };
    let frf_options = args.frf.options()?;
    let recordings = args
        .recordings
        .iter()
        .map(|path| args.fields.load(path, args.subject.height))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let members: Vec<JointMember<'_>> = names
        .iter()
        .zip(&recordings)
        .map(|(name, recording)| JointMember {
            condition: name,
            source: MemberSource::Recording(recording),
        })
        .collect();
    let fit = fit_joint_members(
        &members,
        &frf_options,
        model,
        args.subject.subject().as_ref(),
        per_condition.as_deref(),
        &options,
        &Cancel::never(),
    )
    .map_err(|e| command_line_error(&e, &args.recordings, !args.conditions.is_empty()))?;
    let report = &fit.report;
    if let Some(path) = &args.plot {
        let reports: Vec<_> = (0..report.conditions.len())
            .map(|k| report.condition_report(k))
            .collect();
        let series = fit
            .frfs
            .iter()
            .zip(&reports)
            .zip(&report.conditions)
            .filter_map(|((frf, condition), name)| {
                Some(
                    BodeSeries::frf(name, frf.as_ref()?.frequencies.clone())
                        .with_fit(condition.as_ref()?),
                )
            })
            .collect();
        let bode = Bode {
            figure: bode_figure,
            ..Bode::new(
                format!("Joint fit ({})", report.conditions.join(", ")),
                series,
            )
        };
        args.figure.write(path, &bode_svg(&bode)?, "--plot")?;
    }
    match args.format {
        FitFormat::Json => write_json(report)?,
        FitFormat::Table => print!("{}", table(report)),
        FitFormat::Csv => {
            let mut bytes = Vec::new();
            report.write_parameter_table(&mut bytes)?;
            std::io::Write::write_all(&mut std::io::stdout(), &bytes)?;
        }
    }
    let warned: Vec<String> = report
        .condition_fits
        .iter()
        .filter(|c| any_warning(&c.warnings))
        .map(|c| format!("{}: {}", c.condition, codes(&c.warnings)))
        .collect();
    if args.strict && !warned.is_empty() {
        eprintln!(
            "swayid fit-joint --strict: the result has warnings: {}",
            warned.join("; ")
        );
        return Ok(ExitCode::from(STRICT_EXIT_CODE));
    }
    Ok(ExitCode::SUCCESS)
}

/// The report as aligned text: the shared parameters, then one column per
/// condition for the per-condition ones, then each condition's fit.
fn table(report: &JointFitReport) -> String {
    let mut out = String::new();
    let number = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.6}"));
    let unit = |u: &str| {
        if u.is_empty() {
            "1".to_string()
        } else {
            u.to_string()
        }
    };
    let _ = writeln!(
        out,
        "model {} joint over {} conditions  (m = {} kg, h = {} m, J = {} kg·m²)",
        report.model,
        report.conditions.len(),
        report.subject.m_kg,
        report.subject.h_m,
        report.subject.j_kgm2
    );
    let _ = writeln!(
        out,
        "{:<12} {:<8} {:>14} {:>14} {:>14}  {:<12} note",
        "condition", "param", "value", "sem (eq. 7)", "sem_residual", "unit"
    );
    let rows = report.parameters.0.iter().map(|p| ("shared", p)).chain(
        report
            .per_condition
            .0
            .iter()
            .flat_map(|(c, t)| t.0.iter().map(move |p| (c.as_str(), p))),
    );
    for (condition, p) in rows {
        let note = match (p.fixed, p.at_bound) {
            (true, _) => "fixed",
            (false, true) => "at bound",
            _ => "",
        };
        let _ = writeln!(
            out,
            "{:<12} {:<8} {:>14.6} {:>14} {:>14}  {:<12} {}",
            condition,
            p.id,
            p.value,
            number(p.sem),
            number(p.sem_residual),
            unit(&p.unit),
            note
        );
    }
    if let Some(note) = &report.sem_note {
        let _ = writeln!(out, "sem: {note}");
    }
    let _ = writeln!(
        out,
        "cost E = {:.6e} over {} frequencies; {} starts (best: {}), {} iterations, {} evaluations; {}",
        report.cost,
        report.frequencies_used,
        report.starts,
        report.best_start,
        report.iterations,
        report.evaluations,
        report.termination
    );
    for c in &report.condition_fits {
        let _ = writeln!(
            out,
            "{}: E = {:.6e} over {} frequencies in [{}, {}] Hz, VAF = {} %{}",
            c.condition,
            c.cost,
            c.frequencies_used,
            c.band_hz[0],
            c.band_hz[1],
            number(c.vaf_pct),
            if c.stable { "" } else { ", UNSTABLE" }
        );
        for w in &c.warnings {
            let severity = match w.severity {
                Severity::Warning => "WARNING",
                Severity::Info => "info",
            };
            let _ = writeln!(out, "  {severity} {}: {}", w.code.as_str(), w.message);
        }
    }
    out
}
