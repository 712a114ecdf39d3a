//! `POST /v1/simulations`: a simulated recording from the science core's
//! simulator, returned and, with `"store": true`, stored like a posted one.

use super::error::ApiError;
use super::extract::{content_type, from_value, parse_json, RawBody, JSON};
use super::recordings::{
    created_response, json_response, new_recording, to_json, StoredResource, SummaryResource,
};
use super::AppState;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde_json::value::RawValue;
use serde_json::Value;
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::recording::ValidRecording;

pub async fn post_simulation(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let (store, new, document) = state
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
            let document = serde_json::to_string(&simulated.recording)
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
            let new = if store {
                let valid = ValidRecording::new(simulated.recording)?;
                Some(new_recording(&valid)?.0)
            } else {
                None
            };
            Ok((store, new, document))
        })
        .await?;
    let document = RawValue::from_string(document)
        .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
    match (store, new) {
        (true, Some(new)) => {
            let meta = state.store.insert_recording(new).await?;
            let summary = RawValue::from_string(meta.summary.clone())
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
            Ok(created_response(
                &format!("/v1/recordings/{}", meta.id),
                to_json(&StoredResource {
                    summary: SummaryResource::new(&meta, &summary),
                    recording: &document,
                })?,
            ))
        }
        _ => Ok(json_response(
            StatusCode::OK,
            to_json(&serde_json::json!({ "recording": document }))?,
        )),
    }
}
