//! `POST /v1/coordination`: the postural coordination of a stepped-sine
//! trial sent as a JSON body (ankle and hip series, sample rate, steps), as
//! the document `swayid coordination` prints.

use super::error::ApiError;
use super::extract::{content_type, parse_json, RawBody, JSON};
use super::AppState;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use swayid_core::app::coordination::CoordinationRequest;

pub async fn post_coordination(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    state
        .heavy(move |_| {
            let request: CoordinationRequest = parse_json(&bytes)?;
            let document = request.run()?;
            let body = serde_json::to_vec(&document)
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
            Ok((
                [(header::CONTENT_TYPE, HeaderValue::from_static(JSON))],
                body,
            )
                .into_response())
        })
        .await
}
