//! The bounded queue of CPU-heavy work (parsing large documents, FRFs, fits,
//! simulations, plots). At most `workers` jobs run at once on tokio's
//! blocking pool and at most `max_queued` more wait for a worker; a job
//! beyond that is refused at once with 503 and `Retry-After`, so a flood of
//! heavy requests costs a bounded amount of CPU, threads and memory and the
//! light endpoints keep answering.
//!
//! Each admitted job carries a [`Cancel`] flag and a time budget counted from
//! admission. The flag is set when the budget runs out (the request then gets
//! 504), when the request future is dropped because the client went away, and
//! at shutdown; the science core's loops check it between steps. A job keeps
//! its worker until its closure returns, so work that is still running after
//! its request was answered keeps counting against the limit.

use super::error::ApiError;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use swayid_core::cancel::Cancel;
use tokio::sync::Semaphore;

/// Why a job is refused.
const QUEUE_FULL: &str = "the server is busy with other heavy requests (parsing, FRFs, fits, simulations, plots) and its queue is full (--max-queued-jobs); retry later";

/// The heavy-work queue of one server.
pub struct Jobs {
    /// Permits for running and waiting jobs together (`workers + max_queued`).
    admitted: Arc<Semaphore>,
    /// Permits for running jobs (`workers`).
    running: Arc<Semaphore>,
    budget: Duration,
    /// The flags of admitted jobs, so that shutdown can cancel them all.
    live: Mutex<HashMap<u64, Cancel>>,
    next_id: AtomicU64,
    /// `workers` and `workers + max_queued`, to read depths off the
    /// semaphores.
    workers: usize,
    capacity: usize,
    /// Jobs refused because the queue was full, since start.
    refused: AtomicU64,
}

/// Removes a job's flag from [`Jobs::live`] and sets it when the job's
/// request future is dropped (finished, timed out or abandoned by its client):
/// work still running then stops at its next check.
struct JobGuard<'a> {
    jobs: &'a Jobs,
    id: u64,
    cancel: Cancel,
}

impl Drop for JobGuard<'_> {
    fn drop(&mut self) {
        self.cancel.cancel();
        self.jobs.live().remove(&self.id);
    }
}

impl Jobs {
    /// `workers` jobs run at once (at least one), `max_queued` more wait,
    /// each within `budget` from its admission.
    pub fn new(workers: usize, max_queued: usize, budget: Duration) -> Jobs {
        let workers = workers.max(1);
        Jobs {
            admitted: Arc::new(Semaphore::new(workers + max_queued)),
            running: Arc::new(Semaphore::new(workers)),
            budget,
            live: Mutex::default(),
            next_id: AtomicU64::new(0),
            workers,
            capacity: workers + max_queued,
            refused: AtomicU64::new(0),
        }
    }

    fn live(&self) -> std::sync::MutexGuard<'_, HashMap<u64, Cancel>> {
        // Every operation on the map is one insert or removal, so it is
        // valid after any panic.
        self.live.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Whether a new job would be refused now.
    pub fn is_full(&self) -> bool {
        self.admitted.available_permits() == 0
    }

    /// Jobs holding a worker now (including work still running after its
    /// request was answered).
    pub fn running(&self) -> usize {
        self.workers - self.running.available_permits().min(self.workers)
    }

    /// Jobs admitted and waiting for a worker now.
    pub fn waiting(&self) -> usize {
        let admitted = self.capacity - self.admitted.available_permits().min(self.capacity);
        admitted.saturating_sub(self.running())
    }

    /// Jobs refused with 503 since the server started.
    pub fn refused(&self) -> u64 {
        self.refused.load(Ordering::Relaxed)
    }

    /// Jobs admitted and not yet finished (running or waiting).
    pub fn in_flight(&self) -> usize {
        self.live().len()
    }

    /// Sets the flag of every admitted job (shutdown).
    pub fn cancel_all(&self) {
        for cancel in self.live().values() {
            cancel.cancel();
        }
    }

