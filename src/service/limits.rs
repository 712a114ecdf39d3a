//! Per-request limits, applied as router layers before any handler runs:
//! the size of the URI and of the header section (414/431), request bodies
//! read in full within `--body-timeout-s` (408) and at most
//! `--max-buffered-bodies` of them held at once, the client's request id
//! capped and sanitised before it is logged or echoed, and the last word on
//! every 500: a problem+json body that says "internal error" with the
//! request id (the detail went to the log), whether it came from a handler's
//! error or from a panic.

use super::error::{ApiError, INTERNAL_ERROR, PROBLEM_JSON};
use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;

/// Longest accepted path and query, in bytes.
pub const MAX_URI_BYTES: usize = 8 * 1024;

/// Largest accepted header section (names, values and separators), in bytes.
pub const MAX_HEADER_BYTES: usize = 32 * 1024;

/// Longest request id kept from a client; longer ones are cut.
pub const MAX_REQUEST_ID_CHARS: usize = 128;

/// The request-id header.
pub const REQUEST_ID: &str = "x-request-id";

/// 414 / 431 before anything else looks at the request.
pub async fn check_request_size(request: Request, next: Next) -> Response {
    let uri_bytes = request
        .uri()
        .path_and_query()
        .map_or(0, |p| p.as_str().len());
    if uri_bytes > MAX_URI_BYTES {
        return ApiError::uri_too_long(format!(
            "the request URI is {uri_bytes} bytes long; allowed: at most {MAX_URI_BYTES}"
        ))
        .into_response();
    }
    let header_bytes: usize = request
        .headers()
        .iter()
        .map(|(name, value)| name.as_str().len() + value.len() + 4)
        .sum();
    if header_bytes > MAX_HEADER_BYTES {
        return ApiError::headers_too_large(format!(
            "the request headers are {header_bytes} bytes; allowed: at most {MAX_HEADER_BYTES}"
        ))
        .into_response();
    }
    next.run(request).await
}

/// How request bodies are read.
#[derive(Clone)]
pub struct BodyLimits {
    /// Bodies held in memory at once.
    pub buffered: Arc<Semaphore>,
    pub limit_bytes: usize,
    pub timeout: Duration,
}

/// Reads a request body in full before the handler runs: within the body
/// timeout (counted from the end of the headers, including the wait for a
/// buffer), at most the body limit, and only while fewer than
/// `--max-buffered-bodies` others are being received. A slow sender thus
/// holds one buffer for at most the timeout, and memory for bodies is
/// bounded by (buffers + heavy jobs admitted) × limit.
pub async fn buffer_body(
    State(limits): State<BodyLimits>,
    request: Request,
    next: Next,
) -> Response {
    let declared = axum::body::HttpBody::size_hint(request.body());
    if declared.upper() == Some(0) {
        return next.run(request).await;
    }
    // A larger declared length is refused before waiting for a buffer.
    if declared.lower() > limits.limit_bytes as u64 {
        return too_large(limits.limit_bytes).into_response();
    }
    let deadline = tokio::time::Instant::now() + limits.timeout;
    let seconds = limits.timeout.as_secs_f64();
    let Ok(Ok(permit)) =
        tokio::time::timeout_at(deadline, Arc::clone(&limits.buffered).acquire_owned()).await
    else {
        return ApiError::overloaded(format!(
            "the server holds as many request bodies as it buffers at once (--max-buffered-bodies) and none was freed within {seconds} s; retry later"
        ))
        .into_response();
    };
    let (parts, body) = request.into_parts();
    let bytes = match tokio::time::timeout_at(deadline, read_body(body, limits.limit_bytes)).await {
        Err(_) => {
            return ApiError::request_timeout(format!(
                "the request body did not arrive within {seconds} s (--body-timeout-s)"
            ))
            .into_response()
        }
        Ok(Err(e)) => return e.into_response(),
        Ok(Ok(bytes)) => bytes,
    };
    // Once read, a body is the handler's: a heavy one is admitted to the
    // heavy-work queue or refused at once, so bodies held after reading are
    // bounded by that queue.
    drop(permit);
    next.run(Request::from_parts(parts, Body::from(bytes)))
        .await
}

