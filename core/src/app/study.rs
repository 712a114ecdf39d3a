//! A study: many recordings analysed the same way, with per-file settings
//! from a TOML config and an optional subjects table. This module resolves
//! which settings apply to a file and analyses one file's text; reading the
//! folder, running files in parallel and writing results belong to the
//! `swayid batch` shell.
//!
//! Config (every key optional):
//!
//! ```toml
//! subjects_csv = "subjects.csv"   # columns file, mass_kg, height_m[, condition][, subject]
//! group_by = "condition"          # group averages per condition
//! plots = true                    # Bode and time plots per recording
//!
//! [defaults]                      # for every file
//! model = "ic"
//! condition = "eyes-closed"
//! binning = "none"                # none, peterka, log (+ points_per_decade)
//! f_max_hz = 2.5
//! subject = { mass_kg = 75, height_m = 1.8 }
//! [defaults.recording]            # input options (`InputOptions`): the
//! sample_rate_hz = 100            # recording's field names, and how to
//! cycle_samples = 2000            # read the file
//! skip_cycles = 1
//! preset = "prts-80"              # (older spelling: prts)
//! time_column = "time"            # by name or 1-based position ("1")
//! stimulus_column = "platform_deg"
//! response_column = "cog_deg"
//! hip_height_m = 0.92             # response from hip/shoulder markers
//! shoulder_height_m = 1.45
//! [defaults.fit]                  # FitOptions: band_hz, starts, fixed, bounds, initial
//! fixed = { Kf = 0 }
//!
//! [files."s01_eo.csv"]            # per file; replaces the defaults key by key
//! condition = "eyes-open"         # (a `fit` table replaces the default one whole)
//!
//! [[joint]]                       # a joint fit over files of one subject
//! name = "s01-amplitudes"         # → joint-s01-amplitudes.json and .csv
//! files = ["s01_05.csv", "s01_1.csv", "s01_2.csv", "s01_4.csv"]
//! conditions = ["0.5deg", "1deg", "2deg", "4deg"]  # else each file's condition, else its stem
//! per_condition = ["Wp"]          # else the model's default (Wp)
//! # model, fit, subject: else defaults.model, defaults.fit, the files' own subject
//! ```
//!
//! Precedence for the subject: the file's entry, the subjects table, the
//! defaults, the recording's own `subject`. For the condition: the file's
//! entry, the subjects table, the recording's own `condition`, the defaults.

use crate::anthropometrics::{BodySize, Subject};
use crate::app::analysis::{fit_recording, AnalysisError, RecordingFit};
use crate::app::joint::{fit_joint_members, JointMember, MemberSource};
use crate::cancel::Cancel;
use crate::error::InputError;
use crate::export::optional_number;
use crate::fit::{FitOptions, FitReport, JointFitReport};
use crate::model::{model_by_name, MODELS};
use crate::recording::{InputOptions, Recording, RecordingFormat};
use crate::spectral::{Binning, Frf, FrfOptions};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The commented config `swayid batch --init` writes: every section, the
/// common keys set to their defaults or commented out.
pub const CONFIG_TEMPLATE: &str = r##"# swayid study config: every key is optional.
# subjects_csv = "subjects.csv"   # columns file, mass_kg, height_m[, condition][, subject]
# group_by = "condition"          # average the FRFs per condition and fit each
plots = false                     # Bode and time plots per recording

[defaults]                        # for every file
model = "ic"                      # ic, ic-passive, ic-pid, ic-activation, impedance
binning = "none"                  # none, peterka, log (+ points_per_decade)
# f_max_hz = 2.5                  # highest frequency analysed, Hz
# condition = "eyes-open"
# subject = { mass_kg = 75, height_m = 1.8 }

[defaults.recording]              # input options: the same names as the
preset = "prts-80"                # HTTP query parameters (CLI: --sample-rate, ...)
skip_cycles = 1
# sample_rate_hz = 100            # else from the time column
# time_column = "time"            # by name or 1-based position ("1")
# stimulus_column = "stimulus"
# response_column = "response"
# time_unit = "s"                 # s or ms
# comment = "#"                   # comment lines
# units_row = false               # a row of units under the header
# decimal_comma = false
# gaps = "refuse"                 # or "interpolate" (up to max_gap_samples = 10)
# resample_hz = 100               # irregular time stamps onto a uniform grid
# align = "none"                  # or "auto": find the first full PRTS cycle
# variable = "trial"              # MAT files: the variable
# hip_height_m = 0.92             # the response from hip/shoulder markers
# shoulder_height_m = 1.45        # (hip_column, shoulder_column, marker_unit)

