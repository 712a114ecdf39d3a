//! Recording endpoints: `POST /v1/recordings` (JSON, CSV, MAT, C3D, NumPy
//! `.npy` or raw float64 rows), list, get,
//! delete, and `GET /v1/recordings/{id}/frf`. Parsing, validation and the FRF
//! are the science core's; this module only moves documents in and out.

use super::auth::Caller;
use super::cache::CachedRecording;
use super::error::ApiError;
use super::extract::{
    content_type, parse_query, wants_csv, IdPath, QueryParams, RawBody, CSV, JSON,
};
use super::AppState;
use crate::store::{
    NewRecording, RecordingMeta, RecordingQuery, Signals, StoredRecording, MAX_PAGE_LIMIT,
};
use axum::body::Bytes;
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use swayid_core::anthropometrics::{Body, BodySize, Subject};
use swayid_core::export::write_frf_table;
use swayid_core::recording::{InputOptions, Recording, RecordingFormat, Samples, ValidRecording};
use swayid_core::spectral::{
    frequency_response_checked, Binning, CheckFigures, CheckedFrf, Detrend, FrfOptions,
};
use swayid_core::units::AngleUnit;
use tokio::sync::oneshot;

fn utf8(bytes: &[u8]) -> Result<&str, ApiError> {
    std::str::from_utf8(bytes)
        .map_err(|e| ApiError::malformed(format!("request body is not UTF-8 text: {e}")))
}

/// What `POST /v1/recordings` stores next to the document and returns: the
/// resolved cycles and the checks the FRF made.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecordingSummary {
    pub samples: usize,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub unit: AngleUnit,
    pub cycle_samples: usize,
    pub cycles_found: usize,
    pub cycles_skipped: usize,
    pub cycles_analysed: usize,
    pub ignored_trailing_samples: usize,
    pub fundamental_hz: f64,
    pub stimulus_even_harmonic_power_pct: f64,
    pub even_harmonic_power_pct: f64,
}

impl RecordingSummary {
    fn new(recording: &Recording, figures: &CheckFigures<'_>) -> Self {
        let cycles = figures.cycles;
        RecordingSummary {
            samples: cycles.samples,
            sample_rate_hz: recording.sample_rate_hz,
            duration_s: cycles.duration_s,
            unit: recording.unit,
            cycle_samples: cycles.cycle_samples,
            cycles_found: cycles.cycles_found,
            cycles_skipped: cycles.cycles_skipped,
            cycles_analysed: cycles.cycles_analysed,
            ignored_trailing_samples: cycles.ignored_trailing_samples,
            fundamental_hz: figures.fundamental_hz,
            stimulus_even_harmonic_power_pct: figures.stimulus_even_harmonic_power_pct,
            even_harmonic_power_pct: figures.even_harmonic_power_pct,
        }
    }
}

/// A stored recording as lists and `POST` return it.
#[derive(Serialize)]
pub(super) struct SummaryResource<'a> {
    id: &'a str,
    created_at: &'a str,
    label: Option<&'a str>,
    condition: Option<&'a str>,
    summary: &'a RawValue,
    /// The id of the access token that stored it (with `--auth tokens`).
    #[serde(skip_serializing_if = "Option::is_none")]
    created_by_token: Option<&'a str>,
}

fn raw(entity: &'static str, id: &str, json: &str) -> Result<Box<RawValue>, ApiError> {
    RawValue::from_string(json.to_string()).map_err(|e| ApiError::corrupt(entity, id, e))
}

pub(super) fn json_response(status: StatusCode, body: Vec<u8>) -> Response {
    (
        status,
        [(header::CONTENT_TYPE, HeaderValue::from_static(JSON))],
        body,
    )
        .into_response()
}

/// A CSV table written by one of the science core's export writers
/// (`swayid_core::export`, the writers `swayid` uses on stdout too).
pub(super) fn csv_response(
    status: StatusCode,
    write: impl FnOnce(&mut Vec<u8>) -> csv::Result<()>,
) -> Result<Response, ApiError> {
    let mut body = Vec::new();
    write(&mut body).map_err(|e| ApiError::internal(format!("writing CSV: {e}")))?;
    Ok((
        status,
        [(header::CONTENT_TYPE, HeaderValue::from_static(CSV))],
        body,
    )
        .into_response())
}

