//! Values the science core derives again and again from few distinct
//! inputs (an FFT plan per transform length, a PRTS's ideal period per spec
//! and sample rate), kept per input for the process, most recently used
//! last.
//!
//! A derived value is a pure function of its key, so a kept one gives the
//! same numbers to the bit as a fresh one. A lab or a service sees few
//! distinct keys; the bounds, on entries and on bytes, keep one that sees
//! many (or one very long cycle) from holding memory without limit. A value
//! larger than the byte bound is handed out but not kept.

use std::convert::Infallible;
use std::sync::{Arc, Mutex, PoisonError};

/// Values by key, at most `max_entries` of them and `max_bytes` in all.
pub(crate) struct Memo<K, V: ?Sized> {
    entries: Mutex<Vec<Entry<K, V>>>,
    max_entries: usize,
    max_bytes: usize,
    /// About the heap bytes a value holds, for the byte bound (an estimate
    /// where the value's own layout is not known, as for an FFT plan).
    weigh: fn(&V) -> usize,
}

struct Entry<K, V: ?Sized> {
    key: K,
    value: Arc<V>,
    bytes: usize,
}

impl<K: PartialEq + Clone, V: ?Sized> Memo<K, V> {
    pub(crate) const fn new(max_entries: usize, max_bytes: usize, weigh: fn(&V) -> usize) -> Self {
        Memo {
            entries: Mutex::new(Vec::new()),
            max_entries,
            max_bytes,
            weigh,
        }
    }

    /// The value kept for `key`, or else the one `derive` makes (kept when
    /// it fits the bounds, dropping the least recently used ones). A
    /// failure is handed back and not kept.
    pub(crate) fn get<E>(
        &self,
        key: &K,
        derive: impl FnOnce() -> Result<Arc<V>, E>,
    ) -> Result<Arc<V>, E> {
        // Every change to the list is a single push or remove, so a panic
        // elsewhere while the lock was held cannot leave it inconsistent: a
        // poisoned lock is still usable.
        let lock = || self.entries.lock().unwrap_or_else(PoisonError::into_inner);
        {
            let mut entries = lock();
            if let Some(i) = entries.iter().position(|e| e.key == *key) {
                let entry = entries.remove(i);
                let found = Arc::clone(&entry.value);
                entries.push(entry);
                return Ok(found);
            }
        }
        // Derived without the lock, so other keys are not held up meanwhile.
        let value = derive()?;
        let bytes = (self.weigh)(&value);
        if bytes > self.max_bytes {
            return Ok(value);
        }
        if self.max_entries == 0 {
            return Ok(value);
        }
        // Dropped once the lock is released: freeing a large value need not
        // hold up the other keys.
        let mut dropped = Vec::new();
        let mut entries = lock();
        if !entries.iter().any(|e| e.key == *key) {
            let mut held: usize = entries.iter().map(|e| e.bytes).sum();
            while !entries.is_empty()
                && (entries.len() >= self.max_entries || held + bytes > self.max_bytes)
            {
                let oldest = entries.remove(0);
                held -= oldest.bytes;
                dropped.push(oldest);
            }
            entries.push(Entry {
                key: key.clone(),
                value: Arc::clone(&value),
                bytes,
            });
        }
        drop(entries);
        drop(dropped);
        Ok(value)
    }

    /// [`Memo::get`] for a value whose derivation cannot fail.
    pub(crate) fn get_infallible(&self, key: &K, derive: impl FnOnce() -> Arc<V>) -> Arc<V> {
        let Ok(value) = self.get(key, || Ok::<_, Infallible>(derive()));
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A memo of `n ↦ vec![0; n]` weighed by its length, counting how
    /// often a value was derived.
    struct Counting {
        memo: Memo<usize, Vec<u8>>,
        derived: Cell<usize>,
    }

    impl Counting {
        fn new(max_entries: usize, max_bytes: usize) -> Self {
            Counting {
                memo: Memo::new(max_entries, max_bytes, |v| v.len()),
                derived: Cell::new(0),
            }
        }

        /// The value's length, as handed out.
        fn get(&self, n: usize) -> usize {
            self.memo
                .get_infallible(&n, || {
                    self.derived.set(self.derived.get() + 1);
                    Arc::new(vec![0; n])
                })
                .len()
        }

        fn derived(&self) -> usize {
            self.derived.get()
        }
    }

    #[test]
    fn a_key_is_derived_once_and_the_least_recently_used_goes_first() {
        let memo = Counting::new(3, 10);
        assert_eq!(memo.get(1), 1);
        assert_eq!(memo.get(1), 1);
        assert_eq!(memo.derived(), 1);
        memo.get(2);
        memo.get(3);
        // 1 is used again, so 2 is the least recently used when a fourth
        // entry comes.
        memo.get(1);
        memo.get(4);
        assert_eq!(memo.derived(), 4);
        memo.get(1);
        memo.get(4);
        assert_eq!(memo.derived(), 4, "1 and 4 are kept");
        memo.get(2);
        assert_eq!(memo.derived(), 5, "2 was dropped for 4");
    }

    #[test]
    fn the_byte_bound_drops_old_entries_and_never_keeps_a_value_larger_than_it() {
        let memo = Counting::new(8, 10);
        memo.get(4);
        memo.get(5);
        // 4 + 5 + 6 > 10: 4 goes, then 5 (5 + 6 is still over).
        memo.get(6);
        assert_eq!(memo.derived(), 3);
        memo.get(6);
        assert_eq!(memo.derived(), 3, "6 is kept");
        memo.get(5);
        assert_eq!(memo.derived(), 4, "5 was dropped");
        // Larger than the whole bound: handed out every time, never kept,
        // and what is kept stays.
        assert_eq!(memo.get(11), 11);
        assert_eq!(memo.get(11), 11);
        assert_eq!(memo.derived(), 6);
        memo.get(5);
        assert_eq!(memo.derived(), 6, "5 is still kept");
    }

    #[test]
    fn a_memo_of_no_entries_keeps_nothing() {
        let memo = Counting::new(0, 10);
        memo.get(1);
        memo.get(1);
        assert_eq!(memo.derived(), 2);
    }

    #[test]
    fn a_failure_is_not_kept() {
        let memo = Counting::new(8, 10);
        assert_eq!(memo.memo.get(&1, || Err("no")).err(), Some("no"));
        assert_eq!(memo.get(1), 1);
        assert_eq!(memo.derived(), 1);
    }
}