/// The client's request id as it may be logged and echoed: only
/// `A–Z a–z 0–9 - _ . :`, at most [`MAX_REQUEST_ID_CHARS`]; `None` (a new id
/// is generated) when nothing usable is left.
pub fn sanitised_request_id(value: &HeaderValue) -> Option<HeaderValue> {
    let kept: String = value
        .as_bytes()
        .iter()
        .copied()
        .filter(|b| b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.' | b':'))
        .take(MAX_REQUEST_ID_CHARS)
        .map(char::from)
        .collect();
    if kept.is_empty() {
        None
    } else {
        HeaderValue::from_str(&kept).ok()
    }
}

/// Replaces the client's request id by its sanitised form (or removes it).
pub async fn sanitise_request_id(mut request: Request, next: Next) -> Response {
    if let Some(value) = request.headers().get(REQUEST_ID) {
        match sanitised_request_id(value) {
            Some(clean) => {
                request.headers_mut().insert(REQUEST_ID, clean);
            }
            None => {
                request.headers_mut().remove(REQUEST_ID);
            }
        }
    }
    next.run(request).await
}

/// Every 500 leaves as problem+json saying "internal error" with the
/// request id, so that a user can quote it and an operator find the logged
/// detail.
pub async fn hide_internal_errors(request: Request, next: Next) -> Response {
    let id = request
        .headers()
        .get(REQUEST_ID)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("-")
        .to_string();
    let response = next.run(request).await;
    if response.status() != StatusCode::INTERNAL_SERVER_ERROR {
        return response;
    }
    let body = serde_json::json!({
        "type": "urn:swayid:problem:internal",
        "title": "Internal Server Error",
        "status": 500,
        "detail": format!("{INTERNAL_ERROR} (request id {id})"),
        "request_id": id,
    });
    let (mut parts, _) = response.into_parts();
    parts
        .headers
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(body.to_string()))
}

/// A panic in a handler: logged, answered with a 500 (whose body
/// [`hide_internal_errors`] writes); the server keeps serving.
pub fn panic_response(panic: Box<dyn std::any::Any + Send + 'static>) -> Response {
    let message = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)");
    ApiError::internal(format!("handler panicked: {message}")).into_response()
}

/// 413 for a body beyond the limit.
fn too_large(limit_bytes: usize) -> ApiError {
    ApiError::payload_too_large(format!(
        "request body is larger than this server accepts ({limit_bytes} bytes, --body-limit-mib)"
    ))
}

/// A request body read into one buffer of at most `limit_bytes`: sized
/// once by its `Content-Length` ([`buffer_body`] has refused a larger one),
/// each chunk copied in and dropped as it arrives, so that a body is held
/// once plus a chunk, not once as chunks and again gathered (which made
/// the peak of a large upload up to twice its size). A body without a
/// length grows the buffer as it comes, within the same limit.
async fn read_body(mut body: Body, limit_bytes: usize) -> Result<Bytes, ApiError> {
    let declared = axum::body::HttpBody::size_hint(&body).lower();
    let mut buffer = Vec::with_capacity(declared.min(limit_bytes as u64) as usize);
    while let Some(frame) = body.frame().await {
        let frame = frame
            .map_err(|e| ApiError::malformed(format!("the request body could not be read: {e}")))?;
        if let Some(data) = frame.data_ref() {
            if data.len() > limit_bytes - buffer.len() {
                return Err(too_large(limit_bytes));
            }
            buffer.extend_from_slice(data);
        }
    }
    Ok(Bytes::from(buffer))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tower::ServiceExt;

    #[tokio::test]
    async fn a_panicking_handler_is_a_500_with_the_request_id_only() {
        let app = axum::Router::new()
            .route(
                "/boom",
                axum::routing::get(|| async {
                    if true {
                        panic!("secret internal state");
                    }
                    "unreachable"
                }),
            )
            .layer(tower_http::catch_panic::CatchPanicLayer::custom(
                panic_response,
            ))
            .layer(axum::middleware::from_fn(hide_internal_errors));
        let request = axum::http::Request::get("/boom")
            .header(REQUEST_ID, "r-1")
            .body(Body::empty())
            .unwrap();
        let response = app.clone().oneshot(request).await.unwrap();
        assert_eq!(response.status(), StatusCode::INTERNAL_SERVER_ERROR);
        assert_eq!(response.headers()[header::CONTENT_TYPE], PROBLEM_JSON);
        let bytes = axum::body::to_bytes(response.into_body(), 1 << 16)
            .await
            .unwrap();
        let body: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(body["detail"], "internal error (request id r-1)");
        assert!(!String::from_utf8_lossy(&bytes).contains("secret"));
        // The router still answers.
        let again = axum::http::Request::get("/boom")
            .body(Body::empty())
            .unwrap();
        assert_eq!(
            app.oneshot(again).await.unwrap().status(),
            StatusCode::INTERNAL_SERVER_ERROR
        );
    }

    #[test]
    fn request_ids_are_cut_and_cleaned() {
        let long = HeaderValue::from_str(&"a".repeat(60_000)).unwrap();
        assert_eq!(
            sanitised_request_id(&long).unwrap().len(),
            MAX_REQUEST_ID_CHARS
        );
        let mixed = HeaderValue::from_static("ab c\t<script>-1.2:3_");
        assert_eq!(sanitised_request_id(&mixed).unwrap(), "abcscript-1.2:3_");
        assert_eq!(
            sanitised_request_id(&HeaderValue::from_static("<>{} ")),
            None
        );
    }
}
