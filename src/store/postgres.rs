//! The [`Store`] for several instances: one PostgreSQL database (or one
//! schema in it) shared by every `swayid serve` behind a load balancer.
//!
//! tokio-postgres speaks the protocol asynchronously on the service's own
//! runtime and deadpool-postgres keeps a bounded pool of its connections;
//! both are small and widely used (sqlx would bring a query macro layer and
//! a second SQLite driver beside rusqlite, for nothing used here).
//!
//! Everything that must hold across instances is the database's: ids are
//! generated UUIDs, order is an identity column, a group's members are held
//! by a foreign key without `ON DELETE` action, fits go with their target by
//! `ON DELETE CASCADE`, and the checks that precede a write run in the
//! write's transaction with the rows they read locked (`FOR UPDATE` before a
//! delete, `FOR KEY SHARE` on what a new group or fit refers to), so that no
//! interleaving of two instances breaks them. PostgreSQL's default
//! `synchronous_commit = on` makes a write durable once its `COMMIT`
//! returns, which is when the future resolves.
//!
//! Errors map onto [`StoreError`]'s kinds: a full disk (SQLSTATE 53100) is
//! `Full`; a connection that cannot be had or was lost, a server shutting
//! down, a read-only standby, too many connections or a serialization
//! failure is `Unavailable`; a foreign key violated by a racing delete is
//! `NotFound` or `InUse`, as the check before it would have said.

use super::fit_model::{join_report, split_report, stored_report};
use super::migrations::{self, split_document, MIGRATIONS};
use super::{
    f64_bytes, f64_values, FitTarget, FrfMeta, NewFit, NewFrf, NewGroup, NewJointFit, NewRecording,
    NewToken, Page, RecordingMeta, RecordingQuery, Signals, Store, StoreError, StoreFuture,
    StoredFit, StoredFrf, StoredGroup, StoredJointFit, StoredRecording, StoredToken,
    MAX_PAGE_LIMIT, SWAYID_VERSION,
};
use deadpool_postgres::{Manager, ManagerConfig, Pool, PoolError, RecyclingMethod, Runtime};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio_postgres::error::SqlState;
use tokio_postgres::{GenericClient, IsolationLevel, NoTls, Row};

/// Connections kept open to the server (per instance).
pub const DEFAULT_POOL_SIZE: usize = 16;

/// How long a request waits for a connection, or to open one, before the
/// store is `Unavailable`.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

/// The advisory lock migrations hold (per database): "swayid" in ASCII.
const MIGRATION_LOCK: i64 = 0x7377_6179_6964;

/// Millisecond RFC 3339 UTC time of the transaction, computed by the server
/// so that every instance stamps with one clock.
const NOW: &str = r#"to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD"T"HH24:MI:SS.MS"Z"')"#;

/// Whether `--db` names a PostgreSQL database rather than a SQLite file.
pub fn is_postgres_url(db: &str) -> bool {
    db.starts_with("postgres://") || db.starts_with("postgresql://")
}

/// The database as it may be logged: a URL's password replaced by `***`.
pub fn redacted(db: &str) -> String {
    let Some((scheme, rest)) = db.split_once("://") else {
        return db.to_string();
    };
    let (authority, path) = rest.split_at(rest.find('/').unwrap_or(rest.len()));
    match authority.rsplit_once('@') {
        Some((credentials, host)) => {
            let user = credentials.split(':').next().unwrap_or("");
            let hidden = if credentials.contains(':') {
                ":***"
            } else {
                ""
            };
            format!("{scheme}://{user}{hidden}@{host}{path}")
        }
        None => db.to_string(),
    }
}

/// Checks a schema name: lower-case ASCII letters, digits and `_`, starting
/// with a letter or `_`, at most 63 bytes (PostgreSQL's identifier length),
/// so that it needs no quoting anywhere.
pub fn check_schema_name(schema: &str) -> Result<(), String> {
    let mut chars = schema.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_lowercase() || c == '_');
    if first_ok
        && schema.len() <= 63
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    {
        Ok(())
    } else {
        Err(format!(
            "{schema:?} is not allowed; allowed: 1 to 63 of a-z, 0-9 and _, not starting with a digit"
        ))
    }
}

/// A PostgreSQL-backed store; cheap to clone (clones share the pool).
#[derive(Clone)]
pub struct PgStore {
    inner: Arc<Inner>,
}

struct Inner {
    pool: Pool,
    /// The last write failed for want of space or access; readiness probes
    /// with a real write until one succeeds.
    write_failed: AtomicBool,
}

