//! Reading a recording from CSV text: a header row, then one row per sample
//! with a stimulus and a response column and optionally a time column in
//! seconds. Comma, semicolon and tab separators are recognised from the
//! header row; with semicolons, a decimal comma is accepted too.

use super::{sample_rate, Recording, RecordingError};
use crate::recording::markers::{MarkerGeometry, MarkerSway};
use crate::units::AngleUnit;

/// Which header names hold which series (matched ignoring case and
/// surrounding spaces).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvColumns {
    /// Time in seconds; optional in the file.
    pub time: String,
    /// Support-surface angle. When the file has no such column the recording
    /// has no stimulus and needs a PRTS spec.
    pub stimulus: String,
    /// Body-sway angle; required unless the response comes from markers.
    pub response: String,
    /// Hip and shoulder marker displacements, m (read with
    /// [`CsvOptions::markers`] instead of the response).
    pub hip: String,
    pub shoulder: String,
}

impl Default for CsvColumns {
    fn default() -> Self {
        CsvColumns {
            time: "time".into(),
            stimulus: "stimulus".into(),
            response: "response".into(),
            hip: "hip".into(),
            shoulder: "shoulder".into(),
        }
    }
}

/// What the CSV text itself does not say.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvOptions {
    /// Sample rate in Hz; when `None` it is derived from the time column,
    /// which must then be uniform.
    pub sample_rate_hz: Option<f64>,
    pub columns: CsvColumns,
    /// Angle unit of the stimulus and response columns.
    pub unit: AngleUnit,
    /// When given, the response is computed from the hip and shoulder
    /// columns with this geometry ([`crate::recording::markers`]); a response column is
    /// then not read.
    pub markers: Option<MarkerGeometry>,
}

/// Largest deviation of one time step from the mean step that still counts as
/// uniform sampling: generous enough for time stamps printed with few
/// decimals, strict enough to catch a dropped sample (a step of 2×).
const TIME_STEP_TOLERANCE: f64 = 0.25;

impl Recording {
    /// Reads the series of a recording from CSV text. The cycle fields are
    /// left at their defaults (set them before analysing); the samples and
    /// the sample rate are validated. A file without a stimulus column gives
    /// a recording without stimulus, to be completed with a PRTS spec.
    pub fn from_csv_str(text: &str, options: &CsvOptions) -> Result<Recording, RecordingError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let delimiter = detect_delimiter(text);
        let mut reader = ::csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .trim(::csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers: Vec<String> = reader
            .headers()
            .map_err(csv_syntax)?
            .iter()
            .map(|h| h.to_string())
            .collect();
        let find = |name: &str| {
            headers
                .iter()
                .position(|h| h.trim().eq_ignore_ascii_case(name.trim()))
        };
        let required = |name: &String| {
            find(name).ok_or_else(|| RecordingError::CsvMissingColumn {
                column: name.clone(),
                available: headers.clone(),
            })
        };
        // The columns that make the response: the response itself, or the
        // hip and shoulder markers.
        let response_cols = match options.markers {
            None => vec![(
                required(&options.columns.response)?,
                &options.columns.response,
            )],
            Some(_) => vec![
                (required(&options.columns.hip)?, &options.columns.hip),
                (
                    required(&options.columns.shoulder)?,
                    &options.columns.shoulder,
                ),
            ],
        };
        let stimulus_col = find(&options.columns.stimulus);
        let time_col = find(&options.columns.time);
        let decimal_comma = delimiter == b';';

        let mut series: Vec<Vec<f64>> = vec![Vec::new(); response_cols.len()];
        let mut stimulus = stimulus_col.map(|_| Vec::new());
        let mut time = time_col.map(|_| Vec::new());
        let mut record = ::csv::StringRecord::new();
        while reader.read_record(&mut record).map_err(csv_syntax)? {
            let line = record.position().map_or(0, |p| p.line());
            let index = series[0].len();
            let cell = |col: usize, name: &str| {
                number(record.get(col).unwrap_or(""), decimal_comma).ok_or_else(|| {
                    RecordingError::CsvNotNumber {
                        column: name.to_string(),
                        index,
                        line,
                        text: record.get(col).unwrap_or("").to_string(),
                    }
                })
            };
            for ((col, name), values) in response_cols.iter().zip(series.iter_mut()) {
                values.push(cell(*col, name)?);
            }
            if let (Some(col), Some(series)) = (stimulus_col, stimulus.as_mut()) {
                series.push(cell(col, &options.columns.stimulus)?);
            }
            if let (Some(col), Some(series)) = (time_col, time.as_mut()) {
                series.push((cell(col, &options.columns.time)?, line));
            }
        }
        let samples = series[0].len();
        if samples == 0 {
            return Err(RecordingError::CsvEmpty);
        }
        // A given rate wins: the time column is then not used (time stamps
        // of a logging clock may jitter while the samples are uniform).
        let sample_rate_hz = match (options.sample_rate_hz, &time) {
            (Some(given), _) => sample_rate("sample_rate_hz", given)?,
            (None, Some(time)) => sample_rate_from_time(time)?,
            (None, None) => return Err(RecordingError::NoSampleRate),
        };
        let mut recording = Recording::new(sample_rate_hz, Vec::new(), Vec::new());
        recording.stimulus = stimulus;
        recording.unit = options.unit;
        match options.markers {
            None => recording.response = series.swap_remove(0),
            Some(geometry) => {
                let shoulder = series.swap_remove(1);
                let hip = series.swap_remove(0);
                recording.response_from_markers = Some(MarkerSway::new(geometry, hip, shoulder));
            }
        }
        recording.apply_markers()?;
        recording.validate_samples()?;
        Ok(recording)
    }
}

