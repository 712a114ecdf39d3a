//! Group endpoints, the seed paper's analysis over HTTP: `POST /v1/groups`
//! (recordings on one frequency grid → their averaged FRF), `GET` and
//! `DELETE /v1/groups/{id}`, `POST /v1/groups/{id}/fits` (the model fitted
//! to the averaged FRF) and `GET /v1/groups/{id}/fits`.
//!
//! A group is stored as its definition (member ids, label, FRF options), and
//! its averaged FRF is computed from the members whenever it is needed, just
//! as a recording's FRF is computed from the stored recording: one source of
//! truth, and no second copy of every member's FRF that could disagree with
//! it. That makes the members part of the group, so the store refuses to
//! delete a recording while a group uses it (409). The group's fits are
//! stored with their reports, like a recording's fits.

use super::auth::Caller;
use super::cache::CachedRecording;
use super::error::ApiError;
use super::extract::{content_type, parse_json, wants_csv, IdPath, RawBody, JSON};
use super::fits::{created_fit, fit_list, new_fit, with_stored_fields, FitRequest};
use super::recordings::{created_response, csv_response, json_response, to_json, FrfQuery};
use super::AppState;
use crate::store::{FitTarget, NewGroup, StoreError, StoredGroup};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::sync::Arc;
use swayid_core::anthropometrics::Subject;
use swayid_core::app::analysis::{average_recordings, fit_group_frf, AnalysisError};
use swayid_core::export::write_group_frf_table;
use swayid_core::group::{check_group_size, GroupFrf};
use swayid_core::model::model_by_name;
use swayid_core::recording::Recording;
use swayid_core::spectral::FrfOptions;

/// `POST /v1/groups`: the members and how their FRFs are computed; stored
/// as given (absent options stay absent).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupRequest {
    pub recording_ids: Vec<String>,
    pub label: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binning: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points_per_decade: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_max_hz: Option<f64>,
    /// `none`, `mean` (default) or `linear`, for every member.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detrend: Option<String>,
}

impl GroupRequest {
    fn frf(&self) -> FrfQuery {
        FrfQuery {
            binning: self.binning.clone(),
            points_per_decade: self.points_per_decade,
            f_max_hz: self.f_max_hz,
            detrend: self.detrend.clone(),
        }
    }

    /// Reads a stored definition back.
    fn stored(group: &StoredGroup) -> Result<Self, ApiError> {
        serde_json::from_str(&group.request).map_err(|e| ApiError::corrupt("group", &group.id, e))
    }
}

/// The parsed member recordings, in order. An unknown id is the request
/// body's fault, so it is a 422 naming `recording_ids[k]`, not a 404 (that is
/// for the resource in the URL); so is an id given twice.
async fn requested_members(
    state: &AppState,
    ids: &[String],
) -> Result<Vec<Arc<CachedRecording>>, ApiError> {
    let mut members = Vec::with_capacity(ids.len());
    for (k, id) in ids.iter().enumerate() {
        if let Some(first) = ids[..k].iter().position(|other| other == id) {
            return Err(ApiError::invalid(format!(
                "recording_ids[{k}]: recording {id:?} is already member {first}; a group has each recording once"
            ))
            .with_field(format!("recording_ids[{k}]")));
        }
        members.push(state.recording(id.clone()).await.map_err(|e| {
            if e.status == StatusCode::NOT_FOUND {
                ApiError::invalid(format!(
                    "recording_ids[{k}]: recording {id:?} does not exist"
                ))
                .with_field(format!("recording_ids[{k}]"))
            } else {
                e
            }
        })?);
    }
    Ok(members)
}

/// The members of a stored group; the store keeps them while the group
/// exists, so a missing one is the server's fault.
async fn stored_members(
    state: &AppState,
    group: &StoredGroup,
) -> Result<Vec<Arc<CachedRecording>>, ApiError> {
    let mut members = Vec::with_capacity(group.recording_ids.len());
    for id in &group.recording_ids {
        members.push(state.recording(id.clone()).await.map_err(|e| {
            if e.status == StatusCode::NOT_FOUND {
                ApiError::internal(format!(
                    "group {:?}: member recording {id:?} is missing",
                    group.id
                ))
            } else {
                e
            }
        })?);
    }
    Ok(members)
}

/// A stored group's member recordings and the FRF options its members'
/// FRFs are computed with (for statistics over the members, not their mean).
pub(super) async fn group_members(
    state: &AppState,
    group: &StoredGroup,
) -> Result<(Vec<Arc<CachedRecording>>, FrfOptions), ApiError> {
    let options = GroupRequest::stored(group)?.frf().options()?;
    Ok((stored_members(state, group).await?, options))
}

/// (id, recording) pairs as the science core takes them.
fn named<'a>(
    ids: &'a [String],
    members: &'a [Arc<CachedRecording>],
) -> Vec<(&'a str, &'a Recording)> {
    ids.iter()
        .map(String::as_str)
        .zip(members.iter().map(|r| r.valid.recording()))
        .collect()
}

/// A stored group, its definition and its members' averaged FRF.
pub(super) struct LoadedGroup {
    pub(super) stored: StoredGroup,
    pub(super) members: Vec<Arc<CachedRecording>>,
    pub(super) frf: GroupFrf,
}