impl From<tokio_postgres::Error> for StoreError {
    fn from(error: tokio_postgres::Error) -> Self {
        let message = match error.as_db_error() {
            Some(db) => format!("{}: {}", db.code().code(), db.message()),
            None => error.to_string(),
        };
        let Some(code) = error.code() else {
            // No SQLSTATE: the connection failed or was closed.
            return StoreError::Unavailable(message);
        };
        if *code == SqlState::DISK_FULL {
            StoreError::Full(message)
        } else if code.code().starts_with("08")
            || code.code().starts_with("53")
            || code.code().starts_with("57P")
            || *code == SqlState::READ_ONLY_SQL_TRANSACTION
            || *code == SqlState::T_R_SERIALIZATION_FAILURE
            || *code == SqlState::T_R_DEADLOCK_DETECTED
        {
            StoreError::Unavailable(message)
        } else {
            StoreError::Database(message)
        }
    }
}

impl From<PoolError> for StoreError {
    fn from(error: PoolError) -> Self {
        match error {
            PoolError::Backend(e) => e.into(),
            other => StoreError::Unavailable(format!("no database connection: {other}")),
        }
    }
}

fn is_foreign_key_violation(error: &tokio_postgres::Error) -> bool {
    error.code() == Some(&SqlState::FOREIGN_KEY_VIOLATION)
}

impl PgStore {
    /// Connects to the database at `url` (a libpq connection URL,
    /// `postgres://user@host:port/dbname?…`), in `schema` if given (created
    /// if missing; every connection's `search_path`), and applies any
    /// pending migrations under an advisory lock, so that instances starting
    /// together migrate once. `pool_size` connections at most.
    pub async fn connect(
        url: &str,
        schema: Option<&str>,
        pool_size: usize,
    ) -> Result<Self, StoreError> {
        let mut config: tokio_postgres::Config = url
            .parse()
            .map_err(|e| StoreError::Database(format!("the PostgreSQL URL does not parse: {e}")))?;
        if let Some(schema) = schema {
            check_schema_name(schema).map_err(|e| StoreError::Database(format!("schema: {e}")))?;
            config.options(format!("-c search_path={schema}"));
        }
        if config.get_connect_timeout().is_none() {
            config.connect_timeout(CONNECT_TIMEOUT);
        }
        if config.get_application_name().is_none() {
            config.application_name("swayid");
        }
        let manager = Manager::from_config(
            config,
            NoTls,
            ManagerConfig {
                recycling_method: RecyclingMethod::Fast,
            },
        );
        let pool = Pool::builder(manager)
            .max_size(pool_size.max(1))
            .runtime(Runtime::Tokio1)
            .wait_timeout(Some(CONNECT_TIMEOUT))
            .create_timeout(Some(CONNECT_TIMEOUT))
            .build()
            .map_err(|e| StoreError::Database(format!("connection pool: {e}")))?;
        let store = PgStore {
            inner: Arc::new(Inner {
                pool,
                write_failed: AtomicBool::new(false),
            }),
        };
        store.migrate(schema).await?;
        Ok(store)
    }

    /// The schema version of the database.
    pub async fn schema_version(&self) -> Result<i64, StoreError> {
        let client = self.inner.pool.get().await?;
        let row = client
            .query_one("SELECT version FROM swayid_schema", &[])
            .await?;
        Ok(row.get(0))
    }

