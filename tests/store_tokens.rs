//! What is SQLite's own about the store's size: `size_bytes` is SQLite's
//! page count times its page size plus the WAL file (the token round trips
//! and `created_by_token` run on every backend in `store_suite`).

use swayid::store::{NewRecording, Signals, SqliteStore, Store};

#[tokio::test]
async fn the_size_is_sqlites_page_count_and_wal() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.db");
    let store = SqliteStore::open(&path).unwrap();
    store
        .insert_recording(NewRecording {
            label: None,
            condition: None,
            summary: "{}".into(),
            document: "{}".into(),
            signals: Signals {
                stimulus: None,
                response: vec![0.25; 10_000].into(),
            },
            created_by_token: Some("0123456789abcdef".into()),
        })
        .await
        .unwrap();
    let conn = rusqlite::Connection::open(&path).unwrap();
    let pages: i64 = conn
        .query_row("PRAGMA page_count", [], |r| r.get(0))
        .unwrap();
    let page_size: i64 = conn
        .query_row("PRAGMA page_size", [], |r| r.get(0))
        .unwrap();
    let wal = std::fs::metadata(store.wal_path()).map_or(0, |m| m.len());
    // 10 000 samples are 80 000 bytes of BLOB: the file holds at least them.
    assert!(pages as u64 * page_size as u64 + wal >= 80_000);
    assert_eq!(
        store.size_bytes().await.unwrap(),
        pages as u64 * page_size as u64 + wal
    );
}