    /// Runs `work` on the blocking pool once a worker is free: 503 at once
    /// if the queue is full, 504 when the time budget runs out first.
    pub async fn run<T, F>(&self, work: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce(&Cancel) -> Result<T, ApiError> + Send + 'static,
    {
        let admission = Arc::clone(&self.admitted)
            .try_acquire_owned()
            .map_err(|_| {
                self.refused.fetch_add(1, Ordering::Relaxed);
                ApiError::overloaded(QUEUE_FULL)
            })?;
        let cancel = Cancel::new();
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        self.live().insert(id, cancel.clone());
        let _guard = JobGuard {
            jobs: self,
            id,
            cancel: cancel.clone(),
        };
        let running = Arc::clone(&self.running);
        let job = async move {
            let worker = running
                .acquire_owned()
                .await
                .map_err(|_| ApiError::overloaded(QUEUE_FULL))?;
            tokio::task::spawn_blocking(move || {
                // Both permits go when the work returns, not when the
                // request is answered.
                let _permits = (admission, worker);
                work(&cancel)
            })
            .await
            .map_err(|e| ApiError::internal(format!("worker task failed: {e}")))?
        };
        match tokio::time::timeout(self.budget, job).await {
            Ok(result) => result,
            Err(_) => Err(ApiError::job_timeout(self.budget)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::StatusCode;

    #[tokio::test]
    async fn refuses_beyond_workers_plus_queue_and_cancels_on_timeout() {
        let jobs = Arc::new(Jobs::new(1, 1, Duration::from_millis(200)));
        let (release, released) = std::sync::mpsc::channel::<()>();
        let released = Arc::new(Mutex::new(released));
        // One running (blocked until released), one waiting: the queue is full.
        let first = {
            let (jobs, released) = (jobs.clone(), released.clone());
            tokio::spawn(async move {
                jobs.run(move |cancel| {
                    let _ = released.lock().unwrap().recv();
                    Ok(cancel.is_cancelled())
                })
                .await
            })
        };
        tokio::time::sleep(Duration::from_millis(20)).await;
        let second = {
            let jobs = jobs.clone();
            tokio::spawn(async move { jobs.run(|_| Ok(true)).await })
        };
        tokio::time::sleep(Duration::from_millis(20)).await;
        assert!(jobs.is_full());
        assert_eq!((jobs.running(), jobs.waiting(), jobs.refused()), (1, 1, 0));
        let refused = jobs.run(|_| Ok(true)).await.unwrap_err();
        assert_eq!(refused.status, StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(jobs.refused(), 1);
        // The budget runs out for both: the first while running, the second
        // while waiting for the worker.
        let first = first.await.unwrap().unwrap_err();
        assert_eq!(first.status, StatusCode::GATEWAY_TIMEOUT);
        let second = second.await.unwrap().unwrap_err();
        assert_eq!(second.status, StatusCode::GATEWAY_TIMEOUT);
        // The timed-out job still holds its worker until its work returns.
        assert!(!jobs.is_full());
        release.send(()).unwrap();
        assert!(jobs.run(|_| Ok(1)).await.is_ok());
        assert_eq!(jobs.in_flight(), 0);
    }

    #[tokio::test]
    async fn a_dropped_request_sets_the_flag() {
        let jobs = Arc::new(Jobs::new(1, 0, Duration::from_secs(30)));
        let (seen, saw) = std::sync::mpsc::channel::<bool>();
        let request = {
            let jobs = jobs.clone();
            tokio::spawn(async move {
                jobs.run(move |cancel| {
                    while !cancel.is_cancelled() {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                    let _ = seen.send(true);
                    Ok(())
                })
                .await
            })
        };
        tokio::time::sleep(Duration::from_millis(50)).await;
        request.abort();
        let cancelled =
            tokio::task::spawn_blocking(move || saw.recv_timeout(Duration::from_secs(30)))
                .await
                .unwrap();
        assert_eq!(cancelled, Ok(true));
    }
}
