//! `swayid batch`: every recording (CSV, JSON or MAT) in a study folder, FRF and
//! fit for each in parallel, with a progress bar on a terminal and plain log
//! lines otherwise; writes results.csv, one JSON per recording (+ plots), and
//! group averages per condition. A failing file gets a row with its error
//! and the run goes on; the exit code is 1 if any file or group failed.
//! Outputs hold no timestamps and are written in file-name order, so a rerun
//! gives the same bytes.

use super::output::{json_line, write_file};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use swayid_core::anthropometrics::Subject;
use swayid_core::app::analysis::{fit_group_frf, RecordingFit};
use swayid_core::app::study::{
    analyse_file, coherence_summary, condition_before_parsing, subject_cells, FileAnalysis,
    FitColumns, GroupBy, StudyConfig, SubjectTable, CONFIG_TEMPLATE, SUBJECT_COLUMNS,
};
use swayid_core::cancel::Cancel;
use swayid_core::export::{optional_number, write_csv_records};
use swayid_core::fit::FitReport;
use swayid_core::group::{group_average, GroupFrf};
use swayid_core::model::model_by_name;
use swayid_core::plot::{bode_svg, timeseries_svg, Bode, BodeSeries, Figure, SpreadKind};
use swayid_core::quality::codes;
use swayid_core::InputError;

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Folder holding the recordings (*.csv, *.json, *.mat, *.c3d; the subjects table and
    /// the config are not recordings).
    #[arg(required_unless_present = "init")]
    pub study_dir: Option<PathBuf>,
    /// Write a commented template study.toml into DIR (created if missing;
    /// an existing study.toml is not overwritten) and exit.
    #[arg(long, value_name = "DIR", conflicts_with = "study_dir")]
    pub init: Option<PathBuf>,
    /// Study config (TOML) [default: STUDY_DIR/study.toml when it exists].
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Recordings analysed at once [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Output folder [default: STUDY_DIR/results].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write Bode and time plots per recording and group (also `plots = true`).
    #[arg(long)]
    pub plots: bool,
    /// Average the FRFs per condition and fit each average (also
    /// `group_by = "condition"`).
    #[arg(long = "group-by-condition")]
    pub group_by_condition: bool,
    /// Write a row of units under the header of results.csv and groups.csv
    /// (kg, m, N·m/rad, %, …; `1` for unitless numbers, empty for text and
    /// counts).
    #[arg(long = "units-row")]
    pub units_row: bool,
}

/// One file's outcome.
struct Outcome {
    file: String,
    condition: Option<String>,
    result: Result<FileAnalysis, (String, String)>,
}

#[derive(Serialize)]
struct FileDocument<'a> {
    file: &'a str,
    condition: Option<&'a str>,
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    error_field: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frf: Option<&'a swayid_core::spectral::Frf>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fit: Option<&'a FitReport>,
}

#[derive(Serialize)]
struct GroupDocument<'a> {
    group: &'a GroupFrf,
    fit: &'a FitReport,
}

