//! The embedded default [`Store`]: one SQLite file in WAL mode.
//!
//! WAL lets readers run while a write commits; SQLite allows one writer at a
//! time anyway, so writes go to a single connection owned by one writer
//! thread (`sqlite_writer.rs`) instead of contending for the file lock, and
//! reads through a few connections of their own on tokio's blocking pool,
//! never on the async executor. `synchronous=FULL` makes every commit
//! durable before it is acknowledged (the WAL is fsynced at commit), so
//! neither a killed process nor a power loss drops an acknowledged write.
//! The writer commits the writes waiting at once in one transaction, each in
//! a savepoint of its own (group commit: one fsync for the batch, answers
//! after it). Every commit is checked: a write the disk could not take
//! (`SQLITE_FULL`) is [`StoreError::Full`], one the database could not take
//! now (locked, read-only, I/O error, the writer's queue full) is
//! [`StoreError::Unavailable`], and in both cases nothing was kept.
//!
//! The WAL stays bounded by a limit ([`DEFAULT_WAL_LIMIT_BYTES`], or the one
//! given to [`SqliteStore::open_with_wal_limit`]): a checkpointer thread
//! copies it into the database file whenever half the limit has been stored
//! since its last pass, beside the writes rather than inside a commit as
//! SQLite's automatic checkpoint would (`sqlite_checkpoint.rs`), and once
//! the file is larger than the limit after a write (a checkpoint cannot
//! rewind while readers hold old snapshots, and SQLite never shrinks the
//! file by itself) the writer checkpoints with `TRUNCATE`. The WAL file is
//! then at most the limit plus the largest single write.

use super::fit_model::{join_report, split_report, stored_report};
use super::migrations::{self, split_document, MIGRATIONS};
use super::sqlite_checkpoint::{checkpoint, CheckpointMode, Checkpointer};
pub use super::sqlite_writer::WriteLimits;
use super::sqlite_writer::{Answered, BatchDone, Writer};
use super::{
    f64_bytes, f64_values, FitTarget, FrfMeta, NewFit, NewFrf, NewGroup, NewJointFit, NewRecording,
    NewToken, Page, RecordingMeta, RecordingQuery, Signals, Store, StoreError, StoreFuture,
    StoredFit, StoredFrf, StoredGroup, StoredJointFit, StoredRecording, StoredToken,
    MAX_PAGE_LIMIT, SWAYID_VERSION,
};
use rusqlite::{params, Connection, ErrorCode, OpenFlags, OptionalExtension, TransactionBehavior};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// Deletes the joint fits having `column` (`recording_id` or `group_id`)
/// = `id` among their members, before that member itself is deleted.
fn delete_joint_fits_of(conn: &Connection, column: &str, id: &str) -> Result<(), StoreError> {
    conn.execute(
        &format!(
            "DELETE FROM joint_fits WHERE id IN
             (SELECT joint_fit_id FROM joint_fit_members WHERE {column} = ?1)"
        ),
        [id],
    )?;
    Ok(())
}

/// Read connections kept open; reads beyond this many at once wait.
const READERS: usize = 4;

/// How long a statement waits for a lock held by another process on the
/// same file before failing.
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);

/// WAL file size above which the writer checkpoints with `TRUNCATE` after a
/// write (32 MiB); also SQLite's `journal_size_limit`. Recordings are
/// megabytes each: checkpointing after every ~4 MB of WAL (SQLite's default
/// 1000 pages) would copy and fsync the database file inside nearly every
/// insert; this amortises it over several.
pub const DEFAULT_WAL_LIMIT_BYTES: u64 = 32 * 1024 * 1024;

/// The writer connection's page cache, in KiB (SQLite's default is 2 MiB
/// per connection): room for a 2-minute 1 kHz recording's two signals
/// (3.84 MB) and the rest of its batch, so that the pages its zero BLOBs
/// were written to are still in memory when [`fill_blob`] writes the
/// signals into them. With the default, the first signal's pages have been
/// spilled to the WAL by then and are read back from it and written again.
/// A fixed cost of the store, not of each upload: pages are reused.
const WRITER_CACHE_KIB: i64 = 16 * 1024;

/// SQLite's page size (the default), in bytes.
const PAGE_BYTES: u64 = 4096;

/// Millisecond RFC 3339 UTC time, computed by SQLite so that the store needs
/// no clock of its own.
const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

/// A SQLite-backed store; cheap to clone (all clones share the connections).
#[derive(Clone)]
pub struct SqliteStore {
    inner: Arc<Inner>,
}

struct Inner {
    path: PathBuf,
    /// Declared before the checkpointer: dropped first, it commits what is
    /// queued before the checkpointer stops.
    writer: Writer,
    checkpointer: Arc<Checkpointer>,
    readers: Vec<Mutex<Connection>>,
    next_reader: AtomicUsize,
    /// The last write failed for want of space or access; readiness probes
    /// with a real write until one succeeds.
    write_failed: Arc<AtomicBool>,
}