[defaults.fit]                    # band_hz, starts, fixed, bounds, initial
# fixed = { Kf = 0 }

# [files."s01_eo.csv"]            # per file; replaces the defaults key by key
# condition = "eyes-open"

# [[joint]]                       # a joint fit over files of one subject
# name = "s01-amplitudes"         # → results/joint-s01-amplitudes.json and .csv
# files = ["s01_05.csv", "s01_1.csv"]
# conditions = ["0.5deg", "1deg"] # else each file's condition, else its stem
# per_condition = ["Wp"]          # else the model's default (Wp); the rest shared
"##;

/// The study config file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyConfig {
    /// A subjects table (path relative to the study folder).
    pub subjects_csv: Option<String>,
    /// `condition`: average the FRFs of each condition and fit the average.
    pub group_by: Option<GroupBy>,
    /// Write Bode and time plots per recording (and per group).
    pub plots: bool,
    pub defaults: FileSettings,
    /// Per-file settings, keyed by file name.
    pub files: BTreeMap<String, FileSettings>,
    /// Joint fits over several files of one subject (`[[joint]]`).
    pub joint: Vec<JointSettings>,
}

/// One `[[joint]]` section: a joint fit over files of the study, one
/// condition each, each file analysed with its own settings (input and FRF
/// options) and the FRFs fitted jointly.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointSettings {
    /// Names the output: `joint-{name}.json` and `joint-{name}.csv`.
    pub name: String,
    /// The files, one condition each.
    pub files: Vec<String>,
    /// Their condition names in the order of `files`; else each file's
    /// condition (as the study resolves it), else its name without extension.
    pub conditions: Option<Vec<String>>,
    /// Parameters per condition; else the model's default (Wp).
    pub per_condition: Option<Vec<String>>,
    /// Else `defaults.model`, else `ic`.
    pub model: Option<String>,
    /// Else `defaults.fit`.
    pub fit: Option<FitOptions>,
    /// Else the files' own subjects, which must agree.
    pub subject: Option<Subject>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroupBy {
    Condition,
}

/// Settings of one file (or the defaults); every key optional.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FileSettings {
    pub recording: InputOptions,
    pub subject: Option<Subject>,
    pub condition: Option<String>,
    pub model: Option<String>,
    pub binning: Option<String>,
    pub points_per_decade: Option<f64>,
    pub f_max_hz: Option<f64>,
    /// `none`, `mean` (default) or `linear` ([`crate::spectral::Detrend`]).
    pub detrend: Option<crate::spectral::Detrend>,
    pub fit: Option<FitOptions>,
}

/// One row of the subjects table.
#[derive(Debug, Clone, PartialEq)]
pub struct SubjectRow {
    pub size: BodySize,
    pub condition: Option<String>,
    /// The optional `subject` column: who the file is of (an identifier,
    /// written to the results table).
    pub subject: Option<String>,
}

/// The subjects table, keyed by file name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SubjectTable(pub BTreeMap<String, SubjectRow>);

/// What is wrong with a config or subjects table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ConfigError {
    pub field: String,
    pub message: String,
}

fn config_error(field: impl Into<String>, message: impl Into<String>) -> ConfigError {
    ConfigError {
        field: field.into(),
        message: message.into(),
    }
}