/// The separator that occurs most often in the header row (comma on a tie).
fn detect_delimiter(text: &str) -> u8 {
    let header = text.lines().next().unwrap_or("");
    let count = |c: char| header.matches(c).count();
    [(b'\t', count('\t')), (b';', count(';')), (b',', count(','))]
        .into_iter()
        .max_by_key(|&(_, n)| n)
        .filter(|&(_, n)| n > 0)
        .map_or(b',', |(d, _)| d)
}

fn number(text: &str, decimal_comma: bool) -> Option<f64> {
    let text = text.trim();
    text.parse().ok().or_else(|| {
        decimal_comma
            .then(|| text.replace(',', "."))
            .and_then(|t| t.parse().ok())
    })
}

fn csv_syntax(error: ::csv::Error) -> RecordingError {
    let line = error.position().map_or(0, |p| p.line());
    RecordingError::CsvSyntax {
        line,
        message: error.to_string(),
    }
}

/// 1 / mean time step, after checking that every step is within
/// [`TIME_STEP_TOLERANCE`] of the mean and positive.
fn sample_rate_from_time(time: &[(f64, u64)]) -> Result<f64, RecordingError> {
    if let Some(index) = time.iter().position(|(t, _)| !t.is_finite()) {
        return Err(RecordingError::NotFinite {
            series: "time",
            index,
            value: time[index].0,
        });
    }
    if time.len() < 2 {
        return Err(RecordingError::NoSampleRate);
    }
    let mean_step_s = (time[time.len() - 1].0 - time[0].0) / (time.len() - 1) as f64;
    for (index, pair) in time.windows(2).enumerate() {
        let step_s = pair[1].0 - pair[0].0;
        if !(mean_step_s > 0.0 && (step_s - mean_step_s).abs() <= TIME_STEP_TOLERANCE * mean_step_s)
        {
            return Err(RecordingError::NonUniformTime {
                index: index + 1,
                line: pair[1].1,
                step_s,
                mean_step_s,
            });
        }
    }
    Ok(1.0 / mean_step_s)
}