impl From<rusqlite::Error> for StoreError {
    fn from(error: rusqlite::Error) -> Self {
        match error.sqlite_error_code() {
            Some(ErrorCode::DiskFull) => StoreError::Full(error.to_string()),
            Some(
                ErrorCode::DatabaseBusy
                | ErrorCode::DatabaseLocked
                | ErrorCode::ReadOnly
                | ErrorCode::SystemIoFailure
                | ErrorCode::CannotOpen
                | ErrorCode::PermissionDenied,
            ) => StoreError::Unavailable(error.to_string()),
            _ => StoreError::Database(error.to_string()),
        }
    }
}

/// Whether another connection held the lock (opening retries then).
fn is_busy(error: &rusqlite::Error) -> bool {
    matches!(
        error.sqlite_error_code(),
        Some(ErrorCode::DatabaseBusy | ErrorCode::DatabaseLocked)
    )
}

impl SqliteStore {
    /// Opens the database at `path`, creating the file if it is missing and
    /// applying any pending schema migrations. Blocking: call it before the
    /// server starts or from a blocking thread.
    ///
    /// Several processes may open a fresh file at once: switching it to WAL
    /// and migrating need the file's exclusive or write lock, and SQLite
    /// answers "database is locked" for some of those without waiting, so
    /// opening retries for up to the busy timeout.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, StoreError> {
        Self::open_with_wal_limit(path, DEFAULT_WAL_LIMIT_BYTES)
    }

    /// [`SqliteStore::open`] with the WAL bounded by `wal_limit_bytes`
    /// (at least one page).
    pub fn open_with_wal_limit(
        path: impl AsRef<Path>,
        wal_limit_bytes: u64,
    ) -> Result<Self, StoreError> {
        Self::open_with_limits(path, wal_limit_bytes, WriteLimits::default())
    }

    /// [`SqliteStore::open_with_wal_limit`] with the writer's queue and
    /// batches bounded by `limits`.
    pub fn open_with_limits(
        path: impl AsRef<Path>,
        wal_limit_bytes: u64,
        limits: WriteLimits,
    ) -> Result<Self, StoreError> {
        let wal_limit_bytes = wal_limit_bytes.max(PAGE_BYTES);
        let path = path.as_ref().to_path_buf();
        let started = std::time::Instant::now();
        let writer = loop {
            match open_writer(&path, wal_limit_bytes) {
                Ok(writer) => break writer,
                Err(OpenFailure::Busy(e)) if started.elapsed() < BUSY_TIMEOUT => {
                    tracing::debug!(error = %e, "database busy while opening; retrying");
                    std::thread::sleep(Duration::from_millis(20));
                }
                Err(OpenFailure::Busy(e)) => return Err(e.into()),
                Err(OpenFailure::Store(e)) => return Err(e),
            }
        };
        // The bulk of each checkpoint runs on its own thread
        // (`sqlite_checkpoint.rs`), never inside a commit.
        writer.pragma_update(None, "wal_autocheckpoint", 0)?;
        let readers = (0..READERS)
            .map(|_| connect(&path, wal_limit_bytes).map(Mutex::new))
            .collect::<Result<Vec<_>, _>>()?;
        let checkpointer = Arc::new(Checkpointer::start(
            connect(&path, wal_limit_bytes)?,
            wal_limit_bytes / 2,
        )?);
        let write_failed = Arc::new(AtomicBool::new(false));
        let after_batch = {
            let write_failed = Arc::clone(&write_failed);
            let checkpointer = Arc::clone(&checkpointer);
            let wal = wal_file(&path);
            Box::new(move |conn: &Connection, batch: &BatchDone<'_>| {
                // Readiness follows the last answer, as if the writes had
                // been committed one by one.
                for answer in batch.answers {
                    match answer {
                        Answered::Stored => write_failed.store(false, Ordering::Relaxed),
                        Answered::Refused => write_failed.store(true, Ordering::Relaxed),
                        Answered::Failed => {}
                    }
                }
                if batch.committed {
                    checkpointer.stored(batch.bytes as u64);
                    if checkpointer.pass_finished() {
                        checkpoint(conn, CheckpointMode::Passive);
                    }
                    bound_wal(conn, &wal, wal_limit_bytes);
                }
            })
        };
        let writer = Writer::start(writer, limits, after_batch)?;
        Ok(SqliteStore {
            inner: Arc::new(Inner {
                path,
                writer,
                checkpointer,
                readers,
                next_reader: AtomicUsize::new(0),
                write_failed,
            }),
        })
    }

    /// Write batches the writer has committed or tried to commit since the
    /// store was opened: each is one transaction (one fsync) holding every
    /// write that was waiting when it began.
    pub fn write_batches(&self) -> u64 {
        self.inner.writer.batches()
    }

    /// WAL checkpoint passes the checkpointer thread has run since the
    /// store was opened (at most one per half WAL limit of bytes stored:
    /// what is stored while a pass runs counts towards the next).
    pub fn checkpoints(&self) -> u64 {
        self.inner.checkpointer.checkpoints()
    }

    /// The WAL file (`<db>-wal`).
    pub fn wal_path(&self) -> PathBuf {
        wal_file(&self.inner.path)
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.inner.path
    }

    /// The schema version of the open database.
    pub fn schema_version(&self) -> Result<i64, StoreError> {
        let conn = self.inner.reader();
        Ok(conn.query_row("PRAGMA user_version", [], |r| r.get(0))?)
    }

    fn run<T, F>(&self, work: F) -> StoreFuture<'static, T>
    where
        T: Send + 'static,
        F: FnOnce(&Inner) -> Result<T, StoreError> + Send + 'static,
    {
        let inner = Arc::clone(&self.inner);
        Box::pin(async move {
            tokio::task::spawn_blocking(move || work(&inner))
                .await
                .map_err(|e| StoreError::Worker(e.to_string()))?
        })
    }

    /// Queues a write of about `bytes` (what it stores) for the writer,
    /// which runs it inside its own savepoint of the next batch's
    /// transaction; resolves once that transaction has committed.
    fn write<T, F>(&self, bytes: usize, work: F) -> StoreFuture<'static, T>
    where
        T: Send + 'static,
        F: FnOnce(&Connection) -> Result<T, StoreError> + Send + 'static,
    {
        self.inner.writer.submit(bytes, work)
    }
}

