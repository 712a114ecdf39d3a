//! The columns a table-shaped file (CSV, a MAT matrix) gave, turned into a
//! recording by the same steps for every format: missing samples refused or
//! filled, time and marker units converted, the sample rate checked against
//! the time column (or the irregular time stamps resampled), markers turned
//! into the body-sway angle.

use super::options::{GapPolicy, InputOptions, LengthUnit, TimeUnit};
use super::resample::{fill_gaps, resample_linear, GapProblem};
use super::{sample_rate, InputReport, Recording, RecordingError, Resampling};
use crate::recording::markers::MarkerSway;
use crate::units::AngleUnit;

/// Largest deviation of one time step from the sample interval accepted
/// without resampling, as a share of the interval.
pub const MAX_TIME_JITTER: f64 = 0.01;

/// Largest relative difference between a given sample rate and the rate of
/// the time column.
pub const MAX_RATE_MISMATCH: f64 = 0.001;

/// Resampling may give at most this many times the file's samples (a bound
/// on the memory a short file with a long time span could ask for).
pub const MAX_RESAMPLE_FACTOR: usize = 16;

/// One column as read: its name in the file (for errors) and its values,
/// NaN where the cell was missing.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub values: Vec<f64>,
}

/// Where row `index` of a table is in its file, for error messages.
#[derive(Debug, Clone, PartialEq)]
pub enum Locator {
    /// Text files: the line of each row.
    Lines(Vec<u64>),
    /// Binary files: a row of a named variable or block.
    Rows { what: String },
}

impl Locator {
    pub fn at(&self, index: usize) -> String {
        match self {
            Locator::Lines(lines) => match lines.get(index) {
                Some(line) => format!("line {line}"),
                None => format!("row {}", index + 1),
            },
            Locator::Rows { what } => format!("row {} of {what}", index + 1),
        }
    }
}

/// The columns of a file chosen by the input options.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub time: Option<Series>,
    pub stimulus: Option<Series>,
    /// The visual-scene stimulus, when a column was chosen for it.
    pub visual: Option<Series>,
    /// The response, or the hip and shoulder markers.
    pub response: Vec<Series>,
    /// Units the file states (a units row), used where the options give none.
    pub stated: StatedUnits,
    pub locator: Locator,
}

/// Units a file states for its columns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StatedUnits {
    pub angle: Option<AngleUnit>,
    pub time: Option<TimeUnit>,
    pub marker: Option<LengthUnit>,
}

impl Table {
    /// The recording these columns make under `options`: cycle fields at
    /// their defaults, samples and the sample rate validated.
    pub fn into_recording(mut self, options: &InputOptions) -> Result<Recording, RecordingError> {
        let markers = options.marker_geometry(None)?;
        let samples = self.response.first().map_or(0, |s| s.values.len());
        if samples == 0 {
            return Err(RecordingError::CsvEmpty);
        }
        let gaps_filled = self.fill_gaps(options)?;
        let time_unit = options.time_unit.or(self.stated.time);
        if let Some(time) = self.time.as_mut() {
            let k = time_unit.unwrap_or_default().to_seconds_factor();
            if k != 1.0 {
                time.values.iter_mut().for_each(|t| *t *= k);
            }
        }
        if markers.is_some() {
            let k = options
                .marker_unit
                .or(self.stated.marker)
                .unwrap_or_default()
                .to_metres_factor();
            if k != 1.0 {
                for series in &mut self.response {
                    series.values.iter_mut().for_each(|v| *v *= k);
                }
            }
        }
        let mut resampled = None;
        let sample_rate_hz = match (&self.time, options.resample_hz) {
            (None, Some(_)) => return Err(RecordingError::ResampleWithoutTime),
            (Some(time), Some(rate)) => {
                let rate = sample_rate("resample_hz", rate)?;
                let report = self.resample(&time.values.clone(), rate)?;
                resampled = Some(report);
                rate
            }
            (Some(time), None) => check_time(
                &time.values,
                options.sample_rate_hz,
                time_unit,
                &self.locator,
            )?,
            (None, None) => match options.sample_rate_hz {
                Some(given) => sample_rate("sample_rate_hz", given)?,
                None => return Err(RecordingError::NoSampleRate),
            },
        };
        let mut recording = Recording::new(sample_rate_hz, Vec::new(), Vec::new());
        recording.stimulus = self.stimulus.map(|s| s.values.into());
        recording.stimulus_visual = self.visual.map(|s| s.values.into());
        recording.unit = options.unit.or(self.stated.angle).unwrap_or_default();
        match markers {
            None => recording.response = self.response.swap_remove(0).values.into(),
            Some(geometry) => {
                let shoulder = self.response.swap_remove(1).values;
                let hip = self.response.swap_remove(0).values;
                recording.response_from_markers = Some(MarkerSway::new(geometry, hip, shoulder));
            }
        }
        if gaps_filled > 0 || resampled.is_some() {
            recording.input = Some(InputReport {
                gaps_filled,
                resampled,
                alignment: None,
            });
        }
        recording.apply_markers()?;
        recording.validate_samples()?;
        Ok(recording)
    }

