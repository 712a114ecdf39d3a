//! Joint-fit endpoints: `POST /v1/joint-fits` (one model fitted jointly to
//! several stored recordings or groups of one subject, one condition each,
//! some parameters per condition and the rest shared; stored with its
//! request and the swayid version) and `GET /v1/joint-fits/{id}`.
//!
//! The request is a fit request (`model`, `subject`, the fit options, the
//! FRF options for the recording members) plus `members` and
//! `per_condition`. A member names its condition and exactly one source:
//! `recording_id` or `group_id`. FRF documents (`frf_id`) become a third
//! source where [`MemberRef`] and [`load_members`] read the member; the
//! science core already takes FRF points on their own
//! (`MemberSource::Frf`).

use super::error::ApiError;
use super::extract::{content_type, from_value, parse_json, IdPath, RawBody, JSON};
use super::fits::{with_stored_fields, FitRequest};
use super::members::{load_member, parse_member, Loaded, MemberRef};
use super::recordings::{created_response, json_response, to_json};
use super::AppState;
use crate::store::{FitTarget, NewJointFit, StoredJointFit};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::Deserialize;
use serde_json::{Map, Value};
use swayid_core::anthropometrics::Subject;
use swayid_core::app::joint::{fit_joint_members, JointMember, MemberSource};
use swayid_core::limits::{check_count, MAX_JOINT_MEMBERS};
use swayid_core::model::model_by_name;

/// One member as posted.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct MemberRequest {
    condition: String,
    #[serde(default)]
    recording_id: Option<String>,
    #[serde(default)]
    group_id: Option<String>,
}

impl MemberRequest {
    fn source(&self, k: usize) -> Result<MemberRef, ApiError> {
        MemberRef::one_of(
            &format!("members[{k}]"),
            &[
                ("recording_id", &self.recording_id),
                ("group_id", &self.group_id),
            ],
        )
    }
}

/// The request's parts: the members, `per_condition`, the fit request
/// (everything else) and the request as stored.
struct JointRequest {
    members: Vec<(MemberRequest, MemberRef)>,
    per_condition: Option<Vec<String>>,
    fit: FitRequest,
    normalised: Value,
}

impl JointRequest {
    fn parse(bytes: &[u8]) -> Result<Self, ApiError> {
        let Value::Object(mut object) = parse_json::<Value>(bytes)? else {
            return Err(ApiError::invalid("a joint-fit request is a JSON object"));
        };
        let Some(Value::Array(members)) = object.remove("members") else {
            return Err(ApiError::invalid(
                "members: required, an array of {\"condition\", \"recording_id\" | \"group_id\"}",
            )
            .with_field("members"));
        };
        // Bounded before any member is read.
        check_count("members", members.len(), MAX_JOINT_MEMBERS)?;
        let mut parsed = Vec::with_capacity(members.len());
        for (k, member) in members.iter().enumerate() {
            let request: MemberRequest = parse_member(&format!("members[{k}]"), member.clone())?;
            let source = request.source(k)?;
            parsed.push((request, source));
        }
        let per_condition = object
            .remove("per_condition")
            .map(|v| {
                from_value::<Vec<String>>(v).map_err(|e| {
                    ApiError::invalid(format!("per_condition: {}", e.detail))
                        .with_field("per_condition")
                })
            })
            .transpose()?;
        let fit = FitRequest::parse(&to_json(&Value::Object(object))?)?;
        fit.without_bootstrap("a joint fit")?;
        let mut normalised = match fit.normalised.clone() {
            Value::Object(map) => map,
            _ => Map::new(),
        };
        normalised.insert("members".into(), Value::Array(members));
        if let Some(ids) = &per_condition {
            normalised.insert("per_condition".into(), serde_json::json!(ids));
        }
        Ok(JointRequest {
            members: parsed,
            per_condition,
            fit,
            normalised: Value::Object(normalised),
        })
    }
}

