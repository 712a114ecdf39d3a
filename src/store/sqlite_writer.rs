//! The SQLite store's one writer: a thread that owns the write connection
//! and commits the writes queued meanwhile together (group commit).
//!
//! With `synchronous=FULL` every commit waits for the WAL's fsync, and one
//! write per transaction made every request pay its own. The writer takes
//! every write waiting in the queue (up to [`WriteLimits::batch_writes`] and
//! [`WriteLimits::batch_bytes`]), runs each inside a `SAVEPOINT` of one
//! `BEGIN IMMEDIATE` transaction, commits once and only then answers them
//! all. Durability is unchanged: no write is acknowledged before the commit
//! that holds it has returned, and that commit is as durable as before (the
//! same `synchronous=FULL` fsync, once for the batch). A write that fails
//! (a missing target, a group in use, a constraint) rolls back only its own
//! savepoint and gets its own error; the others commit. A failure that ends
//! the whole transaction (the commit itself on a full disk, an I/O error
//! that makes SQLite roll back) gives every write of the batch that error:
//! none of them was kept.
//!
//! The queue is bounded ([`WriteLimits::queued_writes`],
//! [`WriteLimits::queued_bytes`]): a write beyond it is refused at once with
//! [`StoreError::Unavailable`] (the service's 503 with `Retry-After`), as
//! the service's own queues refuse work beyond their bounds.

use super::{StoreError, StoreFuture};
use rusqlite::{Connection, TransactionBehavior};
use std::collections::VecDeque;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// The bounds of the writer's queue and of one batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteLimits {
    /// Writes waiting at most (the one being committed not counted).
    pub queued_writes: usize,
    /// Bytes of waiting writes at most (documents, signals, reports); one
    /// write larger than this is still taken when the queue is empty.
    pub queued_bytes: usize,
    /// Writes committed together at most.
    pub batch_writes: usize,
    /// Bytes committed together at most; a write larger than this goes in
    /// a batch of its own.
    pub batch_bytes: usize,
}

impl Default for WriteLimits {
    /// 256 writes or 256 MiB waiting; batches of at most 64 writes and
    /// 32 MiB (the WAL's default bound: a batch is about one WAL's worth).
    fn default() -> Self {
        WriteLimits {
            queued_writes: 256,
            queued_bytes: 256 * 1024 * 1024,
            batch_writes: 64,
            batch_bytes: 32 * 1024 * 1024,
        }
    }
}

/// A queued write as the writer sees it, whatever its result type.
trait Pending: Send {
    /// Runs the write's statements on the connection (inside its savepoint);
    /// on failure a copy of its error, which stays its own answer.
    fn run(&mut self, conn: &Connection) -> Result<(), StoreError>;
    /// Answers the caller once the batch is over: the write's own result,
    /// or `batch_error` when the batch did not commit (in place of a
    /// success, or for a write that never ran). Whether the answer was a
    /// success, a failure for want of space or access, or another failure.
    fn answer(self: Box<Self>, batch_error: Option<&StoreError>) -> Answered;
}

/// What a write was answered, for the store's readiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Answered {
    Stored,
    /// `Full` or `Unavailable`: the store may not take writes now.
    Refused,
    Failed,
}

struct Write<T, F> {
    work: Option<F>,
    result: Option<Result<T, StoreError>>,
    reply: tokio::sync::oneshot::Sender<Result<T, StoreError>>,
}

impl<T, F> Pending for Write<T, F>
where
    T: Send + 'static,
    F: FnOnce(&Connection) -> Result<T, StoreError> + Send + 'static,
{
    fn run(&mut self, conn: &Connection) -> Result<(), StoreError> {
        let Some(work) = self.work.take() else {
            return Err(StoreError::Worker("a write was run twice".into()));
        };
        let result = work(conn);
        let outcome = match &result {
            Ok(_) => Ok(()),
            Err(e) => Err(e.clone()),
        };
        self.result = Some(result);
        outcome
    }

    fn answer(self: Box<Self>, batch_error: Option<&StoreError>) -> Answered {
        let result = match (self.result, batch_error) {
            (Some(Err(own)), _) => Err(own),
            (_, Some(batch)) => Err(batch.clone()),
            (Some(Ok(value)), None) => Ok(value),
            (None, None) => Err(StoreError::Worker(
                "the write panicked in the store's writer".into(),
            )),
        };
        let answered = match &result {
            Ok(_) => Answered::Stored,
            Err(StoreError::Full(_) | StoreError::Unavailable(_)) => Answered::Refused,
            Err(_) => Answered::Failed,
        };
        // The caller may have gone away; the write's fate is the same.
        let _ = self.reply.send(result);
        answered
    }
}

struct Job {
    bytes: usize,
    pending: Box<dyn Pending>,
}

#[derive(Default)]
struct Queue {
    jobs: VecDeque<Job>,
    bytes: usize,
    closed: bool,
}

/// What the store's handles and the writer thread share.
struct Shared {
    queue: Mutex<Queue>,
    wake: Condvar,
    limits: WriteLimits,
    batches: AtomicU64,
}

