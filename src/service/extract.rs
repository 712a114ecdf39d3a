//! Request extractors whose every failure is an [`ApiError`] naming the
//! offending field: JSON bodies (path into the document), query strings
//! (parameter name) and content-type checks. axum's own `Json`/`Query` answer
//! in plain text and lose the field, so the service uses these instead.

use super::error::ApiError;
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{header, request::Parts, HeaderMap};
use serde::de::DeserializeOwned;
use swayid_core::error::serde_field;

pub const JSON: &str = "application/json";
pub const CSV: &str = "text/csv";

/// The media type of the request body, one of `allowed`; 415 otherwise.
/// Parameters such as `charset` are ignored.
pub fn content_type(
    headers: &HeaderMap,
    allowed: &[&'static str],
) -> Result<&'static str, ApiError> {
    let allowed_list = allowed.join(", ");
    let Some(value) = headers.get(header::CONTENT_TYPE) else {
        return Err(ApiError::unsupported_media_type(format!(
            "Content-Type header is missing; allowed: {allowed_list}"
        ))
        .with_field("Content-Type"));
    };
    let essence = value
        .to_str()
        .ok()
        .and_then(|v| v.split(';').next())
        .map(|v| v.trim().to_ascii_lowercase())
        .unwrap_or_default();
    allowed
        .iter()
        .copied()
        .find(|a| *a == essence)
        .ok_or_else(|| {
            ApiError::unsupported_media_type(format!(
                "Content-Type {essence:?} is not accepted here; allowed: {allowed_list}"
            ))
            .with_field("Content-Type")
        })
}

/// Whether the client asked for CSV (`Accept: text/csv`); JSON otherwise.
pub fn wants_csv(headers: &HeaderMap) -> bool {
    headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|v| {
            v.split(';')
                .next()
                .is_some_and(|m| m.trim().eq_ignore_ascii_case(CSV))
        })
}

/// The field a deserialisation error points at (the core's one rule for
/// turning serde paths into field names).
fn error_field(path: &serde_path_to_error::Path, message: &str) -> Option<String> {
    serde_field(&path.to_string(), message)
}

/// Parses a JSON document: a syntax error is 400; a document that parses
/// but has the wrong shape (types, unknown or missing fields) is 422 with
/// the path of the offending value. CPU-bound for large documents: call it
/// from [`super::AppState::heavy`] there.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    // serde reads a struct from an array of its fields in order, too; every
    // request body of this API is an object.
    if bytes.trim_ascii_start().starts_with(b"[") {
        return Err(ApiError::invalid(
            "request body is a JSON array; this endpoint takes a JSON object",
        ));
    }
    let mut deserializer = serde_json::Deserializer::from_slice(bytes);
    let value = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let message = e.inner().to_string();
        match e.inner().classify() {
            serde_json::error::Category::Data => {
                let error =
                    ApiError::invalid(format!("request body does not fit the schema: {message}"));
                match error_field(e.path(), &message) {
                    Some(f) => error.with_field(f),
                    None => error,
                }
            }
            _ => ApiError::malformed(format!("request body is not valid JSON: {message}")),
        }
    })?;
    deserializer
        .end()
        .map_err(|e| ApiError::malformed(format!("request body has trailing data: {e}")))?;
    Ok(value)
}

/// Deserialises a request object already parsed (members taken out of a
/// body by hand): 422 naming the member at fault, as [`parse_json`] names it.
pub fn from_value<T: DeserializeOwned>(value: serde_json::Value) -> Result<T, ApiError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let message = e.inner().to_string();
        match error_field(e.path(), &message) {
            Some(field) => ApiError::invalid(format!("{field}: {message}")).with_field(field),
            None => ApiError::invalid(message),
        }
    })
}

/// A JSON request body (`Content-Type: application/json`), deserialised.
pub struct JsonBody<T>(pub T);

impl<T, S> FromRequest<S> for JsonBody<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(request: Request, state: &S) -> Result<Self, ApiError> {
        content_type(request.headers(), &[JSON])?;
        let bytes = Bytes::from_request(request, state).await?;
        parse_json(&bytes).map(JsonBody)
    }
}

/// A request body read whole, with axum's rejections (size limit) as
/// problems.
pub struct RawBody(pub Bytes);

