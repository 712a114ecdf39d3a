//! FRF statistics over stored documents, as `swayid compare-frfs` and
//! `swayid frf-distance` compute them from files: `POST /v1/frf-comparisons`
//! (two sets compared by the permutation test) and `POST /v1/frf-distances`
//! (one FRF's Mahalanobis distance to a reference group). Both are
//! stateless: the answer is the CLI's JSON document, and nothing is stored.
//!
//! A member is a recording (`recording_id`, its FRF computed with the
//! request's FRF options), FRF points (`frf_id`, as given) or a group
//! (`group_id`), which stands for each of its member recordings, their FRFs
//! computed with the group's own FRF options: the test is across subjects,
//! so comparing two groups means comparing their members, not two means.
//! The sets' sizes (after groups are expanded) and the test's options are
//! checked before any recording is read or FRF computed; the statistics and
//! their errors are the core's (`swayid_core::app::frf_stats`), an error
//! about one FRF naming the member's field (`a[2].recording_id`).

use super::cache::CachedRecording;
use super::error::ApiError;
use super::extract::{content_type, parse_json, RawBody, JSON};
use super::groups::group_members;
use super::members::{load_points, missing_member, parse_member, MemberRef};
use super::recordings::{json_response, to_json, FrfQuery};
use super::AppState;
use crate::store::StoredGroup;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use serde::Deserialize;
use serde_json::Value;
use std::sync::Arc;
use swayid_core::app::frf_stats::{
    compare_sources, distance_to_reference, FrfSource, FrfStatsRequestError, NamedSource,
};
use swayid_core::frf_points::FrfPoints;
use swayid_core::frf_stats::{
    check_comparison_size, check_reference_size, ComparisonOptions, DEFAULT_ALPHA,
    DEFAULT_PERMUTATIONS,
};
use swayid_core::limits::{check_count, MAX_FRF_SET_MEMBERS};
use swayid_core::spectral::{Frf, FrfOptions};

/// One member as posted: exactly one source.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MemberRequest {
    #[serde(default)]
    recording_id: Option<String>,
    #[serde(default)]
    frf_id: Option<String>,
    #[serde(default)]
    group_id: Option<String>,
}

/// Member `field` (`a[2]`) of a request.
fn member_ref(field: &str, value: Value) -> Result<MemberRef, ApiError> {
    let member: MemberRequest = parse_member(field, value)?;
    MemberRef::one_of(
        field,
        &[
            ("recording_id", &member.recording_id),
            ("frf_id", &member.frf_id),
            ("group_id", &member.group_id),
        ],
    )
}

fn default_permutations() -> usize {
    DEFAULT_PERMUTATIONS
}

fn default_seed() -> u64 {
    1
}

fn default_alpha() -> f64 {
    DEFAULT_ALPHA
}

/// `POST /v1/frf-comparisons`, with the CLI's defaults.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ComparisonRequest {
    a: Vec<Value>,
    b: Vec<Value>,
    #[serde(default = "default_permutations")]
    permutations: usize,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default = "default_alpha")]
    alpha: f64,
    binning: Option<String>,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
    detrend: Option<String>,
}

/// `POST /v1/frf-distances`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DistanceRequest {
    frf: Value,
    reference: Vec<Value>,
    binning: Option<String>,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
    detrend: Option<String>,
}

/// A member with its group's definition read (the first step: enough to
/// count the FRFs it stands for).
struct Counted {
    field: String,
    source: MemberRef,
    group: Option<StoredGroup>,
}

impl Counted {
    fn frfs(&self) -> usize {
        self.group.as_ref().map_or(1, |g| g.recording_ids.len())
    }
}

/// The members `set[k]` of `values`, their number bounded before any is read.
async fn count_set(
    state: &AppState,
    set: &'static str,
    values: Vec<Value>,
) -> Result<Vec<Counted>, ApiError> {
    check_count(set, values.len(), MAX_FRF_SET_MEMBERS)?;
    let mut counted = Vec::with_capacity(values.len());
    for (k, value) in values.into_iter().enumerate() {
        counted.push(count_member(state, format!("{set}[{k}]"), value).await?);
    }
    Ok(counted)
}