impl StudyConfig {
    pub fn from_toml_str(text: &str) -> Result<StudyConfig, ConfigError> {
        toml::from_str(text).map_err(|e| {
            // toml's message names the key and the line; the span gives the field.
            let field = e
                .span()
                .and_then(|span| text.get(span))
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty() && s.len() < 60)
                .unwrap_or_else(|| "config".into());
            config_error(field, e.message().trim().to_string())
        })
    }

    /// The settings for `file`: its own entry over the defaults.
    pub fn settings_for(
        &self,
        file: &str,
        subjects: &SubjectTable,
    ) -> Result<Settings, ConfigError> {
        let own = self.files.get(file);
        let defaults = &self.defaults;
        let pick = |get: fn(&FileSettings) -> Option<&str>| {
            own.and_then(get)
                .or_else(|| get(defaults))
                .map(str::to_string)
        };
        let table = subjects.0.get(file);
        let model = pick(|s| s.model.as_deref()).unwrap_or_else(|| "ic".into());
        model_by_name(&model)
            .map_err(|e| config_error(format!("files.{file}.model"), e.to_string()))?;
        let binning_name = pick(|s| s.binning.as_deref()).unwrap_or_else(|| "none".into());
        let points_per_decade = own
            .and_then(|s| s.points_per_decade)
            .or(defaults.points_per_decade);
        let binning = Binning::parse(&binning_name, points_per_decade)
            .map_err(|e| config_error(format!("files.{file}.binning"), e.to_string()))?;
        let recording = match own {
            Some(settings) => settings.recording.or(&defaults.recording),
            None => defaults.recording.clone(),
        };
        Ok(Settings {
            recording,
            subject: own
                .and_then(|s| s.subject)
                .or(table.map(|row| Subject::Size(row.size)))
                .or(defaults.subject),
            condition_override: own
                .and_then(|s| s.condition.clone())
                .or(table.and_then(|row| row.condition.clone())),
            default_condition: defaults.condition.clone(),
            model,
            frf: FrfOptions {
                binning,
                f_max_hz: own.and_then(|s| s.f_max_hz).or(defaults.f_max_hz),
                detrend: own
                    .and_then(|s| s.detrend)
                    .or(defaults.detrend)
                    .unwrap_or_default(),
            },
            fit: own
                .and_then(|s| s.fit.clone())
                .or_else(|| defaults.fit.clone())
                .unwrap_or_default(),
            subject_id: table.and_then(|row| row.subject.clone()),
        })
    }

    /// The model and fit options a group of the study is fitted with: the
    /// defaults', never one member's (see [`fit_group_frf`]).
    ///
    /// [`fit_group_frf`]: crate::app::analysis::fit_group_frf
    pub fn group_fit_settings(&self) -> Result<(String, FitOptions), ConfigError> {
        let model = self.defaults.model.clone().unwrap_or_else(|| "ic".into());
        model_by_name(&model).map_err(|e| config_error("defaults.model", e.to_string()))?;
        Ok((model, self.defaults.fit.clone().unwrap_or_default()))
    }

    /// File entries of the config that name none of `files`: likely typos.
    pub fn unmatched_entries<'a>(&'a self, files: &[String]) -> Vec<&'a str> {
        self.files
            .keys()
            .filter(|name| !files.contains(name))
            .map(String::as_str)
            .collect()
    }
}

impl SubjectTable {
    /// Reads `file,mass_kg,height_m[,condition][,subject]` rows (header
    /// names matched ignoring case).
    pub fn from_csv_str(text: &str) -> Result<SubjectTable, ConfigError> {
        let mut reader = ::csv::ReaderBuilder::new()
            .trim(::csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers: Vec<String> = reader
            .headers()
            .map_err(|e| config_error("subjects_csv", e.to_string()))?
            .iter()
            .map(|h| h.to_ascii_lowercase())
            .collect();
        let column = |name: &str| headers.iter().position(|h| h == name);
        let required = |name: &str| {
            column(name).ok_or_else(|| {
                config_error(
                    format!("subjects_csv.{name}"),
                    format!("no such column; columns found: {headers:?}; needed: file, mass_kg, height_m (condition, subject optional)"),
                )
            })
        };
        let (file_col, mass_col, height_col) = (
            required("file")?,
            required("mass_kg")?,
            required("height_m")?,
        );
        let condition_col = column("condition");
        let subject_col = column("subject");
        let mut rows = BTreeMap::new();
        for (index, record) in reader.records().enumerate() {
            let record = record.map_err(|e| config_error("subjects_csv", e.to_string()))?;
            let line = index + 2;
            let number = |col: usize, name: &str| -> Result<f64, ConfigError> {
                let text = record.get(col).unwrap_or("");
                text.parse().map_err(|_| {
                    config_error(
                        format!("subjects_csv.{name}"),
                        format!("{text:?} on line {line} is not a number"),
                    )
                })
            };
            let size = BodySize {
                mass_kg: number(mass_col, "mass_kg")?,
                height_m: number(height_col, "height_m")?,
            };
            size.body().map_err(|e| {
                config_error(
                    format!("subjects_csv.{}", e.field()),
                    format!("line {line}: {e}"),
                )
            })?;
            let file = record.get(file_col).unwrap_or("").to_string();
            let text = |col: Option<usize>| {
                col.and_then(|c| record.get(c))
                    .filter(|c| !c.is_empty())
                    .map(str::to_string)
            };
            let (condition, subject) = (text(condition_col), text(subject_col));
            if rows
                .insert(
                    file.clone(),
                    SubjectRow {
                        size,
                        condition,
                        subject,
                    },
                )
                .is_some()
            {
                return Err(config_error(
                    "subjects_csv.file",
                    format!("{file:?} is listed twice (line {line})"),
                ));
            }
        }
        Ok(SubjectTable(rows))
    }
}

/// Everything needed to analyse one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub recording: InputOptions,
    pub subject: Option<Subject>,
    /// From the file's entry or the subjects table: wins over the recording's.
    pub condition_override: Option<String>,
    /// Used when neither an override nor the recording names a condition.
    pub default_condition: Option<String>,
    pub model: String,
    pub frf: FrfOptions,
    pub fit: FitOptions,
    /// The subjects table's `subject` for the file.
    pub subject_id: Option<String>,
}

