//! Persistence for the HTTP service: recordings, groups, FRF points, fits and joint fits behind one small
//! interface, so that handlers never see a database and another backend (e.g.
//! PostgreSQL for multi-instance deployments) is one new implementation of
//! [`Store`].
//!
//! The store is deliberately ignorant of the science: recordings, group
//! definitions and fits are kept as the canonical JSON text the service produced (exact, since
//! serde_json writes every f64 so that it reads back to the same bits) plus the
//! few columns that lists filter and sort on. A recording's two signal arrays,
//! which are nearly all of its size, are kept once as little-endian float64
//! BLOBs beside the rest of its document ([`Signals`]): storing and reading
//! them back copies bytes instead of writing and parsing decimal text, and
//! every value comes back with the same bits.

use std::borrow::Cow;
use std::future::Future;
use std::pin::Pin;
use swayid_core::recording::Samples;

pub mod fit_model;
pub mod migrations;
pub mod postgres;
pub mod sqlite;
mod sqlite_checkpoint;
mod sqlite_writer;

pub use postgres::PgStore;
pub use sqlite::SqliteStore;

/// The swayid version written next to every fit, so a stored result can be
/// traced to the code that produced it.
pub const SWAYID_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Largest page a list returns (the bound is the core's, shared with every shell).
pub use swayid_core::limits::MAX_PAGE_LIMIT;

/// What every store operation returns: a future, so that async backends
/// (sqlx) and blocking ones (rusqlite on a worker thread) share one interface.
pub type StoreFuture<'a, T> = Pin<Box<dyn Future<Output = Result<T, StoreError>> + Send + 'a>>;

/// Everything a store can report. `NotFound` is the caller's mistake; the rest
/// are the server's.
#[derive(Debug, Clone, thiserror::Error)]
pub enum StoreError {
    #[error("{entity} {id:?} does not exist")]
    NotFound { entity: &'static str, id: String },
    #[error("database: {0}")]
    Database(String),
    #[error(
        "database schema version {found} is newer than this swayid ({supported}); upgrade swayid"
    )]
    SchemaTooNew { found: i64, supported: i64 },
    #[error("stored {entity} {id:?} is unreadable: {reason}")]
    Corrupt {
        entity: &'static str,
        id: String,
        reason: String,
    },
    #[error("{entity} {id:?} belongs to {by_entity} {by:?}; delete {by_entity} {by:?} first")]
    InUse {
        entity: &'static str,
        id: String,
        by_entity: &'static str,
        by: Vec<String>,
    },
    /// The store is out of space (the disk or filesystem is full); nothing
    /// of the write was kept.
    #[error("the database is out of space; nothing was stored: {0}")]
    Full(String),
    /// The store cannot take the write now (locked by another process for
    /// longer than the busy timeout, read-only, an I/O error); nothing of the
    /// write was kept.
    #[error("the database cannot take writes now; nothing was stored: {0}")]
    Unavailable(String),
    #[error("store worker failed: {0}")]
    Worker(String),
}

/// A recording about to be stored. `document` is the canonical recording
/// JSON without its signal arrays (`stimulus` left out, `response` empty),
/// `signals` the arrays, `summary` a JSON object describing it (samples,
/// cycles, duration).
#[derive(Debug, Clone)]
pub struct NewRecording {
    pub label: Option<String>,
    /// The id of the access token the request carried (never its secret),
    /// kept for audit; `None` when the service runs without tokens.
    pub created_by_token: Option<String>,
    pub condition: Option<String>,
    pub summary: String,
    pub document: String,
    pub signals: Signals,
}

/// A recording's signal arrays, stored as little-endian float64 BLOBs
/// ([`f64_bytes`]), so they read back bit for bit without parsing text.
/// Held as [`Samples`], so that the service can hand the store the series
/// its cache keeps (shared, [`Samples::into_shared`]) without a copy.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Signals {
    /// The recorded support-surface angle, if one was recorded.
    pub stimulus: Option<Samples>,
    /// The body-sway angle.
    pub response: Samples,
}

/// The BLOB form of a signal: each value's 8 bytes, little-endian. On a
/// little-endian machine that is the values' own memory, lent without a
/// copy (the database copies it into its pages anyway).
pub fn f64_bytes(values: &[f64]) -> Cow<'_, [u8]> {
    if cfg!(target_endian = "little") {
        return Cow::Borrowed(bytemuck::cast_slice(values));
    }
    let mut bytes = Vec::with_capacity(values.len() * 8);
    for value in values {
        bytes.extend_from_slice(&value.to_le_bytes());
    }
    Cow::Owned(bytes)
}