/// SQLite's write-ahead log beside the database file.
fn wal_file(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push("-wal");
    PathBuf::from(name)
}

/// Why one attempt at opening failed.
enum OpenFailure {
    Busy(rusqlite::Error),
    Store(StoreError),
}

impl From<rusqlite::Error> for OpenFailure {
    fn from(error: rusqlite::Error) -> Self {
        if is_busy(&error) {
            OpenFailure::Busy(error)
        } else {
            OpenFailure::Store(error.into())
        }
    }
}

/// The writer connection, in WAL mode and migrated.
fn open_writer(path: &Path, wal_limit_bytes: u64) -> Result<Connection, OpenFailure> {
    let mut writer = connect(path, wal_limit_bytes).map_err(OpenFailure::Store)?;
    let mode: String = writer.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
    if !mode.eq_ignore_ascii_case("wal") {
        return Err(OpenFailure::Store(StoreError::Database(format!(
            "{}: could not switch to WAL journal mode (got {mode:?})",
            path.display()
        ))));
    }
    migrate(&mut writer)?;
    writer.pragma_update(None, "cache_size", -WRITER_CACHE_KIB)?;
    Ok(writer)
}

/// Checkpoints with `TRUNCATE` once the WAL file is above the limit. Best
/// effort: a checkpoint that cannot finish now (readers on old snapshots, a
/// full disk) is retried after the next batch.
fn bound_wal(conn: &Connection, wal: &Path, wal_limit_bytes: u64) {
    let size = std::fs::metadata(wal).map(|m| m.len()).unwrap_or(0);
    if size <= wal_limit_bytes {
        return;
    }
    checkpoint(conn, CheckpointMode::Truncate);
}

impl Inner {
    fn reader(&self) -> MutexGuard<'_, Connection> {
        let start = self.next_reader.fetch_add(1, Ordering::Relaxed);
        for k in 0..self.readers.len() {
            if let Ok(conn) = self.readers[(start + k) % self.readers.len()].try_lock() {
                return conn;
            }
        }
        self.readers[start % self.readers.len()]
            .lock()
            .unwrap_or_else(|p| p.into_inner())
    }
}

fn connect(path: &Path, wal_limit_bytes: u64) -> Result<Connection, StoreError> {
    let flags = OpenFlags::SQLITE_OPEN_READ_WRITE
        | OpenFlags::SQLITE_OPEN_CREATE
        | OpenFlags::SQLITE_OPEN_NO_MUTEX;
    let conn = Connection::open_with_flags(path, flags)
        .map_err(|e| StoreError::Database(format!("{}: {e}", path.display())))?;
    conn.busy_timeout(BUSY_TIMEOUT)?;
    conn.pragma_update(None, "synchronous", "FULL")?;
    conn.pragma_update(None, "foreign_keys", "ON")?;
    let limit = i64::try_from(wal_limit_bytes).unwrap_or(i64::MAX);
    let autocheckpoint_pages = i64::try_from(wal_limit_bytes / 2 / PAGE_BYTES)
        .unwrap_or(i64::MAX)
        .max(1);
    conn.pragma_update(None, "wal_autocheckpoint", autocheckpoint_pages)?;
    conn.pragma_update(None, "journal_size_limit", limit)?;
    Ok(conn)
}

fn migrate(conn: &mut Connection) -> Result<(), OpenFailure> {
    // IMMEDIATE takes the write lock first, so two servers starting on the
    // same file cannot both apply a migration.
    let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
    let found: i64 = tx.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    let supported = migrations::latest_version();
    if found > supported {
        return Err(OpenFailure::Store(StoreError::SchemaTooNew {
            found,
            supported,
        }));
    }
    for (index, migration) in MIGRATIONS.iter().enumerate().skip(found.max(0) as usize) {
        tracing::info!(
            version = index + 1,
            what = migration.what,
            "migrating the database"
        );
        tx.execute_batch(migration.sqlite)?;
        if migration.split_signals {
            split_signals(&tx).map_err(OpenFailure::Store)?;
        }
        if migration.compact_fit_models {
            compact_fit_models(&tx).map_err(OpenFailure::Store)?;
        }
        tx.pragma_update(None, "user_version", index as i64 + 1)?;
    }
    tx.commit()?;
    Ok(())
}