    /// Refuses or fills the missing samples of every column; the number filled.
    fn fill_gaps(&mut self, options: &InputOptions) -> Result<usize, RecordingError> {
        let policy = options.gaps.unwrap_or_default();
        let max = options.max_gap_samples()?;
        let mut filled = 0;
        let locator = &self.locator;
        let columns = self
            .time
            .iter_mut()
            .chain(self.stimulus.iter_mut())
            .chain(self.visual.iter_mut())
            .chain(self.response.iter_mut());
        for series in columns {
            let limit = match policy {
                GapPolicy::Refuse => 0,
                GapPolicy::Interpolate => max,
            };
            filled += fill_gaps(&mut series.values, limit).map_err(|problem| {
                let column = series.name.clone();
                match problem {
                    GapProblem::TooLong { index, .. } if policy == GapPolicy::Refuse => {
                        RecordingError::Gap {
                            column,
                            index,
                            at: locator.at(index),
                        }
                    }
                    GapProblem::TooLong { index, len } => RecordingError::GapTooLong {
                        column,
                        index,
                        len,
                        max,
                        at: locator.at(index),
                    },
                    GapProblem::AtEdge { index, edge } => RecordingError::GapAtEdge {
                        column,
                        index,
                        at: locator.at(index),
                        edge,
                    },
                }
            })?;
        }
        Ok(filled)
    }

    /// Replaces every series by its linear interpolation on the grid
    /// `time[0] + k / rate_hz` up to the last time stamp.
    fn resample(&mut self, time: &[f64], rate_hz: f64) -> Result<Resampling, RecordingError> {
        let mut largest_step_s: f64 = 0.0;
        for (index, pair) in time.windows(2).enumerate() {
            let step = pair[1] - pair[0];
            // NaN-safe: a step that is not positive is refused.
            if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(RecordingError::TimeNotIncreasing {
                    index: index + 1,
                    at: self.locator.at(index + 1),
                });
            }
            largest_step_s = largest_step_s.max(step);
        }
        let (first, last) = match (time.first(), time.last()) {
            (Some(&first), Some(&last)) => (first, last),
            _ => return Err(RecordingError::CsvEmpty),
        };
        let duration_s = last - first;
        let samples = (duration_s * rate_hz).floor() + 1.0;
        let max = time.len().saturating_mul(MAX_RESAMPLE_FACTOR);
        if !samples.is_finite() || samples > max as f64 {
            return Err(RecordingError::ResampleTooLong {
                duration_s,
                rate_hz,
                samples,
                max,
            });
        }
        let n = samples as usize;
        for series in self
            .stimulus
            .iter_mut()
            .chain(self.visual.iter_mut())
            .chain(self.response.iter_mut())
        {
            series.values = resample_linear(time, &series.values, first, rate_hz, n);
        }
        Ok(Resampling {
            method: "linear".into(),
            rate_hz,
            original_samples: time.len(),
            largest_original_step_s: largest_step_s,
        })
    }
}

/// The sample rate of a uniform time column (in s), checked against a given
/// rate; irregular steps and millisecond-looking stamps are refused.
fn check_time(
    time: &[f64],
    given_hz: Option<f64>,
    time_unit: Option<TimeUnit>,
    locator: &Locator,
) -> Result<f64, RecordingError> {
    if let Some(given) = given_hz {
        sample_rate("sample_rate_hz", given)?;
    }
    if time.len() < 2 {
        return match given_hz {
            Some(given) => Ok(given),
            None => Err(RecordingError::NoSampleRate),
        };
    }
    let mean_step_s = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    let median = median_step(time);
    if time_unit.is_none() {
        // No balance recording is sampled below 1 Hz: such steps are ms.
        if median >= 1.0 {
            return Err(RecordingError::TimeLooksLikeMs {
                median_step: median,
            });
        }
    }
    // The median step, not the mean, so that one dropped sample is the step
    // reported.
    let interval_s = match given_hz {
        Some(given) => 1.0 / given,
        None => median,
    };
    for (index, pair) in time.windows(2).enumerate() {
        let step_s = pair[1] - pair[0];
        let off = (step_s - interval_s).abs();
        if !(interval_s > 0.0 && off <= MAX_TIME_JITTER * interval_s) {
            if let Some(given) = given_hz {
                // A uniform column at another rate is a rate mismatch, not jitter.
                let time_hz = 1.0 / mean_step_s;
                if uniform(time, mean_step_s) {
                    return Err(rate_mismatch(given, time_hz));
                }
            }
            return Err(RecordingError::TimeJitter {
                index: index + 1,
                at: locator.at(index + 1),
                step_s,
                interval_s,
            });
        }
    }
    let time_hz = 1.0 / mean_step_s;
    match given_hz {
        Some(given) if ((time_hz - given) / given).abs() > MAX_RATE_MISMATCH => {
            Err(rate_mismatch(given, time_hz))
        }
        Some(given) => Ok(given),
        None => Ok(time_hz),
    }
}

fn rate_mismatch(given_hz: f64, time_hz: f64) -> RecordingError {
    let ms_like = ((time_hz * 1000.0 - given_hz) / given_hz).abs() <= MAX_RATE_MISMATCH;
    RecordingError::RateMismatch {
        given_hz,
        time_hz,
        hint: if ms_like {
            "; the time column looks like milliseconds: give time_unit = \"ms\""
        } else {
            ""
        },
    }
}

fn uniform(time: &[f64], step: f64) -> bool {
    step > 0.0
        && time
            .windows(2)
            .all(|p| ((p[1] - p[0]) - step).abs() <= MAX_TIME_JITTER * step)
}

fn median_step(time: &[f64]) -> f64 {
    let mut steps: Vec<f64> = time.windows(2).map(|p| p[1] - p[0]).collect();
    let middle = steps.len() / 2;
    let (_, median, _) = steps.select_nth_unstable_by(middle, f64::total_cmp);
    *median
}