/// The members' documents, in order (unknown ids: [`load_member`]'s 422).
async fn load_members(
    state: &AppState,
    members: &[(MemberRequest, MemberRef)],
) -> Result<Vec<Loaded>, ApiError> {
    let mut loaded = Vec::with_capacity(members.len());
    for (k, (_, source)) in members.iter().enumerate() {
        loaded.push(load_member(state, &format!("members[{k}]"), source).await?);
    }
    Ok(loaded)
}

/// A stored joint fit as the API returns it: the joint fit report with the
/// id, members, time, swayid version and request alongside.
fn joint_fit_value(fit: &StoredJointFit) -> Result<Value, ApiError> {
    let report: Map<String, Value> = serde_json::from_str(&fit.report)
        .map_err(|e| ApiError::corrupt("joint fit", &fit.id, e))?;
    let mut object =
        with_stored_fields(report, "joint fit", &fit.id, &fit.created_at, &fit.request)?;
    let members: Vec<Value> = fit
        .members
        .iter()
        .map(|(condition, target)| {
            let (key, id) = match target {
                FitTarget::Recording(id) => ("recording_id", id),
                FitTarget::Group(id) => ("group_id", id),
                FitTarget::Frf(id) => ("frf_id", id),
            };
            serde_json::json!({ "condition": condition, key: id })
        })
        .collect();
    object.insert("members".into(), Value::Array(members));
    object.insert(
        "swayid_version".into(),
        Value::String(fit.swayid_version.clone()),
    );
    Ok(Value::Object(object))
}

pub async fn post_joint_fit(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let request = JointRequest::parse(&bytes)?;
    let model = model_by_name(&request.fit.model)?;
    let loaded = load_members(&state, &request.members).await?;
    let new = state
        .heavy(move |cancel| {
            let group_subjects: Vec<Vec<(&str, Option<&Subject>)>> = loaded
                .iter()
                .map(|member| match member {
                    Loaded::Group(group) => group
                        .stored
                        .recording_ids
                        .iter()
                        .map(String::as_str)
                        .zip(
                            group
                                .members
                                .iter()
                                .map(|r| r.valid.recording().subject.as_ref()),
                        )
                        .collect(),
                    Loaded::Recording(_) => Vec::new(),
                })
                .collect();
            let members: Vec<JointMember<'_>> = request
                .members
                .iter()
                .zip(&loaded)
                .zip(&group_subjects)
                .map(|(((member, _), loaded), subjects)| JointMember {
                    condition: &member.condition,
                    source: match loaded {
                        Loaded::Recording(recording) => {
                            MemberSource::Recording(recording.valid.recording())
                        }
                        Loaded::Group(group) => MemberSource::Group {
                            frf: &group.frf,
                            members: subjects,
                        },
                    },
                })
                .collect();
            let fit = fit_joint_members(
                &members,
                &request.fit.frf.options()?,
                model,
                request.fit.subject.as_ref(),
                request.per_condition.as_deref(),
                &request.fit.options,
                cancel,
            )
            .map_err(|e| ApiError::from_input(&e))?;
            Ok(NewJointFit {
                members: request
                    .members
                    .iter()
                    .map(|(member, source)| {
                        let target = match source {
                            MemberRef::Recording(id) => FitTarget::Recording(id.clone()),
                            MemberRef::Group(id) => FitTarget::Group(id.clone()),
                            MemberRef::Frf(id) => FitTarget::Frf(id.clone()),
                        };
                        (member.condition.clone(), target)
                    })
                    .collect(),
                model: model.name().to_string(),
                request: request.normalised.to_string(),
                report: serde_json::to_string(&fit.report)
                    .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
            })
        })
        .await?;
    let stored = state.store.insert_joint_fit(new).await?;
    Ok(created_response(
        &format!("/v1/joint-fits/{}", stored.id),
        to_json(&joint_fit_value(&stored)?)?,
    ))
}

pub async fn get_joint_fit(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    let fit = state.store.get_joint_fit(id).await?;
    Ok(json_response(
        StatusCode::OK,
        to_json(&joint_fit_value(&fit)?)?,
    ))
}
