//! A stepped-sine trial's postural coordination as callers ask for it: the
//! ankle and hip angles read as a recording (the ankle in the stimulus
//! column's place, the hip in the response's, so every input format and
//! option applies), or computed from hip and shoulder markers; the steps
//! given as a stepped-sine design; and the document `swayid coordination`
//! prints.
//!
//! From markers, the joint angles are those of the paper's double inverted
//! pendulum (knees locked, "θ₀ = (π/2, 0)" at quiet stance): the ankle angle
//! is the legs' angle from the vertical, the hip angle the trunk's angle
//! relative to the legs, both on the Winter chain the body-sway markers use
//! ([`crate::recording::markers`]: hip and shoulder markers' anterior–posterior
//! displacements, their heights above the ankle axis, the body height).

use crate::coordination::{coordination, CoordinationError, CoordinationOptions, StepCoordination};
use crate::recording::markers::{MarkerError, MarkerGeometry, SwayAngle};
use crate::recording::{InputOptions, Recording, RecordingError, RecordingFormat};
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

/// The trial in `bytes` as a recording of its ankle (stimulus) and hip
/// (response) angles, in the recording's unit. Without marker heights in
/// `options` the two angle columns are read as they are
/// (`stimulus_column`, `response_column`); with them, the angles come from
/// the hip and shoulder marker columns (`hip_column`, `shoulder_column`):
/// the file is read once with the legs' angle as the response and once with
/// the trunk's, and the hip angle is their difference (θ_T − θ_L), so that
/// every format, unit and gap option of the recording reader applies
/// unchanged. A JSON recording carries its own `response_from_markers` and
/// one angle only, so markers are read from table files.
pub fn read_trial(
    bytes: &[u8],
    format: RecordingFormat,
    options: &InputOptions,
) -> Result<Recording, TrialError> {
    if options.marker_geometry(None)?.is_none() {
        return Ok(Recording::from_bytes(bytes, format, options)?);
    }
    if format == RecordingFormat::Json {
        return Err(TrialError::MarkersInJson);
    }
    let read = |angle: SwayAngle| {
        let options = InputOptions {
            sway_angle: Some(angle),
            // The angles come from the markers; no angle column is read.
            stimulus_column: None,
            ..options.clone()
        };
        Recording::from_bytes(bytes, format, &options)
    };
    let mut legs = read(SwayAngle::Leg)?;
    let trunk = read(SwayAngle::Trunk)?;
    let hip: Vec<f64> = trunk
        .response
        .iter()
        .zip(legs.response.iter())
        .map(|(t, l)| t - l)
        .collect();
    legs.stimulus = Some(std::mem::take(&mut legs.response));
    legs.response = hip.into();
    Ok(legs)
}

/// Why a trial file could not be read as ankle and hip angles.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrialError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("hip_height_m: marker heights apply to table files (CSV, MAT, C3D, .npy, .f64); a JSON trial gives its ankle and hip angles as stimulus and response")]
    MarkersInJson,
}

impl crate::error::InputError for TrialError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            TrialError::Recording(e) => e.field(),
            TrialError::MarkersInJson => "hip_height_m".into(),
        }
    }

    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            TrialError::Recording(e) => e.kind(),
            TrialError::MarkersInJson => crate::error::ErrorKind::Invalid,
        }
    }
}

/// Hip and shoulder markers in a coordination body: their anterior–posterior
/// displacements from the ankle vertical (m, one value per sample), their
/// heights above the ankle axis when upright and the body height (m).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinationMarkers {
    pub hip_ap_m: Vec<f64>,
    pub shoulder_ap_m: Vec<f64>,
    pub hip_height_m: f64,
    pub shoulder_height_m: f64,
    pub height_m: f64,
}

impl CoordinationMarkers {
    /// The ankle and hip angles of every sample, in rad.
    pub fn joint_angles_rad(&self) -> Result<(Vec<f64>, Vec<f64>), MarkerError> {
        let geometry = MarkerGeometry {
            hip_height_m: self.hip_height_m,
            shoulder_height_m: self.shoulder_height_m,
            height_m: Some(self.height_m),
            angle: SwayAngle::default(),
        };
        let angles = geometry.angles(&self.hip_ap_m, &self.shoulder_ap_m, None)?;
        Ok(angles.iter().map(|a| (a.leg_rad, a.hip_rad)).unzip())
    }
}

/// A coordination request as a JSON body: the two angle series (or the
/// markers they come from) with their sample rate and unit, and the steps
/// as played.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinationRequest {
    pub sample_rate_hz: f64,
    #[serde(default)]
    pub unit: crate::units::AngleUnit,
    /// Ankle angle, in `unit` (with `hip`, instead of `markers`).
    #[serde(default)]
    pub ankle: Option<Vec<f64>>,
    /// Hip angle, in `unit`.
    #[serde(default)]
    pub hip: Option<Vec<f64>>,
    /// Hip and shoulder markers, instead of `ankle` and `hip`; the document's
    /// angles are then in `unit`.
    #[serde(default)]
    pub markers: Option<CoordinationMarkers>,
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
    // The marker error's own message names its field inside `markers`.
    #[error("markers.{0}")]
    Markers(MarkerError),
    #[error("{field}: {reason}; allowed: `ankle` and `hip` (angle series), or `markers` (hip and shoulder markers)")]
    Series {
        field: &'static str,
        reason: &'static str,
    },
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
            CoordinationBodyError::Markers(e) => format!("markers.{}", e.field()).into(),
            CoordinationBodyError::Series { field, .. } => (*field).into(),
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
        let (ankle, hip) = match (self.ankle, self.hip, &self.markers) {
            (Some(ankle), Some(hip), None) => (ankle, hip),
            (None, None, Some(markers)) => {
                let (ankle, hip) = markers
                    .joint_angles_rad()
                    .map_err(CoordinationBodyError::Markers)?;
                (self.unit.from_radians(&ankle), self.unit.from_radians(&hip))
            }
            (_, _, Some(_)) => {
                return Err(CoordinationBodyError::Series {
                    field: "markers",
                    reason: "given together with angle series",
                })
            }
            (None, _, None) => {
                return Err(CoordinationBodyError::Series {
                    field: "ankle",
                    reason: "missing",
                })
            }
            (Some(_), None, None) => {
                return Err(CoordinationBodyError::Series {
                    field: "hip",
                    reason: "missing",
                })
            }
        };
        let max = crate::limits::max_abs_angle(self.unit);
        for (series, values) in [("ankle", &ankle), ("hip", &hip)] {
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
        let mut recording = Recording::new(self.sample_rate_hz, Vec::new(), hip);
        recording.stimulus = Some(ankle.into());
        recording.unit = self.unit;
        Ok(coordination_of(&recording, &options)?)
    }
}