/// A signal from its BLOB form; `Corrupt` when the length is not a whole
/// number of values.
pub fn f64_values(
    bytes: &[u8],
    entity: &'static str,
    id: &str,
    column: &str,
) -> Result<Samples, StoreError> {
    if bytes.len() % 8 != 0 {
        return Err(StoreError::Corrupt {
            entity,
            id: id.to_string(),
            reason: format!(
                "{column} holds {} bytes, not a whole number of 8-byte float64 values",
                bytes.len()
            ),
        });
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|chunk| {
            let mut value = [0u8; 8];
            value.copy_from_slice(chunk);
            f64::from_le_bytes(value)
        })
        .collect())
}

/// The indexed part of a stored recording: what lists return.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingMeta {
    pub id: String,
    /// RFC 3339 UTC timestamp with millisecond precision.
    pub created_at: String,
    pub label: Option<String>,
    pub condition: Option<String>,
    /// JSON object, as given at insert.
    pub summary: String,
    /// The id of the access token that stored it, if any.
    pub created_by_token: Option<String>,
}

/// A stored recording with its full document.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredRecording {
    pub meta: RecordingMeta,
    /// The recording JSON without its signal arrays, as inserted (a
    /// recording stored before signals were BLOBs: its JSON object with the
    /// number arrays `stimulus` and `response` taken out, keys in sorted order).
    pub document: String,
    /// The signal arrays, bit for bit as inserted.
    pub signals: Signals,
}

/// Which recordings a list returns: exact-match filters, newest first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingQuery {
    pub label: Option<String>,
    pub condition: Option<String>,
    /// At most this many items (clamped to 1..=[`MAX_PAGE_LIMIT`]).
    pub limit: u32,
    /// Skip this many matching items.
    pub offset: u64,
}

impl Default for RecordingQuery {
    fn default() -> Self {
        RecordingQuery {
            label: None,
            condition: None,
            limit: 50,
            offset: 0,
        }
    }
}

/// One page of a list, with the number of matches over all pages.
#[derive(Debug, Clone, PartialEq)]
pub struct Page<T> {
    pub items: Vec<T>,
    pub total: u64,
}

/// What a fit was fitted to: one recording's FRF, a group's averaged FRF
/// or FRF points given directly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FitTarget {
    Recording(String),
    Group(String),
    Frf(String),
}

/// FRF points about to be stored: the canonical points document (JSON) and
/// a JSON object summarising them.
#[derive(Debug, Clone)]
pub struct NewFrf {
    pub label: Option<String>,
    pub summary: String,
    pub document: String,
}

/// The indexed part of stored FRF points.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfMeta {
    pub id: String,
    /// RFC 3339 UTC timestamp with millisecond precision.
    pub created_at: String,
    pub label: Option<String>,
    /// JSON object, as given at insert.
    pub summary: String,
}

/// Stored FRF points with their document, byte for byte as inserted.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredFrf {
    pub meta: FrfMeta,
    pub document: String,
}

/// A group about to be stored: its definition. The averaged FRF is not
/// stored; it is computed from the members (which cannot be deleted while
/// the group exists), as a recording's FRF is computed from the recording.
#[derive(Debug, Clone)]
pub struct NewGroup {
    pub label: String,
    /// Member recordings, in the order given; each exists, none twice.
    pub recording_ids: Vec<String>,
    /// The request that defined it (JSON).
    pub request: String,
    /// The id of the access token that stored it, if any.
    pub created_by_token: Option<String>,
}

/// A stored group.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredGroup {
    pub id: String,
    pub created_at: String,
    pub label: String,
    pub recording_ids: Vec<String>,
    pub request: String,
    pub created_by_token: Option<String>,
}

/// A fit about to be stored: the request that asked for it (JSON) and the fit
/// report (JSON).
#[derive(Debug, Clone)]
pub struct NewFit {
    pub target: FitTarget,
    pub model: String,
    pub request: String,
    /// The fit report's JSON; with [`NewFit::frf_model`] its `frf_model`
    /// array is empty and the points are there instead.
    pub report: String,
    /// The report's model FRF already apart from its text, as
    /// [`fit_model::model_values`] gives it (the caller had the points and
    /// wrote the rest without them: `fit_model.rs`); `None` when the text
    /// holds them, and the store takes them out itself.
    pub frf_model: Option<Vec<f64>>,
    /// The id of the access token that stored it, if any.
    pub created_by_token: Option<String>,
}

/// A stored fit.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredFit {
    pub id: String,
    pub target: FitTarget,
    pub created_at: String,
    pub model: String,
    /// [`SWAYID_VERSION`] of the server that computed it.
    pub swayid_version: String,
    pub request: String,
    pub report: String,
    pub created_by_token: Option<String>,
}

/// An access token about to be stored: its public id, what it may do and
/// the salted hash of its secret (the secret itself is never stored; see
/// `crate::auth`). The store keeps these as opaque text.
#[derive(Debug, Clone)]
pub struct NewToken {
    pub id: String,
    pub label: Option<String>,
    /// `read`, `write` or `admin`.
    pub scope: String,
    /// Hex of the per-token salt.
    pub salt: String,
    /// Hex of HMAC-SHA-256(salt, secret).
    pub hash: String,
}

