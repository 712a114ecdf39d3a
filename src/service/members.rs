//! The members of a request over several stored documents (a joint fit's
//! conditions, the sets of an FRF comparison): each names exactly one
//! stored source, a recording (`recording_id`), FRF points (`frf_id`) or a
//! group (`group_id`), read here once for every handler that takes them.
//!
//! An unknown id is the request body's fault, so it is a 422 naming the
//! member's field (`members[2].recording_id`), not a 404: a 404 is for the
//! resource in the URL (as for a group's `recording_ids`).

use super::cache::CachedRecording;
use super::error::ApiError;
use super::extract::from_value;
use super::frfs::stored_points;
use super::groups::{load_group, LoadedGroup};
use super::AppState;
use axum::http::StatusCode;
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::sync::Arc;
use swayid_core::frf_points::FrfPoints;

/// Which stored document a member is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum MemberRef {
    Recording(String),
    Frf(String),
    Group(String),
}

impl MemberRef {
    /// The one source among `ids` (key, value) that is given; `field` is
    /// the member's (`members[2]`).
    pub(super) fn one_of(field: &str, ids: &[(&str, &Option<String>)]) -> Result<Self, ApiError> {
        let given: Vec<(&str, &String)> = ids
            .iter()
            .filter_map(|(key, id)| id.as_ref().map(|id| (*key, id)))
            .collect();
        match given.as_slice() {
            [(key, id)] => Ok(MemberRef::from_key(key, id.to_string())),
            _ => {
                let keys: Vec<&str> = ids.iter().map(|(key, _)| *key).collect();
                Err(
                    ApiError::invalid(format!("{field}: give exactly one of {}", keys.join(", ")))
                        .with_field(field.to_string()),
                )
            }
        }
    }

    fn from_key(key: &str, id: String) -> Self {
        match key {
            "frf_id" => MemberRef::Frf(id),
            "group_id" => MemberRef::Group(id),
            _ => MemberRef::Recording(id),
        }
    }

    /// The request's key of this source.
    pub(super) fn key(&self) -> &'static str {
        match self {
            MemberRef::Recording(_) => "recording_id",
            MemberRef::Frf(_) => "frf_id",
            MemberRef::Group(_) => "group_id",
        }
    }

    pub(super) fn id(&self) -> &str {
        match self {
            MemberRef::Recording(id) | MemberRef::Frf(id) | MemberRef::Group(id) => id,
        }
    }
}

/// Member `field` (`members[2]`) of a request, deserialised; its errors name
/// the member's own fields (`members[2].condition`).
pub(super) fn parse_member<T: DeserializeOwned>(field: &str, value: Value) -> Result<T, ApiError> {
    from_value(value).map_err(|e| match &e.field {
        Some(inner) => ApiError::invalid(format!("{field}.{}", e.detail))
            .with_field(format!("{field}.{inner}")),
        None => ApiError::invalid(format!("{field}: {}", e.detail)).with_field(field.to_string()),
    })
}

/// A loaded member of a joint fit.
pub(super) enum Loaded {
    Recording(Arc<CachedRecording>),
    Group(Box<LoadedGroup>),
}

/// A "not found" of member `field`'s `source` as the body's fault: 422
/// naming `{field}.recording_id` (or `frf_id`, `group_id`); other errors
/// pass.
pub(super) fn missing_member(field: &str, source: &MemberRef, error: ApiError) -> ApiError {
    if error.status != StatusCode::NOT_FOUND {
        return error;
    }
    let what = match source {
        MemberRef::Recording(_) => "recording",
        MemberRef::Frf(_) => "frf",
        MemberRef::Group(_) => "group",
    };
    let field = format!("{field}.{}", source.key());
    ApiError::invalid(format!("{field}: {what} {:?} does not exist", source.id())).with_field(field)
}

/// Member `field`'s document as a joint fit takes it (a group with its
/// averaged FRF).
pub(super) async fn load_member(
    state: &AppState,
    field: &str,
    source: &MemberRef,
) -> Result<Loaded, ApiError> {
    let missing = |e: ApiError| missing_member(field, source, e);
    Ok(match source {
        MemberRef::Recording(id) => {
            Loaded::Recording(state.recording(id.clone()).await.map_err(missing)?)
        }
        // A joint fit takes no FRF points yet (its members name none).
        MemberRef::Frf(_) => {
            return Err(ApiError::invalid(format!(
                "{field}.frf_id: FRF points are not taken here; give a recording_id or group_id"
            ))
            .with_field(format!("{field}.frf_id")))
        }
        MemberRef::Group(id) => Loaded::Group(Box::new(
            load_group(state, id.clone()).await.map_err(missing)?,
        )),
    })
}

/// Stored FRF points, read (off the executor).
pub(super) async fn load_points(state: &AppState, id: &str) -> Result<FrfPoints, ApiError> {
    let stored = state.store.get_frf(id.to_string()).await?;
    state.heavy(move |_| stored_points(&stored)).await
}
