//! What is SQLite's own about tokens and `created_by_token`: the size the
//! store reports against SQLite's own page count (the round trips and
//! revocation run on every backend in `store_suite`).

use swayid::store::{FitTarget, NewFit, NewGroup, NewRecording, Signals, SqliteStore, Store};

#[tokio::test]
async fn what_a_token_stored_names_it_and_the_size_is_sqlites() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.db");
    let store = SqliteStore::open(&path).unwrap();
    let recording = store
        .insert_recording(NewRecording {
            label: None,
            condition: None,
            summary: "{}".into(),
            document: "{}".into(),
            signals: Signals::default(),
            created_by_token: Some("0123456789abcdef".into()),
        })
        .await
        .unwrap();
    let got = store.get_recording(recording.id.clone()).await.unwrap();
    assert_eq!(
        got.meta.created_by_token.as_deref(),
        Some("0123456789abcdef")
    );
    let group = store
        .insert_group(NewGroup {
            label: "g".into(),
            recording_ids: vec![recording.id.clone()],
            request: "{}".into(),
            created_by_token: Some("fedcba9876543210".into()),
        })
        .await
        .unwrap();
    assert_eq!(
        store
            .get_group(group.id.clone())
            .await
            .unwrap()
            .created_by_token
            .as_deref(),
        Some("fedcba9876543210")
    );
    let fit = store
        .insert_fit(NewFit {
            target: FitTarget::Group(group.id),
            model: "ic".into(),
            request: "{}".into(),
            report: "{}".into(),
            created_by_token: None,
        })
        .await
        .unwrap();
    assert_eq!(store.get_fit(fit.id).await.unwrap().created_by_token, None);
    let conn = rusqlite::Connection::open(&path).unwrap();
    let pages: i64 = conn
        .query_row("PRAGMA page_count", [], |r| r.get(0))
        .unwrap();
    let wal = std::fs::metadata(store.wal_path()).map_or(0, |m| m.len());
    assert_eq!(store.size_bytes().await.unwrap(), pages as u64 * 4096 + wal);
}