    async fn migrate(&self, schema: Option<&str>) -> Result<(), StoreError> {
        let mut client = self.inner.pool.get().await?;
        let tx = client.transaction().await?;
        // Held until the transaction ends: a second instance waits here and
        // then finds the schema migrated.
        tx.execute("SELECT pg_advisory_xact_lock($1)", &[&MIGRATION_LOCK])
            .await?;
        if let Some(schema) = schema {
            // The name was checked: letters, digits and `_` only.
            tx.batch_execute(&format!("CREATE SCHEMA IF NOT EXISTS {schema}"))
                .await?;
        }
        tx.batch_execute("CREATE TABLE IF NOT EXISTS swayid_schema (version BIGINT NOT NULL)")
            .await?;
        let found: i64 = match tx
            .query_opt("SELECT version FROM swayid_schema", &[])
            .await?
        {
            Some(row) => row.get(0),
            None => {
                tx.execute("INSERT INTO swayid_schema (version) VALUES (0)", &[])
                    .await?;
                0
            }
        };
        let supported = migrations::latest_version();
        if found > supported {
            return Err(StoreError::SchemaTooNew { found, supported });
        }
        for (index, migration) in MIGRATIONS.iter().enumerate().skip(found.max(0) as usize) {
            tracing::info!(
                version = index + 1,
                what = migration.what,
                "migrating the database"
            );
            tx.batch_execute(migration.postgres).await?;
            if migration.split_signals {
                split_signals(&tx).await?;
            }
            if migration.compact_fit_models {
                compact_fit_models(&tx).await?;
            }
            tx.execute(
                "UPDATE swayid_schema SET version = $1",
                &[&(index as i64 + 1)],
            )
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }

    /// Runs a write, recording whether the store takes writes (readiness).
    async fn write<T>(
        &self,
        work: impl std::future::Future<Output = Result<T, StoreError>>,
    ) -> Result<T, StoreError> {
        let result = work.await;
        match &result {
            Err(StoreError::Full(_) | StoreError::Unavailable(_)) => {
                self.inner.write_failed.store(true, Ordering::Relaxed)
            }
            Err(_) => {}
            Ok(_) => self.inner.write_failed.store(false, Ordering::Relaxed),
        }
        result
    }

    async fn client(&self) -> Result<deadpool_postgres::Object, StoreError> {
        Ok(self.inner.pool.get().await?)
    }
}

/// A read-only transaction on one snapshot, for a read whose statements
/// must agree (a page and its total, a row and its members).
async fn snapshot(
    client: &mut deadpool_postgres::Object,
) -> Result<deadpool_postgres::Transaction<'_>, StoreError> {
    Ok(client
        .build_transaction()
        .isolation_level(IsolationLevel::RepeatableRead)
        .read_only(true)
        .start()
        .await?)
}

/// The `seq` of every row of `table`, oldest first, for the migrations that
/// rewrite rows one at a time.
async fn seqs(
    tx: &deadpool_postgres::Transaction<'_>,
    table: &str,
) -> Result<Vec<i64>, StoreError> {
    Ok(tx
        .query(&format!("SELECT seq FROM {table} ORDER BY seq"), &[])
        .await?
        .iter()
        .map(|r| r.get(0))
        .collect())
}

/// Moves the model FRF of every fit report stored whole into `frf_model`,
/// one row at a time.
async fn compact_fit_models(tx: &deadpool_postgres::Transaction<'_>) -> Result<(), StoreError> {
    for seq in seqs(tx, "fits").await? {
        let row = tx
            .query_one("SELECT report FROM fits WHERE seq = $1", &[&seq])
            .await?;
        let report: String = row.get(0);
        let Some((rest, model)) = split_report(&report) else {
            continue;
        };
        tx.execute(
            "UPDATE fits SET report = $2, frf_model = $3 WHERE seq = $1",
            &[&seq, &rest, &model],
        )
        .await?;
    }
    Ok(())
}

/// Moves the signal arrays of every recording stored as JSON text into the
/// BYTEA columns, one row at a time.
async fn split_signals(tx: &deadpool_postgres::Transaction<'_>) -> Result<(), StoreError> {
    for seq in seqs(tx, "recordings").await? {
        let row = tx
            .query_one("SELECT document FROM recordings WHERE seq = $1", &[&seq])
            .await?;
        let document: String = row.get(0);
        let Some((rest, signals)) = split_document(&document) else {
            continue;
        };
        tx.execute(
            "UPDATE recordings SET document = $2, stimulus = $3, response = $4 WHERE seq = $1",
            &[
                &seq,
                &rest,
                &signals.stimulus.as_deref().map(f64_bytes),
                &f64_bytes(&signals.response),
            ],
        )
        .await?;
    }
    Ok(())
}

fn new_id() -> String {
    uuid::Uuid::new_v4().to_string()
}

const META_COLUMNS: &str = "id, created_at, label, condition, summary, created_by_token";

fn recording_meta(row: &Row) -> RecordingMeta {
    RecordingMeta {
        id: row.get(0),
        created_at: row.get(1),
        label: row.get(2),
        condition: row.get(3),
        summary: row.get(4),
        created_by_token: row.get(5),
    }
}

const TOKEN_COLUMNS: &str = "id, created_at, label, scope, salt, hash, revoked_at";

fn stored_token(row: &Row) -> StoredToken {
    StoredToken {
        id: row.get(0),
        created_at: row.get(1),
        label: row.get(2),
        scope: row.get(3),
        salt: row.get(4),
        hash: row.get(5),
        revoked_at: row.get(6),
    }
}

fn token_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "token",
        id,
    }
}

const FIT_COLUMNS: &str =
    "id, recording_id, group_id, created_at, model, swayid_version, request, report, created_by_token, frf_id, frf_model";