impl<S: Send + Sync> FromRequest<S> for RawBody {
    type Rejection = ApiError;
    async fn from_request(request: Request, state: &S) -> Result<Self, ApiError> {
        Ok(RawBody(Bytes::from_request(request, state).await?))
    }
}

/// The `{id}` path parameter; a rejection (bad percent-encoding) is a
/// problem like every other error.
pub struct IdPath(pub String);

impl<S: Send + Sync> FromRequestParts<S> for IdPath {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        let axum::extract::Path(id) =
            axum::extract::Path::<String>::from_request_parts(parts, state).await?;
        Ok(IdPath(id))
    }
}

/// The query string, deserialised; errors name the parameter.
pub struct QueryParams<T>(pub T);

impl<T, S> FromRequestParts<S> for QueryParams<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        parse_query(parts.uri.query().unwrap_or("")).map(QueryParams)
    }
}

/// Parses a URL query string into `T`; errors are 400 naming the parameter.
pub fn parse_query<T: DeserializeOwned>(query: &str) -> Result<T, ApiError> {
    let deserializer =
        serde_urlencoded::Deserializer::new(form_urlencoded::parse(query.as_bytes()));
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let message = e.inner().to_string();
        let error = ApiError::malformed(format!("query string: {message}"));
        match error_field(e.path(), &message) {
            Some(f) => error.with_field(f),
            None => error,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::StatusCode;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        mass_kg: f64,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        sample_rate_hz: f64,
        stimulus: Vec<f64>,
        subject: Option<Inner>,
    }

    fn field_of(json: &str) -> (StatusCode, Option<String>) {
        let e = parse_json::<Doc>(json.as_bytes()).unwrap_err();
        (e.status, e.field)
    }

    #[test]
    fn json_errors_name_the_path() {
        assert_eq!(
            field_of(r#"{"sample_rate_hz": 100, "stimulus": [1, "x"]}"#),
            (StatusCode::UNPROCESSABLE_ENTITY, Some("stimulus[1]".into()))
        );
        assert_eq!(
            field_of(r#"{"stimulus": []}"#),
            (
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("sample_rate_hz".into())
            )
        );
        assert_eq!(
            field_of(r#"{"sample_rate_hz": 1, "stimulus": [], "subject": {"mass": 3}}"#),
            (
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("subject.mass".into())
            )
        );
        assert_eq!(
            field_of(r#"[100, [], null]"#),
            (StatusCode::UNPROCESSABLE_ENTITY, None)
        );
        assert_eq!(
            field_of(r#"{"sample_rate_hz": "#),
            (StatusCode::BAD_REQUEST, None)
        );
        assert_eq!(
            field_of(r#"{"sample_rate_hz": 1, "stimulus": []} x"#),
            (StatusCode::BAD_REQUEST, None)
        );
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Q {
        order: u8,
        sample_rate_hz: Option<f64>,
    }

    #[test]
    fn query_errors_name_the_parameter() {
        let e = parse_query::<Q>("order=abc").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("order"));
        let e = parse_query::<Q>("sample_rate_hz=1").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("order"));
        let e = parse_query::<Q>("order=4&smaple_rate_hz=1").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("smaple_rate_hz"));
        let q = parse_query::<Q>("order=4&sample_rate_hz=100.5").unwrap();
        assert_eq!((q.order, q.sample_rate_hz), (4, Some(100.5)));
    }

    #[test]
    fn content_types_are_matched_by_essence() {
        let mut headers = HeaderMap::new();
        assert_eq!(content_type(&headers, &[JSON]).unwrap_err().status, 415);
        headers.insert(
            header::CONTENT_TYPE,
            "Application/JSON; charset=utf-8".parse().unwrap(),
        );
        assert_eq!(content_type(&headers, &[JSON, CSV]).unwrap(), JSON);
        headers.insert(header::CONTENT_TYPE, "text/plain".parse().unwrap());
        assert_eq!(
            content_type(&headers, &[JSON, CSV]).unwrap_err().status,
            415
        );
        headers.insert(
            header::ACCEPT,
            "application/json;q=0.5, text/csv".parse().unwrap(),
        );
        assert!(wants_csv(&headers));
    }
}