async fn count_member(state: &AppState, field: String, value: Value) -> Result<Counted, ApiError> {
    let source = member_ref(&field, value)?;
    let group = match &source {
        MemberRef::Group(id) => Some(
            state
                .store
                .get_group(id.clone())
                .await
                .map_err(|e| missing_member(&field, &source, e.into()))?,
        ),
        _ => None,
    };
    Ok(Counted {
        field,
        source,
        group,
    })
}

/// The FRFs a set stands for, its groups expanded.
fn expanded_len(set: &[Counted]) -> usize {
    set.iter().map(Counted::frfs).sum()
}

/// One FRF compared, read: the request field it came from
/// (`a[1].group_id`), its name (the recording's or the points' id) and
/// what it is.
struct Resolved {
    field: String,
    name: String,
    what: Data,
}

/// A recording with the FRF options of its FRF, or FRF points as given.
enum Data {
    Recording(Arc<CachedRecording>, FrfOptions),
    Points(Box<FrfPoints>),
}

/// The FRFs a set's members stand for, in order, a group's members in its
/// order.
async fn resolve_set(
    state: &AppState,
    set: Vec<Counted>,
    options: &FrfOptions,
) -> Result<Vec<Resolved>, ApiError> {
    let mut resolved = Vec::with_capacity(expanded_len(&set));
    for counted in set {
        let field = format!("{}.{}", counted.field, counted.source.key());
        let missing = |e| missing_member(&counted.field, &counted.source, e);
        match (&counted.source, counted.group) {
            (MemberRef::Group(_), Some(group)) => {
                let (members, group_options) = group_members(state, &group).await?;
                for (id, recording) in group.recording_ids.iter().zip(members) {
                    resolved.push(Resolved {
                        field: field.clone(),
                        name: id.clone(),
                        what: Data::Recording(recording, group_options),
                    });
                }
            }
            (MemberRef::Frf(id), _) => resolved.push(Resolved {
                field,
                name: id.clone(),
                what: Data::Points(Box::new(load_points(state, id).await.map_err(missing)?)),
            }),
            (source, _) => resolved.push(Resolved {
                field,
                name: source.id().to_string(),
                what: Data::Recording(
                    state
                        .recording(source.id().to_string())
                        .await
                        .map_err(missing)?,
                    *options,
                ),
            }),
        }
    }
    Ok(resolved)
}

/// The recordings' FRFs, computed (points need none), in order; an FRF
/// that cannot be computed names its member and the field at fault (the
/// FRF options, the recording's fields), as the core's use case does.
fn analyse(members: &[Resolved]) -> Result<Vec<Option<Arc<Frf>>>, ApiError> {
    members
        .iter()
        .map(|member| match &member.what {
            Data::Recording(recording, options) => {
                recording.frf(options).map(Some).map_err(|error| {
                    ApiError::from_input(&FrfStatsRequestError::Member {
                        field: member.field.clone(),
                        name: member.name.clone(),
                        error: Box::new(error),
                    })
                })
            }
            Data::Points(_) => Ok(None),
        })
        .collect()
}

/// An error about one FRF, named by the request's field of its member.
fn at_member(mut error: ApiError, field: &str) -> ApiError {
    error.field = Some(field.to_string());
    error
}

/// The members as the core takes them.
fn sources<'a>(members: &'a [Resolved], frfs: &'a [Option<Arc<Frf>>]) -> Vec<NamedSource<'a>> {
    members
        .iter()
        .zip(frfs)
        .map(|(member, frf)| NamedSource {
            name: &member.name,
            source: match (&member.what, frf) {
                (_, Some(frf)) => FrfSource::Analysed(frf),
                (Data::Points(points), None) => FrfSource::Points(points),
                // A recording's FRF is always computed by `analyse`.
                (Data::Recording(recording, _), None) => {
                    FrfSource::Recording(recording.valid.recording())
                }
            },
        })
        .collect()
}