fn stored_fit(row: &Row) -> Result<StoredFit, StoreError> {
    let id: String = row.get(0);
    let recording_id: Option<String> = row.get(1);
    let group_id: Option<String> = row.get(2);
    let frf_id: Option<String> = row.get(9);
    // The table's CHECK makes exactly one of the three non-null.
    let target = match (recording_id, group_id, frf_id) {
        (Some(id), _, _) => FitTarget::Recording(id),
        (None, Some(id), _) => FitTarget::Group(id),
        (None, None, Some(id)) => FitTarget::Frf(id),
        (None, None, None) => {
            return Err(StoreError::Corrupt {
                entity: "fit",
                id,
                reason: "it has no recording, group or FRF points".into(),
            })
        }
    };
    Ok(StoredFit {
        target,
        created_at: row.get(3),
        model: row.get(4),
        swayid_version: row.get(5),
        request: row.get(6),
        report: join_report(row.get(7), row.get::<_, Option<&[u8]>>(10), &id)?,
        created_by_token: row.get(8),
        id,
    })
}

fn recording_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "recording",
        id,
    }
}

fn group_not_found(id: String) -> StoreError {
    StoreError::NotFound {
        entity: "group",
        id,
    }
}

fn frf_not_found(id: String) -> StoreError {
    StoreError::NotFound { entity: "frf", id }
}

fn target_not_found(target: FitTarget) -> StoreError {
    match target {
        FitTarget::Recording(id) => recording_not_found(id),
        FitTarget::Group(id) => group_not_found(id),
        FitTarget::Frf(id) => frf_not_found(id),
    }
}

/// The target's (recording_id, group_id, frf_id) columns.
fn target_columns(target: &FitTarget) -> (Option<&str>, Option<&str>, Option<&str>) {
    match target {
        FitTarget::Recording(id) => (Some(id), None, None),
        FitTarget::Group(id) => (None, Some(id), None),
        FitTarget::Frf(id) => (None, None, Some(id)),
    }
}

/// Whether the target exists; with `lock`, its row is held (`FOR KEY
/// SHARE`) until the transaction ends, so that it cannot be deleted before
/// what refers to it is inserted.
async fn target_exists(
    client: &impl GenericClient,
    target: &FitTarget,
    lock: bool,
) -> Result<bool, StoreError> {
    let (table, id) = match target {
        FitTarget::Recording(id) => ("recordings", id),
        FitTarget::Group(id) => ("groups", id),
        FitTarget::Frf(id) => ("frfs", id),
    };
    let lock = if lock { " FOR KEY SHARE" } else { "" };
    Ok(client
        .query_opt(&format!("SELECT 1 FROM {table} WHERE id = $1{lock}"), &[id])
        .await?
        .is_some())
}

/// Deletes the joint fits having `column` (`recording_id` or `group_id`) =
/// `id` among their members, before that member itself is deleted (their
/// member rows go by cascade).
async fn delete_joint_fits_of(
    client: &impl GenericClient,
    column: &str,
    id: &str,
) -> Result<(), StoreError> {
    client
        .execute(
            &format!(
                "DELETE FROM joint_fits WHERE id IN
                 (SELECT joint_fit_id FROM joint_fit_members WHERE {column} = $1)"
            ),
            &[&id],
        )
        .await?;
    Ok(())
}

/// The groups that hold a recording, oldest first.
async fn groups_holding(client: &impl GenericClient, id: &str) -> Result<Vec<String>, StoreError> {
    Ok(client
        .query(
            "SELECT g.id FROM group_members m JOIN groups g ON g.id = m.group_id
             WHERE m.recording_id = $1 ORDER BY g.seq",
            &[&id],
        )
        .await?
        .iter()
        .map(|r| r.get(0))
        .collect())
}