pub fn run(args: BatchArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &args.init {
        return init(dir);
    }
    let Some(dir) = &args.study_dir else {
        anyhow::bail!("give the study folder (or --init DIR)");
    };
    let config_path = args.config.clone().or_else(|| {
        let default = dir.join("study.toml");
        default.exists().then_some(default)
    });
    let config = match &config_path {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            StudyConfig::from_toml_str(&text)
                .with_context(|| format!("reading {}", path.display()))?
        }
        None => StudyConfig::default(),
    };
    let subjects_path = config.subjects_csv.as_ref().map(|name| dir.join(name));
    let subjects = match &subjects_path {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            SubjectTable::from_csv_str(&text)
                .with_context(|| format!("reading {}", path.display()))?
        }
        None => SubjectTable::default(),
    };
    let out_dir = args.out.clone().unwrap_or_else(|| dir.join("results"));
    let files = recording_files(dir, &[config_path.as_deref(), subjects_path.as_deref()])?;
    for name in config.unmatched_entries(&files) {
        eprintln!("swayid batch: warning: the config has settings for {name:?}, which is not a recording in {}", dir.display());
    }
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let plots = args.plots || config.plots;

    let progress = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(files.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} recordings, {elapsed} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let total = files.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let analyse = |file: &String| -> Outcome {
        let outcome = analyse_one(dir, file, &config, &subjects);
        let status = match &outcome.result {
            Ok(analysis) => match analysis.result.fit.vaf_pct {
                Some(vaf) => format!("ok (VAF {vaf:.1} %)"),
                None => "ok".into(),
            },
            Err((_, message)) => format!("failed: {message}"),
        };
        let count = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        match &progress {
            Some(bar) => {
                bar.inc(1);
                bar.set_message(format!("{file} {status}"));
            }
            None => eprintln!("swayid batch: [{count}/{total}] {file} {status}"),
        }
        outcome
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let outcomes: Vec<Outcome> = pool.install(|| files.par_iter().map(analyse).collect());
    if let Some(bar) = &progress {
        bar.finish_with_message("done");
    }

    // Per-recording documents and plots.
    for outcome in &outcomes {
        let (frf, fit, error) = match &outcome.result {
            Ok(a) => (Some(&a.result.frf), Some(&a.result.fit), None),
            Err(e) => (None, None, Some(e)),
        };
        let document = FileDocument {
            file: &outcome.file,
            condition: outcome.condition.as_deref(),
            status: if error.is_none() { "ok" } else { "error" },
            error_field: error.map(|(field, _)| field.as_str()),
            error: error.map(|(_, message)| message.as_str()),
            frf,
            fit,
        };
        write_file(
            &out_dir.join(format!("{}.json", outcome.file)),
            &json_line(&document)?,
        )?;
        if let (true, Ok(a)) = (plots, &outcome.result) {
            write_plots(&out_dir, &outcome.file, &a.result)?;
        }
    }
    let failed_files = outcomes.iter().filter(|o| o.result.is_err()).count();
    write_results_csv(&out_dir.join("results.csv"), &outcomes, args.units_row)?;

    let mut failed_groups = 0;
    if args.group_by_condition || config.group_by == Some(GroupBy::Condition) {
        failed_groups = write_groups(&out_dir, &outcomes, &config, plots, args.units_row)?;
    }
    let failed_joints = write_joint_fits(&out_dir, &outcomes, &config)?;
    eprintln!(
        "swayid batch: {} recordings, {} ok, {failed_files} failed; results in {}",
        outcomes.len(),
        outcomes.len() - failed_files,
        out_dir.display()
    );
    Ok(if failed_files + failed_groups + failed_joints > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// `--init DIR`: the template config, never over an existing one.
fn init(dir: &Path) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join("study.toml");
    if path.exists() {
        anyhow::bail!("--init: {} exists; not overwritten", path.display());
    }
    write_file(&path, CONFIG_TEMPLATE.as_bytes())?;
    eprintln!("swayid batch: wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}

/// The recording files of `dir`, sorted by name, without `exclude`.
fn recording_files(dir: &Path, exclude: &[Option<&Path>]) -> anyhow::Result<Vec<String>> {
    let excluded: Vec<std::ffi::OsString> = exclude
        .iter()
        .flatten()
        .filter_map(|p| p.file_name().map(|n| n.to_os_string()))
        .collect();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let entry = entry?;
        let path = entry.path();
        let is_recording = path.extension().is_some_and(|e| {
            ["csv", "json", "mat", "c3d"]
                .iter()
                .any(|x| e.eq_ignore_ascii_case(x))
        });
        if !is_recording || !path.is_file() || excluded.contains(&entry.file_name()) {
            continue;
        }
        files.push(entry.file_name().to_string_lossy().into_owned());
    }
    files.sort();
    Ok(files)
}

fn analyse_one(dir: &Path, file: &str, config: &StudyConfig, subjects: &SubjectTable) -> Outcome {
    let settings = match config.settings_for(file, subjects) {
        Ok(settings) => settings,
        Err(e) => {
            return Outcome {
                file: file.into(),
                condition: None,
                result: Err((e.field.clone(), e.to_string())),
            }
        }
    };
    let condition = condition_before_parsing(&settings);
    let bytes = match std::fs::read(dir.join(file)) {
        Ok(bytes) => bytes,
        Err(e) => {
            return Outcome {
                file: file.into(),
                condition,
                result: Err(("file".into(), format!("reading {file}: {e}"))),
            }
        }
    };
    match analyse_file(file, &bytes, &settings, &Cancel::never()) {
        Ok(analysis) => Outcome {
            file: file.into(),
            condition: analysis.condition.clone(),
            result: Ok(analysis),
        },
        Err(e) => Outcome {
            file: file.into(),
            condition,
            result: Err((e.field().into_owned(), e.to_string())),
        },
    }
}

fn write_plots(out_dir: &Path, name: &str, result: &RecordingFit) -> anyhow::Result<()> {
    let bode = bode_svg(&Bode::new(
        format!("Fit of {name}"),
        vec![BodeSeries::frf("measured", result.frf.frequencies.clone()).with_fit(&result.fit)],
    ))?;
    write_file(&out_dir.join(format!("{name}.bode.svg")), bode.as_bytes())?;
    let time = timeseries_svg(
        &result.frf.cycle_average,
        Some(&result.fit),
        &format!("Cycle average of {name}"),
        Figure::TIMESERIES,
    )?;
    write_file(
        &out_dir.join(format!("{name}.timeseries.svg")),
        time.as_bytes(),
    )
}

/// Writes a results table: the header, the units row when asked for, the
/// rows.
fn write_table(
    path: &Path,
    columns: &[(String, String)],
    units_row: bool,
    rows: impl Iterator<Item = Vec<String>>,
) -> anyhow::Result<()> {
    let headers: Vec<&str> = columns.iter().map(|(h, _)| h.as_str()).collect();
    let units = units_row.then(|| columns.iter().map(|(_, u)| u.clone()).collect::<Vec<_>>());
    let mut bytes = Vec::new();
    write_csv_records(&mut bytes, &headers, units.into_iter().chain(rows))?;
    write_file(path, &bytes)
}

/// (header, unit) pairs of columns without a unit.
fn unitless(names: &[&str]) -> Vec<(String, String)> {
    names
        .iter()
        .map(|n| (n.to_string(), String::new()))
        .collect()
}

/// `results.csv`: one row per file, documented in the README ("The study
/// folder's results").
fn write_results_csv(path: &Path, outcomes: &[Outcome], units_row: bool) -> anyhow::Result<()> {
    let fit_columns = FitColumns::for_fits(
        outcomes
            .iter()
            .filter_map(|o| o.result.as_ref().ok())
            .map(|a| &a.result.fit),
    );
    let mut columns = unitless(&["file", "subject", "condition", "status", "model"]);
    columns.extend(
        SUBJECT_COLUMNS
            .iter()
            .map(|(h, u)| (h.to_string(), u.to_string())),
    );
    columns.extend(fit_columns.headers());
    columns.extend(
        [
            ("coherence_mean", "1"),
            ("coherence_min", "1"),
            ("even_harmonic_power_pct", "%"),
            ("cycles_analysed", ""),
            ("frequencies_used", ""),
            ("warnings", ""),
            ("error_field", ""),
            ("error", ""),
        ]
        .map(|(h, u)| (h.to_string(), u.to_string())),
    );
    let rows = outcomes.iter().map(|o| {
        let analysis = o.result.as_ref().ok();
        let fit = analysis.map(|a| &a.result.fit);
        let frf = analysis.map(|a| &a.result.frf);
        let coherence = analysis.and_then(|a| {
            let band = (a.result.fit.band_hz[0], a.result.fit.band_hz[1]);
            coherence_summary(&a.result.frf, band)
        });
        let mut row = vec![
            o.file.clone(),
            analysis
                .and_then(|a| a.subject_id.clone())
                .unwrap_or_default(),
            o.condition.clone().unwrap_or_default(),
            if analysis.is_some() { "ok" } else { "error" }.to_string(),
            fit.map(|f| f.model.to_string()).unwrap_or_default(),
        ];
        row.extend(subject_cells(
            analysis.and_then(|a| a.subject.as_ref()),
            fit,
        ));
        row.extend(fit_columns.cells(fit));
        row.push(optional_number(coherence.map(|c| c.0)));
        row.push(optional_number(coherence.map(|c| c.1)));
        row.push(optional_number(frf.map(|f| f.even_harmonic_power_pct)));
        row.push(
            frf.map(|f| f.cycles_analysed.to_string())
                .unwrap_or_default(),
        );
        row.push(
            fit.map(|f| f.frequencies_used.to_string())
                .unwrap_or_default(),
        );
        row.push(fit.map(|f| codes(&f.warnings)).unwrap_or_default());
        let (field, message) = o.result.as_ref().err().cloned().unwrap_or_default();
        row.push(field);
        row.push(message);
        row
    });
    write_table(path, &columns, units_row, rows)
}

/// A condition as a file-name part: letters, digits, '-', '_' kept.
fn file_part(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The `[[joint]]` sections' joint fits, each as `joint-NAME.json` (the
/// report) and `joint-NAME.csv` (its tidy parameter table); returns the
/// number that failed (each said on stderr).
fn write_joint_fits(
    out_dir: &Path,
    outcomes: &[Outcome],
    config: &StudyConfig,
) -> anyhow::Result<usize> {
    let analyses: Vec<(&str, Result<&FileAnalysis, &str>)> = outcomes
        .iter()
        .map(|o| {
            let result = o.result.as_ref().map_err(|(_, message)| message.as_str());
            (o.file.as_str(), result)
        })
        .collect();
    let mut failed = 0;
    for (index, section) in config.joint.iter().enumerate() {
        match section.fit(index, config, &analyses, &Cancel::never()) {
            Ok(report) => {
                let stem = format!("joint-{}", file_part(&section.name));
                write_file(&out_dir.join(format!("{stem}.json")), &json_line(&report)?)?;
                let mut bytes = Vec::new();
                report.write_parameter_table(&mut bytes)?;
                write_file(&out_dir.join(format!("{stem}.csv")), &bytes)?;
                eprintln!(
                    "swayid batch: joint {} over {} conditions: E = {:e}",
                    section.name,
                    report.conditions.len(),
                    report.cost
                );
            }
            Err(e) => {
                failed += 1;
                eprintln!("swayid batch: joint {:?} failed: {e}", section.name);
            }
        }
    }
    Ok(failed)
}

/// Group averages per condition; returns the number of groups that failed.
fn write_groups(
    out_dir: &Path,
    outcomes: &[Outcome],
    config: &StudyConfig,
    plots: bool,
    units_row: bool,
) -> anyhow::Result<usize> {
    let mut groups: BTreeMap<&str, Vec<(&str, &FileAnalysis)>> = BTreeMap::new();
    for o in outcomes {
        if let (Some(condition), Ok(analysis)) = (&o.condition, &o.result) {
            groups
                .entry(condition)
                .or_default()
                .push((&o.file, analysis));
        }
    }
    let mut results: Vec<(String, usize, String, Result<FitReport, String>)> = Vec::new();
    for (condition, members) in &groups {
        let outcome = (|| -> anyhow::Result<(GroupFrf, FitReport)> {
            let frfs: Vec<(&str, &swayid_core::spectral::Frf)> = members
                .iter()
                .map(|(name, a)| (*name, &a.result.frf))
                .collect();
            let group = group_average(condition, &frfs)?;
            let subjects: Vec<(&str, Option<&Subject>)> = members
                .iter()
                .map(|(name, a)| (*name, a.subject.as_ref()))
                .collect();
            let (model, options) = config.group_fit_settings()?;
            let fit = fit_group_frf(
                &group,
                &subjects,
                None,
                model_by_name(&model)?,
                &options,
                &Cancel::never(),
            )?;
            Ok((group, fit))
        })();
        let names: Vec<&str> = members.iter().map(|(n, _)| *n).collect();
        match outcome {
            Ok((group, fit)) => {
                let stem = format!("group-{}", file_part(condition));
                write_file(
                    &out_dir.join(format!("{stem}.json")),
                    &json_line(&GroupDocument {
                        group: &group,
                        fit: &fit,
                    })?,
                )?;
                if plots {
                    let bode = bode_svg(&Bode::new(
                        format!("Group {condition} (n = {})", names.len()),
                        vec![BodeSeries::group("group mean", &group, SpreadKind::Sd).with_fit(&fit)],
                    ))?;
                    write_file(&out_dir.join(format!("{stem}.bode.svg")), bode.as_bytes())?;
                    let time = timeseries_svg(
                        &group.cycle_average,
                        Some(&fit),
                        &format!("Group {condition}: mean cycle average"),
                        Figure::TIMESERIES,
                    )?;
                    write_file(
                        &out_dir.join(format!("{stem}.timeseries.svg")),
                        time.as_bytes(),
                    )?;
                }
                results.push((condition.to_string(), names.len(), names.join(";"), Ok(fit)));
            }
            Err(e) => results.push((
                condition.to_string(),
                names.len(),
                names.join(";"),
                Err(format!("{e:#}")),
            )),
        }
    }
    let fit_columns = FitColumns::for_fits(results.iter().filter_map(|r| r.3.as_ref().ok()));
    let mut columns = unitless(&["condition", "members", "files", "status"]);
    columns.extend(fit_columns.headers());
    columns.push(("error".into(), String::new()));
    let rows = results.iter().map(|(condition, n, files, fit)| {
        let mut row = vec![
            condition.clone(),
            n.to_string(),
            files.clone(),
            if fit.is_ok() { "ok" } else { "error" }.into(),
        ];
        row.extend(fit_columns.cells(fit.as_ref().ok()));
        row.push(fit.as_ref().err().cloned().unwrap_or_default());
        row
    });
    write_table(&out_dir.join("groups.csv"), &columns, units_row, rows)?;
    Ok(results.iter().filter(|r| r.3.is_err()).count())
}