/// One analysed file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileAnalysis {
    pub condition: Option<String>,
    /// The subject the file was fitted with (its settings', else its own).
    pub subject: Option<Subject>,
    /// Who the file is of: the subjects table's `subject`, else the
    /// recording's `label`.
    pub subject_id: Option<String>,
    pub result: RecordingFit,
}

/// The condition a file belongs to, as far as it is known before parsing.
pub fn condition_before_parsing(settings: &Settings) -> Option<String> {
    settings
        .condition_override
        .clone()
        .or_else(|| settings.default_condition.clone())
}

/// Parses and fits one file's contents.
pub fn analyse_file(
    file_name: &str,
    bytes: &[u8],
    settings: &Settings,
    cancel: &Cancel,
) -> Result<FileAnalysis, AnalysisError> {
    let format = RecordingFormat::detect(file_name, bytes);
    let mut options = settings.recording.clone();
    // The marker geometry's body height defaults to the subject's.
    if let (None, Some(Subject::Size(size))) = (options.marker_body_height_m, &settings.subject) {
        if options.markers.is_none_or(|m| m.height_m.is_none()) {
            options.marker_body_height_m = Some(size.height_m);
        }
    }
    let recording = Recording::from_bytes(bytes, format, &options)?;
    // The settings name the model; an unknown one was refused by settings_for.
    let model = model_by_name(&settings.model).map_err(|e| {
        AnalysisError::Fit(crate::fit::FitError::Invalid {
            field: "model".into(),
            reason: e.to_string(),
        })
    })?;
    let result = fit_recording(
        &recording,
        &settings.frf,
        model,
        settings.subject.as_ref(),
        &settings.fit,
        cancel,
    )?;
    let condition = settings
        .condition_override
        .clone()
        .or_else(|| recording.condition.clone())
        .or_else(|| settings.default_condition.clone());
    Ok(FileAnalysis {
        condition,
        subject: settings.subject.or(recording.subject),
        subject_id: settings.subject_id.clone().or(recording.label),
        result,
    })
}