/// Loads a group and computes its averaged FRF (off the executor).
pub(super) async fn load_group(state: &AppState, id: String) -> Result<LoadedGroup, ApiError> {
    let stored = state.store.get_group(id).await?;
    let members = stored_members(state, &stored).await?;
    let metrics = Arc::clone(&state.metrics);
    state
        .heavy(move |_| {
            let started = std::time::Instant::now();
            let request = GroupRequest::stored(&stored)?;
            let frf = average_recordings(
                &stored.label,
                &named(&stored.recording_ids, &members),
                &request.frf().options()?,
            )?;
            metrics.observe_frf("group", started);
            Ok(LoadedGroup {
                stored,
                members,
                frf,
            })
        })
        .await
}

/// A group as the API returns it: the science core's group JSON (label,
/// members, frequencies with spread, even-harmonic share) with the stored
/// group's id, time and request alongside.
fn group_value(stored: &StoredGroup, frf: &GroupFrf) -> Result<Value, ApiError> {
    let object: Map<String, Value> = match serde_json::to_value(frf) {
        Ok(Value::Object(object)) => object,
        _ => return Err(ApiError::internal("group did not serialise as an object")),
    };
    let object = with_stored_fields(
        object,
        "group",
        &stored.id,
        &stored.created_at,
        &stored.request,
    )?;
    let mut object = object;
    if let Some(token) = &stored.created_by_token {
        object.insert("created_by_token".into(), Value::String(token.clone()));
    }
    Ok(Value::Object(object))
}

pub async fn post_group(
    State(state): State<AppState>,
    Caller(caller): Caller,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let request: GroupRequest = parse_json(&bytes)?;
    check_group_size(&request.label, request.recording_ids.len()).map_err(AnalysisError::from)?;
    let options = request.frf().options()?;
    let members = requested_members(&state, &request.recording_ids).await?;
    let (request, frf) = state
        .heavy(move |_| {
            let frf = average_recordings(
                &request.label,
                &named(&request.recording_ids, &members),
                &options,
            )?;
            Ok((request, frf))
        })
        .await?;
    let stored = state
        .store
        .insert_group(NewGroup {
            label: request.label.clone(),
            recording_ids: request.recording_ids.clone(),
            request: serde_json::to_string(&request)
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
            created_by_token: caller,
        })
        .await
        .map_err(|e| match e {
            // Deleted between the check above and the insert.
            StoreError::NotFound {
                entity: "recording",
                id,
            } => {
                let k = request
                    .recording_ids
                    .iter()
                    .position(|r| *r == id)
                    .unwrap_or(0);
                ApiError::invalid(format!(
                    "recording_ids[{k}]: recording {id:?} does not exist"
                ))
                .with_field(format!("recording_ids[{k}]"))
            }
            other => other.into(),
        })?;
    Ok(created_response(
        &format!("/v1/groups/{}", stored.id),
        to_json(&group_value(&stored, &frf)?)?,
    ))
}

/// A group with its averaged FRF, or with `Accept: text/csv` that FRF's
/// long table ([`swayid_core::export::write_group_frf_table`], as `swayid
/// group --format csv`).
pub async fn get_group(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let group = load_group(&state, id).await?;
    if wants_csv(&headers) {
        return csv_response(StatusCode::OK, |out| write_group_frf_table(out, &group.frf));
    }
    Ok(json_response(
        StatusCode::OK,
        to_json(&group_value(&group.stored, &group.frf)?)?,
    ))
}

pub async fn delete_group(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<StatusCode, ApiError> {
    state.store.delete_group(id).await?;
    Ok(StatusCode::NO_CONTENT)
}

pub async fn post_group_fit(
    State(state): State<AppState>,
    Caller(caller): Caller,
    IdPath(group_id): IdPath,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let request = FitRequest::parse(&bytes)?;
    request.without_bootstrap("a group's mean FRF")?;
    // The grid is the group's: every member was averaged on it.
    for (name, given) in [
        ("binning", request.frf.binning.is_some()),
        ("points_per_decade", request.frf.points_per_decade.is_some()),
        ("f_max_hz", request.frf.f_max_hz.is_some()),
        ("detrend", request.frf.detrend.is_some()),
    ] {
        if given {
            return Err(ApiError::invalid(format!(
                "{name}: a group's FRF options are set when the group is created (POST /v1/groups), not per fit"
            ))
            .with_field(name));
        }
    }
    let model = model_by_name(&request.model)?;
    let group = load_group(&state, group_id).await?;
    let metrics = std::sync::Arc::clone(&state.metrics);
    let new = state
        .heavy(move |cancel| {
            let started = std::time::Instant::now();
            let members: Vec<(&str, Option<&Subject>)> =
                named(&group.stored.recording_ids, &group.members)
                    .into_iter()
                    .map(|(name, recording)| (name, recording.subject.as_ref()))
                    .collect();
            let report = fit_group_frf(
                &group.frf,
                &members,
                request.subject.as_ref(),
                model,
                &request.options,
                cancel,
            )?;
            let target = FitTarget::Group(group.stored.id);
            metrics.observe_fit(&target, started);
            new_fit(target, model, &request, report)
        })
        .await?;
    created_fit(&state, new, caller, wants_csv(&headers)).await
}

pub async fn list_group_fits(
    State(state): State<AppState>,
    IdPath(group_id): IdPath,
) -> Result<Response, ApiError> {
    fit_list(&state, FitTarget::Group(group_id)).await
}