/// A stored access token (without its secret, which is not kept).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredToken {
    pub id: String,
    pub created_at: String,
    pub label: Option<String>,
    pub scope: String,
    pub salt: String,
    pub hash: String,
    /// When it was revoked (RFC 3339 UTC); a revoked token authorises
    /// nothing.
    pub revoked_at: Option<String>,
}

/// A joint fit about to be stored: its members (condition, and the
/// recording or group it is; each exists), the request (JSON) and the joint
/// fit report (JSON).
#[derive(Debug, Clone)]
pub struct NewJointFit {
    pub members: Vec<(String, FitTarget)>,
    pub model: String,
    pub request: String,
    pub report: String,
}

/// A stored joint fit.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredJointFit {
    pub id: String,
    pub created_at: String,
    /// (condition, recording or group), in the order given.
    pub members: Vec<(String, FitTarget)>,
    pub model: String,
    pub swayid_version: String,
    pub request: String,
    pub report: String,
}

/// Recordings, groups, FRF points, fits and joint fits. Every write is atomic and durable once its future
/// resolves with `Ok`: an acknowledged write survives a crash of the process,
/// and a write that fails (`Full`, `Unavailable`, …) left nothing behind.
pub trait Store: Send + Sync + 'static {
    /// Whether the store takes writes now (readiness): `Full` or
    /// `Unavailable` when it does not.
    fn check_writable(&self) -> StoreFuture<'_, ()>;
    /// Whether a recording exists, read from the store itself (never from a
    /// cache), so that callers holding a parsed copy can check it is still
    /// there.
    fn recording_exists(&self, id: String) -> StoreFuture<'_, bool>;
    /// Stores a recording under a new id.
    fn insert_recording(&self, new: NewRecording) -> StoreFuture<'_, RecordingMeta>;
    fn get_recording(&self, id: String) -> StoreFuture<'_, StoredRecording>;
    fn list_recordings(&self, query: RecordingQuery) -> StoreFuture<'_, Page<RecordingMeta>>;
    /// Deletes a recording and its fits; `InUse` (nothing deleted) while a
    /// group has it as a member.
    fn delete_recording(&self, id: String) -> StoreFuture<'_, ()>;
    /// Stores a group under a new id (NotFound naming the first member that
    /// is not there).
    fn insert_group(&self, new: NewGroup) -> StoreFuture<'_, StoredGroup>;
    fn get_group(&self, id: String) -> StoreFuture<'_, StoredGroup>;
    /// Deletes a group and its fits (its recordings stay).
    fn delete_group(&self, id: String) -> StoreFuture<'_, ()>;
    /// Stores FRF points under a new id.
    fn insert_frf(&self, new: NewFrf) -> StoreFuture<'_, FrfMeta>;
    fn get_frf(&self, id: String) -> StoreFuture<'_, StoredFrf>;
    /// Deletes FRF points and their fits.
    fn delete_frf(&self, id: String) -> StoreFuture<'_, ()>;
    /// Stores a fit of an existing recording, group or FRF under a new id
    /// (NotFound if the target is not there). The stored fit it answers
    /// with holds the report as given (without its model FRF when that
    /// came apart); reading the fit back gives it whole.
    fn insert_fit(&self, new: NewFit) -> StoreFuture<'_, StoredFit>;
    fn get_fit(&self, id: String) -> StoreFuture<'_, StoredFit>;
    /// The fits of a recording, group or FRF, oldest first (NotFound if the
    /// target is not there).
    fn list_fits(&self, target: FitTarget) -> StoreFuture<'_, Vec<StoredFit>>;
    /// Stores an access token under its given id.
    fn insert_token(&self, new: NewToken) -> StoreFuture<'_, StoredToken>;
    /// One token, revoked or not (NotFound if it never existed).
    fn get_token(&self, id: String) -> StoreFuture<'_, StoredToken>;
    /// Every token, oldest first, revoked ones included.
    fn list_tokens(&self) -> StoreFuture<'_, Vec<StoredToken>>;
    /// Marks a token revoked from now on (NotFound if it does not exist;
    /// revoking it again keeps the first time).
    fn revoke_token(&self, id: String) -> StoreFuture<'_, StoredToken>;
    /// The space the database takes, in bytes (for the service's metrics).
    fn size_bytes(&self) -> StoreFuture<'_, u64>;
    /// Stores a joint fit under a new id (NotFound naming the first member
    /// that is not there). A joint fit goes with any of its members: deleting
    /// a member recording or group deletes the joint fits it is in, as it
    /// deletes its own fits.
    fn insert_joint_fit(&self, new: NewJointFit) -> StoreFuture<'_, StoredJointFit>;
    fn get_joint_fit(&self, id: String) -> StoreFuture<'_, StoredJointFit>;
}
