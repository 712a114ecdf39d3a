//! Fit and model endpoints: `POST /v1/recordings/{id}/fits` (FRF of the
//! stored recording → model fit → stored with its request and the swayid
//! version), `GET /v1/fits/{id}` (fits of recordings, groups and FRF points),
//! `GET /v1/recordings/{id}/fits`, and `GET /v1/models` from the model
//! registry.

use super::auth::Caller;
use super::error::ApiError;
use super::extract::{content_type, from_value, wants_csv, IdPath, QueryParams, RawBody, JSON};
use super::recordings::{
    created_response, csv_response, json_response, subject_from_parts, to_json, with_location,
    FrfQuery,
};
use super::AppState;
use crate::store::{fit_model, FitTarget, NewFit, StoredFit};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use swayid_core::anthropometrics::Subject;
use swayid_core::app::analysis::{bootstrap_fit, fit_recording_with};
use swayid_core::error::{nested, serde_field};
use swayid_core::export::write_parameter_table;
use swayid_core::fit::bootstrap::{Bootstrap, BootstrapError, BootstrapRequest};
use swayid_core::fit::{FitOptions, FitReport, FrfPoint};
use swayid_core::model::{describe_all, model_by_name, Model, REFERENCE_BODY};

/// The model fitted when a request names none.
pub const DEFAULT_MODEL: &str = "ic";

/// Deserialises one member of a request object, naming it in errors.
fn member<T: serde::de::DeserializeOwned>(name: &str, value: Value) -> Result<T, ApiError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let message = e.inner().to_string();
        let field = nested(
            name,
            &serde_field(&e.path().to_string(), &message).unwrap_or_default(),
        );
        ApiError::invalid(format!("{field}: {message}")).with_field(field)
    })
}

/// A parsed fit request. Its JSON is the fit options of the science core
/// (`band_hz`, `starts`, `max_iterations`, `fixed`, `bounds`, `initial`) plus
/// `model`, an optional `subject` (else the recording's), the FRF options
/// (`binning`, `points_per_decade`, `f_max_hz`, `detrend`) and the cycle
/// bootstrap (`bootstrap` resamples, `bootstrap_seed`).
pub(super) struct FitRequest {
    pub(super) model: String,
    pub(super) subject: Option<Subject>,
    pub(super) frf: FrfQuery,
    pub(super) options: FitOptions,
    /// The cycle bootstrap asked for, checked against its bound.
    pub(super) bootstrap: Option<Bootstrap>,
    /// The request as stored: as posted, with the model filled in.
    pub(super) normalised: Value,
}

impl FitRequest {
    pub(super) fn parse(bytes: &[u8]) -> Result<Self, ApiError> {
        let value: Value = super::extract::parse_json(bytes)?;
        let Value::Object(mut object) = value else {
            return Err(ApiError::invalid("a fit request is a JSON object"));
        };
        let normalised = {
            let mut copy = object.clone();
            copy.entry("model")
                .or_insert_with(|| Value::String(DEFAULT_MODEL.into()));
            Value::Object(copy)
        };
        let model = match object.remove("model") {
            Some(v) => member::<String>("model", v)?,
            None => DEFAULT_MODEL.to_string(),
        };
        let subject = object
            .remove("subject")
            .map(|v| member::<Subject>("subject", v))
            .transpose()?;
        let mut frf_members = Map::new();
        for key in ["binning", "points_per_decade", "f_max_hz", "detrend"] {
            if let Some(v) = object.remove(key) {
                frf_members.insert(key.to_string(), v);
            }
        }
        let frf = from_value(Value::Object(frf_members))?;
        let mut bootstrap_members = Map::new();
        for key in ["bootstrap", "bootstrap_seed"] {
            if let Some(v) = object.remove(key) {
                bootstrap_members.insert(key.to_string(), v);
            }
        }
        let bootstrap =
            from_value::<BootstrapRequest>(Value::Object(bootstrap_members))?.checked()?;
        let options = from_value(Value::Object(object))?;
        Ok(FitRequest {
            model,
            subject,
            frf,
            options,
            bootstrap,
            normalised,
        })
    }

    /// Refuses a bootstrap for a fit of `what`, which has no cycles to
    /// resample (FRF points, a group's mean FRF, a joint fit).
    pub(super) fn without_bootstrap(&self, what: &'static str) -> Result<(), ApiError> {
        match self.bootstrap {
            Some(_) => Err(BootstrapError::NoCycles { what }.into()),
            None => Ok(()),
        }
    }
}

/// A stored fit's report, read back (for plotting it).
pub(super) fn stored_report(fit: &StoredFit) -> Result<swayid_core::fit::FitReport, ApiError> {
    serde_json::from_str(&fit.report).map_err(|e| ApiError::corrupt("fit", &fit.id, e))
}

