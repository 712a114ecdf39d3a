//! Access tokens and `created_by_token` in the SQLite store: round trips,
//! revocation kept at its first time, typed not-found errors, the scope
//! constraint refusing what is not a scope (nothing stored), and the size
//! the store reports against SQLite's own page count.

use swayid::store::{
    FitTarget, NewFit, NewGroup, NewRecording, NewToken, Signals, SqliteStore, Store, StoreError,
};

fn token(id: &str, scope: &str) -> NewToken {
    NewToken {
        id: id.into(),
        label: Some(format!("{scope} token")),
        scope: scope.into(),
        salt: "00ff".into(),
        hash: "abcd".into(),
    }
}

#[tokio::test]
async fn tokens_round_trip_and_revocation_keeps_its_first_time() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(dir.path().join("t.db")).unwrap();
    let a = store.insert_token(token("a1", "read")).await.unwrap();
    let b = store.insert_token(token("b2", "admin")).await.unwrap();
    assert_eq!((a.scope.as_str(), a.revoked_at.as_deref()), ("read", None));
    assert_eq!(store.get_token("b2".into()).await.unwrap(), b);
    assert_eq!(
        store.list_tokens().await.unwrap(),
        vec![a.clone(), b.clone()]
    );
    let revoked = store.revoke_token("a1".into()).await.unwrap();
    let at = revoked.revoked_at.clone().unwrap();
    assert!(at.ends_with('Z') && at.len() == 24, "{at}");
    std::thread::sleep(std::time::Duration::from_millis(5));
    let again = store.revoke_token("a1".into()).await.unwrap();
    assert_eq!(again.revoked_at.as_deref(), Some(at.as_str()));
    assert_eq!(store.get_token("a1".into()).await.unwrap(), again);
    for result in [
        store.get_token("zz".into()).await,
        store.revoke_token("zz".into()).await,
    ] {
        assert!(
            matches!(result, Err(StoreError::NotFound { entity: "token", ref id }) if id == "zz"),
            "{result:?}"
        );
    }
    // Not a scope: refused by the table, nothing stored.
    assert!(matches!(
        store.insert_token(token("c3", "owner")).await,
        Err(StoreError::Database(_))
    ));
    assert_eq!(store.list_tokens().await.unwrap().len(), 2);
}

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
