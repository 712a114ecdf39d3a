//! The SQLite store's checkpointer: a thread that copies committed WAL
//! frames into the database file beside the writer, so that the writer does
//! not stop for the bulk of the copy.
//!
//! SQLite's automatic checkpoint runs inside the `COMMIT` that crosses its
//! threshold, on the one writer: every write queued behind it waits for the
//! copy of half a WAL limit of pages into the database file and its fsync.
//! A commit is durable once its own WAL frames are fsynced, so durability
//! does not wait for the checkpoint either way. So the writer's connection
//! has the automatic checkpoint off and, after each committed batch, tells
//! this thread how many bytes it stored; once they add up to the threshold
//! (half the WAL limit, where SQLite's own checkpoint ran), the thread runs
//! a `PASSIVE` checkpoint on a connection of its own, which takes no lock a
//! writer or a reader needs. A checkpoint that runs while commits keep
//! coming never reaches the WAL's end, and SQLite restarts the WAL from its
//! beginning only after a checkpoint that did; so once a pass is over, the
//! writer itself, between two batches, checkpoints the few frames committed
//! during it ([`Checkpointer::pass_finished`]). The writer's bound on the
//! WAL file (`TRUNCATE` above the limit, `sqlite.rs`) still holds if this
//! thread falls behind.

use super::StoreError;
use rusqlite::Connection;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// The handle on the checkpointer thread; dropping it stops the thread
/// (after the checkpoint in progress, if any) and closes its connection.
pub(super) struct Checkpointer {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
    /// Bytes stored since the last checkpoint that start the next one.
    threshold_bytes: u64,
    /// A pass ended and the writer has not checkpointed its tail yet.
    finished: AtomicBool,
    checkpoints: AtomicU64,
}

#[derive(Default)]
struct State {
    stored_bytes: u64,
    closed: bool,
}

impl Shared {
    fn state(&self) -> MutexGuard<'_, State> {
        // A counter and a flag, each updated in one step: a panic elsewhere
        // while holding the lock leaves them consistent.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Waits until a checkpoint is due; `false` once the store is closing.
    fn wait_until_due(&self) -> bool {
        let mut state = self.state();
        while state.stored_bytes < self.threshold_bytes && !state.closed {
            state = self.wake.wait(state).unwrap_or_else(|p| p.into_inner());
        }
        state.stored_bytes = 0;
        !state.closed
    }
}

impl Checkpointer {
    /// Starts the thread on `conn`, checkpointing after every
    /// `threshold_bytes` stored.
    pub(super) fn start(conn: Connection, threshold_bytes: u64) -> Result<Self, StoreError> {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            wake: Condvar::new(),
            threshold_bytes: threshold_bytes.max(1),
            finished: AtomicBool::new(false),
            checkpoints: AtomicU64::new(0),
        });
        let thread_shared = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("swayid-sqlite-checkpoint".into())
            .spawn(move || checkpoint_loop(&thread_shared, conn))
            .map_err(|e| StoreError::Worker(format!("starting the WAL checkpointer: {e}")))?;
        Ok(Checkpointer {
            shared,
            thread: Some(thread),
        })
    }

    /// A batch of about `bytes` committed.
    pub(super) fn stored(&self, bytes: u64) {
        let mut state = self.shared.state();
        state.stored_bytes = state.stored_bytes.saturating_add(bytes);
        let due = state.stored_bytes >= self.shared.threshold_bytes;
        drop(state);
        if due {
            self.shared.wake.notify_one();
        }
    }

    /// Whether a pass has ended since the last call: the writer then
    /// checkpoints what was committed during it (a passive [`checkpoint`] on
    /// its own connection, between batches), so that the WAL can restart.
    pub(super) fn pass_finished(&self) -> bool {
        self.shared.finished.swap(false, Ordering::AcqRel)
    }

    /// Checkpoint passes this thread has run since the store was opened.
    pub(super) fn checkpoints(&self) -> u64 {
        self.shared.checkpoints.load(Ordering::Relaxed)
    }
}

impl Drop for Checkpointer {
    fn drop(&mut self) {
        self.shared.state().closed = true;
        self.shared.wake.notify_all();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn checkpoint_loop(shared: &Shared, conn: Connection) {
    while shared.wait_until_due() {
        checkpoint(&conn, CheckpointMode::Passive);
        shared.checkpoints.fetch_add(1, Ordering::Relaxed);
        shared.finished.store(true, Ordering::Release);
    }
}

/// How far a checkpoint goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum CheckpointMode {
    /// Copy what no open snapshot still needs, taking no lock a writer or
    /// a reader needs; copying part of the log is routine.
    Passive,
    /// Copy everything and truncate the WAL file to zero bytes, waiting (up
    /// to the busy timeout) for the locks that takes; not finishing is
    /// worth a warning.
    Truncate,
}

/// A checkpoint of `mode` on `conn`. Best effort: what it cannot copy now
/// waits for the next one.
pub(super) fn checkpoint(conn: &Connection, mode: CheckpointMode) {
    let sql = match mode {
        CheckpointMode::Passive => "PRAGMA wal_checkpoint(PASSIVE)",
        CheckpointMode::Truncate => "PRAGMA wal_checkpoint(TRUNCATE)",
    };
    let result = conn.query_row(sql, [], |r| {
        Ok((
            r.get::<_, i64>(0)?,
            r.get::<_, i64>(1)?,
            r.get::<_, i64>(2)?,
        ))
    });
    match (result, mode) {
        (Ok((0, log, copied)), _) if copied >= log => {}
        (Ok((busy, log, copied)), CheckpointMode::Passive) => {
            tracing::debug!(busy, log, copied, "WAL checkpoint copied part of the log")
        }
        (Ok((busy, log, copied)), CheckpointMode::Truncate) => tracing::warn!(
            busy,
            log,
            copied,
            "WAL checkpoint could not finish; retrying after the next write"
        ),
        (Err(e), _) => {
            tracing::warn!(error = %e, "WAL checkpoint failed; retrying after the next write")
        }
    }
}