/// The `seq` of every row of `table`, oldest first, for the migrations that
/// rewrite rows one at a time.
fn seqs(tx: &rusqlite::Transaction<'_>, table: &str) -> Result<Vec<i64>, StoreError> {
    let mut statement = tx.prepare(&format!("SELECT seq FROM {table} ORDER BY seq"))?;
    let rows = statement.query_map([], |r| r.get::<_, i64>(0))?;
    Ok(rows.collect::<Result<Vec<_>, _>>()?)
}

/// Moves the signal arrays of every recording stored as JSON text into the
/// BLOB columns, one row at a time (a recording is megabytes).
fn split_signals(tx: &rusqlite::Transaction<'_>) -> Result<(), StoreError> {
    for seq in seqs(tx, "recordings")? {
        let document: String = tx.query_row(
            "SELECT document FROM recordings WHERE seq = ?1",
            [seq],
            |r| r.get(0),
        )?;
        let Some((rest, signals)) = split_document(&document) else {
            continue;
        };
        tx.execute(
            "UPDATE recordings SET document = ?2, stimulus = ?3, response = ?4 WHERE seq = ?1",
            params![
                seq,
                rest,
                signals.stimulus.as_deref().map(f64_bytes),
                f64_bytes(&signals.response)
            ],
        )?;
    }
    Ok(())
}

/// Moves the model FRF of every fit report stored whole into `frf_model`,
/// one row at a time.
fn compact_fit_models(tx: &rusqlite::Transaction<'_>) -> Result<(), StoreError> {
    for seq in seqs(tx, "fits")? {
        let report: String =
            tx.query_row("SELECT report FROM fits WHERE seq = ?1", [seq], |r| {
                r.get(0)
            })?;
        let Some((rest, model)) = split_report(&report) else {
            continue;
        };
        tx.execute(
            "UPDATE fits SET report = ?2, frf_model = ?3 WHERE seq = ?1",
            params![seq, rest, model],
        )?;
    }
    Ok(())
}

/// A zero-filled BLOB as long as `bytes`, for [`fill_blob`] to write into:
/// bound as a value, the bytes would be copied by SQLite (rusqlite binds
/// with `SQLITE_TRANSIENT`) and copied again into the row's record, two
/// copies of the signal in memory before any page is written; a zero BLOB
/// is written to its pages without being built in memory.
fn zero_blob(bytes: &[u8]) -> Result<rusqlite::blob::ZeroBlob, StoreError> {
    i32::try_from(bytes.len())
        .map(rusqlite::blob::ZeroBlob)
        .map_err(|_| {
            StoreError::Database(format!(
                "a signal of {} bytes is longer than a SQLite BLOB can be",
                bytes.len()
            ))
        })
}

/// Writes `bytes` into the [`zero_blob`] of `column` in the recording
/// `seq`, in place (incremental BLOB I/O, inside the write's transaction).
fn fill_blob(conn: &Connection, column: &str, seq: i64, bytes: &[u8]) -> Result<(), StoreError> {
    let mut blob = conn.blob_open(rusqlite::MAIN_DB, "recordings", column, seq, false)?;
    blob.write_at(bytes, 0)?;
    Ok(())
}

fn new_id() -> String {
    uuid::Uuid::new_v4().to_string()
}

fn recording_meta(row: &rusqlite::Row<'_>) -> rusqlite::Result<RecordingMeta> {
    Ok(RecordingMeta {
        id: row.get(0)?,
        created_at: row.get(1)?,
        label: row.get(2)?,
        condition: row.get(3)?,
        summary: row.get(4)?,
        created_by_token: row.get(5)?,
    })
}

const TOKEN_COLUMNS: &str = "id, created_at, label, scope, salt, hash, revoked_at";

fn stored_token(row: &rusqlite::Row<'_>) -> rusqlite::Result<StoredToken> {
    Ok(StoredToken {
        id: row.get(0)?,
        created_at: row.get(1)?,
        label: row.get(2)?,
        scope: row.get(3)?,
        salt: row.get(4)?,
        hash: row.get(5)?,
        revoked_at: row.get(6)?,
    })
}

fn token_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "token",
        id,
    }
}

const FIT_COLUMNS: &str =
    "id, recording_id, group_id, created_at, model, swayid_version, request, report, frf_id, created_by_token, frf_model";

/// A fit row and its model FRF's bytes, if kept apart ([`with_model`]).
fn stored_fit(row: &rusqlite::Row<'_>) -> rusqlite::Result<(StoredFit, Option<Vec<u8>>)> {
    let recording_id: Option<String> = row.get(1)?;
    let group_id: Option<String> = row.get(2)?;
    let frf_id: Option<String> = row.get(8)?;
    // The table's CHECK makes exactly one of the three non-null.
    let target = match (recording_id, group_id, frf_id) {
        (Some(id), _, _) => FitTarget::Recording(id),
        (None, Some(id), _) => FitTarget::Group(id),
        (None, None, Some(id)) => FitTarget::Frf(id),
        (None, None, None) => {
            return Err(rusqlite::Error::InvalidColumnType(
                1,
                "recording_id".into(),
                rusqlite::types::Type::Null,
            ))
        }
    };
    Ok((
        StoredFit {
            id: row.get(0)?,
            target,
            created_at: row.get(3)?,
            model: row.get(4)?,
            swayid_version: row.get(5)?,
            request: row.get(6)?,
            report: row.get(7)?,
            created_by_token: row.get(9)?,
        },
        row.get(10)?,
    ))
}

