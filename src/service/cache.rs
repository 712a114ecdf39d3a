//! The few most recently posted or fitted recordings, parsed, so that the
//! usual "post, then fit" workflow does not read and parse a multi-megabyte
//! document back from the store. Recordings never change once stored (they
//! are only deleted), so a cached copy is never stale while the recording
//! exists; [`crate::service::AppState::recording`] checks that it still does
//! in the store on every hit (a delete by a racing request or by another
//! server on the same database would not evict this cache), and deletion
//! evicts it here.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use swayid_core::recording::Recording;

/// How many parsed recordings are kept (a 2-minute 1 kHz recording is about
/// 2 MB of samples).
pub const CACHED_RECORDINGS: usize = 8;

#[derive(Default)]
pub struct RecordingCache {
    entries: Mutex<VecDeque<(String, Arc<Recording>)>>,
}

impl RecordingCache {
    fn entries(&self) -> std::sync::MutexGuard<'_, VecDeque<(String, Arc<Recording>)>> {
        // The queue is valid after any panic (every operation is one push
        // or removal), so a poisoned lock is still usable.
        self.entries.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn get(&self, id: &str) -> Option<Arc<Recording>> {
        self.entries()
            .iter()
            .find(|(key, _)| key == id)
            .map(|(_, recording)| Arc::clone(recording))
    }

    pub fn insert(&self, id: String, recording: Arc<Recording>) {
        let mut entries = self.entries();
        entries.retain(|(key, _)| *key != id);
        entries.push_front((id, recording));
        entries.truncate(CACHED_RECORDINGS);
    }

    pub fn remove(&self, id: &str) {
        self.entries().retain(|(key, _)| key != id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_most_recent_and_forgets_removed() {
        let cache = RecordingCache::default();
        let recording = Arc::new(Recording::new(100.0, vec![0.0], vec![0.0]));
        for k in 0..CACHED_RECORDINGS + 2 {
            cache.insert(format!("r{k}"), Arc::clone(&recording));
        }
        assert!(cache.get("r0").is_none());
        assert!(cache.get("r1").is_none());
        assert!(cache.get("r2").is_some());
        assert!(cache.get(&format!("r{}", CACHED_RECORDINGS + 1)).is_some());
        cache.remove("r2");
        assert!(cache.get("r2").is_none());
    }
}