impl Shared {
    fn queue(&self) -> MutexGuard<'_, Queue> {
        // The queue is only pushed to and popped from; a panic elsewhere
        // while holding the lock leaves it consistent.
        self.queue.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn push(&self, job: Job) -> Result<(), StoreError> {
        let mut queue = self.queue();
        let limits = &self.limits;
        if queue.closed {
            return Err(StoreError::Worker("the store is closed".into()));
        }
        if queue.jobs.len() >= limits.queued_writes
            || (!queue.jobs.is_empty() && queue.bytes + job.bytes > limits.queued_bytes)
        {
            return Err(StoreError::Unavailable(format!(
                "{} writes ({} bytes) are already waiting for the database (at most {} writes, {} bytes); retry later",
                queue.jobs.len(),
                queue.bytes,
                limits.queued_writes,
                limits.queued_bytes
            )));
        }
        queue.bytes += job.bytes;
        queue.jobs.push_back(job);
        drop(queue);
        self.wake.notify_one();
        Ok(())
    }

    /// The next batch: every waiting write within the batch bounds (at least
    /// one); `None` once the store is closed and the queue empty.
    fn next_batch(&self) -> Option<Vec<Job>> {
        let mut queue = self.queue();
        while queue.jobs.is_empty() {
            if queue.closed {
                return None;
            }
            queue = self.wake.wait(queue).unwrap_or_else(|p| p.into_inner());
        }
        let (mut batch, mut bytes) = (Vec::new(), 0usize);
        while let Some(job) = queue.jobs.front() {
            if !batch.is_empty()
                && (batch.len() >= self.limits.batch_writes
                    || bytes + job.bytes > self.limits.batch_bytes)
            {
                break;
            }
            bytes += job.bytes;
            if let Some(job) = queue.jobs.pop_front() {
                batch.push(job);
            }
        }
        queue.bytes -= bytes;
        Some(batch)
    }
}

/// What the writer did with one batch, after answering it.
pub(super) struct BatchDone<'a> {
    /// The answers given, in order.
    pub answers: &'a [Answered],
    /// Whether the batch committed.
    pub committed: bool,
    /// About how many bytes its writes stored (their queued sizes).
    pub bytes: usize,
}

/// Called after every batch.
pub(super) type AfterBatch = Box<dyn FnMut(&Connection, &BatchDone<'_>) + Send>;

/// The handle on the writer thread; dropping it lets the thread commit
/// what is queued and waits for it to close the connection.
pub(super) struct Writer {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl Writer {
    /// Starts the writer thread on `conn`; `after_batch` runs on it after
    /// every batch (readiness, the WAL's bound).
    pub(super) fn start(
        conn: Connection,
        limits: WriteLimits,
        after_batch: AfterBatch,
    ) -> Result<Writer, StoreError> {
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue::default()),
            wake: Condvar::new(),
            limits,
            batches: AtomicU64::new(0),
        });
        let thread_shared = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("swayid-sqlite-writer".into())
            .spawn(move || write_loop(&thread_shared, conn, after_batch))
            .map_err(|e| StoreError::Worker(format!("starting the database writer: {e}")))?;
        Ok(Writer {
            shared,
            thread: Some(thread),
        })
    }

    /// Queues `work` (about `bytes` large) and resolves once the batch
    /// holding it has committed, with its result. The write is queued when
    /// the future is first polled.
    pub(super) fn submit<T, F>(&self, bytes: usize, work: F) -> StoreFuture<'static, T>
    where
        T: Send + 'static,
        F: FnOnce(&Connection) -> Result<T, StoreError> + Send + 'static,
    {
        let shared = Arc::clone(&self.shared);
        Box::pin(async move {
            let (reply, answer) = tokio::sync::oneshot::channel();
            shared.push(Job {
                bytes,
                pending: Box::new(Write {
                    work: Some(work),
                    result: None,
                    reply,
                }),
            })?;
            answer
                .await
                .map_err(|_| StoreError::Worker("the database writer stopped".into()))?
        })
    }

    /// Batches committed (or attempted) since the store was opened.
    pub(super) fn batches(&self) -> u64 {
        self.shared.batches.load(Ordering::Relaxed)
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        self.shared.queue().closed = true;
        self.shared.wake.notify_all();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn write_loop(shared: &Shared, mut conn: Connection, mut after_batch: AfterBatch) {
    while let Some(mut batch) = shared.next_batch() {
        let error = run_batch(&mut conn, &mut batch).err();
        shared.batches.fetch_add(1, Ordering::Relaxed);
        let bytes = batch.iter().map(|job| job.bytes).sum();
        let answers: Vec<Answered> = batch
            .into_iter()
            .map(|job| job.pending.answer(error.as_ref()))
            .collect();
        after_batch(
            &conn,
            &BatchDone {
                answers: &answers,
                committed: error.is_none(),
                bytes,
            },
        );
    }
}

/// Runs every write of the batch in its own savepoint of one transaction
/// and commits it; `Err` when the transaction as a whole did not commit.
fn run_batch(conn: &mut Connection, batch: &mut [Job]) -> Result<(), StoreError> {
    let mut tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
    for job in batch.iter_mut() {
        let savepoint = tx.savepoint()?;
        let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| job.pending.run(&savepoint)))
            .unwrap_or_else(|_| {
                Err(StoreError::Worker(
                    "a write panicked in the database writer".into(),
                ))
            });
        match outcome {
            Ok(()) => savepoint.commit()?,
            Err(error) => {
                // Dropping the savepoint rolls it back and releases it.
                drop(savepoint);
                // Some errors (a full disk, an I/O error) make SQLite roll
                // back the whole transaction: what the batch's earlier
                // writes did is gone with it.
                if tx.is_autocommit() {
                    return Err(error);
                }
            }
        }
    }
    tx.commit()?;
    Ok(())
}