/// 201 with the created resource and its `Location`.
pub(super) fn created_response(location: &str, body: Vec<u8>) -> Response {
    with_location(json_response(StatusCode::CREATED, body), location)
}

/// `response` with a `Location` header.
pub(super) fn with_location(mut response: Response, location: &str) -> Response {
    // Ids are generated UUIDs, so the header value is always valid; a
    // response without it beats a panic.
    if let Ok(location) = HeaderValue::from_str(location) {
        response.headers_mut().insert(header::LOCATION, location);
    }
    response
}

pub(super) fn to_json<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, ApiError> {
    serde_json::to_vec(value).map_err(|e| ApiError::internal(format!("writing JSON: {e}")))
}

impl<'a> SummaryResource<'a> {
    pub(super) fn new(meta: &'a RecordingMeta, summary: &'a RawValue) -> Self {
        SummaryResource {
            id: &meta.id,
            created_at: &meta.created_at,
            label: meta.label.as_deref(),
            condition: meta.condition.as_deref(),
            summary,
            created_by_token: meta.created_by_token.as_deref(),
        }
    }
}

fn summary_json(meta: &RecordingMeta) -> Result<Vec<u8>, ApiError> {
    let summary = raw("recording", &meta.id, &meta.summary)?;
    to_json(&SummaryResource::new(meta, &summary))
}

/// What a query string adds to a posted file besides the input options:
/// the subject, label and condition.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UploadExtras {
    mass_kg: Option<f64>,
    height_m: Option<f64>,
    m_kg: Option<f64>,
    h_m: Option<f64>,
    #[serde(rename = "J_kgm2")]
    j_kgm2: Option<f64>,
    label: Option<String>,
    condition: Option<String>,
}

const EXTRA_PARAMETERS: [&str; 7] = [
    "mass_kg",
    "height_m",
    "m_kg",
    "h_m",
    "J_kgm2",
    "label",
    "condition",
];

/// The query string of an upload: the input options (the same names as a
/// study's `[defaults.recording]`) and the extras.
fn upload_query(query: &str) -> Result<(InputOptions, UploadExtras), ApiError> {
    let mut options = form_urlencoded::Serializer::new(String::new());
    let mut extras = form_urlencoded::Serializer::new(String::new());
    for (key, value) in form_urlencoded::parse(query.as_bytes()) {
        if EXTRA_PARAMETERS.contains(&key.as_ref()) {
            extras.append_pair(&key, &value);
        } else {
            options.append_pair(&key, &value);
        }
    }
    let mut options: InputOptions = parse_query(&options.finish())?;
    let extras: UploadExtras = parse_query(&extras.finish())?;
    // The markers' body height is the subject's unless given.
    options.marker_body_height_m = options.marker_body_height_m.or(extras.height_m);
    Ok((options, extras))
}

impl UploadExtras {
    /// Sets what the query gives over what the file gave (a MAT file's
    /// `info` may carry the subject).
    fn apply(self, recording: &mut Recording) -> Result<(), ApiError> {
        if let Some(subject) = subject_from_parts(
            self.mass_kg,
            self.height_m,
            self.m_kg,
            self.h_m,
            self.j_kgm2,
        )? {
            recording.subject = Some(subject);
        }
        if self.label.is_some() {
            recording.label = self.label;
        }
        if self.condition.is_some() {
            recording.condition = self.condition;
        }
        Ok(())
    }
}

/// The subject given as query parameters: body size, or the pendulum
/// quantities, or nothing.
pub(super) fn subject_from_parts(
    mass_kg: Option<f64>,
    height_m: Option<f64>,
    m_kg: Option<f64>,
    h_m: Option<f64>,
    j_kgm2: Option<f64>,
) -> Result<Option<Subject>, ApiError> {
    match (mass_kg, height_m, m_kg, h_m, j_kgm2) {
        (None, None, None, None, None) => Ok(None),
        (Some(mass_kg), Some(height_m), None, None, None) => {
            Ok(Some(Subject::Size(BodySize { mass_kg, height_m })))
        }
        (None, None, Some(m_kg), Some(h_m), Some(j_kgm2)) => {
            Ok(Some(Subject::Body(Body { m_kg, h_m, j_kgm2 })))
        }
        _ => Err(ApiError::malformed(
            "subject: give mass_kg and height_m, or m_kg, h_m and J_kgm2 (not a mix)",
        )
        .with_field("subject")),
    }
}

