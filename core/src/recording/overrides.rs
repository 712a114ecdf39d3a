//! Reading a recording from file text with the fields a caller sets on top
//! (command-line flags, a batch study's config): one definition, so that
//! `swayid frf`, `fit`, `group` and `batch` treat a file the same way.

use super::{CsvColumns, CsvOptions, Recording, RecordingError};
use crate::recording::markers::MarkerGeometry;
use crate::units::AngleUnit;
use serde::Deserialize;

/// Fields that replace the file's (or, for CSV, supply what it lacks).
/// As TOML/JSON every field is optional; names are the recording's.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordingOverrides {
    /// Hz; for CSV it also replaces the rate derived from the time column.
    pub sample_rate_hz: Option<f64>,
    pub cycle_samples: Option<usize>,
    pub skip_cycles: Option<usize>,
    pub start_sample: Option<usize>,
    pub stimulus_lag_samples: Option<i64>,
    /// Angle unit of the series (for CSV: of its stimulus and response columns).
    pub unit: Option<AngleUnit>,
    /// A PRTS preset name (`prts-80`, `prts-242`).
    pub prts: Option<String>,
    /// In `unit`; for the ideal PRTS stimulus when the file has none.
    pub stimulus_amplitude_pp: Option<f64>,
    /// CSV only: compute the response from the hip and shoulder columns
    /// (a JSON recording carries its own `response_from_markers`).
    pub markers: Option<MarkerGeometry>,
}

/// How the text of a recording file is to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordingFormat {
    Json,
    Csv,
}

impl RecordingFormat {
    /// JSON by a `.json` name or a leading `{`, else CSV.
    pub fn detect(file_name: &str, text: &str) -> RecordingFormat {
        let json_name = std::path::Path::new(file_name)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if json_name || text.trim_start().starts_with('{') {
            RecordingFormat::Json
        } else {
            RecordingFormat::Csv
        }
    }
}

impl Recording {
    /// Parses `text` and applies `overrides`; the result still has to be
    /// validated ([`Recording::validate`], or by analysing it).
    pub fn from_text(
        text: &str,
        format: RecordingFormat,
        overrides: &RecordingOverrides,
        columns: &CsvColumns,
    ) -> Result<Recording, RecordingError> {
        let mut recording = match format {
            RecordingFormat::Json => Recording::parse_json_str(text)?,
            RecordingFormat::Csv => Recording::from_csv_str(
                text,
                &CsvOptions {
                    sample_rate_hz: overrides.sample_rate_hz,
                    columns: columns.clone(),
                    unit: overrides.unit.unwrap_or_default(),
                    markers: overrides.markers,
                },
            )?,
        };
        overrides.apply(&mut recording)?;
        Ok(recording)
    }
}

impl RecordingOverrides {
    /// Sets every given field on `recording`.
    pub fn apply(&self, recording: &mut Recording) -> Result<(), RecordingError> {
        if let Some(v) = self.sample_rate_hz {
            recording.sample_rate_hz = v;
        }
        if let Some(v) = self.cycle_samples {
            recording.cycle_samples = Some(v);
        }
        if let Some(v) = self.skip_cycles {
            recording.skip_cycles = v;
        }
        if let Some(v) = self.start_sample {
            recording.start_sample = v;
        }
        if let Some(v) = self.stimulus_lag_samples {
            recording.stimulus_lag_samples = v;
        }
        if let Some(v) = self.unit {
            recording.unit = v;
        }
        if let Some(name) = &self.prts {
            recording.prts = Some(prts::PrtsSpec::preset(name)?);
        }
        if let Some(v) = self.stimulus_amplitude_pp {
            recording.stimulus_amplitude_pp = Some(v);
        }
        Ok(())
    }
}