/// The core's error, its field (`a[5]`, an FRF of the sets as expanded)
/// named by the request's member (`a[1].group_id`) and, for a group's
/// member, which member it is.
fn from_stats(error: &FrfStatsRequestError, sets: &[(&str, &[Resolved])]) -> ApiError {
    let mut api = ApiError::from_input(error);
    let Some(field) = api.field.clone() else {
        return api;
    };
    for (set, members) in sets {
        let index = if *set == "frf" {
            (field == "frf").then_some(0)
        } else {
            field
                .strip_prefix(set)
                .and_then(|rest| rest.strip_prefix('['))
                .and_then(|rest| rest.strip_suffix(']'))
                .and_then(|k| k.parse::<usize>().ok())
        };
        if let Some(member) = index.and_then(|k| members.get(k)) {
            if member.field.ends_with(".group_id") {
                api.detail = format!(
                    "{field} is recording {:?} of {}: {}",
                    member.name, member.field, api.detail
                );
            }
            return at_member(api, &member.field);
        }
    }
    api
}

pub async fn post_frf_comparison(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let request: ComparisonRequest = parse_json(&bytes)?;
    let options = ComparisonOptions {
        permutations: request.permutations,
        seed: request.seed,
        alpha: request.alpha,
    };
    let frf_options = FrfQuery {
        binning: request.binning,
        points_per_decade: request.points_per_decade,
        f_max_hz: request.f_max_hz,
        detrend: request.detrend,
    }
    .options()?;
    let a = count_set(&state, "a", request.a).await?;
    let b = count_set(&state, "b", request.b).await?;
    // The FRFs the sets stand for, bounded before any recording is read.
    check_comparison_size(expanded_len(&a), expanded_len(&b), &options)
        .map_err(|e| ApiError::from_input(&e))?;
    let a = resolve_set(&state, a, &frf_options).await?;
    let b = resolve_set(&state, b, &frf_options).await?;
    let comparison = state
        .heavy(move |cancel| {
            let (a_frfs, b_frfs) = (analyse(&a)?, analyse(&b)?);
            compare_sources(
                &sources(&a, &a_frfs),
                &sources(&b, &b_frfs),
                &FrfOptions::default(),
                &options,
                cancel,
            )
            .map_err(|e| from_stats(&e, &[("a", &a), ("b", &b)]))
        })
        .await?;
    Ok(json_response(StatusCode::OK, to_json(&comparison)?))
}

pub async fn post_frf_distance(
    State(state): State<AppState>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let request: DistanceRequest = parse_json(&bytes)?;
    let frf_options = FrfQuery {
        binning: request.binning,
        points_per_decade: request.points_per_decade,
        f_max_hz: request.f_max_hz,
        detrend: request.detrend,
    }
    .options()?;
    let source = member_ref("frf", request.frf)?;
    if let MemberRef::Group(_) = source {
        return Err(ApiError::invalid(
            "frf.group_id: a group is several FRFs; the FRF measured against the reference is one recording_id or frf_id",
        )
        .with_field("frf.group_id"));
    }
    let frf = Counted {
        field: "frf".into(),
        source,
        group: None,
    };
    let reference = count_set(&state, "reference", request.reference).await?;
    check_reference_size(expanded_len(&reference)).map_err(|e| ApiError::from_input(&e))?;
    let frf = resolve_set(&state, vec![frf], &frf_options).await?;
    let reference = resolve_set(&state, reference, &frf_options).await?;
    let distance = state
        .heavy(move |_| {
            let (frf_frfs, reference_frfs) = (analyse(&frf)?, analyse(&reference)?);
            let frf_sources = sources(&frf, &frf_frfs);
            let Some(measured) = frf_sources.first() else {
                return Err(ApiError::internal("the FRF measured was not read"));
            };
            distance_to_reference(
                measured,
                &sources(&reference, &reference_frfs),
                &FrfOptions::default(),
            )
            .map_err(|e| from_stats(&e, &[("frf", &frf), ("reference", &reference)]))
        })
        .await?;
    Ok(json_response(StatusCode::OK, to_json(&distance)?))
}
