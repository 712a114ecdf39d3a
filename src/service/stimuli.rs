//! `GET /v1/stimuli/{multisine,sum-of-sines,stepped-sine}`: a designed
//! stimulus as the core's stimulus document (JSON) or as the
//! `time,velocity,position` CSV of `GET /v1/prts`. The query parameters are
//! those of `swayid stimulus …`, named as the document's fields.

use super::error::ApiError;
use super::extract::{wants_csv, QueryParams};
use super::prts::signal_response;
use super::AppState;
use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;
use prts::{LineGrid, MultisineSpec, PhaseRule, SteppedSineSpec, SumOfSinesSpec};
use serde::Deserialize;
use swayid_core::app::stimulus::{
    design_stimulus, parse_frequencies, parse_numbers, PlatformLimits, StimulusDesign,
    StimulusRequest,
};
use swayid_core::units::AngleUnit;

/// The multisine's parameters; the platform's limits in unit/s and unit/s².
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultisineQuery {
    pub period_s: f64,
    pub sample_rate_hz: f64,
    /// `all`, `odd`, `odd-odd`, `random-odd` or comma-separated harmonics.
    #[serde(default = "odd")]
    pub lines: String,
    pub f_max_hz: Option<f64>,
    #[serde(default)]
    pub f_min_hz: f64,
    #[serde(default)]
    pub amplitude_exponent: f64,
    #[serde(default = "schroeder")]
    pub phases: String,
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "one_f64")]
    pub amplitude_pp: f64,
    #[serde(default = "one")]
    pub cycles: usize,
    #[serde(default)]
    pub unit: AngleUnit,
    pub max_velocity: Option<f64>,
    pub max_acceleration: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumOfSinesQuery {
    pub frequencies_hz: String,
    pub amplitudes: String,
    pub phases_deg: Option<String>,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    #[serde(default)]
    pub unit: AngleUnit,
    pub max_velocity: Option<f64>,
    pub max_acceleration: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteppedSineQuery {
    pub frequencies_hz: String,
    #[serde(default = "ten")]
    pub periods: u32,
    #[serde(default)]
    pub ramp_periods: f64,
    #[serde(default = "one_f64")]
    pub amplitude_pp: f64,
    pub sample_rate_hz: f64,
    #[serde(default)]
    pub unit: AngleUnit,
    pub max_velocity: Option<f64>,
    pub max_acceleration: Option<f64>,
}

fn odd() -> String {
    "odd".into()
}

fn schroeder() -> String {
    "schroeder".into()
}

fn one() -> usize {
    1
}

fn one_f64() -> f64 {
    1.0
}

fn ten() -> u32 {
    10
}

pub async fn get_multisine(
    State(state): State<AppState>,
    headers: HeaderMap,
    QueryParams(query): QueryParams<MultisineQuery>,
) -> Result<Response, ApiError> {
    let csv = wants_csv(&headers);
    let lines: LineGrid = query.lines.parse().map_err(|e: prts::LineGridParseError| {
        ApiError::malformed(e.to_string()).with_field("lines")
    })?;
    let phases: PhaseRule = query
        .phases
        .parse()
        .map_err(|e: String| ApiError::malformed(e).with_field("phases"))?;
    let f_max_hz = match (query.f_max_hz, &lines) {
        (Some(f), _) => f,
        (None, LineGrid::List(_)) => 0.0,
        (None, grid) => {
            return Err(ApiError::malformed(format!(
                "f_max_hz: required with lines={grid}; give the highest excited frequency in Hz, or list the harmonics in lines"
            ))
            .with_field("f_max_hz"))
        }
    };
    let request = StimulusRequest {
        design: StimulusDesign::Multisine {
            spec: MultisineSpec {
                period_s: query.period_s,
                f_min_hz: query.f_min_hz,
                f_max_hz,
                lines,
                amplitude_exponent: query.amplitude_exponent,
                phases,
                seed: query.seed,
            },
            amplitude_pp: query.amplitude_pp,
            cycles: query.cycles,
        },
        sample_rate_hz: query.sample_rate_hz,
        unit: query.unit,
        platform: PlatformLimits {
            max_velocity: query.max_velocity,
            max_acceleration: query.max_acceleration,
        },
    };
    respond(state, request, csv).await
}

pub async fn get_sum_of_sines(
    State(state): State<AppState>,
    headers: HeaderMap,
    QueryParams(query): QueryParams<SumOfSinesQuery>,
) -> Result<Response, ApiError> {
    let csv = wants_csv(&headers);
    let request = StimulusRequest {
        design: StimulusDesign::SumOfSines(SumOfSinesSpec {
            frequencies_hz: parse_frequencies("frequencies_hz", &query.frequencies_hz)?,
            amplitudes: parse_numbers("amplitudes", &query.amplitudes)?,
            phases_deg: query
                .phases_deg
                .as_deref()
                .map(|t| parse_numbers("phases_deg", t))
                .transpose()?
                .unwrap_or_default(),
            duration_s: query.duration_s,
        }),
        sample_rate_hz: query.sample_rate_hz,
        unit: query.unit,
        platform: PlatformLimits {
            max_velocity: query.max_velocity,
            max_acceleration: query.max_acceleration,
        },
    };
    respond(state, request, csv).await
}

pub async fn get_stepped_sine(
    State(state): State<AppState>,
    headers: HeaderMap,
    QueryParams(query): QueryParams<SteppedSineQuery>,
) -> Result<Response, ApiError> {
    let csv = wants_csv(&headers);
    let request = StimulusRequest {
        design: StimulusDesign::SteppedSine {
            spec: SteppedSineSpec {
                frequencies_hz: parse_frequencies("frequencies_hz", &query.frequencies_hz)?,
                periods: query.periods,
                ramp_periods: query.ramp_periods,
            },
            amplitude_pp: query.amplitude_pp,
        },
        sample_rate_hz: query.sample_rate_hz,
        unit: query.unit,
        platform: PlatformLimits {
            max_velocity: query.max_velocity,
            max_acceleration: query.max_acceleration,
        },
    };
    respond(state, request, csv).await
}

/// Designs on the heavy-work queue (the optimisation and the series are
/// CPU-bound), refused before sampling when over the bounds.
async fn respond(
    state: AppState,
    request: StimulusRequest,
    csv: bool,
) -> Result<Response, ApiError> {
    state
        .heavy(move |_| {
            let document = design_stimulus(&request)?;
            signal_response(&document, csv)
        })
        .await
}
