//! `GET /v1/prts`: a PRTS perturbation signal and its metadata, as the
//! shared [`SignalDocument`] (JSON) or as `time,velocity,position` CSV.

use super::error::ApiError;
use super::extract::{wants_csv, QueryParams, CSV, JSON};
use super::AppState;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use prts::SignalOptions;
use serde::Deserialize;
use swayid_core::app::signal_document::{
    choose_spec, published_signal, SignalColumns, SignalDocument, SIGNAL_CSV_HEADERS,
};
use swayid_core::export::write_csv_columns;
use swayid_core::units::AngleUnit;

/// The query parameters; same meanings as `swayid prts`' flags.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrtsQuery {
    pub preset: Option<String>,
    pub order: Option<u8>,
    pub state_duration_s: Option<f64>,
    /// Comma-separated feedback coefficients in {−1, 0, 1}, one per stage.
    pub feedback: Option<String>,
    /// Comma-separated initial register contents, one per stage.
    pub seed: Option<String>,
    #[serde(default)]
    pub start_state: usize,
    #[serde(default)]
    pub invert: bool,
    pub sample_rate_hz: f64,
    /// Peak-to-peak position amplitude, in `unit`.
    pub amplitude_pp: f64,
    #[serde(default)]
    pub unit: AngleUnit,
    #[serde(default = "one")]
    pub cycles: usize,
    #[serde(default)]
    pub lead_in_s: f64,
    #[serde(default)]
    pub lead_out_s: f64,
}

fn one() -> usize {
    1
}

fn digits(name: &'static str, text: &str) -> Result<Vec<i8>, ApiError> {
    text.split(',')
        .map(|d| {
            d.trim().parse::<i8>().map_err(|_| {
                ApiError::malformed(format!(
                    "{name}: {d:?} is not an integer; give comma-separated digits -1, 0, 1"
                ))
                .with_field(name)
            })
        })
        .collect()
}

pub async fn get_prts(
    State(state): State<AppState>,
    headers: HeaderMap,
    QueryParams(query): QueryParams<PrtsQuery>,
) -> Result<Response, ApiError> {
    let csv = wants_csv(&headers);
    state.heavy(move |_| render(&query, csv)).await
}

fn render(query: &PrtsQuery, csv: bool) -> Result<Response, ApiError> {
    if query.preset.is_some() && query.order.is_some() {
        return Err(ApiError::malformed(
            "give either preset or order (with state_duration_s), not both",
        )
        .with_field("order"));
    }
    let mut spec = choose_spec(query.preset.as_deref(), query.order, query.state_duration_s)?
        .ok_or_else(|| {
            ApiError::malformed(
                "give either preset (prts-80, prts-242) or order with state_duration_s",
            )
            .with_field(if query.order.is_some() {
                "state_duration_s"
            } else {
                "preset"
            })
        })?;
    spec.feedback = query
        .feedback
        .as_deref()
        .map(|t| digits("feedback", t))
        .transpose()?;
    spec.seed = query
        .seed
        .as_deref()
        .map(|t| digits("seed", t))
        .transpose()?;
    spec.start_state = query.start_state;
    spec.invert = query.invert;

    let mut options = SignalOptions::new(query.sample_rate_hz, query.amplitude_pp, query.cycles);
    options.lead_in_s = query.lead_in_s;
    options.lead_out_s = query.lead_out_s;
    // Refused before anything is generated when too long.
    let signal = published_signal(&spec, &options, query.unit)?;
    let document = SignalDocument::new(&spec, &signal, query.unit, query.cycles);
    signal_response(&document, csv)
}

/// A stimulus document (a PRTS or a designed stimulus) as the response body:
/// CSV `time,velocity,position` or JSON, the one path every stimulus route
/// answers through.
pub fn signal_response<T>(document: &T, csv: bool) -> Result<Response, ApiError>
where
    T: serde::Serialize + SignalColumns,
{
    if csv {
        let mut body = Vec::new();
        write_csv_columns(&mut body, &SIGNAL_CSV_HEADERS, &document.csv_columns())
            .map_err(|e| ApiError::internal(format!("writing CSV: {e}")))?;
        Ok((
            [(header::CONTENT_TYPE, HeaderValue::from_static(CSV))],
            body,
        )
            .into_response())
    } else {
        let body = serde_json::to_vec(document)
            .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
        Ok((
            [(header::CONTENT_TYPE, HeaderValue::from_static(JSON))],
            body,
        )
            .into_response())
    }
}
