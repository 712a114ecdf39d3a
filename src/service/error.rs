//! The one error type of the HTTP API, written as `application/problem+json`
//! (RFC 9457): type, title, status, detail and, when one input is to blame,
//! the offending `field`. Store errors, the core's input errors and axum's
//! own extractor rejections all convert into it, so no response leaves the
//! service in any other error format.
//!
//! Statuses of input errors, the same for every body and query: 400 when the
//! text cannot be parsed at all (JSON or CSV syntax, a cut-off body); 422
//! when it parses but has wrong types, unknown or missing fields, or values
//! out of range ([`ErrorKind`] of the core's [`InputError`]).

use crate::store::StoreError;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use swayid_core::anthropometrics::AnthropometricsError;
use swayid_core::app::analysis::AnalysisError;
use swayid_core::app::simulation::SimulationRequestError;
use swayid_core::model::UnknownModel;
use swayid_core::recording::RecordingError;
use swayid_core::spectral::SpectralError;
use swayid_core::{ErrorKind, InputError};

/// Media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// What a 500 body says instead of its detail.
pub const INTERNAL_ERROR: &str = "internal error";

/// `Retry-After` of every 503, in seconds.
pub const RETRY_AFTER_S: u32 = 1;

/// An error response. `kind` names the problem type; the `type` member of the
/// body is `urn:swayid:problem:{kind}`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiError {
    pub status: StatusCode,
    pub kind: &'static str,
    pub detail: String,
    pub field: Option<String>,
}

/// The RFC 9457 body.
#[derive(Debug, Serialize)]
struct Problem<'a> {
    #[serde(rename = "type")]
    type_uri: String,
    title: &'a str,
    status: u16,
    detail: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
}

impl ApiError {
    fn new(status: StatusCode, kind: &'static str, detail: impl Into<String>) -> Self {
        ApiError {
            status,
            kind,
            detail: detail.into(),
            field: None,
        }
    }

    /// Names the input at fault (a JSON path like `subject.mass_kg`, a query
    /// parameter or a CSV column).
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    /// 400: the request cannot be parsed at all (syntax, a cut-off body).
    pub fn malformed(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, "malformed-request", detail)
    }

    /// 422: the request parses but its types, fields or values cannot be
    /// used.
    pub fn invalid(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid-input", detail)
    }

    /// 404.
    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not-found", detail)
    }

    /// 409: the request conflicts with what is stored (e.g. deleting a
    /// recording a group still uses).
    pub fn conflict(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::CONFLICT, "conflict", detail)
    }

    /// 401: the request needs an access token it did not carry, or carried
    /// one that is unknown or revoked.
    pub fn unauthorized(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::UNAUTHORIZED, "unauthorized", detail)
    }

    /// 403: the request's token is valid but its scope is too small.
    pub fn forbidden(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::FORBIDDEN, "forbidden", detail)
    }

    /// 421: the Host header names a host this server does not answer for
    /// (`--allowed-host`; the DNS-rebinding defence).
    pub fn misdirected(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::MISDIRECTED_REQUEST,
            "misdirected-request",
            detail,
        )
    }

    /// 405.
    pub fn method_not_allowed(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::METHOD_NOT_ALLOWED, "method-not-allowed", detail)
    }

    /// 413.
    pub fn payload_too_large(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::PAYLOAD_TOO_LARGE, "payload-too-large", detail)
    }

    /// 415.
    pub fn unsupported_media_type(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            detail,
        )
    }

    /// 500: the server's fault; the detail goes to the log only, the body
    /// says "internal error" with the request id.
    pub fn internal(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", detail)
    }

    /// 503 with `Retry-After`: the server is at one of its limits (the
    /// heavy-work queue, the request bodies buffered at once) or not ready.
    pub fn overloaded(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::SERVICE_UNAVAILABLE, "overloaded", detail)
    }

    /// 503 with `Retry-After`: the store cannot take the write now (locked,
    /// read-only, I/O error); nothing was stored.
    pub fn store_unavailable(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::SERVICE_UNAVAILABLE, "store-unavailable", detail)
    }

    /// 504: the request's heavy work ran out of its time budget
    /// (`--job-timeout-s`) and was cancelled; nothing was stored.
    pub fn job_timeout(budget: std::time::Duration) -> Self {
        Self::new(
            StatusCode::GATEWAY_TIMEOUT,
            "job-timeout",
            format!(
                "the work took longer than this server's budget of {} s (--job-timeout-s) and was cancelled; nothing was stored",
                budget.as_secs_f64()
            ),
        )
    }

    /// 507: the store is out of space; nothing was stored.
    pub fn insufficient_storage(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::INSUFFICIENT_STORAGE,
            "insufficient-storage",
            detail,
        )
    }

    /// 408: the request body did not arrive within `--body-timeout-s`.
    pub fn request_timeout(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::REQUEST_TIMEOUT, "request-timeout", detail)
    }

    /// 414.
    pub fn uri_too_long(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::URI_TOO_LONG, "uri-too-long", detail)
    }

    /// 431.
    pub fn headers_too_large(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            "headers-too-large",
            detail,
        )
    }

    /// 500: a document this service stored does not read back, so the fault
    /// is the server's, not the caller's.
    pub fn corrupt(entity: &'static str, id: &str, reason: impl std::fmt::Display) -> Self {
        StoreError::Corrupt {
            entity,
            id: id.to_string(),
            reason: reason.to_string(),
        }
        .into()
    }

    /// The one conversion of an input error of the core, which knows its
    /// own kind (malformed → 400, invalid → 422) and the field at fault
    /// (empty when no single field is).
    pub fn from_input(error: &dyn InputError) -> Self {
        let detail = error.to_string();
        let api = match error.kind() {
            ErrorKind::Malformed => ApiError::malformed(detail),
            ErrorKind::Invalid => ApiError::invalid(detail),
        };
        let field = error.field();
        if field.is_empty() {
            api
        } else {
            api.with_field(field)
        }
    }

    /// The `type` member of the body.
    pub fn type_uri(&self) -> String {
        format!("urn:swayid:problem:{}", self.kind)
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.field {
            Some(field) => write!(f, "{} ({field}): {}", self.status, self.detail),
            None => write!(f, "{}: {}", self.status, self.detail),
        }
    }
}

