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