/// The fit with its report whole again.
fn with_model((mut fit, model): (StoredFit, Option<Vec<u8>>)) -> Result<StoredFit, StoreError> {
    fit.report = join_report(std::mem::take(&mut fit.report), model.as_deref(), &fit.id)?;
    Ok(fit)
}

/// The target's (recording_id, group_id, frf_id) columns.
fn target_columns(target: &FitTarget) -> (Option<&str>, Option<&str>, Option<&str>) {
    match target {
        FitTarget::Recording(id) => (Some(id), None, None),
        FitTarget::Group(id) => (None, Some(id), None),
        FitTarget::Frf(id) => (None, None, Some(id)),
    }
}

fn target_exists(conn: &Connection, target: &FitTarget) -> Result<bool, StoreError> {
    match target {
        FitTarget::Recording(id) => recording_exists(conn, id),
        FitTarget::Group(id) => Ok(conn
            .query_row("SELECT 1 FROM groups WHERE id = ?1", [id], |_| Ok(()))
            .optional()?
            .is_some()),
        FitTarget::Frf(id) => Ok(conn
            .query_row("SELECT 1 FROM frfs WHERE id = ?1", [id], |_| Ok(()))
            .optional()?
            .is_some()),
    }
}

fn target_not_found(target: FitTarget) -> StoreError {
    match target {
        FitTarget::Recording(id) => recording_not_found(id),
        FitTarget::Group(id) => group_not_found(id),
        FitTarget::Frf(id) => frf_not_found(id),
    }
}

fn frf_not_found(id: String) -> StoreError {
    StoreError::NotFound { entity: "frf", id }
}

fn group_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "group",
        id,
    }
}

fn recording_exists(conn: &Connection, id: &str) -> Result<bool, StoreError> {
    Ok(conn
        .prepare_cached("SELECT 1 FROM recordings WHERE id = ?1")?
        .query_row([id], |_| Ok(()))
        .optional()?
        .is_some())
}

fn recording_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "recording",
        id,
    }
}