impl JointSettings {
    /// The joint fit of this section (`joint[index]` of the config) over
    /// `analyses`: each of its files with its analysis, or why it has none.
    pub fn fit(
        &self,
        index: usize,
        config: &StudyConfig,
        analyses: &[(&str, Result<&FileAnalysis, &str>)],
        cancel: &Cancel,
    ) -> Result<JointFitReport, ConfigError> {
        let field = |inner: &str| format!("joint[{index}].{inner}");
        if self.name.trim().is_empty() {
            return Err(config_error(
                field("name"),
                "required: names the output joint-NAME.json",
            ));
        }
        if self.files.is_empty() {
            return Err(config_error(
                field("files"),
                "required: the files of the joint fit, one condition each",
            ));
        }
        if let Some(conditions) = &self.conditions {
            if conditions.len() != self.files.len() {
                return Err(config_error(
                    field("conditions"),
                    format!(
                        "{} conditions for {} files; give one per file, in the order of files",
                        conditions.len(),
                        self.files.len()
                    ),
                ));
            }
        }
        let model_name = self
            .model
            .clone()
            .or_else(|| config.defaults.model.clone())
            .unwrap_or_else(|| "ic".into());
        let model =
            model_by_name(&model_name).map_err(|e| config_error(field("model"), e.to_string()))?;
        let options = self
            .fit
            .clone()
            .or_else(|| config.defaults.fit.clone())
            .unwrap_or_default();
        let mut members = Vec::with_capacity(self.files.len());
        let mut names = Vec::with_capacity(self.files.len());
        for (k, file) in self.files.iter().enumerate() {
            let analysis = match analyses.iter().find(|(name, _)| name == file) {
                None => {
                    return Err(config_error(
                        field(&format!("files[{k}]")),
                        format!("{file:?} is not a recording of the study"),
                    ))
                }
                Some((_, Err(reason))) => {
                    return Err(config_error(
                        field(&format!("files[{k}]")),
                        format!("{file:?} could not be analysed: {reason}"),
                    ))
                }
                Some((_, Ok(analysis))) => *analysis,
            };
            let condition = match &self.conditions {
                Some(conditions) => conditions[k].clone(),
                None => analysis.condition.clone().unwrap_or_else(|| {
                    std::path::Path::new(file)
                        .file_stem()
                        .map_or_else(|| file.clone(), |s| s.to_string_lossy().into_owned())
                }),
            };
            names.push(condition);
            members.push(analysis);
        }
        let joint_members: Vec<JointMember<'_>> = names
            .iter()
            .zip(&members)
            .map(|(name, analysis)| JointMember {
                condition: name,
                source: MemberSource::Analysed {
                    frf: &analysis.result.frf,
                    subject: analysis.subject.as_ref(),
                },
            })
            .collect();
        fit_joint_members(
            &joint_members,
            &FrfOptions::default(),
            model,
            self.subject.as_ref(),
            self.per_condition.as_deref(),
            &options,
            cancel,
        )
        .map(|fit| fit.report)
        .map_err(|e| {
            let inner = e.field();
            let message = e.to_string();
            let message = message
                .strip_prefix(inner.as_ref())
                .map_or(message.clone(), |rest| {
                    rest.trim_start_matches(": ").to_string()
                });
            let inner = match inner.strip_prefix("members") {
                Some(rest) => format!("files{rest}"),
                None => inner.into_owned(),
            };
            config_error(field(&inner), message)
        })
    }
}

/// Mean and minimum coherence over the FRF points inside `band_hz`.
pub fn coherence_summary(frf: &Frf, band_hz: (f64, f64)) -> Option<(f64, f64)> {
    let values: Vec<f64> = frf
        .frequencies
        .iter()
        .filter(|p| p.f_hz >= band_hz.0 && p.f_hz <= band_hz.1)
        .map(|p| p.coherence)
        .collect();
    if values.is_empty() {
        return None;
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    Some((mean, values.iter().copied().fold(f64::INFINITY, f64::min)))
}

/// The columns a study's results tables (`results.csv`, `groups.csv`) give
/// a fit: each parameter of every model used, in model-listing order, with
/// both SEMs (eq. 7 and the residual one), then both VAFs and the cost.
/// Each column has its unit, for the optional units row.
#[derive(Debug, Clone, PartialEq)]
pub struct FitColumns {
    parameters: Vec<(&'static str, &'static str)>,
}

/// A unit as a results table's units row writes it: `1` for unitless.
fn unit_cell(unit: &str) -> String {
    if unit.is_empty() { "1" } else { unit }.to_string()
}

impl FitColumns {
    /// The parameters of the models these fits used.
    pub fn for_fits<'a>(fits: impl Iterator<Item = &'a FitReport>) -> FitColumns {
        Self::for_models(fits.map(|f| f.model.as_str()))
    }

    /// The parameters of these models (by name).
    pub fn for_models<'a>(models: impl Iterator<Item = &'a str>) -> FitColumns {
        let used: Vec<&str> = models.collect();
        let mut parameters: Vec<(&'static str, &'static str)> = Vec::new();
        for model in MODELS.iter().filter(|m| used.contains(&m.name())) {
            for spec in model.parameters() {
                if !parameters.iter().any(|(id, _)| *id == spec.id) {
                    parameters.push((spec.id, spec.unit));
                }
            }
        }
        FitColumns { parameters }
    }

    /// (header, unit) of each column.
    pub fn headers(&self) -> Vec<(String, String)> {
        let mut headers = Vec::new();
        for (id, unit) in &self.parameters {
            headers.push((id.to_string(), unit_cell(unit)));
            headers.push((format!("{id}_sem"), unit_cell(unit)));
            headers.push((format!("{id}_sem_residual"), unit_cell(unit)));
        }
        headers.extend([
            ("vaf_pct".to_string(), "%".to_string()),
            ("vaf_measured_pct".to_string(), "%".to_string()),
            ("cost".to_string(), "1".to_string()),
        ]);
        headers
    }

    /// The cells of one fit (all empty without one; a parameter the fit's
    /// model does not have stays empty too).
    pub fn cells(&self, fit: Option<&FitReport>) -> Vec<String> {
        let mut cells = Vec::new();
        for (id, _) in &self.parameters {
            let p = fit.and_then(|f| f.parameter(id));
            cells.push(optional_number(p.map(|p| p.value)));
            cells.push(optional_number(p.and_then(|p| p.sem)));
            cells.push(optional_number(p.and_then(|p| p.sem_residual)));
        }
        cells.push(optional_number(fit.and_then(|f| f.vaf_pct)));
        cells.push(optional_number(fit.and_then(|f| f.vaf_measured_pct)));
        cells.push(optional_number(fit.map(|f| f.cost)));
        cells
    }
}

