//! The most recently posted or fitted recordings, validated once, with the
//! FRF the post computed (default options), so that the usual "post, then
//! fit" workflow neither reads and parses a multi-megabyte document back from
//! the store nor re-validates it, regenerates its PRTS or recomputes its FRF.
//! Recordings never change once stored (they are only deleted), so a cached
//! copy is never stale while the recording exists;
//! [`crate::service::AppState::recording`] checks that it still does in the
//! store on every hit (a delete by a racing request or by another server on
//! the same database would not evict this cache), and deletion evicts it
//! here.
//!
//! The cache is bounded in bytes (the series and FRFs it holds) as well as
//! in entries: the least recently used go first, and a recording larger
//! than the whole bound is not cached at all.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use swayid_core::recording::ValidRecording;
use swayid_core::spectral::{frequency_response_valid, Frf, FrfOptions, SpectralError};

/// Most recordings kept, however small.
pub const CACHED_RECORDINGS: usize = 64;

/// Most bytes of series and FRFs kept (a 2-minute 1 kHz recording with
/// its FRF is about 3 MB; a 1-hour one about 75 MB).
pub const CACHE_BYTES: usize = 128 * 1024 * 1024;

/// A recording as the cache keeps it: validated, with its FRF under the
/// default options (what `POST /v1/recordings` computed, and what a fit
/// without FRF options uses).
#[derive(Debug)]
pub struct CachedRecording {
    pub valid: ValidRecording,
    default_frf: Option<Arc<Frf>>,
}

impl CachedRecording {
    /// `valid` with `default_frf`, its FRF under [`FrfOptions::default`]
    /// (computed here when not given; `None` if it cannot be).
    pub fn new(valid: ValidRecording, default_frf: Option<Frf>) -> Self {
        let default_frf = default_frf
            .or_else(|| frequency_response_valid(&valid, &FrfOptions::default()).ok())
            .map(Arc::new);
        CachedRecording { valid, default_frf }
    }

    /// The FRF under `options`: the kept one for the default options,
    /// otherwise computed from the validated recording.
    pub fn frf(&self, options: &FrfOptions) -> Result<Arc<Frf>, SpectralError> {
        match &self.default_frf {
            Some(frf) if *options == FrfOptions::default() => Ok(Arc::clone(frf)),
            _ => frequency_response_valid(&self.valid, options).map(Arc::new),
        }
    }

    /// Bytes held: the series and the kept FRF.
    pub fn bytes(&self) -> usize {
        self.valid.heap_bytes() + self.default_frf.as_ref().map_or(0, |f| f.heap_bytes())
    }
}

struct Entry {
    id: String,
    recording: Arc<CachedRecording>,
    bytes: usize,
}

pub struct RecordingCache {
    entries: Mutex<VecDeque<Entry>>,
    max_entries: usize,
    max_bytes: usize,
}

impl Default for RecordingCache {
    fn default() -> Self {
        RecordingCache::with_bounds(CACHED_RECORDINGS, CACHE_BYTES)
    }
}

impl RecordingCache {
    /// A cache of at most `max_entries` recordings and `max_bytes` bytes.
    pub fn with_bounds(max_entries: usize, max_bytes: usize) -> Self {
        RecordingCache {
            entries: Mutex::new(VecDeque::new()),
            max_entries,
            max_bytes,
        }
    }

    fn entries(&self) -> std::sync::MutexGuard<'_, VecDeque<Entry>> {
        // The queue is valid after any panic (every operation is one push
        // or removal), so a poisoned lock is still usable.
        self.entries.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn get(&self, id: &str) -> Option<Arc<CachedRecording>> {
        let mut entries = self.entries();
        let index = entries.iter().position(|entry| entry.id == id)?;
        // Most recently used first.
        let entry = entries.remove(index)?;
        let recording = Arc::clone(&entry.recording);
        entries.push_front(entry);
        Some(recording)
    }

    pub fn insert(&self, id: String, recording: Arc<CachedRecording>) {
        let bytes = recording.bytes();
        let mut entries = self.entries();
        entries.retain(|entry| entry.id != id);
        if bytes > self.max_bytes {
            return;
        }
        entries.push_front(Entry {
            id,
            recording,
            bytes,
        });
        let mut total: usize = entries.iter().map(|e| e.bytes).sum();
        while entries.len() > self.max_entries || total > self.max_bytes {
            match entries.pop_back() {
                Some(evicted) => total -= evicted.bytes,
                None => break,
            }
        }
    }

    pub fn remove(&self, id: &str) {
        self.entries().retain(|entry| entry.id != id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swayid_core::recording::Recording;

    /// A valid recording of `samples` samples (cycles of 4), without FRF.
    fn cached(samples: usize) -> Arc<CachedRecording> {
        let stimulus: Vec<f64> = (0..samples)
            .map(|i| if i % 4 < 2 { 1.0 } else { -1.0 })
            .collect();
        let mut recording = Recording::new(4.0, stimulus.clone(), stimulus);
        recording.cycle_samples = Some(4);
        Arc::new(CachedRecording {
            valid: ValidRecording::new(recording).unwrap(),
            default_frf: None,
        })
    }

    #[test]
    fn keeps_the_most_recently_used_and_forgets_removed() {
        let cache = RecordingCache::with_bounds(8, CACHE_BYTES);
        let recording = cached(8);
        for k in 0..8 + 2 {
            cache.insert(format!("r{k}"), Arc::clone(&recording));
        }
        assert!(cache.get("r0").is_none());
        assert!(cache.get("r1").is_none());
        // r2 is now the most recently used; r3 the least.
        assert!(cache.get("r2").is_some());
        cache.insert("new".into(), Arc::clone(&recording));
        assert!(cache.get("r3").is_none());
        assert!(cache.get("r2").is_some());
        cache.remove("r2");
        assert!(cache.get("r2").is_none());
    }

    #[test]
    fn bounded_in_bytes() {
        // Two series of 400 samples: 6 400 bytes, plus one cycle start of 8
        // bytes per series for each of the 99 analysed cycles of 4.
        let entry = cached(400);
        assert_eq!(entry.bytes(), 16 * 400 + 8 * 2 * 99);
        let cache = RecordingCache::with_bounds(100, 3 * entry.bytes());
        for k in 0..3 {
            cache.insert(format!("r{k}"), Arc::clone(&entry));
        }
        assert!(cache.get("r0").is_some());
        // A fourth does not fit: the least recently used (r1) goes.
        cache.insert("r3".into(), Arc::clone(&entry));
        assert!(cache.get("r1").is_none());
        assert!(["r0", "r2", "r3"].iter().all(|id| cache.get(id).is_some()));
        // One larger than the whole bound is not kept, and evicts nothing.
        cache.insert("huge".into(), cached(1600));
        assert!(cache.get("huge").is_none());
        assert!(["r0", "r2", "r3"].iter().all(|id| cache.get(id).is_some()));
    }
}