/// A MATLAB level-5 MAT file as a request body.
pub const MAT: &str = "application/x-matlab-data";

/// A C3D motion-capture file as a request body.
pub const C3D: &str = "application/x-c3d";

/// Raw array rows as a request body (`format=f64le`, `columns=…`).
pub const OCTET_STREAM: &str = "application/octet-stream";

/// A NumPy `.npy` array as a request body (`columns=…`).
pub const NPY: &str = "application/x-npy";

/// Reads, validates and analyses a posted recording: sends what the store
/// keeps to `stored` as soon as the FRF's checks have passed, then makes the
/// rest of the FRF (its points, cycle averages and warnings, which cannot
/// refuse the recording) while the store writes, and returns the recording
/// validated with its default FRF, for the cache. The body is dropped as
/// soon as it is read, so that it and the stored form are not held at once.
fn prepare(
    media_type: &str,
    query: Option<&str>,
    bytes: Bytes,
    stored: oneshot::Sender<NewRecording>,
) -> Result<CachedRecording, ApiError> {
    let file_format = match media_type {
        CSV => Some(RecordingFormat::Csv),
        MAT => Some(RecordingFormat::Mat),
        C3D => Some(RecordingFormat::C3d),
        NPY => Some(RecordingFormat::Npy),
        OCTET_STREAM => Some(RecordingFormat::F64le),
        _ => None,
    };
    let recording = if let Some(format) = file_format {
        let (options, extras) = upload_query(query.unwrap_or(""))?;
        // Raw bytes say nothing of their layout: it is stated, so that
        // another layout can be added without guessing.
        if format == RecordingFormat::F64le && options.format.is_none() {
            return Err(ApiError::malformed(
                "format: an application/octet-stream body needs format=f64le (little-endian float64, rows interleaved) and columns=… naming its columns",
            )
            .with_field("format"));
        }
        let mut recording = Recording::from_bytes(&bytes, format, &options)?;
        extras.apply(&mut recording)?;
        recording
    } else {
        let text = utf8(&bytes)?;
        if query.is_some_and(|q| !q.is_empty()) {
            return Err(ApiError::malformed(
                "query parameters are for file bodies (CSV, MAT, C3D, .npy, raw arrays); a JSON recording carries its options in the document",
            )
            .with_field("query"));
        }
        Recording::parse_json_str(text)?
    };
    drop(bytes);
    // The series shared, so that the store is handed the ones the cache
    // keeps rather than copies (16 bytes per sample each).
    let mut recording = recording;
    recording.response = recording.response.into_shared();
    recording.stimulus = recording.stimulus.map(Samples::into_shared);
    let valid = ValidRecording::new(recording)?;
    let checked = frequency_response_checked(&valid, &FrfOptions::default())?;
    if stored.send(new_recording(&valid, &checked)?).is_err() {
        // The request ended (its time budget, or the client went away):
        // nothing is stored, and the rest of the FRF is not needed.
        return Err(ApiError::internal(
            "the request ended before its recording was stored",
        ));
    }
    let frf = checked.finish();
    Ok(CachedRecording::new(valid, Some(frf)))
}

/// What the store keeps of a recording: its signal arrays, the canonical
/// document without them, and its summary from its FRF with default
/// options, `checked`. Only a recording whose FRF checks passed (cycles,
/// odd harmonics, power: the complete check) has a [`CheckedFrf`], so one
/// that cannot be analysed is refused before anything is stored. The
/// posted text itself is not kept: [`stored_recording`] puts the same
/// values back.
pub(super) fn new_recording(
    valid: &ValidRecording,
    checked: &CheckedFrf<'_>,
) -> Result<NewRecording, ApiError> {
    let recording = valid.recording();
    let summary = RecordingSummary::new(recording, &checked.figures());
    // A clone of shared series ([`prepare`]) shares them.
    let mut rest = recording.clone();
    let signals = Signals {
        stimulus: rest.stimulus.take(),
        response: std::mem::take(&mut rest.response),
    };
    let new = NewRecording {
        label: recording.label.clone(),
        condition: recording.condition.clone(),
        summary: serde_json::to_string(&summary)
            .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
        document: serde_json::to_string(&rest)
            .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?,
        signals,
        created_by_token: None,
    };
    Ok(new)
}

