//! The SQLite store's group commit: writes waiting together commit in one
//! transaction, each in its own savepoint, and are acknowledged only after
//! that commit. Many concurrent writers are all acknowledged and all there
//! after reopening; a write that fails in a batch (after writing part of
//! itself) takes nothing of the others with it and leaves nothing of itself;
//! and a full queue refuses at once. (That a write acknowledged by a
//! `swayid serve` is in the file after a SIGKILL, under eight clients whose
//! writes the writer groups, is `serve_binary`'s.)
//!
//! To put writes in one batch for certain, another connection holds the
//! file's write lock: the writer takes the first write and waits for the
//! lock (the busy timeout is 10 s), the others queue up behind it, and when
//! the lock is released they form the next batch.

use crate::store_suite::recording;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use swayid::store::sqlite::{WriteLimits, DEFAULT_WAL_LIMIT_BYTES};
use swayid::store::{FitTarget, NewFit, NewGroup, RecordingQuery, SqliteStore, Store, StoreError};

/// Another connection holding the database's write lock until dropped.
struct WriteLock(rusqlite::Connection);

impl WriteLock {
    fn take(path: &Path) -> WriteLock {
        let conn = rusqlite::Connection::open(path).unwrap();
        conn.execute_batch("BEGIN IMMEDIATE").unwrap();
        WriteLock(conn)
    }
}

impl Drop for WriteLock {
    fn drop(&mut self) {
        self.0.execute_batch("ROLLBACK").unwrap();
    }
}

/// Long enough for the writer to take what is queued, or for spawned
/// writes to be queued.
async fn settle() {
    tokio::time::sleep(Duration::from_millis(300)).await;
}

fn count(path: &Path, table: &str) -> i64 {
    rusqlite::Connection::open(path)
        .unwrap()
        .query_row(&format!("SELECT count(*) FROM {table}"), [], |r| r.get(0))
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn many_concurrent_writers_are_all_acknowledged_and_all_there_after_reopening() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.db");
    let store = Arc::new(SqliteStore::open(&path).unwrap());
    let lock = WriteLock::take(&path);
    let first = {
        let store = Arc::clone(&store);
        tokio::spawn(async move { store.insert_recording(recording("w", "first", 0)).await })
    };
    settle().await;
    let writers: Vec<_> = (1..=40)
        .map(|k| {
            let store = Arc::clone(&store);
            tokio::spawn(async move {
                store
                    .insert_recording(recording("w", &format!("c{k}"), k))
                    .await
            })
        })
        .collect();
    settle().await;
    let batches_before = store.write_batches();
    drop(lock);
    let mut ids = vec![first.await.unwrap().unwrap().id];
    for writer in writers {
        ids.push(writer.await.unwrap().unwrap().id);
    }
    // The first write alone, then the 40 that queued behind it together.
    let batches = store.write_batches() - batches_before;
    assert!(batches <= 2, "41 writes took {batches} batches");
    drop(store);

    let store = SqliteStore::open(&path).unwrap();
    for (k, id) in ids.iter().enumerate() {
        let got = store.get_recording(id.clone()).await.unwrap();
        assert_eq!(got.signals.response, vec![0.1, k as f64], "{id}");
    }
    let page = store
        .list_recordings(RecordingQuery {
            limit: 100,
            ..RecordingQuery::default()
        })
        .await
        .unwrap();
    assert_eq!(page.total, 41);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_failing_write_in_a_batch_loses_none_of_the_others_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.db");
    let store = Arc::new(SqliteStore::open(&path).unwrap());
    let member = store
        .insert_recording(recording("m", "member", 1))
        .await
        .unwrap()
        .id;
    let lock = WriteLock::take(&path);
    let probe = {
        let store = Arc::clone(&store);
        tokio::spawn(async move { store.check_writable().await })
    };
    settle().await;
    let a = {
        let store = Arc::clone(&store);
        tokio::spawn(async move { store.insert_recording(recording("a", "x", 2)).await })
    };
    // Both members exist, so the group row and its first member are
    // written before the second member breaks UNIQUE (group_id,
    // recording_id): the savepoint must take those two rows back.
    let group = {
        let store = Arc::clone(&store);
        let member = member.clone();
        tokio::spawn(async move {
            store
                .insert_group(NewGroup {
                    label: "twice".into(),
                    recording_ids: vec![member.clone(), member],
                    request: "{}".into(),
                    created_by_token: None,
                })
                .await
        })
    };
    let fit = {
        let store = Arc::clone(&store);
        tokio::spawn(async move {
            store
                .insert_fit(NewFit {
                    target: FitTarget::Recording("no-such-recording".into()),
                    model: "ic".into(),
                    request: "{}".into(),
                    report: "{}".into(),
                    frf_model: None,
                    created_by_token: None,
                })
                .await
        })
    };
    let b = {
        let store = Arc::clone(&store);
        tokio::spawn(async move { store.insert_recording(recording("b", "x", 3)).await })
    };
    settle().await;
    let batches_before = store.write_batches();
    drop(lock);
    probe.await.unwrap().unwrap();
    let a = a.await.unwrap().unwrap().id;
    let group = group.await.unwrap();
    assert!(
        matches!(&group, Err(StoreError::Database(m)) if m.contains("UNIQUE")),
        "{group:?}"
    );
    let fit = fit.await.unwrap();
    assert!(
        matches!(&fit, Err(StoreError::NotFound { entity: "recording", id }) if id == "no-such-recording"),
        "{fit:?}"
    );
    let b = b.await.unwrap().unwrap().id;
    assert!(store.write_batches() - batches_before <= 2);
    drop(store);

    let store = SqliteStore::open(&path).unwrap();
    for (id, n) in [(&member, 1.0), (&a, 2.0), (&b, 3.0)] {
        let got = store.get_recording(id.clone()).await.unwrap();
        assert_eq!(got.signals.response, vec![0.1, n]);
    }
    drop(store);
    assert_eq!(count(&path, "recordings"), 3);
    assert_eq!(count(&path, "groups"), 0);
    assert_eq!(count(&path, "group_members"), 0);
    assert_eq!(count(&path, "fits"), 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_write_queue_refuses_at_once_and_keeps_what_it_took() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.db");
    let limits = WriteLimits {
        queued_writes: 2,
        ..WriteLimits::default()
    };
    let store =
        Arc::new(SqliteStore::open_with_limits(&path, DEFAULT_WAL_LIMIT_BYTES, limits).unwrap());
    let lock = WriteLock::take(&path);
    let spawn = |k: usize| {
        let store = Arc::clone(&store);
        tokio::spawn(async move {
            store
                .insert_recording(recording("q", &format!("c{k}"), k))
                .await
        })
    };
    // The first is taken by the writer (waiting for the lock), the next
    // two wait in the queue, which is then full.
    let taken = spawn(0);
    settle().await;
    let queued = [spawn(1), spawn(2)];
    settle().await;
    let refused = store.insert_recording(recording("q", "c3", 3)).await;
    match &refused {
        Err(StoreError::Unavailable(message)) => assert!(
            message.contains("2 writes") && message.contains("at most 2 writes"),
            "{message}"
        ),
        other => panic!("expected Unavailable, got {other:?}"),
    }
    drop(lock);
    taken.await.unwrap().unwrap();
    for write in queued {
        write.await.unwrap().unwrap();
    }
    // Room again.
    store
        .insert_recording(recording("q", "c4", 4))
        .await
        .unwrap();
    drop(store);
    assert_eq!(count(&path, "recordings"), 4);
}