/// (header, unit) of the subject columns of `results.csv`: the body size
/// the file was fitted with (empty when it was given as m, h, J) and the
/// pendulum the fit used.
pub const SUBJECT_COLUMNS: [(&str, &str); 5] = [
    ("mass_kg", "kg"),
    ("height_m", "m"),
    ("m_kg", "kg"),
    ("h_m", "m"),
    ("J_kgm2", "kg·m²"),
];

/// The subject cells of one file, in [`SUBJECT_COLUMNS`] order.
pub fn subject_cells(subject: Option<&Subject>, fit: Option<&FitReport>) -> Vec<String> {
    let size = match subject {
        Some(Subject::Size(size)) => Some(size),
        _ => None,
    };
    let body = fit.map(|f| &f.subject);
    vec![
        optional_number(size.map(|s| s.mass_kg)),
        optional_number(size.map(|s| s.height_m)),
        optional_number(body.map(|b| b.m_kg)),
        optional_number(body.map(|b| b.h_m)),
        optional_number(body.map(|b| b.j_kgm2)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: &str = r#"
subjects_csv = "subjects.csv"
group_by = "condition"

[defaults]
model = "ic"
condition = "baseline"
f_max_hz = 2.5
subject = { mass_kg = 70, height_m = 1.7 }
[defaults.recording]
sample_rate_hz = 100
skip_cycles = 1
prts = "prts-80"
stimulus_column = "platform_deg"
[defaults.fit]
fixed = { Kf = 0 }

[files."a.csv"]
condition = "eyes-open"
model = "ic-passive"
[files."a.csv".recording]
skip_cycles = 2
"#;

    #[test]
    fn the_subjects_table_may_name_the_subject_and_it_reaches_the_settings() {
        let subjects = SubjectTable::from_csv_str(
            "file,mass_kg,height_m,Subject\na.csv,80,1.9,P07\nb.csv,70,1.7,\n",
        )
        .unwrap();
        let config = StudyConfig::default();
        let a = config.settings_for("a.csv", &subjects).unwrap();
        assert_eq!(a.subject_id.as_deref(), Some("P07"));
        // An empty cell, a file not in the table, no column: no subject id.
        assert_eq!(
            config.settings_for("b.csv", &subjects).unwrap().subject_id,
            None
        );
        assert_eq!(
            config.settings_for("c.csv", &subjects).unwrap().subject_id,
            None
        );
    }

    #[test]
    fn fit_columns_give_each_parameter_its_unit_and_both_sems() {
        let columns = FitColumns::for_models(["ic"].into_iter()).headers();
        let names: Vec<&str> = columns.iter().map(|(h, _)| h.as_str()).collect();
        assert_eq!(
            names[..6],
            [
                "Wp",
                "Wp_sem",
                "Wp_sem_residual",
                "Kp",
                "Kp_sem",
                "Kp_sem_residual"
            ]
        );
        assert_eq!(columns[0].1, "1");
        assert_eq!(columns[4].1, "N·m/rad");
        assert_eq!(
            names[names.len() - 3..],
            ["vaf_pct", "vaf_measured_pct", "cost"]
        );
        // No fit: every cell empty.
        let cells = FitColumns::for_models(["ic"].into_iter()).cells(None);
        assert_eq!(cells.len(), columns.len());
        assert!(cells.iter().all(String::is_empty));
    }

    #[test]
    fn file_entries_override_the_defaults_key_by_key() {
        let config = StudyConfig::from_toml_str(CONFIG).unwrap();
        assert_eq!(config.group_by, Some(GroupBy::Condition));
        let subjects = SubjectTable::from_csv_str(
            "file,mass_kg,height_m,condition\nb.csv,80,1.9,eyes-closed\n",
        )
        .unwrap();
        let a = config.settings_for("a.csv", &subjects).unwrap();
        assert_eq!(a.model, "ic-passive");
        assert_eq!(a.recording.skip_cycles, Some(2));
        assert_eq!(a.recording.sample_rate_hz, Some(100.0));
        assert_eq!(a.recording.preset.as_deref(), Some("prts-80"));
        assert_eq!(a.recording.stimulus_column.as_deref(), Some("platform_deg"));
        assert_eq!(a.condition_override.as_deref(), Some("eyes-open"));
        assert_eq!(a.fit.fixed.get("Kf"), Some(&0.0));
        assert_eq!(a.frf.f_max_hz, Some(2.5));
        assert_eq!(
            a.subject,
            Some(Subject::Size(BodySize {
                mass_kg: 70.0,
                height_m: 1.7
            }))
        );
        let b = config.settings_for("b.csv", &subjects).unwrap();
        assert_eq!(b.model, "ic");
        assert_eq!(b.recording.skip_cycles, Some(1));
        assert_eq!(
            b.subject,
            Some(Subject::Size(BodySize {
                mass_kg: 80.0,
                height_m: 1.9
            }))
        );
        assert_eq!(b.condition_override.as_deref(), Some("eyes-closed"));
        assert_eq!(config.unmatched_entries(&["b.csv".into()]), vec!["a.csv"]);
    }

    #[test]
    fn the_init_template_is_a_valid_config() {
        let config = StudyConfig::from_toml_str(CONFIG_TEMPLATE).unwrap();
        assert_eq!(config.defaults.recording.preset.as_deref(), Some("prts-80"));
        assert_eq!(config.defaults.model.as_deref(), Some("ic"));
        // Every commented key parses too, once uncommented.
        let uncommented: String = CONFIG_TEMPLATE
            .lines()
            .map(|l| match l.strip_prefix("# ") {
                Some(rest) if rest.contains(" = ") || rest.starts_with('[') => rest,
                _ => l,
            })
            .collect::<Vec<_>>()
            .join("\n");
        StudyConfig::from_toml_str(&uncommented).unwrap();
    }

    #[test]
    fn config_errors_are_precise() {
        let e = StudyConfig::from_toml_str("[defaults]\nmodle = \"ic\"\n").unwrap_err();
        assert!(e.to_string().contains("modle"), "{e}");
        let config = StudyConfig::from_toml_str("[defaults]\nmodel = \"pid\"\n").unwrap();
        let e = config
            .settings_for("x.csv", &SubjectTable::default())
            .unwrap_err();
        assert_eq!(e.field, "files.x.csv.model");
        assert!(e.message.contains("allowed: ic, ic-passive"), "{e}");
        let e = SubjectTable::from_csv_str("file,mass_kg\na.csv,70\n").unwrap_err();
        assert_eq!(e.field, "subjects_csv.height_m");
        let e = SubjectTable::from_csv_str("file,mass_kg,height_m\na.csv,heavy,1.8\n").unwrap_err();
        assert_eq!(e.field, "subjects_csv.mass_kg");
        assert!(e.message.contains("line 2"), "{e}");
        let e = SubjectTable::from_csv_str("file,mass_kg,height_m\na.csv,-70,1.8\n").unwrap_err();
        assert_eq!(e.field, "subjects_csv.mass_kg");
    }
}
