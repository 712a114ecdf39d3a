//! What only the SQLite store has: its file in WAL mode, its schema version
//! in `PRAGMA user_version`, and the migration of databases written by
//! earlier releases. What every backend does is in `store_suite`.

use swayid::store::{FitTarget, NewFit, NewGroup, SqliteStore, Store, StoreError};

#[test]
fn a_database_from_a_newer_swayid_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    drop(SqliteStore::open(&path).unwrap());
    let conn = rusqlite::Connection::open(&path).unwrap();
    conn.pragma_update(None, "user_version", 99).unwrap();
    drop(conn);
    assert!(matches!(
        SqliteStore::open(&path),
        Err(StoreError::SchemaTooNew {
            found: 99,
            supported
        }) if supported == swayid::store::migrations::latest_version()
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
    assert_eq!(
        store.schema_version().unwrap(),
        swayid::store::migrations::latest_version()
    );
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
            created_by_token: None,
        })
        .await
        .unwrap();
    let new_fit = store
        .insert_fit(NewFit {
            target: FitTarget::Recording("r1".into()),
            model: "ic".into(),
            request: "{}".into(),
            report: "{}".into(),
            frf_model: None,
            created_by_token: None,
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
        swayid::store::migrations::latest_version()
    );
}

/// A version-4 database (as released before signals were BLOBs) holding a
/// recording as JSON text.
#[tokio::test]
async fn a_version_4_database_has_its_signals_moved_to_blobs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v4.db");
    version_1_database(&path);
    drop(SqliteStore::open(&path).unwrap());
    // Back to version 4 by hand: the later tables and the signal columns
    // dropped again, and a recording document with its arrays as JSON text.
    let conn = rusqlite::Connection::open(&path).unwrap();
    conn.execute_batch(
        "DROP TABLE joint_fit_members;
         DROP TABLE joint_fits;
         ALTER TABLE fits DROP COLUMN frf_model;
         ALTER TABLE recordings DROP COLUMN stimulus;
         ALTER TABLE recordings DROP COLUMN response;
         INSERT INTO recordings (id, created_at, label, condition, summary, document)
             VALUES ('r2', '2024-01-03T00:00:00.000Z', NULL, NULL, '{}',
                     '{\"sample_rate_hz\":100.0,\"stimulus\":[0.1,-2.5e-310,3],\"response\":[1e300,-0.0],\"unit\":\"deg\"}');
         PRAGMA user_version = 4;",
    )
    .unwrap();
    drop(conn);
    let store = SqliteStore::open(&path).unwrap();
    assert_eq!(
        store.schema_version().unwrap(),
        swayid::store::migrations::latest_version()
    );
    let got = store.get_recording("r2".into()).await.unwrap();
    assert_eq!(got.document, r#"{"sample_rate_hz":100.0,"unit":"deg"}"#);
    // The decimal texts above, read as the nearest f64 by hand: 0.1 is
    // 0x3FB999999999999A, 2.5e-310 is subnormal, -0.0 keeps its sign bit.
    let stimulus = got.signals.stimulus.unwrap();
    assert_eq!(stimulus[0].to_bits(), 0x3FB9_9999_9999_999A);
    assert!(stimulus[1] < 0.0 && stimulus[1].is_subnormal());
    assert_eq!(stimulus[2], 3.0);
    assert_eq!(got.signals.response[0], 1e300);
    assert_eq!(got.signals.response[1].to_bits(), 0x8000_0000_0000_0000);
    // The BLOB is the values' little-endian bytes, 8 per sample.
    let conn = rusqlite::Connection::open(&path).unwrap();
    let blob: Vec<u8> = conn
        .query_row("SELECT response FROM recordings WHERE id = 'r2'", [], |r| {
            r.get(0)
        })
        .unwrap();
    assert_eq!(blob.len(), 16);
    assert_eq!(&blob[8..], &[0, 0, 0, 0, 0, 0, 0, 0x80]);
    // The version-1 document that holds no arrays is left as it was.
    assert_eq!(
        store.get_recording("r1".into()).await.unwrap().document,
        r#"{"x":0.1}"#
    );
}

#[tokio::test]
async fn frf_points_keep_their_document_and_fits_and_take_them_along() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    let store = SqliteStore::open(&path).unwrap();
    let document = r#"{"points":[{"f_hz":0.05,"re":0.1,"im":-0.30000000000000004}]}"#;
    let frf = store
        .insert_frf(swayid::store::NewFrf {
            label: Some("normative".into()),
            summary: r#"{"points":1}"#.into(),
            document: document.into(),
        })
        .await
        .unwrap();
    let fit = store
        .insert_fit(NewFit {
            target: FitTarget::Frf(frf.id.clone()),
            model: "ic".into(),
            request: "{}".into(),
            report: r#"{"cost":1}"#.into(),
            frf_model: None,
            created_by_token: None,
        })
        .await
        .unwrap();
    drop(store);
    // Reopened: the document byte for byte, the fit with its target.
    let store = SqliteStore::open(&path).unwrap();
    let stored = store.get_frf(frf.id.clone()).await.unwrap();
    assert_eq!(stored.document, document);
    assert_eq!(stored.meta, frf);
    assert_eq!(
        store.get_fit(fit.id.clone()).await.unwrap().target,
        FitTarget::Frf(frf.id.clone())
    );
    let listed = store
        .list_fits(FitTarget::Frf(frf.id.clone()))
        .await
        .unwrap();
    assert_eq!(listed.len(), 1);
    store.delete_frf(frf.id.clone()).await.unwrap();
    assert!(matches!(
        store.get_fit(fit.id.clone()).await,
        Err(StoreError::NotFound { entity: "fit", .. })
    ));
    for result in [
        store.delete_frf(frf.id.clone()).await,
        store.get_frf(frf.id.clone()).await.map(|_| ()),
        store
            .insert_fit(NewFit {
                target: FitTarget::Frf(frf.id.clone()),
                model: "ic".into(),
                request: "{}".into(),
                report: "{}".into(),
                frf_model: None,
                created_by_token: None,
            })
            .await
            .map(|_| ()),
    ] {
        assert!(matches!(
            result,
            Err(StoreError::NotFound { entity: "frf", .. })
        ));
    }
}

