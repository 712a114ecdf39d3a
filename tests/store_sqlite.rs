//! The SQLite store through the `Store` trait: round trips, filters,
//! pagination, cascades, typed errors, migrations, reopening, and concurrent
//! writers losing or duplicating nothing.

use std::collections::HashSet;
use std::sync::Arc;
use swayid::store::{
    FitTarget, NewFit, NewGroup, NewRecording, RecordingQuery, SqliteStore, Store, StoreError,
    SWAYID_VERSION,
};

fn recording(label: &str, condition: &str, n: usize) -> NewRecording {
    NewRecording {
        label: Some(label.into()),
        condition: Some(condition.into()),
        summary: format!(r#"{{"samples":{n}}}"#),
        document: format!(r#"{{"response":[0.1,{n}],"sample_rate_hz":100.0}}"#),
    }
}

#[tokio::test]
async fn recordings_and_fits_round_trip_and_survive_reopening() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nested.db");
    assert!(!path.exists());
    let store = SqliteStore::open(&path).unwrap();
    assert!(path.exists(), "database file is created");
    assert_eq!(store.schema_version().unwrap(), 3);

    let a = store
        .insert_recording(recording("s01", "eyes-closed", 1))
        .await
        .unwrap();
    let b = store
        .insert_recording(recording("s01", "eyes-open", 2))
        .await
        .unwrap();
    let c = store
        .insert_recording(recording("s02", "eyes-closed", 3))
        .await
        .unwrap();
    assert_ne!(a.id, b.id);
    assert!(
        a.created_at.ends_with('Z') && a.created_at.len() == 24,
        "{}",
        a.created_at
    );

    let got = store.get_recording(b.id.clone()).await.unwrap();
    assert_eq!(got.meta, b);
    assert_eq!(
        got.document,
        r#"{"response":[0.1,2],"sample_rate_hz":100.0}"#
    );

    let fit = store
        .insert_fit(NewFit {
            target: FitTarget::Recording(a.id.clone()),
            model: "ic".into(),
            request: r#"{"model":"ic"}"#.into(),
            report: r#"{"cost":0.5}"#.into(),
        })
        .await
        .unwrap();
    assert_eq!(fit.swayid_version, SWAYID_VERSION);
    drop(store);

    let store = SqliteStore::open(&path).unwrap();
    assert_eq!(store.get_recording(b.id.clone()).await.unwrap(), got);
    assert_eq!(store.get_fit(fit.id.clone()).await.unwrap(), fit);
    assert_eq!(
        store
            .list_fits(FitTarget::Recording(a.id.clone()))
            .await
            .unwrap(),
        vec![fit.clone()]
    );
    assert_eq!(
        store
            .list_fits(FitTarget::Recording(b.id.clone()))
            .await
            .unwrap(),
        vec![]
    );

    // Newest first; filters are exact matches and combine.
    let all = store
        .list_recordings(RecordingQuery::default())
        .await
        .unwrap();
    assert_eq!(all.total, 3);
    let ids: Vec<&str> = all.items.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(ids, [c.id.as_str(), b.id.as_str(), a.id.as_str()]);
    let s01 = store
        .list_recordings(RecordingQuery {
            label: Some("s01".into()),
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!((s01.total, s01.items.len()), (2, 2));
    let closed_s02 = store
        .list_recordings(RecordingQuery {
            label: Some("s02".into()),
            condition: Some("eyes-closed".into()),
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!(closed_s02.items, vec![c.clone()]);
    let page = store
        .list_recordings(RecordingQuery {
            limit: 1,
            offset: 1,
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!((page.total, page.items), (3, vec![b.clone()]));

    // Deleting a recording deletes its fits.
    store.delete_recording(a.id.clone()).await.unwrap();
    assert!(matches!(
        store.get_fit(fit.id.clone()).await,
        Err(StoreError::NotFound { entity: "fit", .. })
    ));
    assert!(matches!(
        store.delete_recording(a.id.clone()).await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
}

#[tokio::test]
async fn missing_ids_are_typed_not_found_errors() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(dir.path().join("s.db")).unwrap();
    let missing = "no-such-id".to_string();
    assert!(matches!(
        store.get_recording(missing.clone()).await,
        Err(StoreError::NotFound { entity: "recording", id }) if id == missing
    ));
    assert!(matches!(
        store.list_fits(FitTarget::Recording(missing.clone())).await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
    // A fit of a missing recording is refused and nothing is stored.
    assert!(matches!(
        store
            .insert_fit(NewFit {
                target: FitTarget::Recording(missing.clone()),
                model: "ic".into(),
                request: "{}".into(),
                report: "{}".into(),
            })
            .await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
}

#[test]
fn a_database_from_a_newer_swayid_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    drop(SqliteStore::open(&path).unwrap());
    let conn = rusqlite::Connection::open(&path).unwrap();
    conn.pragma_update(None, "user_version", 7).unwrap();
    drop(conn);
    assert!(matches!(
        SqliteStore::open(&path),
        Err(StoreError::SchemaTooNew {
            found: 7,
            supported: 3
        })
    ));
}

#[test]
fn the_database_is_in_wal_mode() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    let _store = SqliteStore::open(&path).unwrap();
    let conn = rusqlite::Connection::open(&path).unwrap();
    let mode: String = conn
        .query_row("PRAGMA journal_mode", [], |r| r.get(0))
        .unwrap();
    assert_eq!(mode, "wal");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn concurrent_writers_lose_and_duplicate_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let store = Arc::new(SqliteStore::open(dir.path().join("s.db")).unwrap());
    const WRITERS: usize = 32;
    const EACH: usize = 20;
    let tasks: Vec<_> = (0..WRITERS)
        .map(|w| {
            let store = Arc::clone(&store);
            tokio::spawn(async move {
                let mut ids = Vec::new();
                for k in 0..EACH {
                    let meta = store
                        .insert_recording(recording(&format!("w{w}"), "c", k))
                        .await
                        .unwrap();
                    // Reads interleave with the writes.
                    let got = store.get_recording(meta.id.clone()).await.unwrap();
                    assert_eq!(got.meta, meta);
                    ids.push(meta.id);
                }
                ids
            })
        })
        .collect();
    let mut acknowledged = HashSet::new();
    for task in tasks {
        for id in task.await.unwrap() {
            assert!(acknowledged.insert(id), "duplicate id");
        }
    }
    assert_eq!(acknowledged.len(), WRITERS * EACH);
    let mut listed = HashSet::new();
    let mut offset = 0;
    loop {
        let page = store
            .list_recordings(RecordingQuery {
                limit: 100,
                offset,
                ..Default::default()
            })
            .await
            .unwrap();
        assert_eq!(page.total as usize, WRITERS * EACH);
        if page.items.is_empty() {
            break;
        }
        offset += page.items.len() as u64;
        for meta in page.items {
            assert!(listed.insert(meta.id), "listed twice");
        }
    }
    assert_eq!(listed, acknowledged);
    for w in 0..WRITERS {
        let mine = store
            .list_recordings(RecordingQuery {
                label: Some(format!("w{w}")),
                ..Default::default()
            })
            .await
            .unwrap();
        assert_eq!(mine.total as usize, EACH);
    }
}

#[tokio::test]
async fn groups_keep_their_members_and_fits_and_hold_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    let store = SqliteStore::open(&path).unwrap();
    let a = store
        .insert_recording(recording("s01", "c", 1))
        .await
        .unwrap();
    let b = store
        .insert_recording(recording("s02", "c", 2))
        .await
        .unwrap();
    let lone = store
        .insert_recording(recording("s03", "c", 3))
        .await
        .unwrap();
    // Members in the order given, not sorted.
    let ids = vec![b.id.clone(), a.id.clone()];
    let group = store
        .insert_group(NewGroup {
            label: "c".into(),
            recording_ids: ids.clone(),
            request: r#"{"label":"c"}"#.into(),
        })
        .await
        .unwrap();
    assert_eq!(group.recording_ids, ids);
    let fit = store
        .insert_fit(NewFit {
            target: FitTarget::Group(group.id.clone()),
            model: "ic".into(),
            request: "{}".into(),
            report: r#"{"cost":1}"#.into(),
        })
        .await
        .unwrap();
    drop(store);
    let store = SqliteStore::open(&path).unwrap();
    assert_eq!(store.get_group(group.id.clone()).await.unwrap(), group);
    assert_eq!(store.get_fit(fit.id.clone()).await.unwrap(), fit);
    assert_eq!(
        store
            .list_fits(FitTarget::Group(group.id.clone()))
            .await
            .unwrap(),
        vec![fit.clone()]
    );
    // A member cannot be deleted while the group exists; nothing is deleted.
    match store.delete_recording(a.id.clone()).await {
        Err(StoreError::InUse {
            by,
            by_entity: "group",
            ..
        }) => assert_eq!(by, vec![group.id.clone()]),
        other => panic!("{other:?}"),
    }
    assert!(store.get_recording(a.id.clone()).await.is_ok());
    store.delete_recording(lone.id.clone()).await.unwrap();
    // A group of a missing recording is refused, naming it, storing nothing.
    match store
        .insert_group(NewGroup {
            label: "x".into(),
            recording_ids: vec![a.id.clone(), lone.id.clone()],
            request: "{}".into(),
        })
        .await
    {
        Err(StoreError::NotFound {
            entity: "recording",
            id,
        }) => assert_eq!(id, lone.id),
        other => panic!("{other:?}"),
    }
    // Deleting the group deletes its fits and frees the recordings.
    store.delete_group(group.id.clone()).await.unwrap();
    assert!(matches!(
        store.get_fit(fit.id.clone()).await,
        Err(StoreError::NotFound { entity: "fit", .. })
    ));
    assert!(matches!(
        store.get_group(group.id.clone()).await,
        Err(StoreError::NotFound {
            entity: "group",
            ..
        })
    ));
    store.delete_recording(a.id.clone()).await.unwrap();
}

/// Schema version 1 as released (migration 1), with one recording and fit.
fn version_1_database(path: &std::path::Path) {
    let conn = rusqlite::Connection::open(path).unwrap();
    conn.execute_batch(
        "CREATE TABLE recordings (
            seq        INTEGER PRIMARY KEY AUTOINCREMENT,
            id         TEXT NOT NULL UNIQUE,
            created_at TEXT NOT NULL,
            label      TEXT,
            condition  TEXT,
            summary    TEXT NOT NULL,
            document   TEXT NOT NULL
        );
        CREATE INDEX recordings_label ON recordings(label, seq);
        CREATE INDEX recordings_condition ON recordings(condition, seq);
        CREATE TABLE fits (
            seq            INTEGER PRIMARY KEY AUTOINCREMENT,
            id             TEXT NOT NULL UNIQUE,
            recording_id   TEXT NOT NULL REFERENCES recordings(id) ON DELETE CASCADE,
            created_at     TEXT NOT NULL,
            model          TEXT NOT NULL,
            swayid_version TEXT NOT NULL,
            request        TEXT NOT NULL,
            report         TEXT NOT NULL
        );
        CREATE INDEX fits_recording ON fits(recording_id, seq);
        INSERT INTO recordings (id, created_at, label, condition, summary, document)
            VALUES ('r1', '2024-01-02T03:04:05.678Z', 's01', 'c', '{\"samples\":1}', '{\"x\":0.1}');
        INSERT INTO fits (id, recording_id, created_at, model, swayid_version, request, report)
            VALUES ('f1', 'r1', '2024-01-02T03:04:06.000Z', 'ic', '0.0.9', '{\"model\":\"ic\"}', '{\"cost\":2}'),
                   ('f2', 'r1', '2024-01-02T03:04:07.000Z', 'ic', '0.0.9', '{}', '{\"cost\":3}');
        PRAGMA user_version = 1;",
    )
    .unwrap();
}

#[tokio::test]
async fn a_version_1_database_is_migrated_keeping_recordings_and_fits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v1.db");
    version_1_database(&path);
    let store = SqliteStore::open(&path).unwrap();
    assert_eq!(store.schema_version().unwrap(), 3);
    let recording = store.get_recording("r1".into()).await.unwrap();
    assert_eq!(recording.document, r#"{"x":0.1}"#);
    assert_eq!(recording.meta.created_at, "2024-01-02T03:04:05.678Z");
    let fits = store
        .list_fits(FitTarget::Recording("r1".into()))
        .await
        .unwrap();
    let ids: Vec<&str> = fits.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["f1", "f2"]);
    assert_eq!(fits[0].target, FitTarget::Recording("r1".into()));
    assert_eq!(
        (fits[0].swayid_version.as_str(), fits[0].report.as_str()),
        ("0.0.9", r#"{"cost":2}"#)
    );
    // The migrated schema takes groups and new fits, and keeps cascades.
    let group = store
        .insert_group(NewGroup {
            label: "c".into(),
            recording_ids: vec!["r1".into()],
            request: "{}".into(),
        })
        .await
        .unwrap();
    let new_fit = store
        .insert_fit(NewFit {
            target: FitTarget::Recording("r1".into()),
            model: "ic".into(),
            request: "{}".into(),
            report: "{}".into(),
        })
        .await
        .unwrap();
    let listed = store
        .list_fits(FitTarget::Recording("r1".into()))
        .await
        .unwrap();
    assert_eq!(
        listed.last().unwrap().id,
        new_fit.id,
        "new fits sort after old ones"
    );
    store.delete_group(group.id).await.unwrap();
    store.delete_recording("r1".into()).await.unwrap();
    assert!(store.get_fit("f1".into()).await.is_err());
    drop(store);
    // Opening again applies nothing twice.
    assert_eq!(
        SqliteStore::open(&path).unwrap().schema_version().unwrap(),
        3
    );
}