pub async fn post_recording(
    State(state): State<AppState>,
    Caller(caller): Caller,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    let media_type = content_type(&headers, &[JSON, CSV, MAT, C3D, NPY, OCTET_STREAM])?;
    let (stored, mut to_store) = oneshot::channel();
    let analysis = state.heavy(move |_| prepare(media_type, query.as_deref(), bytes, stored));
    tokio::pin!(analysis);
    // The write starts once the checks have passed, and the rest of the
    // analysis runs meanwhile: the answer waits for both, and the commit
    // is still the last step before it.
    let (mut new, ended) = tokio::select! {
        biased;
        Ok(new) = &mut to_store => (new, None),
        ended = &mut analysis => match to_store.try_recv() {
            // The analysis may be seen to end before the channel is seen
            // to hold what it sent (tokio's budget can defer a ready
            // receiver).
            Ok(new) => (new, Some(ended)),
            Err(_) => {
                return Err(ended.err().unwrap_or_else(|| {
                    ApiError::internal("the analysis ended without a recording to store")
                }))
            }
        },
    };
    new.created_by_token = caller;
    let insert = state.store.insert_recording(new);
    let (meta, recording) = match ended {
        Some(ended) => (insert.await, ended),
        None => tokio::join!(insert, analysis),
    };
    let meta = meta?;
    // Stored: the cache is an optimisation, so a job that ended without
    // its FRF after the checks passed (its time budget ran out, or a bug)
    // leaves it cold.
    if let Ok(recording) = recording {
        state
            .recordings
            .insert(meta.id.clone(), std::sync::Arc::new(recording));
    }
    Ok(created_response(
        &format!("/v1/recordings/{}", meta.id),
        summary_json(&meta)?,
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    label: Option<String>,
    condition: Option<String>,
    limit: Option<u32>,
    #[serde(default)]
    offset: u64,
}

pub async fn list_recordings(
    State(state): State<AppState>,
    QueryParams(query): QueryParams<ListQuery>,
) -> Result<Response, ApiError> {
    let limit = query.limit.unwrap_or(50);
    if !(1..=MAX_PAGE_LIMIT).contains(&limit) {
        return Err(ApiError::invalid(format!(
            "limit: {limit} is out of range; allowed: 1 to {MAX_PAGE_LIMIT}"
        ))
        .with_field("limit"));
    }
    let page = state
        .store
        .list_recordings(RecordingQuery {
            label: query.label,
            condition: query.condition,
            limit,
            offset: query.offset,
        })
        .await?;
    let summaries = page
        .items
        .iter()
        .map(|meta| raw("recording", &meta.id, &meta.summary))
        .collect::<Result<Vec<_>, ApiError>>()?;
    let items: Vec<SummaryResource<'_>> = page
        .items
        .iter()
        .zip(&summaries)
        .map(|(meta, summary)| SummaryResource::new(meta, summary))
        .collect();
    #[derive(Serialize)]
    struct ListBody<'a> {
        items: Vec<SummaryResource<'a>>,
        total: u64,
        limit: u32,
        offset: u64,
    }
    Ok(json_response(
        StatusCode::OK,
        to_json(&ListBody {
            items,
            total: page.total,
            limit,
            offset: query.offset,
        })?,
    ))
}

/// A stored recording: its summary and the canonical document.
#[derive(Serialize)]
pub(super) struct StoredResource<'a> {
    #[serde(flatten)]
    pub(super) summary: SummaryResource<'a>,
    pub(super) recording: &'a RawValue,
}