/// A version-6 database (as released before a fit's model FRF was kept as
/// bytes) holding a fit whose report has its model FRF as JSON text.
#[tokio::test]
async fn a_version_6_database_has_its_fit_models_moved_to_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v6.db");
    version_1_database(&path);
    drop(SqliteStore::open(&path).unwrap());
    let report = r#"{"cost":0.25,"frf_model":[{"f_hz":0.05,"re":0.1,"im":-0.30000000000000004},{"f_hz":0.15,"re":-2.5e-310,"im":1e+300}],"warnings":[]}"#;
    let conn = rusqlite::Connection::open(&path).unwrap();
    conn.execute_batch("ALTER TABLE fits DROP COLUMN frf_model; PRAGMA user_version = 6;")
        .unwrap();
    conn.execute("UPDATE fits SET report = ?1 WHERE id = 'f1'", [report])
        .unwrap();
    drop(conn);
    let store = SqliteStore::open(&path).unwrap();
    assert_eq!(
        store.schema_version().unwrap(),
        swayid::store::migrations::latest_version()
    );
    // Read back byte for byte, alone and in the list; the report without a
    // model FRF is left as it was.
    assert_eq!(store.get_fit("f1".into()).await.unwrap().report, report);
    let listed = store
        .list_fits(FitTarget::Recording("r1".into()))
        .await
        .unwrap();
    let reports: Vec<&str> = listed.iter().map(|f| f.report.as_str()).collect();
    assert_eq!(reports, [report, r#"{"cost":3}"#]);
    // Stored: the report with an empty array, and 2 points × 3 float64;
    // 0.05 is 0x3FA999999999999A.
    let conn = rusqlite::Connection::open(&path).unwrap();
    let (rest, model): (String, Vec<u8>) = conn
        .query_row(
            "SELECT report, frf_model FROM fits WHERE id = 'f1'",
            [],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .unwrap();
    assert_eq!(rest, r#"{"cost":0.25,"frf_model":[],"warnings":[]}"#);
    assert_eq!(model.len(), 48);
    assert_eq!(&model[..8], &0x3FA9_9999_9999_999Au64.to_le_bytes());
    let untouched: Option<Vec<u8>> = conn
        .query_row("SELECT frf_model FROM fits WHERE id = 'f2'", [], |r| {
            r.get(0)
        })
        .unwrap();
    assert_eq!(untouched, None);
}

#[tokio::test]
async fn the_checkpoint_runs_beside_the_writer_and_the_data_reaches_the_file() {
    // WAL limit 8 MiB: a checkpoint pass once 4 MiB have been stored, on the
    // checkpointer's thread. Twelve recordings of 80 000 samples (640 000
    // bytes of BLOB each) are 7.68 MB: one pass is due after the seventh,
    // and the WAL never exceeds the limit, so the writer's own `TRUNCATE`
    // checkpoint never runs: whatever reaches the database file, the pass
    // copied.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.db");
    let limit = 8 * 1024 * 1024;
    let store = SqliteStore::open_with_wal_limit(&path, limit).unwrap();
    let recording = |k: usize| swayid::store::NewRecording {
        label: Some(format!("r{k}")),
        condition: None,
        summary: "{}".into(),
        document: "{}".into(),
        signals: swayid::store::Signals {
            stimulus: None,
            response: vec![k as f64; 80_000].into(),
        },
        created_by_token: None,
    };
    let mut ids = Vec::new();
    for k in 0..12 {
        ids.push(store.insert_recording(recording(k)).await.unwrap().id);
    }
    // The pass runs on its own thread: wait for it and for the file to
    // hold the seven recordings stored before it was due (10 s at most).
    let file = || std::fs::metadata(&path).unwrap().len();
    let started = std::time::Instant::now();
    while (store.checkpoints() < 1 || file() < 7 * 640_000)
        && started.elapsed() < std::time::Duration::from_secs(10)
    {
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    assert!(store.checkpoints() >= 1, "{} passes", store.checkpoints());
    assert!(file() >= 7 * 640_000, "database file {} bytes", file());
    let wal = std::fs::metadata(store.wal_path()).map_or(0, |m| m.len());
    assert!(wal <= limit, "WAL {wal} bytes");
    for (k, id) in ids.into_iter().enumerate() {
        let stored = store.get_recording(id).await.unwrap();
        assert_eq!(stored.signals.response[..], vec![k as f64; 80_000][..]);
    }
}
