//! A stepped-sine trial's postural coordination as callers ask for it: the
//! ankle and hip angles read as a recording (the ankle in the stimulus
//! column's place, the hip in the response's, so every input format and
//! option applies), the steps given as a stepped-sine design, and the
//! document `swayid coordination` prints.

use crate::coordination::{coordination, CoordinationError, CoordinationOptions, StepCoordination};
use crate::recording::Recording;
use serde::Serialize;

/// The coordination analysis of one trial, angles in `unit`, phases in
/// degrees, frequencies in Hz.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoordinationDocument {
    pub unit: &'static str,
    pub sample_rate_hz: f64,
    pub skip_periods: u32,
    pub steps: Vec<StepCoordination>,
    pub transition_frequency_hz: Option<f64>,
}

/// CSV header of the per-step table, in the order of
/// [`CoordinationDocument::csv_columns`].
pub const COORDINATION_CSV_HEADERS: [&str; 11] = [
    "frequency_hz",
    "relative_phase_deg",
    "relative_phase_sd_deg",
    "dft_relative_phase_deg",
    "in_phase",
    "ankle_amplitude",
    "ankle_phase_deg",
    "ankle_peak_to_peak",
    "hip_amplitude",
    "hip_phase_deg",
    "hip_peak_to_peak",
];

impl CoordinationDocument {
    /// One row per step under [`COORDINATION_CSV_HEADERS`] (`in_phase` 1 or 0).
    pub fn csv_columns(&self) -> Vec<Vec<f64>> {
        let column = |f: &dyn Fn(&StepCoordination) -> f64| self.steps.iter().map(f).collect();
        vec![
            column(&|s| s.frequency_hz),
            column(&|s| s.relative_phase_deg),
            column(&|s| s.relative_phase_sd_deg),
            column(&|s| s.dft_relative_phase_deg),
            column(&|s| f64::from(u8::from(s.mode == crate::coordination::Mode::InPhase))),
            column(&|s| s.ankle.amplitude),
            column(&|s| s.ankle.phase_deg),
            column(&|s| s.ankle.peak_to_peak),
            column(&|s| s.hip.amplitude),
            column(&|s| s.hip.phase_deg),
            column(&|s| s.hip.peak_to_peak),
        ]
    }
}

/// Why a recording is missing what the analysis needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoordinationRequestError {
    #[error("ankle: the recording has no ankle angle; give the ankle column (read in the stimulus column's place)")]
    NoAnkle,
    #[error(transparent)]
    Analysis(#[from] CoordinationError),
}

impl crate::error::InputError for CoordinationRequestError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            CoordinationRequestError::NoAnkle => "ankle".into(),
            CoordinationRequestError::Analysis(e) => e.field(),
        }
    }
}

/// The coordination of `recording`'s ankle (its stimulus series) and hip
/// (its response series).
pub fn coordination_of(
    recording: &Recording,
    options: &CoordinationOptions,
) -> Result<CoordinationDocument, CoordinationRequestError> {
    let ankle = recording
        .stimulus
        .as_deref()
        .ok_or(CoordinationRequestError::NoAnkle)?;
    let report = coordination(
        ankle,
        &recording.response,
        recording.sample_rate_hz,
        options,
    )?;
    Ok(CoordinationDocument {
        unit: recording.unit.symbol(),
        sample_rate_hz: recording.sample_rate_hz,
        skip_periods: options.skip_periods,
        steps: report.steps,
        transition_frequency_hz: report.transition_frequency_hz,
    })
}

/// A coordination request as a JSON body: the two angle series with their
/// sample rate and unit, and the steps as played.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinationRequest {
    pub sample_rate_hz: f64,
    #[serde(default)]
    pub unit: crate::units::AngleUnit,
    /// Ankle angle, in `unit`.
    pub ankle: Vec<f64>,
    /// Hip angle, in `unit`.
    pub hip: Vec<f64>,
    /// Step frequencies in Hz: `start:stop:step` or comma separated.
    pub steps: String,
    #[serde(default = "ten")]
    pub periods: u32,
    #[serde(default)]
    pub ramp_periods: f64,
    #[serde(default = "one")]
    pub skip_periods: u32,
    #[serde(default)]
    pub start_s: f64,
}

fn ten() -> u32 {
    10
}

fn one() -> u32 {
    1
}

/// Why a coordination request was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoordinationBodyError {
    #[error(transparent)]
    Limit(#[from] crate::limits::LimitError),
    #[error(transparent)]
    Steps(#[from] super::stimulus::StimulusError),
    #[error(transparent)]
    Analysis(#[from] CoordinationRequestError),
    #[error("{series}[{index}]: {value} is not a finite angle within ±{max} {unit}")]
    Sample {
        series: &'static str,
        index: usize,
        value: f64,
        max: f64,
        unit: &'static str,
    },
}

impl crate::error::InputError for CoordinationBodyError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            CoordinationBodyError::Limit(e) => e.field(),
            CoordinationBodyError::Steps(e) => e.field(),
            CoordinationBodyError::Analysis(e) => e.field(),
            CoordinationBodyError::Sample { series, index, .. } => {
                format!("{series}[{index}]").into()
            }
        }
    }

    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            CoordinationBodyError::Steps(e) => e.kind(),
            _ => crate::error::ErrorKind::Invalid,
        }
    }
}

impl CoordinationRequest {
    /// The document for this body: sample rate and every sample checked
    /// against [`crate::limits`] first.
    pub fn run(self) -> Result<CoordinationDocument, CoordinationBodyError> {
        crate::limits::check_sample_rate("sample_rate_hz", self.sample_rate_hz)?;
        let max = crate::limits::max_abs_angle(self.unit);
        for (series, values) in [("ankle", &self.ankle), ("hip", &self.hip)] {
            if let Some((index, &value)) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && v.abs() <= max))
            {
                return Err(CoordinationBodyError::Sample {
                    series,
                    index,
                    value,
                    max,
                    unit: self.unit.symbol(),
                });
            }
        }
        let options = CoordinationOptions {
            steps: prts::SteppedSineSpec {
                frequencies_hz: super::stimulus::parse_frequencies("steps", &self.steps)?,
                periods: self.periods,
                ramp_periods: self.ramp_periods,
            },
            skip_periods: self.skip_periods,
            start_s: self.start_s,
        };
        let mut recording = Recording::new(self.sample_rate_hz, Vec::new(), self.hip);
        recording.stimulus = Some(self.ankle.into());
        recording.unit = self.unit;
        Ok(coordination_of(&recording, &options)?)
    }
}