/// A stored document as the API returns it: the science core's JSON object
/// with the stored id, creation time and request (kept as JSON text)
/// alongside.
pub(super) fn with_stored_fields<M: Extend<(String, Value)>>(
    mut object: M,
    entity: &'static str,
    id: &str,
    created_at: &str,
    request: &str,
) -> Result<M, ApiError> {
    let request: Value =
        serde_json::from_str(request).map_err(|e| ApiError::corrupt(entity, id, e))?;
    object.extend([
        ("id".into(), Value::String(id.to_string())),
        ("created_at".into(), Value::String(created_at.to_string())),
        ("request".into(), request),
    ]);
    Ok(object)
}

/// A fit report's members, written in the order a `serde_json::Map`
/// writes them (by key, at every level), which is the order of every fit
/// document the API has answered with. The bulky member, the model FRF
/// (5 000 points of a 1 kHz recording), is written as JSON text once, in
/// that order, instead of being built as 5 000 JSON objects and written
/// from them; the rest (parameters, notes, warnings) is small and goes
/// through `Value`, which sorts it.
#[derive(Default)]
pub(super) struct ReportMembers(BTreeMap<String, Member>);

/// One member of [`ReportMembers`].
#[derive(Serialize)]
#[serde(untagged)]
enum Member {
    Value(Value),
    Text(Box<RawValue>),
}

impl Extend<(String, Value)> for ReportMembers {
    fn extend<I: IntoIterator<Item = (String, Value)>>(&mut self, members: I) {
        self.0.extend(
            members
                .into_iter()
                .map(|(key, value)| (key, Member::Value(value))),
        );
    }
}

impl Serialize for ReportMembers {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl ReportMembers {
    /// `report` with `frf_model` as its model FRF, as the API writes it
    /// (see the type's documentation); `report`'s own `frf_model` is not
    /// written.
    fn new(report: &FitReport, frf_model: &[FrfPoint]) -> Result<Self, ApiError> {
        let writing = |e: serde_json::Error| ApiError::internal(format!("writing JSON: {e}"));
        /// A model FRF point with its members in key order.
        #[derive(Serialize)]
        struct Point {
            f_hz: f64,
            im: f64,
            re: f64,
        }
        struct Points<'a>(&'a [FrfPoint]);
        impl Serialize for Points<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.collect_seq(self.0.iter().map(|p| Point {
                    f_hz: p.f_hz,
                    im: p.im,
                    re: p.re,
                }))
            }
        }
        let frf_model = Points(frf_model);
        let Value::Object(object) = serde_json::to_value(report).map_err(writing)? else {
            return Err(ApiError::internal(
                "a fit report did not serialise as an object",
            ));
        };
        let mut members = ReportMembers::default();
        members.extend(object);
        members.0.insert(
            "frf_model".into(),
            Member::Text(serde_json::value::to_raw_value(&frf_model).map_err(writing)?),
        );
        Ok(members)
    }
}

/// A stored fit as the API returns it: the fit report (the science core's
/// canonical fit JSON) with the stored fit's id, recording or group, time,
/// swayid version and request alongside.
pub(super) fn fit_value(fit: &StoredFit) -> Result<Value, ApiError> {
    let report: Map<String, Value> =
        serde_json::from_str(&fit.report).map_err(|e| ApiError::corrupt("fit", &fit.id, e))?;
    stored_fit_value(fit, report).map(Value::Object)
}

/// [`fit_value`] with the report already read as `report`.
fn stored_fit_value<M: Extend<(String, Value)>>(fit: &StoredFit, report: M) -> Result<M, ApiError> {
    let mut report = with_stored_fields(report, "fit", &fit.id, &fit.created_at, &fit.request)?;
    if let Some(token) = &fit.created_by_token {
        report.extend([("created_by_token".into(), Value::String(token.clone()))]);
    }
    let (key, target) = match &fit.target {
        FitTarget::Recording(id) => ("recording_id", id),
        FitTarget::Group(id) => ("group_id", id),
        FitTarget::Frf(id) => ("frf_id", id),
    };
    report.extend([
        (key.into(), Value::String(target.clone())),
        (
            "swayid_version".into(),
            Value::String(fit.swayid_version.clone()),
        ),
    ]);
    Ok(report)
}

