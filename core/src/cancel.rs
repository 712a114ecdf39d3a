//! Cooperative cancellation of CPU-bound work. A shell (the HTTP service, on
//! a time budget or a client that went away) holds one side and sets it; the
//! core's loops (multi-start fits, the simulator's integrator, bootstrap
//! resamples) check it between steps and stop with [`Cancelled`]. Checking
//! is one relaxed atomic load, cheap enough for every iteration.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A flag shared between the caller that may cancel and the work that
/// checks it. Cloning shares the same flag.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

/// Work stopped because its [`Cancel`] was set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled: the work's time budget ran out or its client went away")]
pub struct Cancelled;

impl Cancel {
    /// A flag that is not set.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// A flag that is never set, for callers with no budget (the CLI).
    pub fn never() -> Cancel {
        Cancel::default()
    }

    /// Sets the flag; every holder sees it at its next check.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` once the flag is set, for `?` inside loops.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clone_sees_the_cancellation() {
        let cancel = Cancel::new();
        let seen_by_work = cancel.clone();
        assert_eq!(seen_by_work.check(), Ok(()));
        cancel.cancel();
        assert!(seen_by_work.is_cancelled());
        assert_eq!(seen_by_work.check(), Err(Cancelled));
    }
}
