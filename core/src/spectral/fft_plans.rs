//! Real FFT plans, kept per transform length for every transform the science
//! core runs again and again (the per-cycle spectra, the VAF's periodic
//! response), so that each length is planned once per process.
//!
//! Planning a transform (its twiddle factors and algorithm choice) costs
//! about as much as running it. A fresh planner makes the same plan for the
//! same length, so a cached plan gives the same numbers to the bit. A lab or
//! a service sees few cycle lengths; the bound keeps one that sees many from
//! growing without limit.

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::{Arc, Mutex, PoisonError};

/// Plans kept for this many lengths, per direction.
const CACHED_LENGTHS: usize = 8;

/// Plans by length, most recently used last.
struct PlanCache<T: ?Sized>(Mutex<Vec<(usize, Arc<T>)>>);

impl<T: ?Sized> PlanCache<T> {
    const fn new() -> Self {
        PlanCache(Mutex::new(Vec::new()))
    }

    fn get(&self, n: usize, plan: impl FnOnce() -> Arc<T>) -> Arc<T> {
        // Every change to the list is a single push or remove, so a panic
        // elsewhere while the lock was held cannot leave it inconsistent: a
        // poisoned lock is still usable.
        let lock = || self.0.lock().unwrap_or_else(PoisonError::into_inner);
        {
            let mut plans = lock();
            if let Some(i) = plans.iter().position(|(len, _)| *len == n) {
                let entry = plans.remove(i);
                let found = Arc::clone(&entry.1);
                plans.push(entry);
                return found;
            }
        }
        // Planned without the lock, so other lengths are not held up meanwhile.
        let planned = plan();
        let mut plans = lock();
        if !plans.iter().any(|(len, _)| *len == n) {
            if plans.len() == CACHED_LENGTHS {
                plans.remove(0);
            }
            plans.push((n, Arc::clone(&planned)));
        }
        planned
    }
}

static FORWARD: PlanCache<dyn RealToComplex<f64>> = PlanCache::new();
static INVERSE: PlanCache<dyn ComplexToReal<f64>> = PlanCache::new();

/// The real-to-complex plan of length `n`.
pub fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    FORWARD.get(n, || RealFftPlanner::<f64>::new().plan_fft_forward(n))
}

/// The complex-to-real plan of length `n`.
pub fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    INVERSE.get(n, || RealFftPlanner::<f64>::new().plan_fft_inverse(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_is_planned_once_and_the_oldest_length_is_dropped() {
        let cache: PlanCache<usize> = PlanCache::new();
        let planned = std::cell::Cell::new(0);
        let get = |n: usize| {
            *cache.get(n, || {
                planned.set(planned.get() + 1);
                Arc::new(n)
            })
        };
        assert_eq!(get(5), 5);
        assert_eq!(get(5), 5);
        assert_eq!(planned.get(), 1);
        for n in 100..100 + CACHED_LENGTHS {
            get(n);
        }
        // 5 was the least recently used of nine lengths: planned again.
        assert_eq!(planned.get(), 1 + CACHED_LENGTHS);
        get(5);
        assert_eq!(planned.get(), 2 + CACHED_LENGTHS);
        // The most recent lengths are still there.
        get(100 + CACHED_LENGTHS - 1);
        assert_eq!(planned.get(), 2 + CACHED_LENGTHS);
    }
}