pub async fn post_fit(
    State(state): State<AppState>,
    Caller(caller): Caller,
    IdPath(recording_id): IdPath,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let recording = state.recording(recording_id.clone()).await?;
    let metrics = std::sync::Arc::clone(&state.metrics);
    let new = state
        .heavy(move |cancel| {
            let started = std::time::Instant::now();
            let request = FitRequest::parse(&bytes)?;
            let model = model_by_name(&request.model)?;
            let frf_options = request.frf.options()?;
            let (frf, mut report) = fit_recording_with(
                recording.valid.recording(),
                || recording.frf(&frf_options),
                model,
                request.subject.as_ref(),
                &request.options,
                cancel,
            )?;
            if let Some(bootstrap) = &request.bootstrap {
                bootstrap_fit(
                    recording.valid.recording(),
                    &frf,
                    &mut report,
                    model,
                    &request.options,
                    bootstrap,
                    cancel,
                )?;
            }
            let target = FitTarget::Recording(recording_id);
            metrics.observe_fit(&target, started);
            new_fit(target, model, &request, report)
        })
        .await?;
    created_fit(&state, new, caller, wants_csv(&headers)).await
}

/// What the store keeps of a fit: its target, model, the request as
/// normalised and the report's canonical JSON (in field order: the
/// parameters read back in the model's order, which the parameter table
/// and the figures keep) with its model FRF handed over apart, as values
/// (`store::fit_model`: the points are written as text once, for the
/// answer, and never read back); and the report's members as the API
/// answers with them ([`ReportMembers`]), so that the stored text is not
/// parsed back.
pub(super) fn new_fit(
    target: FitTarget,
    model: &dyn Model,
    request: &FitRequest,
    mut report: FitReport,
) -> Result<(NewFit, ReportMembers), ApiError> {
    let frf_model = std::mem::take(&mut report.frf_model);
    let stored = serde_json::to_string(&report)
        .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
    let members = ReportMembers::new(&report, &frf_model)?;
    let new = NewFit {
        target,
        model: model.name().to_string(),
        request: request.normalised.to_string(),
        report: stored,
        frf_model: Some(fit_model::model_values(&frf_model)),
        created_by_token: None,
    };
    Ok((new, members))
}

/// Stores a fit as made by `caller` (the token id, when auth is on) and
/// answers 201 with it and its Location: the report as [`fit_value`] gives
/// it for the stored fit; with `csv` (`Accept: text/csv`) the body is the
/// fit's parameter table instead.
pub(super) async fn created_fit(
    state: &AppState,
    (mut new, report): (NewFit, ReportMembers),
    caller: Option<String>,
    csv: bool,
) -> Result<Response, ApiError> {
    new.created_by_token = caller;
    let stored_fit = state.store.insert_fit(new).await?;
    let location = format!("/v1/fits/{}", stored_fit.id);
    if csv {
        return Ok(with_location(
            parameter_table(&stored_fit, StatusCode::CREATED)?,
            &location,
        ));
    }
    Ok(created_response(
        &location,
        to_json(&stored_fit_value(&stored_fit, report)?)?,
    ))
}

/// A stored fit's tidy parameter table
/// ([`swayid_core::export::write_parameter_table`], as `swayid fit --format
/// csv`).
fn parameter_table(fit: &StoredFit, status: StatusCode) -> Result<Response, ApiError> {
    let report = stored_report(fit)?;
    csv_response(status, |out| write_parameter_table(out, &report))
}

/// A stored fit: JSON, or with `Accept: text/csv` its parameter table.
pub async fn get_fit(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let fit = state.store.get_fit(id).await?;
    if wants_csv(&headers) {
        return parameter_table(&fit, StatusCode::OK);
    }
    Ok(json_response(StatusCode::OK, to_json(&fit_value(&fit)?)?))
}

pub async fn list_fits(
    State(state): State<AppState>,
    IdPath(recording_id): IdPath,
) -> Result<Response, ApiError> {
    fit_list(&state, FitTarget::Recording(recording_id)).await
}

/// The fits of a recording or group as the API lists them.
pub(super) async fn fit_list(state: &AppState, target: FitTarget) -> Result<Response, ApiError> {
    let fits = state.store.list_fits(target).await?;
    let items = fits.iter().map(fit_value).collect::<Result<Vec<_>, _>>()?;
    Ok(json_response(
        StatusCode::OK,
        to_json(&serde_json::json!({ "items": items }))?,
    ))
}

/// `GET /v1/models`: the subject whose defaults and bounds are listed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelsQuery {
    mass_kg: Option<f64>,
    height_m: Option<f64>,
    m_kg: Option<f64>,
    h_m: Option<f64>,
    #[serde(rename = "J_kgm2")]
    j_kgm2: Option<f64>,
}

pub async fn list_models(
    QueryParams(query): QueryParams<ModelsQuery>,
) -> Result<Response, ApiError> {
    let body = match subject_from_parts(
        query.mass_kg,
        query.height_m,
        query.m_kg,
        query.h_m,
        query.j_kgm2,
    )? {
        Some(subject) => subject.body()?,
        None => REFERENCE_BODY,
    };
    Ok(json_response(
        StatusCode::OK,
        to_json(&serde_json::json!({ "models": describe_all(&body) }))?,
    ))
}