impl std::error::Error for ApiError {}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if self.status.is_server_error() {
            tracing::error!(detail = %self.detail, "request failed");
        }
        // A 500's detail (a panic message, a SQLite error) stays in the log;
        // the router's last layer writes its body with the request id.
        let detail = if self.status == StatusCode::INTERNAL_SERVER_ERROR {
            INTERNAL_ERROR
        } else {
            &self.detail
        };
        let body = Problem {
            type_uri: self.type_uri(),
            title: self.status.canonical_reason().unwrap_or("Error"),
            status: self.status.as_u16(),
            detail,
            field: self.field.as_deref(),
        };
        let mut response = match serde_json::to_vec(&body) {
            Ok(bytes) => (
                self.status,
                [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))],
                bytes,
            )
                .into_response(),
            // A struct of strings and an integer always serialises; this arm
            // only keeps the response path free of panics.
            Err(_) => self.status.into_response(),
        };
        if self.status == StatusCode::SERVICE_UNAVAILABLE {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(RETRY_AFTER_S));
        }
        response
    }
}

impl From<StoreError> for ApiError {
    fn from(error: StoreError) -> Self {
        match error {
            StoreError::NotFound { .. } => ApiError::not_found(error.to_string()).with_field("id"),
            StoreError::InUse { .. } => ApiError::conflict(error.to_string()).with_field("id"),
            StoreError::Full(_) => ApiError::insufficient_storage(error.to_string()),
            StoreError::Unavailable(_) => ApiError::store_unavailable(error.to_string()),
            other => ApiError::internal(other.to_string()),
        }
    }
}

/// `?` on every input error type of the core, through [`ApiError::from_input`].
macro_rules! from_input_errors {
    ($($error:ty),* $(,)?) => {$(
        impl From<$error> for ApiError {
            fn from(error: $error) -> Self {
                ApiError::from_input(&error)
            }
        }
    )*};
}

from_input_errors!(
    RecordingError,
    SpectralError,
    AnalysisError,
    UnknownModel,
    SimulationRequestError,
    prts::PrtsError,
    swayid_core::limits::LimitError,
    swayid_core::app::signal_document::SignalError,
    swayid_core::frf_points::FrfPointsError,
    swayid_core::app::stimulus::StimulusError,
    swayid_core::app::coordination::CoordinationBodyError,
    swayid_core::fit::bootstrap::BootstrapError,
);

/// A subject given in a request sits under `subject`.
impl From<AnthropometricsError> for ApiError {
    fn from(error: AnthropometricsError) -> Self {
        AnalysisError::from(error).into()
    }
}

/// Reading the body failed: over the size limit (413) or cut off (400).
impl From<BytesRejection> for ApiError {
    fn from(rejection: BytesRejection) -> Self {
        if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::payload_too_large(format!(
                "request body is larger than this server accepts ({})",
                rejection.body_text()
            ))
        } else {
            ApiError::malformed(rejection.body_text())
        }
    }
}

impl From<PathRejection> for ApiError {
    fn from(rejection: PathRejection) -> Self {
        ApiError::malformed(rejection.body_text())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn problem_body_has_rfc9457_members_and_media_type() {
        let response = ApiError::invalid("cycles: must be at least 1")
            .with_field("cycles")
            .into_response();
        assert_eq!(response.status(), StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(
            response.headers().get(header::CONTENT_TYPE).unwrap(),
            PROBLEM_JSON
        );
        let bytes = axum::body::to_bytes(response.into_body(), 1 << 16)
            .await
            .unwrap();
        let body: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(
            body,
            serde_json::json!({
                "type": "urn:swayid:problem:invalid-input",
                "title": "Unprocessable Entity",
                "status": 422,
                "detail": "cycles: must be at least 1",
                "field": "cycles"
            })
        );
    }

    #[test]
    fn prts_errors_name_the_query_parameter() {
        let e: ApiError = prts::PrtsError::OrderOutOfRange(9).into();
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.field.as_deref(), Some("order"));
        let e: ApiError = prts::PrtsError::NotPositive {
            name: "sample_rate_hz",
            value: -1.0,
        }
        .into();
        assert_eq!(e.field.as_deref(), Some("sample_rate_hz"));
    }

    #[test]
    fn store_not_found_is_404_on_id() {
        let e: ApiError = StoreError::NotFound {
            entity: "fit",
            id: "x".into(),
        }
        .into();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
        assert_eq!(e.field.as_deref(), Some("id"));
        let e: ApiError = StoreError::InUse {
            entity: "recording",
            id: "r".into(),
            by_entity: "group",
            by: vec!["g".into()],
        }
        .into();
        assert_eq!((e.status, e.kind), (StatusCode::CONFLICT, "conflict"));
        assert!(
            e.detail.contains(r#"belongs to group ["g"]"#),
            "{}",
            e.detail
        );
    }
}