impl Store for SqliteStore {
    fn check_writable(&self) -> StoreFuture<'_, ()> {
        let probe = self.inner.write_failed.load(Ordering::Relaxed);
        // The batch's BEGIN IMMEDIATE shows that the write lock can be had.
        self.write(0, move |conn| {
            if probe {
                // The last write failed: only a real commit shows whether
                // space or access is back. Rewriting the schema cookie with
                // its own value writes one page and changes nothing.
                let version: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
                conn.pragma_update(None, "user_version", version)?;
            }
            Ok(())
        })
    }

    fn recording_exists(&self, id: String) -> StoreFuture<'_, bool> {
        self.run(move |inner| recording_exists(&inner.reader(), &id))
    }

    fn insert_recording(&self, new: NewRecording) -> StoreFuture<'_, RecordingMeta> {
        let samples =
            new.signals.response.len() + new.signals.stimulus.as_ref().map_or(0, |s| s.len());
        let bytes = new.document.len() + new.summary.len() + 8 * samples;
        self.write(bytes, move |conn| {
            let id = new_id();
            let stimulus = new.signals.stimulus.as_deref().map(f64_bytes);
            let response = f64_bytes(&new.signals.response);
            // Prepared once per connection: the writes a service makes most.
            let (created_at, seq): (String, i64) = conn
                .prepare_cached(&format!(
                    "INSERT INTO recordings
                         (id, created_at, label, condition, summary, document, stimulus, response,
                          created_by_token)
                     VALUES (?1, {NOW}, ?2, ?3, ?4, ?5, ?6, ?7, ?8) RETURNING created_at, seq"
                ))?
                .query_row(
                    params![
                        id,
                        new.label,
                        new.condition,
                        new.summary,
                        new.document,
                        stimulus.as_deref().map(zero_blob).transpose()?,
                        zero_blob(&response)?,
                        new.created_by_token
                    ],
                    |r| Ok((r.get(0)?, r.get(1)?)),
                )?;
            if let Some(stimulus) = &stimulus {
                fill_blob(conn, "stimulus", seq, stimulus)?;
            }
            fill_blob(conn, "response", seq, &response)?;
            Ok(RecordingMeta {
                id,
                created_at,
                label: new.label,
                condition: new.condition,
                summary: new.summary,
                created_by_token: new.created_by_token,
            })
        })
    }

    fn get_recording(&self, id: String) -> StoreFuture<'_, StoredRecording> {
        self.run(move |inner| {
            let conn = inner.reader();
            let row = conn
                .query_row(
                    "SELECT id, created_at, label, condition, summary, created_by_token,
                            document, stimulus, response
                     FROM recordings WHERE id = ?1",
                    [&id],
                    |row| {
                        Ok((
                            recording_meta(row)?,
                            row.get::<_, String>(6)?,
                            row.get::<_, Option<Vec<u8>>>(7)?,
                            row.get::<_, Vec<u8>>(8)?,
                        ))
                    },
                )
                .optional()?;
            let Some((meta, document, stimulus, response)) = row else {
                return Err(recording_not_found(id));
            };
            let signals = Signals {
                stimulus: stimulus
                    .map(|bytes| f64_values(&bytes, "recording", &id, "stimulus"))
                    .transpose()?,
                response: f64_values(&response, "recording", &id, "response")?,
            };
            Ok(StoredRecording {
                meta,
                document,
                signals,
            })
        })
    }

    fn list_recordings(&self, query: RecordingQuery) -> StoreFuture<'_, Page<RecordingMeta>> {
        self.run(move |inner| {
            let limit = query.limit.clamp(1, MAX_PAGE_LIMIT);
            let offset = i64::try_from(query.offset).unwrap_or(i64::MAX);
            let filter = "(?1 IS NULL OR label = ?1) AND (?2 IS NULL OR condition = ?2)";
            let mut conn = inner.reader();
            // One read transaction so that the page and the total agree.
            let tx = conn.transaction()?;
            let total: i64 = tx.query_row(
                &format!("SELECT count(*) FROM recordings WHERE {filter}"),
                params![query.label, query.condition],
                |r| r.get(0),
            )?;
            let items = {
                let mut statement = tx.prepare(&format!(
                    "SELECT id, created_at, label, condition, summary, created_by_token FROM recordings
                     WHERE {filter} ORDER BY seq DESC LIMIT ?3 OFFSET ?4"
                ))?;
                let rows = statement.query_map(
                    params![query.label, query.condition, limit, offset],
                    recording_meta,
                )?;
                rows.collect::<Result<Vec<_>, _>>()?
            };
            tx.finish()?;
            Ok(Page {
                items,
                total: total.max(0) as u64,
            })
        })
    }

    fn delete_recording(&self, id: String) -> StoreFuture<'_, ()> {
        self.write(id.len(), move |conn| {
            let groups = {
                let mut statement = conn.prepare(
                    "SELECT g.id FROM group_members m JOIN groups g ON g.id = m.group_id
                     WHERE m.recording_id = ?1 ORDER BY g.seq",
                )?;
                let rows = statement.query_map([&id], |r| r.get::<_, String>(0))?;
                rows.collect::<Result<Vec<_>, _>>()?
            };
            if !groups.is_empty() {
                return Err(StoreError::InUse {
                    entity: "recording",
                    id,
                    by_entity: "group",
                    by: groups,
                });
            }
            delete_joint_fits_of(conn, "recording_id", &id)?;
            // Fits go with it: ON DELETE CASCADE.
            let deleted = conn.execute("DELETE FROM recordings WHERE id = ?1", [&id])?;
            if deleted == 0 {
                return Err(recording_not_found(id));
            }
            Ok(())
        })
    }

    fn insert_group(&self, new: NewGroup) -> StoreFuture<'_, StoredGroup> {
        self.write(
            new.request.len() + new.label.len() + 64 * new.recording_ids.len(),
            move |conn| {
                let id = new_id();
                for recording_id in &new.recording_ids {
                    if !recording_exists(conn, recording_id)? {
                        return Err(recording_not_found(recording_id.clone()));
                    }
                }
                let created_at: String = conn.query_row(
                    &format!(
                        "INSERT INTO groups (id, created_at, label, request, created_by_token)
                     VALUES (?1, {NOW}, ?2, ?3, ?4) RETURNING created_at"
                    ),
                    params![id, new.label, new.request, new.created_by_token],
                    |r| r.get(0),
                )?;
                {
                    let mut statement = conn.prepare(
                        "INSERT INTO group_members (group_id, position, recording_id)
                     VALUES (?1, ?2, ?3)",
                    )?;
                    for (position, recording_id) in new.recording_ids.iter().enumerate() {
                        statement.execute(params![id, position as i64, recording_id])?;
                    }
                }
                Ok(StoredGroup {
                    id,
                    created_at,
                    label: new.label,
                    recording_ids: new.recording_ids,
                    request: new.request,
                    created_by_token: new.created_by_token,
                })
            },
        )
    }

    fn get_group(&self, id: String) -> StoreFuture<'_, StoredGroup> {
        self.run(move |inner| {
            let mut conn = inner.reader();
            let tx = conn.transaction()?;
            let Some((created_at, label, request, created_by_token)) = tx
                .query_row(
                    "SELECT created_at, label, request, created_by_token FROM groups WHERE id = ?1",
                    [&id],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
                )
                .optional()?
            else {
                return Err(group_not_found(id));
            };
            let recording_ids = {
                let mut statement = tx.prepare(
                    "SELECT recording_id FROM group_members WHERE group_id = ?1 ORDER BY position",
                )?;
                let rows = statement.query_map([&id], |r| r.get::<_, String>(0))?;
                rows.collect::<Result<Vec<_>, _>>()?
            };
            tx.finish()?;
            Ok(StoredGroup {
                id,
                created_at,
                label,
                recording_ids,
                request,
                created_by_token,
            })
        })
    }

    fn delete_group(&self, id: String) -> StoreFuture<'_, ()> {
        self.write(id.len(), move |conn| {
            delete_joint_fits_of(conn, "group_id", &id)?;
            // Members and fits go with it: ON DELETE CASCADE.
            let deleted = conn.execute("DELETE FROM groups WHERE id = ?1", [&id])?;
            if deleted == 0 {
                return Err(group_not_found(id));
            }
            Ok(())
        })
    }

    fn insert_frf(&self, new: NewFrf) -> StoreFuture<'_, FrfMeta> {
        self.write(new.document.len() + new.summary.len(), move |conn| {
            let id = new_id();
            let created_at: String = conn.query_row(
                &format!(
                    "INSERT INTO frfs (id, created_at, label, summary, document)
                     VALUES (?1, {NOW}, ?2, ?3, ?4) RETURNING created_at"
                ),
                params![id, new.label, new.summary, new.document],
                |r| r.get(0),
            )?;
            Ok(FrfMeta {
                id,
                created_at,
                label: new.label,
                summary: new.summary,
            })
        })
    }

    fn get_frf(&self, id: String) -> StoreFuture<'_, StoredFrf> {
        self.run(move |inner| {
            let conn = inner.reader();
            conn.query_row(
                "SELECT id, created_at, label, summary, document FROM frfs WHERE id = ?1",
                [&id],
                |row| {
                    Ok(StoredFrf {
                        meta: FrfMeta {
                            id: row.get(0)?,
                            created_at: row.get(1)?,
                            label: row.get(2)?,
                            summary: row.get(3)?,
                        },
                        document: row.get(4)?,
                    })
                },
            )
            .optional()?
            .ok_or_else(|| frf_not_found(id))
        })
    }

    fn delete_frf(&self, id: String) -> StoreFuture<'_, ()> {
        self.write(id.len(), move |conn| {
            // Fits go with it: ON DELETE CASCADE.
            let deleted = conn.execute("DELETE FROM frfs WHERE id = ?1", [&id])?;
            if deleted == 0 {
                return Err(frf_not_found(id));
            }
            Ok(())
        })
    }

    fn insert_fit(&self, new: NewFit) -> StoreFuture<'_, StoredFit> {
        let model_bytes = new.frf_model.as_ref().map_or(0, |values| 8 * values.len());
        self.write(new.request.len() + new.report.len() + model_bytes, move |conn| {
            let id = new_id();
            if !target_exists(conn, &new.target)? {
                return Err(target_not_found(new.target));
            }
            let (recording_id, group_id, frf_id) = target_columns(&new.target);
            let (report, frf_model) = stored_report(&new);
            let created_at: String = conn.prepare_cached(
                &format!(
                    "INSERT INTO fits (id, recording_id, group_id, frf_id, created_at, model, swayid_version, request, report, created_by_token, frf_model)
                     VALUES (?1, ?2, ?3, ?4, {NOW}, ?5, ?6, ?7, ?8, ?9, ?10) RETURNING created_at"
                ))?.query_row(
                params![id, recording_id, group_id, frf_id, new.model, SWAYID_VERSION, new.request, report, new.created_by_token, frf_model.as_deref()],
                |r| r.get(0),
            )?;
            Ok(StoredFit {
                id,
                target: new.target,
                created_at,
                model: new.model,
                swayid_version: SWAYID_VERSION.to_string(),
                request: new.request,
                report: new.report,
                created_by_token: new.created_by_token,
            })
        })
    }

    fn get_fit(&self, id: String) -> StoreFuture<'_, StoredFit> {
        self.run(move |inner| {
            let conn = inner.reader();
            conn.query_row(
                &format!("SELECT {FIT_COLUMNS} FROM fits WHERE id = ?1"),
                [&id],
                stored_fit,
            )
            .optional()?
            .ok_or(StoreError::NotFound { entity: "fit", id })
            .and_then(with_model)
        })
    }

    fn list_fits(&self, target: FitTarget) -> StoreFuture<'_, Vec<StoredFit>> {
        self.run(move |inner| {
            let mut conn = inner.reader();
            let tx = conn.transaction()?;
            if !target_exists(&tx, &target)? {
                return Err(target_not_found(target));
            }
            let (column, id) = match &target {
                FitTarget::Recording(id) => ("recording_id", id),
                FitTarget::Group(id) => ("group_id", id),
                FitTarget::Frf(id) => ("frf_id", id),
            };
            let fits = {
                let mut statement = tx.prepare(&format!(
                    "SELECT {FIT_COLUMNS} FROM fits WHERE {column} = ?1 ORDER BY seq"
                ))?;
                let rows = statement.query_map([id], stored_fit)?;
                rows.collect::<Result<Vec<_>, _>>()?
            };
            let fits = fits
                .into_iter()
                .map(with_model)
                .collect::<Result<Vec<_>, _>>()?;
            tx.finish()?;
            Ok(fits)
        })
    }

    fn insert_token(&self, new: NewToken) -> StoreFuture<'_, StoredToken> {
        self.write(new.hash.len() + new.salt.len(), move |conn| {
            let created_at: String = conn.query_row(
                &format!(
                    "INSERT INTO tokens (id, created_at, label, scope, salt, hash)
                     VALUES (?1, {NOW}, ?2, ?3, ?4, ?5) RETURNING created_at"
                ),
                params![new.id, new.label, new.scope, new.salt, new.hash],
                |r| r.get(0),
            )?;
            Ok(StoredToken {
                id: new.id,
                created_at,
                label: new.label,
                scope: new.scope,
                salt: new.salt,
                hash: new.hash,
                revoked_at: None,
            })
        })
    }

    fn insert_joint_fit(&self, new: NewJointFit) -> StoreFuture<'_, StoredJointFit> {
        self.write(new.request.len() + new.report.len() + 64 * new.members.len(), move |conn| {
            let id = new_id();
            for (_, target) in &new.members {
                if !target_exists(conn, target)? {
                    return Err(target_not_found(target.clone()));
                }
            }
            let created_at: String = conn.query_row(
                &format!(
                    "INSERT INTO joint_fits (id, created_at, model, swayid_version, request, report)
                     VALUES (?1, {NOW}, ?2, ?3, ?4, ?5) RETURNING created_at"
                ),
                params![id, new.model, SWAYID_VERSION, new.request, new.report],
                |r| r.get(0),
            )?;
            {
                let mut statement = conn.prepare(
                    "INSERT INTO joint_fit_members (joint_fit_id, position, condition, recording_id, group_id)
                     VALUES (?1, ?2, ?3, ?4, ?5)",
                )?;
                for (position, (condition, target)) in new.members.iter().enumerate() {
                    let (recording_id, group_id, _) = target_columns(target);
                    statement.execute(params![id, position as i64, condition, recording_id, group_id])?;
                }
            }
            Ok(StoredJointFit {
                id,
                created_at,
                members: new.members,
                model: new.model,
                swayid_version: SWAYID_VERSION.to_string(),
                request: new.request,
                report: new.report,
            })
        })
    }

    fn get_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        self.run(move |inner| {
            inner
                .reader()
                .query_row(
                    &format!("SELECT {TOKEN_COLUMNS} FROM tokens WHERE id = ?1"),
                    [&id],
                    stored_token,
                )
                .optional()?
                .ok_or_else(|| token_not_found(id))
        })
    }

    fn list_tokens(&self) -> StoreFuture<'_, Vec<StoredToken>> {
        self.run(move |inner| {
            let conn = inner.reader();
            let mut statement =
                conn.prepare(&format!("SELECT {TOKEN_COLUMNS} FROM tokens ORDER BY seq"))?;
            let rows = statement.query_map([], stored_token)?;
            Ok(rows.collect::<Result<Vec<_>, _>>()?)
        })
    }

    fn revoke_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        self.write(id.len(), move |conn| {
            let token = conn
                .query_row(
                    &format!(
                        "UPDATE tokens SET revoked_at = coalesce(revoked_at, {NOW})
                         WHERE id = ?1 RETURNING {TOKEN_COLUMNS}"
                    ),
                    [&id],
                    stored_token,
                )
                .optional()?
                .ok_or_else(|| token_not_found(id))?;
            Ok(token)
        })
    }

    fn size_bytes(&self) -> StoreFuture<'_, u64> {
        self.run(move |inner| {
            let conn = inner.reader();
            let pages: i64 = conn.query_row("PRAGMA page_count", [], |r| r.get(0))?;
            let page_size: i64 = conn.query_row("PRAGMA page_size", [], |r| r.get(0))?;
            // The WAL holds committed pages not yet copied back: part of
            // what the database takes on disk.
            let wal = std::fs::metadata(wal_file(&inner.path)).map_or(0, |m| m.len());
            Ok((pages.max(0) as u64) * (page_size.max(0) as u64) + wal)
        })
    }

    fn get_joint_fit(&self, id: String) -> StoreFuture<'_, StoredJointFit> {
        self.run(move |inner| {
            let mut conn = inner.reader();
            let tx = conn.transaction()?;
            let Some((created_at, model, swayid_version, request, report)) = tx
                .query_row(
                    "SELECT created_at, model, swayid_version, request, report FROM joint_fits WHERE id = ?1",
                    [&id],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)),
                )
                .optional()?
            else {
                return Err(StoreError::NotFound { entity: "joint fit", id });
            };
            let members = {
                let mut statement = tx.prepare(
                    "SELECT condition, recording_id, group_id FROM joint_fit_members
                     WHERE joint_fit_id = ?1 ORDER BY position",
                )?;
                let rows = statement.query_map([&id], |r| {
                    let condition: String = r.get(0)?;
                    let recording_id: Option<String> = r.get(1)?;
                    let group_id: Option<String> = r.get(2)?;
                    // The table's CHECK makes exactly one of the two non-null.
                    let target = match (recording_id, group_id) {
                        (Some(id), _) => FitTarget::Recording(id),
                        (None, Some(id)) => FitTarget::Group(id),
                        (None, None) => {
                            return Err(rusqlite::Error::InvalidColumnType(
                                1,
                                "recording_id".into(),
                                rusqlite::types::Type::Null,
                            ))
                        }
                    };
                    Ok((condition, target))
                })?;
                rows.collect::<Result<Vec<_>, _>>()?
            };
            tx.finish()?;
            Ok(StoredJointFit {
                id,
                created_at,
                members,
                model,
                swayid_version,
                request,
                report,
            })
        })
    }
}
