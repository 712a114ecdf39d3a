//! `POST /v1/simulations`: a simulated recording from the science core's
//! simulator and, with `"store": true`, stored like a posted one. The answer
//! is the recording's summary (cycles, even-harmonic shares), as a CSV
//! upload's is: a simulated trial at 1 kHz is megabytes of samples a client
//! rarely wants back; `?include=recording` adds them.

use super::auth::Caller;
use super::error::ApiError;
use super::extract::{content_type, from_value, parse_json, QueryParams, RawBody, JSON};
use super::recordings::{
    created_response, json_response, new_recording, to_json, StoredResource, SummaryResource,
};
use super::AppState;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use serde_json::Value;
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::recording::ValidRecording;
use swayid_core::spectral::{frequency_response_checked, FrfOptions};

/// The query of `POST /v1/simulations`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationQuery {
    /// `recording`: the answer carries the simulated recording too.
    include: Option<String>,
}

impl SimulationQuery {
    /// Whether the recording goes into the answer; anything but
    /// `recording` is refused, naming the parameter.
    fn includes_recording(&self) -> Result<bool, ApiError> {
        match self.include.as_deref() {
            None => Ok(false),
            Some("recording") => Ok(true),
            Some(other) => Err(ApiError::malformed(format!(
                "include: {other:?} is not allowed; allowed: recording"
            ))
            .with_field("include")),
        }
    }
}

/// A simulation that was not stored: its summary (and the recording, when
/// asked for).
#[derive(Serialize)]
struct UnstoredSimulation<'a> {
    summary: &'a RawValue,
    #[serde(skip_serializing_if = "Option::is_none")]
    recording: Option<&'a RawValue>,
}

fn raw_json(text: String) -> Result<Box<RawValue>, ApiError> {
    RawValue::from_string(text).map_err(|e| ApiError::internal(format!("writing JSON: {e}")))
}

pub async fn post_simulation(
    State(state): State<AppState>,
    Caller(caller): Caller,
    headers: HeaderMap,
    QueryParams(query): QueryParams<SimulationQuery>,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let include_recording = query.includes_recording()?;
    let (store, mut new, document) = state
        .heavy(move |cancel| {
            let mut object: serde_json::Map<String, Value> = parse_json(&bytes)?;
            let store = match object.remove("store") {
                None => false,
                Some(Value::Bool(b)) => b,
                Some(_) => {
                    return Err(
                        ApiError::invalid("store: expected true or false").with_field("store")
                    )
                }
            };
            let request: SimulationRequest = from_value(Value::Object(object))?;
            let simulated = request.run(cancel)?;
            // The summary and what is stored, as for a posted recording;
            // the whole recording (the stored document leaves its signals
            // out) only when the answer carries it.
            let document = include_recording
                .then(|| serde_json::to_string(&simulated.recording))
                .transpose()
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
            let valid = ValidRecording::new(simulated.recording)?;
            let checked = frequency_response_checked(&valid, &FrfOptions::default())?;
            Ok((store, new_recording(&valid, &checked)?, document))
        })
        .await?;
    let document = document.map(raw_json).transpose()?;
    if store {
        new.created_by_token = caller;
        let meta = state.store.insert_recording(new).await?;
        let summary = raw_json(meta.summary.clone())?;
        let summary = SummaryResource::new(&meta, &summary);
        let location = format!("/v1/recordings/{}", meta.id);
        let body = match &document {
            Some(recording) => to_json(&StoredResource { summary, recording })?,
            None => to_json(&summary)?,
        };
        return Ok(created_response(&location, body));
    }
    let summary = raw_json(new.summary)?;
    Ok(json_response(
        StatusCode::OK,
        to_json(&UnstoredSimulation {
            summary: &summary,
            recording: document.as_deref(),
        })?,
    ))
}