impl Store for PgStore {
    fn check_writable(&self) -> StoreFuture<'_, ()> {
        let probe = self.inner.write_failed.load(Ordering::Relaxed);
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let tx = client.transaction().await?;
            if probe {
                // The last write failed: only a real commit shows whether
                // space or access is back. Rewriting the version with its
                // own value writes one row version and changes nothing.
                tx.execute("UPDATE swayid_schema SET version = version", &[])
                    .await?;
                tx.commit().await?;
            } else {
                // A standby (or a read-only default) refuses writes.
                let row = tx
                    .query_one("SELECT current_setting('transaction_read_only')", &[])
                    .await?;
                let read_only: String = row.get(0);
                tx.rollback().await?;
                if read_only == "on" {
                    return Err(StoreError::Unavailable(
                        "the PostgreSQL server takes no writes (read-only)".into(),
                    ));
                }
            }
            Ok(())
        }))
    }

    fn recording_exists(&self, id: String) -> StoreFuture<'_, bool> {
        Box::pin(async move {
            let client = self.client().await?;
            // On every hit of a service's recording cache: one prepared
            // statement per connection.
            let statement = client
                .prepare_cached("SELECT 1 FROM recordings WHERE id = $1")
                .await?;
            Ok(client.query_opt(&statement, &[&id]).await?.is_some())
        })
    }

    fn insert_recording(&self, new: NewRecording) -> StoreFuture<'_, RecordingMeta> {
        Box::pin(self.write(async move {
            let client = self.client().await?;
            let id = new_id();
            // One statement is one transaction; its commit error is the
            // statement's.
            let statement = client
                .prepare_cached(&format!(
                    "INSERT INTO recordings
                         (id, created_at, label, condition, summary, document, stimulus, response,
                          created_by_token)
                     VALUES ($1, {NOW}, $2, $3, $4, $5, $6, $7, $8) RETURNING created_at"
                ))
                .await?;
            let row = client
                .query_one(
                    &statement,
                    &[
                        &id,
                        &new.label,
                        &new.condition,
                        &new.summary,
                        &new.document,
                        &new.signals.stimulus.as_deref().map(f64_bytes),
                        &f64_bytes(&new.signals.response),
                        &new.created_by_token,
                    ],
                )
                .await?;
            Ok(RecordingMeta {
                id,
                created_at: row.get(0),
                label: new.label,
                condition: new.condition,
                summary: new.summary,
                created_by_token: new.created_by_token,
            })
        }))
    }

    fn get_recording(&self, id: String) -> StoreFuture<'_, StoredRecording> {
        Box::pin(async move {
            let client = self.client().await?;
            let statement = client
                .prepare_cached(&format!(
                    "SELECT {META_COLUMNS}, document, stimulus, response
                     FROM recordings WHERE id = $1"
                ))
                .await?;
            let Some(row) = client.query_opt(&statement, &[&id]).await? else {
                return Err(recording_not_found(id));
            };
            let stimulus: Option<&[u8]> = row.get(7);
            let signals = Signals {
                stimulus: stimulus
                    .map(|bytes| f64_values(bytes, "recording", &id, "stimulus"))
                    .transpose()?,
                response: f64_values(row.get(8), "recording", &id, "response")?,
            };
            Ok(StoredRecording {
                meta: recording_meta(&row),
                document: row.get(6),
                signals,
            })
        })
    }

    fn list_recordings(&self, query: RecordingQuery) -> StoreFuture<'_, Page<RecordingMeta>> {
        Box::pin(async move {
            let limit = i64::from(query.limit.clamp(1, MAX_PAGE_LIMIT));
            let offset = i64::try_from(query.offset).unwrap_or(i64::MAX);
            let filter =
                "($1::TEXT IS NULL OR label = $1) AND ($2::TEXT IS NULL OR condition = $2)";
            let mut client = self.client().await?;
            // One snapshot so that the page and the total agree.
            let tx = snapshot(&mut client).await?;
            let total: i64 = tx
                .query_one(
                    &format!("SELECT count(*) FROM recordings WHERE {filter}"),
                    &[&query.label, &query.condition],
                )
                .await?
                .get(0);
            let items = tx
                .query(
                    &format!(
                        "SELECT {META_COLUMNS} FROM recordings
                         WHERE {filter} ORDER BY seq DESC LIMIT $3 OFFSET $4"
                    ),
                    &[&query.label, &query.condition, &limit, &offset],
                )
                .await?
                .iter()
                .map(recording_meta)
                .collect();
            tx.commit().await?;
            Ok(Page {
                items,
                total: total.max(0) as u64,
            })
        })
    }

    fn delete_recording(&self, id: String) -> StoreFuture<'_, ()> {
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let tx = client.transaction().await?;
            // The row lock waits for any transaction adding the recording to
            // a group (it holds the row FOR KEY SHARE) and keeps new ones
            // out, so the member check below cannot go stale.
            if tx
                .query_opt("SELECT 1 FROM recordings WHERE id = $1 FOR UPDATE", &[&id])
                .await?
                .is_none()
            {
                return Err(recording_not_found(id));
            }
            let groups = groups_holding(&*tx, &id).await?;
            if !groups.is_empty() {
                return Err(StoreError::InUse {
                    entity: "recording",
                    id,
                    by_entity: "group",
                    by: groups,
                });
            }
            delete_joint_fits_of(&*tx, "recording_id", &id).await?;
            // Fits go with it: ON DELETE CASCADE. The foreign key from
            // group_members refuses the delete should a member appear anyway.
            match tx
                .execute("DELETE FROM recordings WHERE id = $1", &[&id])
                .await
            {
                Ok(_) => {}
                Err(e) if is_foreign_key_violation(&e) => {
                    drop(tx);
                    let by = groups_holding(&**client, &id).await?;
                    return Err(StoreError::InUse {
                        entity: "recording",
                        id,
                        by_entity: "group",
                        by,
                    });
                }
                Err(e) => return Err(e.into()),
            }
            tx.commit().await?;
            Ok(())
        }))
    }

    fn insert_group(&self, new: NewGroup) -> StoreFuture<'_, StoredGroup> {
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let id = new_id();
            let tx = client.transaction().await?;
            for recording_id in &new.recording_ids {
                let member = FitTarget::Recording(recording_id.clone());
                if !target_exists(&*tx, &member, true).await? {
                    return Err(recording_not_found(recording_id.clone()));
                }
            }
            let created_at: String = tx
                .query_one(
                    &format!(
                        "INSERT INTO groups (id, created_at, label, request, created_by_token)
                         VALUES ($1, {NOW}, $2, $3, $4) RETURNING created_at"
                    ),
                    &[&id, &new.label, &new.request, &new.created_by_token],
                )
                .await?
                .get(0);
            let statement = tx
                .prepare(
                    "INSERT INTO group_members (group_id, position, recording_id)
                     VALUES ($1, $2, $3)",
                )
                .await?;
            for (position, recording_id) in new.recording_ids.iter().enumerate() {
                let position = position as i32;
                tx.execute(&statement, &[&id, &position, recording_id])
                    .await?;
            }
            tx.commit().await?;
            Ok(StoredGroup {
                id,
                created_at,
                label: new.label,
                recording_ids: new.recording_ids,
                request: new.request,
                created_by_token: new.created_by_token,
            })
        }))
    }

    fn get_group(&self, id: String) -> StoreFuture<'_, StoredGroup> {
        Box::pin(async move {
            let mut client = self.client().await?;
            let tx = snapshot(&mut client).await?;
            let Some(row) = tx
                .query_opt(
                    "SELECT created_at, label, request, created_by_token FROM groups WHERE id = $1",
                    &[&id],
                )
                .await?
            else {
                return Err(group_not_found(id));
            };
            let recording_ids = tx
                .query(
                    "SELECT recording_id FROM group_members WHERE group_id = $1 ORDER BY position",
                    &[&id],
                )
                .await?
                .iter()
                .map(|r| r.get(0))
                .collect();
            tx.commit().await?;
            Ok(StoredGroup {
                id,
                created_at: row.get(0),
                label: row.get(1),
                recording_ids,
                request: row.get(2),
                created_by_token: row.get(3),
            })
        })
    }

    fn delete_group(&self, id: String) -> StoreFuture<'_, ()> {
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let tx = client.transaction().await?;
            delete_joint_fits_of(&*tx, "group_id", &id).await?;
            // Members and fits go with it: ON DELETE CASCADE.
            let deleted = tx
                .execute("DELETE FROM groups WHERE id = $1", &[&id])
                .await?;
            if deleted == 0 {
                return Err(group_not_found(id));
            }
            tx.commit().await?;
            Ok(())
        }))
    }

    fn insert_joint_fit(&self, new: NewJointFit) -> StoreFuture<'_, StoredJointFit> {
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let id = new_id();
            let tx = client.transaction().await?;
            for (_, target) in &new.members {
                if matches!(target, FitTarget::Frf(_)) || !target_exists(&*tx, target, true).await? {
                    return Err(target_not_found(target.clone()));
                }
            }
            let row = tx
                .query_one(
                    &format!(
                        "INSERT INTO joint_fits (id, created_at, model, swayid_version, request, report)
                         VALUES ($1, {NOW}, $2, $3, $4, $5) RETURNING created_at"
                    ),
                    &[&id, &new.model, &SWAYID_VERSION, &new.request, &new.report],
                )
                .await?;
            let created_at: String = row.get(0);
            for (position, (condition, target)) in new.members.iter().enumerate() {
                let (recording_id, group_id, _) = target_columns(target);
                let inserted = tx
                    .execute(
                        "INSERT INTO joint_fit_members (joint_fit_id, position, condition, recording_id, group_id)
                         VALUES ($1, $2, $3, $4, $5)",
                        &[&id, &(position as i32), condition, &recording_id, &group_id],
                    )
                    .await;
                match inserted {
                    Ok(_) => {}
                    Err(e) if is_foreign_key_violation(&e) => {
                        return Err(target_not_found(target.clone()))
                    }
                    Err(e) => return Err(e.into()),
                }
            }
            tx.commit().await?;
            Ok(StoredJointFit {
                id,
                created_at,
                members: new.members,
                model: new.model,
                swayid_version: SWAYID_VERSION.to_string(),
                request: new.request,
                report: new.report,
            })
        }))
    }

    fn get_joint_fit(&self, id: String) -> StoreFuture<'_, StoredJointFit> {
        Box::pin(async move {
            let mut client = self.client().await?;
            // One snapshot for the fit and its members.
            let tx = snapshot(&mut client).await?;
            let Some(row) = tx
                .query_opt(
                    "SELECT created_at, model, swayid_version, request, report FROM joint_fits WHERE id = $1",
                    &[&id],
                )
                .await?
            else {
                return Err(StoreError::NotFound {
                    entity: "joint fit",
                    id,
                });
            };
            let members = tx
                .query(
                    "SELECT condition, recording_id, group_id FROM joint_fit_members
                     WHERE joint_fit_id = $1 ORDER BY position",
                    &[&id],
                )
                .await?
                .iter()
                .map(|member| {
                    let condition: String = member.get(0);
                    let recording_id: Option<String> = member.get(1);
                    let group_id: Option<String> = member.get(2);
                    // The table's CHECK makes exactly one of the two non-null.
                    match (recording_id, group_id) {
                        (Some(r), _) => Ok((condition, FitTarget::Recording(r))),
                        (None, Some(g)) => Ok((condition, FitTarget::Group(g))),
                        (None, None) => Err(StoreError::Corrupt {
                            entity: "joint fit",
                            id: id.clone(),
                            reason: "a member is neither a recording nor a group".into(),
                        }),
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            tx.commit().await?;
            Ok(StoredJointFit {
                id,
                created_at: row.get(0),
                members,
                model: row.get(1),
                swayid_version: row.get(2),
                request: row.get(3),
                report: row.get(4),
            })
        })
    }

    fn insert_frf(&self, new: NewFrf) -> StoreFuture<'_, FrfMeta> {
        Box::pin(self.write(async move {
            let client = self.client().await?;
            let id = new_id();
            let row = client
                .query_one(
                    &format!(
                        "INSERT INTO frfs (id, created_at, label, summary, document)
                         VALUES ($1, {NOW}, $2, $3, $4) RETURNING created_at"
                    ),
                    &[&id, &new.label, &new.summary, &new.document],
                )
                .await?;
            Ok(FrfMeta {
                id,
                created_at: row.get(0),
                label: new.label,
                summary: new.summary,
            })
        }))
    }

    fn get_frf(&self, id: String) -> StoreFuture<'_, StoredFrf> {
        Box::pin(async move {
            let client = self.client().await?;
            let Some(row) = client
                .query_opt(
                    "SELECT id, created_at, label, summary, document FROM frfs WHERE id = $1",
                    &[&id],
                )
                .await?
            else {
                return Err(frf_not_found(id));
            };
            Ok(StoredFrf {
                meta: FrfMeta {
                    id: row.get(0),
                    created_at: row.get(1),
                    label: row.get(2),
                    summary: row.get(3),
                },
                document: row.get(4),
            })
        })
    }

    fn delete_frf(&self, id: String) -> StoreFuture<'_, ()> {
        Box::pin(self.write(async move {
            let client = self.client().await?;
            // Fits go with it: ON DELETE CASCADE.
            let deleted = client
                .execute("DELETE FROM frfs WHERE id = $1", &[&id])
                .await?;
            if deleted == 0 {
                return Err(frf_not_found(id));
            }
            Ok(())
        }))
    }

    fn insert_fit(&self, new: NewFit) -> StoreFuture<'_, StoredFit> {
        Box::pin(self.write(async move {
            let mut client = self.client().await?;
            let id = new_id();
            let tx = client.transaction().await?;
            if !target_exists(&*tx, &new.target, true).await? {
                return Err(target_not_found(new.target));
            }
            let (recording_id, group_id, frf_id) = target_columns(&new.target);
            let (report, frf_model) = stored_report(&new);
            let frf_model = frf_model.as_deref();
            let inserted = tx
                .query_one(
                    &format!(
                        "INSERT INTO fits (id, recording_id, group_id, frf_id, created_at, model, swayid_version, request, report, created_by_token, frf_model)
                         VALUES ($1, $2, $3, $4, {NOW}, $5, $6, $7, $8, $9, $10) RETURNING created_at"
                    ),
                    &[&id, &recording_id, &group_id, &frf_id, &new.model, &SWAYID_VERSION, &new.request, &report.as_ref(), &new.created_by_token, &frf_model],
                )
                .await;
            let created_at: String = match inserted {
                Ok(row) => row.get(0),
                Err(e) if is_foreign_key_violation(&e) => return Err(target_not_found(new.target)),
                Err(e) => return Err(e.into()),
            };
            tx.commit().await?;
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
        }))
    }

    fn get_fit(&self, id: String) -> StoreFuture<'_, StoredFit> {
        Box::pin(async move {
            let client = self.client().await?;
            match client
                .query_opt(
                    &format!("SELECT {FIT_COLUMNS} FROM fits WHERE id = $1"),
                    &[&id],
                )
                .await?
            {
                Some(row) => stored_fit(&row),
                None => Err(StoreError::NotFound { entity: "fit", id }),
            }
        })
    }

    fn list_fits(&self, target: FitTarget) -> StoreFuture<'_, Vec<StoredFit>> {
        Box::pin(async move {
            let mut client = self.client().await?;
            let tx = snapshot(&mut client).await?;
            if !target_exists(&*tx, &target, false).await? {
                return Err(target_not_found(target));
            }
            let (column, id) = match &target {
                FitTarget::Recording(id) => ("recording_id", id),
                FitTarget::Group(id) => ("group_id", id),
                FitTarget::Frf(id) => ("frf_id", id),
            };
            let fits = tx
                .query(
                    &format!("SELECT {FIT_COLUMNS} FROM fits WHERE {column} = $1 ORDER BY seq"),
                    &[id],
                )
                .await?
                .iter()
                .map(stored_fit)
                .collect::<Result<Vec<_>, _>>()?;
            tx.commit().await?;
            Ok(fits)
        })
    }

    fn insert_token(&self, new: NewToken) -> StoreFuture<'_, StoredToken> {
        Box::pin(self.write(async move {
            let client = self.client().await?;
            let row = client
                .query_one(
                    &format!(
                        "INSERT INTO tokens (id, created_at, label, scope, salt, hash)
                         VALUES ($1, {NOW}, $2, $3, $4, $5) RETURNING created_at"
                    ),
                    &[&new.id, &new.label, &new.scope, &new.salt, &new.hash],
                )
                .await?;
            Ok(StoredToken {
                id: new.id,
                created_at: row.get(0),
                label: new.label,
                scope: new.scope,
                salt: new.salt,
                hash: new.hash,
                revoked_at: None,
            })
        }))
    }

    fn get_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        Box::pin(async move {
            let client = self.client().await?;
            match client
                .query_opt(
                    &format!("SELECT {TOKEN_COLUMNS} FROM tokens WHERE id = $1"),
                    &[&id],
                )
                .await?
            {
                Some(row) => Ok(stored_token(&row)),
                None => Err(token_not_found(id)),
            }
        })
    }

    fn list_tokens(&self) -> StoreFuture<'_, Vec<StoredToken>> {
        Box::pin(async move {
            let client = self.client().await?;
            Ok(client
                .query(
                    &format!("SELECT {TOKEN_COLUMNS} FROM tokens ORDER BY seq"),
                    &[],
                )
                .await?
                .iter()
                .map(stored_token)
                .collect())
        })
    }

    fn revoke_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        Box::pin(self.write(async move {
            let client = self.client().await?;
            // One statement: two instances revoking at once keep the first time.
            match client
                .query_opt(
                    &format!(
                        "UPDATE tokens SET revoked_at = coalesce(revoked_at, {NOW})
                         WHERE id = $1 RETURNING {TOKEN_COLUMNS}"
                    ),
                    &[&id],
                )
                .await?
            {
                Some(row) => Ok(stored_token(&row)),
                None => Err(token_not_found(id)),
            }
        }))
    }

    fn size_bytes(&self) -> StoreFuture<'_, u64> {
        Box::pin(async move {
            let client = self.client().await?;
            // Every table of swayid's schema with its indexes and TOAST
            // (where the signals of large recordings are).
            let row = client
                .query_one(
                    "SELECT coalesce(sum(pg_total_relation_size(c.oid)), 0)::BIGINT
                     FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace
                     WHERE n.nspname = current_schema() AND c.relkind = 'r'",
                    &[],
                )
                .await?;
            let bytes: i64 = row.get(0);
            Ok(bytes.max(0) as u64)
        })
    }
}
