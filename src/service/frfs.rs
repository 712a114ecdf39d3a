//! FRF point endpoints: `POST /v1/frfs` (the JSON points document, or CSV
//! with its label and subject as query parameters), `GET` and
//! `DELETE /v1/frfs/{id}`, `POST /v1/frfs/{id}/fits` (the model fitted to the
//! points: no VAF, no FRF options) and `GET /v1/frfs/{id}/fits`. Points are
//! stored like recordings: the canonical document, as the core writes it,
//! and a summary. Reading, checking and fitting are the core's
//! (`swayid_core::frf_points`, `app::frf_points`).

use super::auth::Caller;
use super::error::ApiError;
use super::extract::{content_type, parse_query, wants_csv, IdPath, RawBody, CSV, JSON};
use super::fits::{created_fit, fit_list, new_fit, FitRequest};
use super::recordings::{created_response, json_response, subject_from_parts, to_json};
use super::AppState;
use crate::store::{FitTarget, FrfMeta, NewFrf, StoredFrf};
use axum::extract::{RawQuery, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use swayid_core::app::frf_points::fit_frf_points;
use swayid_core::frf_points::FrfPoints;
use swayid_core::model::model_by_name;
use swayid_core::quality::{frf_points_warnings, Warning};

/// What `POST /v1/frfs` stores next to the document and returns.
#[derive(Debug, Clone, Serialize)]
struct FrfSummary {
    points: usize,
    f_min_hz: f64,
    f_max_hz: f64,
    /// Whether any point gives its coherence (else every γ² is 1).
    coherence_given: bool,
    warnings: Vec<Warning>,
}

/// The query string of a CSV upload: the label and the subject (body size,
/// or the pendulum quantities).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CsvQuery {
    label: Option<String>,
    mass_kg: Option<f64>,
    height_m: Option<f64>,
    m_kg: Option<f64>,
    h_m: Option<f64>,
    #[serde(rename = "J_kgm2")]
    j_kgm2: Option<f64>,
}

/// Reads and checks posted points; what the store keeps.
fn prepare(media_type: &str, query: Option<&str>, bytes: &[u8]) -> Result<NewFrf, ApiError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ApiError::malformed(format!("request body is not UTF-8 text: {e}")))?;
    let points = if media_type == CSV {
        let query: CsvQuery = parse_query(query.unwrap_or(""))?;
        let mut points = FrfPoints::from_csv_str(text)?;
        if let Some(label) = &query.label {
            swayid_core::limits::check_label("label", label)?;
        }
        points.label = query.label;
        points.subject = subject_from_parts(
            query.mass_kg,
            query.height_m,
            query.m_kg,
            query.h_m,
            query.j_kgm2,
        )?;
        if let Some(subject) = &points.subject {
            subject.body()?;
        }
        points
    } else {
        if query.is_some_and(|q| !q.is_empty()) {
            return Err(ApiError::malformed(
                "query parameters are for text/csv bodies; JSON points carry their label and subject in the document",
            )
            .with_field("query"));
        }
        FrfPoints::from_json_str(text)?
    };
    let summary = FrfSummary {
        points: points.points.len(),
        f_min_hz: points.points.first().map_or(0.0, |p| p.f_hz),
        f_max_hz: points.points.last().map_or(0.0, |p| p.f_hz),
        coherence_given: points.coherence_given(),
        warnings: frf_points_warnings(&points),
    };
    Ok(NewFrf {
        label: points.label.clone(),
        summary: String::from_utf8(to_json(&summary)?)
            .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
        document: String::from_utf8(to_json(&points)?)
            .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
    })
}

/// Stored points as `POST` returns them, and `GET` with the document.
#[derive(Serialize)]
struct FrfResource<'a> {
    id: &'a str,
    created_at: &'a str,
    label: Option<&'a str>,
    summary: &'a RawValue,
    #[serde(skip_serializing_if = "Option::is_none")]
    frf: Option<&'a RawValue>,
}

fn raw(id: &str, json: &str) -> Result<Box<RawValue>, ApiError> {
    RawValue::from_string(json.to_string()).map_err(|e| ApiError::corrupt("frf", id, e))
}

fn resource_json(meta: &FrfMeta, document: Option<&str>) -> Result<Vec<u8>, ApiError> {
    let summary = raw(&meta.id, &meta.summary)?;
    let document = document.map(|d| raw(&meta.id, d)).transpose()?;
    to_json(&FrfResource {
        id: &meta.id,
        created_at: &meta.created_at,
        label: meta.label.as_deref(),
        summary: &summary,
        frf: document.as_deref(),
    })
}

/// Reads a stored points document back; it was written by this service, so
/// a failure is the server's (500), not the caller's.
pub(super) fn stored_points(stored: &StoredFrf) -> Result<FrfPoints, ApiError> {
    FrfPoints::from_json_str(&stored.document)
        .map_err(|e| ApiError::corrupt("frf", &stored.meta.id, e))
}

pub async fn post_frf(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    let media_type = content_type(&headers, &[JSON, CSV])?;
    let new = state
        .heavy(move |_| prepare(media_type, query.as_deref(), &bytes))
        .await?;
    let meta = state.store.insert_frf(new).await?;
    Ok(created_response(
        &format!("/v1/frfs/{}", meta.id),
        resource_json(&meta, None)?,
    ))
}

pub async fn get_frf(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    let stored = state.store.get_frf(id).await?;
    Ok(json_response(
        StatusCode::OK,
        resource_json(&stored.meta, Some(&stored.document))?,
    ))
}

pub async fn delete_frf(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<StatusCode, ApiError> {
    state.store.delete_frf(id).await?;
    Ok(StatusCode::NO_CONTENT)
}

/// The FRF options of a recording's fit request, which points do not take:
/// they are fitted as given.
const RECORDING_ONLY: [&str; 4] = ["binning", "points_per_decade", "f_max_hz", "detrend"];

pub async fn post_frf_fit(
    State(state): State<AppState>,
    Caller(caller): Caller,
    IdPath(frf_id): IdPath,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let stored = state.store.get_frf(frf_id.clone()).await?;
    let metrics = std::sync::Arc::clone(&state.metrics);
    let new = state
        .heavy(move |cancel| {
            let started = std::time::Instant::now();
            let request = FitRequest::parse(&bytes)?;
            request.without_bootstrap("a fit of FRF points")?;
            if let Some(key) = RECORDING_ONLY
                .iter()
                .find(|key| request.normalised.get(**key).is_some())
            {
                return Err(ApiError::invalid(format!(
                    "{key}: FRF points are fitted as given; {key} applies to a recording's FRF only"
                ))
                .with_field(*key));
            }
            let points = stored_points(&stored)?;
            let model = model_by_name(&request.model)?;
            let report = fit_frf_points(
                &points,
                model,
                request.subject.as_ref(),
                &request.options,
                cancel,
            )?;
            let target = FitTarget::Frf(frf_id);
            metrics.observe_fit(&target, started);
            new_fit(target, model, &request, report)
        })
        .await?;
    created_fit(&state, new, caller, wants_csv(&headers)).await
}

pub async fn list_frf_fits(
    State(state): State<AppState>,
    IdPath(frf_id): IdPath,
) -> Result<Response, ApiError> {
    fit_list(&state, FitTarget::Frf(frf_id)).await
}