pub async fn get_recording(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    let stored = state.store.get_recording(id).await?;
    state
        .heavy(move |_| {
            let meta = stored.meta.clone();
            let summary = raw("recording", &meta.id, &meta.summary)?;
            let recording = stored_recording(stored)?;
            // The recording is written with the shortest text that reads
            // back to each stored f64, so the numbers posted come back with
            // the same bits (the posted text itself is not kept).
            let mut body = to_json(&SummaryResource::new(&meta, &summary))?;
            if body.pop() != Some(b'}') {
                return Err(ApiError::internal("summary did not serialise as an object"));
            }
            body.reserve(24 * (recording.response.len() + 1) * 2);
            body.extend_from_slice(br#","recording":"#);
            serde_json::to_writer(&mut body, &recording)
                .map_err(|e| ApiError::internal(format!("writing JSON: {e}")))?;
            body.push(b'}');
            Ok(json_response(StatusCode::OK, body))
        })
        .await
}

pub async fn delete_recording(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<StatusCode, ApiError> {
    state.recordings.remove(&id);
    state.store.delete_recording(id.clone()).await?;
    // A request that read the recording before the delete may have cached
    // it since; the cache checks existence on every hit anyway.
    state.recordings.remove(&id);
    Ok(StatusCode::NO_CONTENT)
}

/// A stored recording back as a [`Recording`]: its document (small: the
/// signal arrays are not in it) parsed, the stored arrays moved in as they
/// are, without parsing them or checking them again (they were checked
/// before they were stored, and come back bit for bit). It was written by
/// this service, so a failure is the server's (500), not the caller's.
pub fn stored_recording(stored: StoredRecording) -> Result<Recording, ApiError> {
    let id = stored.meta.id;
    let mut recording: Recording = serde_json::from_str(&stored.document)
        .map_err(|e| ApiError::corrupt("recording", &id, e))?;
    if let Some(stimulus) = stored.signals.stimulus {
        recording.stimulus = Some(stimulus);
    }
    // Empty only for a document stored before signals were BLOBs whose
    // response was not an array of numbers: it stayed in the document.
    if !stored.signals.response.is_empty() {
        recording.response = stored.signals.response;
    }
    Ok(recording)
}

/// [`stored_recording`], validated once for analysis ([`ValidRecording`]).
pub fn stored_valid_recording(stored: StoredRecording) -> Result<ValidRecording, ApiError> {
    let id = stored.meta.id.clone();
    ValidRecording::new(stored_recording(stored)?)
        .map_err(|e| ApiError::corrupt("recording", &id, e))
}

/// How to compute an FRF: `binning`, `points_per_decade`, `f_max_hz`.
#[derive(Debug, Default, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrfQuery {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binning: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points_per_decade: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_max_hz: Option<f64>,
    /// `none`, `mean` (default) or `linear` ([`Detrend`]), read by
    /// [`FrfQuery::options`] so that a wrong value names the field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detrend: Option<String>,
}

impl FrfQuery {
    pub fn options(&self) -> Result<FrfOptions, ApiError> {
        let binning = match &self.binning {
            Some(name) => Binning::parse(name, self.points_per_decade)?,
            None if self.points_per_decade.is_some() => {
                Binning::parse("log", self.points_per_decade)?
            }
            None => Binning::default(),
        };
        Ok(FrfOptions {
            binning,
            f_max_hz: self.f_max_hz,
            detrend: match &self.detrend {
                None => Detrend::default(),
                Some(name) => Detrend::parse(name).ok_or_else(|| {
                    ApiError::malformed(format!(
                        "detrend: {name:?} is not allowed; allowed: {}",
                        Detrend::NAMES.join(", ")
                    ))
                    .with_field("detrend")
                })?,
            },
        })
    }
}

/// The FRF document, or with `Accept: text/csv` its long table
/// ([`swayid_core::export::write_frf_table`], as `swayid frf --format csv`).
pub async fn get_frf(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    headers: HeaderMap,
    QueryParams(query): QueryParams<FrfQuery>,
) -> Result<Response, ApiError> {
    let options = query.options()?;
    let csv = wants_csv(&headers);
    let recording = state.recording(id).await?;
    let metrics = std::sync::Arc::clone(&state.metrics);
    state
        .heavy(move |_| {
            let started = std::time::Instant::now();
            let frf = recording.frf(&options)?;
            metrics.observe_frf("recording", started);
            if csv {
                return csv_response(StatusCode::OK, |out| write_frf_table(out, &frf));
            }
            Ok(json_response(StatusCode::OK, to_json(&*frf)?))
        })
        .await
}
