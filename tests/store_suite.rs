//! Every backend of the `Store` trait, through the trait: lossless round
//! trips (signals bit for bit), filters and pagination, cascades, typed
//! errors, groups holding their members, fits of recordings and groups,
//! reopening, concurrent writers on two handles losing or duplicating
//! nothing, a group and a delete racing from two handles, several handles
//! migrating a fresh database at once, and a newer schema refused. Each
//! behaviour is one generic body run against SQLite (a temporary file) and
//! PostgreSQL (a schema of its own on `SWAYID_TEST_POSTGRES`).

use crate::common::postgres::TestSchema;
use std::collections::HashSet;
use std::sync::Arc;
use swayid::store::migrations::latest_version;
use swayid::store::{
    FitTarget, NewFit, NewGroup, NewJointFit, NewRecording, NewToken, PgStore, RecordingQuery,
    Signals, SqliteStore, Store, StoreError, SWAYID_VERSION,
};

/// One backend's database, which can be opened any number of times (each
/// handle is what one server process holds).
pub enum Backend {
    Sqlite(tempfile::TempDir),
    Postgres(TestSchema),
}

impl Backend {
    pub fn sqlite() -> Option<Backend> {
        Some(Backend::Sqlite(tempfile::tempdir().unwrap()))
    }

    pub fn postgres(test: &str) -> Option<Backend> {
        TestSchema::new(test).map(Backend::Postgres)
    }

    pub async fn try_open(&self) -> Result<Arc<dyn Store>, StoreError> {
        Ok(match self {
            Backend::Sqlite(dir) => {
                let path = dir.path().join("store.db");
                let store = tokio::task::spawn_blocking(move || SqliteStore::open(path))
                    .await
                    .unwrap()?;
                Arc::new(store)
            }
            Backend::Postgres(schema) => {
                Arc::new(PgStore::connect(&schema.url, Some(&schema.name), 8).await?)
            }
        })
    }

    pub async fn open(&self) -> Arc<dyn Store> {
        self.try_open().await.unwrap()
    }

    /// Writes a schema version into the database by hand.
    async fn set_schema_version(&self, version: i64) {
        match self {
            Backend::Sqlite(dir) => {
                let conn = rusqlite::Connection::open(dir.path().join("store.db")).unwrap();
                conn.pragma_update(None, "user_version", version).unwrap();
            }
            Backend::Postgres(schema) => crate::common::postgres::blocking(
                &schema.url,
                &format!(
                    "UPDATE {}.swayid_schema SET version = {version}",
                    schema.name
                ),
            )
            .unwrap(),
        }
    }
}

/// Runs one generic body against each backend: `NAME::sqlite` and
/// `NAME::postgres`.
macro_rules! on_every_backend {
    ($($name:ident),* $(,)?) => {$(
        mod $name {
            #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
            async fn sqlite() {
                super::$name(super::Backend::sqlite().unwrap()).await;
            }
            #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
            async fn postgres() {
                if let Some(backend) = super::Backend::postgres(stringify!($name)) {
                    super::$name(backend).await;
                }
            }
        }
    )*};
}

on_every_backend!(
    recordings_and_fits_round_trip_and_survive_reopening,
    signals_come_back_bit_for_bit,
    missing_ids_are_typed_not_found_errors,
    concurrent_writers_on_two_handles_lose_and_duplicate_nothing,
    groups_keep_their_members_and_fits_and_hold_recordings,
    a_group_and_a_delete_racing_from_two_handles_never_both_win,
    handles_opening_a_fresh_database_at_once_migrate_it_once,
    a_database_from_a_newer_swayid_is_refused,
    tokens_round_trip_and_revocation_keeps_its_first_time,
    what_a_token_stored_names_it_and_the_size_grows_with_the_signals,
    frf_points_keep_their_document_and_fits_and_take_them_along,
    joint_fits_are_stored_with_their_members_and_go_with_them,
    a_fit_report_with_its_model_frf_reads_back_byte_for_byte,
);

pub fn recording(label: &str, condition: &str, n: usize) -> NewRecording {
    NewRecording {
        label: Some(label.into()),
        condition: Some(condition.into()),
        summary: format!(r#"{{"samples":{n}}}"#),
        document: r#"{"sample_rate_hz":100.0}"#.into(),
        signals: Signals {
            stimulus: None,
            response: vec![0.1, n as f64].into(),
        },
        created_by_token: None,
    }
}

fn fit_of(target: FitTarget, report: &str) -> NewFit {
    NewFit {
        target,
        model: "ic".into(),
        request: r#"{"model":"ic"}"#.into(),
        report: report.into(),
        frf_model: None,
        created_by_token: None,
    }
}

async fn recordings_and_fits_round_trip_and_survive_reopening(backend: Backend) {
    let store = backend.open().await;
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
    assert_eq!(got.document, r#"{"sample_rate_hz":100.0}"#);
    assert_eq!(*got.signals.response, [0.1, 2.0]);
    assert_eq!(got.signals.stimulus, None);
    assert_eq!(got.meta.summary, r#"{"samples":2}"#);

    let fit = store
        .insert_fit(fit_of(
            FitTarget::Recording(a.id.clone()),
            r#"{"cost":0.5}"#,
        ))
        .await
        .unwrap();
    assert_eq!(fit.swayid_version, SWAYID_VERSION);
    drop(store);

    let store = backend.open().await;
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
    let beyond = store
        .list_recordings(RecordingQuery {
            offset: 3,
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!((beyond.total, beyond.items.len()), (3, 0));

    // Deleting a recording deletes its fits.
    store.delete_recording(a.id.clone()).await.unwrap();
    assert!(matches!(
        store.get_fit(fit.id.clone()).await,
        Err(StoreError::NotFound { entity: "fit", .. })
    ));
    assert!(!store.recording_exists(a.id.clone()).await.unwrap());
    assert!(store.recording_exists(b.id.clone()).await.unwrap());
    assert!(matches!(
        store.delete_recording(a.id.clone()).await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
    store.check_writable().await.unwrap();
}

async fn signals_come_back_bit_for_bit(backend: Backend) {
    let store = backend.open().await;
    // Values whose decimal text would be long or special: the extremes, a
    // subnormal, negative zero, and NaNs with payloads (no text form keeps
    // those at all).
    let awkward: Vec<f64> = [
        0x3FB9_9999_9999_999A_u64, // 0.1
        0x7FEF_FFFF_FFFF_FFFF,     // f64::MAX
        0x0000_0000_0000_0001,     // the smallest subnormal
        0x8000_0000_0000_0000,     // -0.0
        0x7FF8_0000_0000_0123,     // a quiet NaN with a payload
        0xFFF4_0000_0000_0001,     // a signalling NaN, negative
        0x4009_21FB_5444_2D18,     // pi
    ]
    .into_iter()
    .map(f64::from_bits)
    .collect();
    let long: Vec<f64> = (0..100_000).map(|k| (k as f64 * 0.001).sin()).collect();
    let cases = [
        Signals {
            stimulus: Some(awkward.clone().into()),
            response: awkward.iter().rev().copied().collect(),
        },
        Signals {
            stimulus: None,
            response: long.clone().into(),
        },
        Signals {
            stimulus: Some(Vec::new().into()),
            response: vec![1.0].into(),
        },
    ];
    for signals in cases {
        let meta = store
            .insert_recording(NewRecording {
                label: None,
                condition: None,
                summary: "{}".into(),
                document: "{}".into(),
                signals: signals.clone(),
                created_by_token: None,
            })
            .await
            .unwrap();
        let got = store.get_recording(meta.id).await.unwrap().signals;
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got.response), bits(&signals.response));
        assert_eq!(
            got.stimulus.as_deref().map(bits),
            signals.stimulus.as_deref().map(bits)
        );
    }
}

async fn missing_ids_are_typed_not_found_errors(backend: Backend) {
    let store = backend.open().await;
    let missing = "no-such-id".to_string();
    assert!(matches!(
        store.get_recording(missing.clone()).await,
        Err(StoreError::NotFound { entity: "recording", id }) if id == missing
    ));
    assert!(matches!(
        store.get_group(missing.clone()).await,
        Err(StoreError::NotFound { entity: "group", id }) if id == missing
    ));
    assert!(matches!(
        store.delete_group(missing.clone()).await,
        Err(StoreError::NotFound {
            entity: "group",
            ..
        })
    ));
    assert!(matches!(
        store.list_fits(FitTarget::Recording(missing.clone())).await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
    assert!(matches!(
        store.list_fits(FitTarget::Group(missing.clone())).await,
        Err(StoreError::NotFound {
            entity: "group",
            ..
        })
    ));
    // A fit of a missing recording or group is refused and nothing is stored.
    assert!(matches!(
        store
            .insert_fit(fit_of(FitTarget::Recording(missing.clone()), "{}"))
            .await,
        Err(StoreError::NotFound {
            entity: "recording",
            ..
        })
    ));
    assert!(matches!(
        store
            .insert_fit(fit_of(FitTarget::Group(missing.clone()), "{}"))
            .await,
        Err(StoreError::NotFound {
            entity: "group",
            ..
        })
    ));
    assert!(!store.recording_exists(missing).await.unwrap());
}

async fn concurrent_writers_on_two_handles_lose_and_duplicate_nothing(backend: Backend) {
    // Two handles on one database, as two servers hold.
    let stores = [backend.open().await, backend.open().await];
    const WRITERS: usize = 32;
    const EACH: usize = 20;
    let tasks: Vec<_> = (0..WRITERS)
        .map(|w| {
            let store = Arc::clone(&stores[w % 2]);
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
                    assert_eq!(*got.signals.response, [0.1, k as f64]);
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
    for store in &stores {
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
    }
    for w in 0..WRITERS {
        let mine = stores[(w + 1) % 2]
            .list_recordings(RecordingQuery {
                label: Some(format!("w{w}")),
                ..Default::default()
            })
            .await
            .unwrap();
        assert_eq!(mine.total as usize, EACH);
    }
}

async fn groups_keep_their_members_and_fits_and_hold_recordings(backend: Backend) {
    let store = backend.open().await;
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
            created_by_token: None,
        })
        .await
        .unwrap();
    assert_eq!(group.recording_ids, ids);
    let fit = store
        .insert_fit(fit_of(FitTarget::Group(group.id.clone()), r#"{"cost":1}"#))
        .await
        .unwrap();
    assert_eq!(fit.target, FitTarget::Group(group.id.clone()));
    drop(store);
    let store = backend.open().await;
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
            created_by_token: None,
        })
        .await
    {
        Err(StoreError::NotFound {
            entity: "recording",
            id,
        }) => assert_eq!(id, lone.id),
        other => panic!("{other:?}"),
    }
    // Still only the one group holds `a`.
    match store.delete_recording(a.id.clone()).await {
        Err(StoreError::InUse { by, .. }) => assert_eq!(by, vec![group.id.clone()]),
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
    store.delete_recording(b.id.clone()).await.unwrap();
}

async fn a_group_and_a_delete_racing_from_two_handles_never_both_win(backend: Backend) {
    let (one, two) = (backend.open().await, backend.open().await);
    let mut outcomes = [0usize; 2];
    for k in 0..40 {
        let member = one
            .insert_recording(recording("race", "c", k))
            .await
            .unwrap();
        let grouping = {
            let store = Arc::clone(&one);
            let id = member.id.clone();
            tokio::spawn(async move {
                store
                    .insert_group(NewGroup {
                        label: "race".into(),
                        recording_ids: vec![id],
                        request: "{}".into(),
                        created_by_token: None,
                    })
                    .await
            })
        };
        let deleting = {
            let store = Arc::clone(&two);
            let id = member.id.clone();
            tokio::spawn(async move { store.delete_recording(id).await })
        };
        let (grouped, deleted) = (grouping.await.unwrap(), deleting.await.unwrap());
        match (grouped, deleted) {
            // The group came first: the delete was refused, naming it.
            (Ok(group), Err(StoreError::InUse { by, .. })) => {
                assert_eq!(by, vec![group.id.clone()]);
                assert!(two.recording_exists(member.id.clone()).await.unwrap());
                assert_eq!(two.get_group(group.id.clone()).await.unwrap(), group);
                two.delete_group(group.id).await.unwrap();
                outcomes[0] += 1;
            }
            // The delete came first: the group was refused, naming it.
            (Err(StoreError::NotFound { id, .. }), Ok(())) => {
                assert_eq!(id, member.id);
                assert!(!one.recording_exists(member.id.clone()).await.unwrap());
                outcomes[1] += 1;
            }
            other => panic!("both or neither won: {other:?}"),
        }
    }
    assert_eq!(outcomes[0] + outcomes[1], 40);
    // No group is left over from the races.
    let left = one
        .list_recordings(RecordingQuery {
            label: Some("race".into()),
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!(left.total as usize, outcomes[0]);
    for meta in left.items {
        one.delete_recording(meta.id).await.unwrap();
    }
}

async fn handles_opening_a_fresh_database_at_once_migrate_it_once(backend: Backend) {
    let backend = Arc::new(backend);
    let opening: Vec<_> = (0..6)
        .map(|_| {
            let backend = Arc::clone(&backend);
            tokio::spawn(async move { backend.try_open().await.map(|_| ()) })
        })
        .collect();
    for task in opening {
        task.await.unwrap().unwrap();
    }
    // Every table is there once: a write touching each of them works.
    let store = backend.open().await;
    let meta = store
        .insert_recording(recording("m", "c", 1))
        .await
        .unwrap();
    let group = store
        .insert_group(NewGroup {
            label: "g".into(),
            recording_ids: vec![meta.id.clone()],
            request: "{}".into(),
            created_by_token: None,
        })
        .await
        .unwrap();
    store
        .insert_fit(fit_of(FitTarget::Group(group.id), "{}"))
        .await
        .unwrap();
    drop(store);
    let backend = Arc::into_inner(backend).unwrap();
    // Reopening at the latest version is refused for a newer one only.
    backend.set_schema_version(latest_version()).await;
    backend.open().await;
}

async fn a_database_from_a_newer_swayid_is_refused(backend: Backend) {
    drop(backend.open().await);
    backend.set_schema_version(latest_version() + 4).await;
    match backend.try_open().await {
        Err(StoreError::SchemaTooNew { found, supported }) => {
            assert_eq!((found, supported), (latest_version() + 4, latest_version()))
        }
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("a newer schema was opened"),
    }
}

fn token(id: &str, scope: &str) -> NewToken {
    NewToken {
        id: id.into(),
        label: Some(format!("{scope} token")),
        scope: scope.into(),
        salt: "00ff".into(),
        hash: "abcd".into(),
    }
}

async fn tokens_round_trip_and_revocation_keeps_its_first_time(backend: Backend) {
    let (store, other) = (backend.open().await, backend.open().await);
    let a = store.insert_token(token("a1", "read")).await.unwrap();
    let b = store.insert_token(token("b2", "admin")).await.unwrap();
    assert_eq!((a.scope.as_str(), a.revoked_at.as_deref()), ("read", None));
    assert_eq!(other.get_token("b2".into()).await.unwrap(), b);
    assert_eq!(
        other.list_tokens().await.unwrap(),
        vec![a.clone(), b.clone()]
    );
    let revoked = store.revoke_token("a1".into()).await.unwrap();
    let at = revoked.revoked_at.clone().unwrap();
    assert!(at.ends_with('Z') && at.len() == 24, "{at}");
    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    // Revoked again through the other handle: the first time stays.
    let again = other.revoke_token("a1".into()).await.unwrap();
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

async fn what_a_token_stored_names_it_and_the_size_grows_with_the_signals(backend: Backend) {
    let store = backend.open().await;
    let before = store.size_bytes().await.unwrap();
    // 2 × 500 000 float64 values of a 64-bit LCG (no compression gains on
    // them): 8 000 000 bytes of signals.
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        f64::from_bits((state >> 12) | 0x3FF0_0000_0000_0000)
    };
    let stimulus: Vec<f64> = (0..500_000).map(|_| next()).collect();
    let response: Vec<f64> = (0..500_000).map(|_| next()).collect();
    let recording = store
        .insert_recording(NewRecording {
            label: None,
            condition: None,
            summary: "{}".into(),
            document: "{}".into(),
            signals: Signals {
                stimulus: Some(stimulus.into()),
                response: response.into(),
            },
            created_by_token: Some("0123456789abcdef".into()),
        })
        .await
        .unwrap();
    let after = store.size_bytes().await.unwrap();
    // At least the signals; SQLite's count also has the WAL, which holds a
    // second copy until it is checkpointed.
    assert!(
        after >= before + 8_000_000 && after < before + 2 * 8_500_000,
        "{before} -> {after} bytes"
    );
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
            frf_model: None,
            created_by_token: Some("00000000ffffffff".into()),
            ..fit_of(FitTarget::Group(group.id), "{}")
        })
        .await
        .unwrap();
    assert_eq!(
        store
            .get_fit(fit.id)
            .await
            .unwrap()
            .created_by_token
            .as_deref(),
        Some("00000000ffffffff")
    );
}

async fn frf_points_keep_their_document_and_fits_and_take_them_along(backend: Backend) {
    let store = backend.open().await;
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
        .insert_fit(fit_of(FitTarget::Frf(frf.id.clone()), r#"{"cost":1}"#))
        .await
        .unwrap();
    drop(store);
    // Reopened: the document byte for byte, the fit with its target.
    let store = backend.open().await;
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
    assert_eq!(listed, vec![fit.clone()]);
    store.delete_frf(frf.id.clone()).await.unwrap();
    assert!(matches!(
        store.get_fit(fit.id.clone()).await,
        Err(StoreError::NotFound { entity: "fit", .. })
    ));
    for result in [
        store.delete_frf(frf.id.clone()).await,
        store.get_frf(frf.id.clone()).await.map(|_| ()),
        store
            .insert_fit(fit_of(FitTarget::Frf(frf.id.clone()), "{}"))
            .await
            .map(|_| ()),
    ] {
        assert!(matches!(
            result,
            Err(StoreError::NotFound { entity: "frf", .. })
        ));
    }
}

fn joint(members: Vec<(String, FitTarget)>) -> NewJointFit {
    NewJointFit {
        members,
        model: "ic".into(),
        request: r#"{"members":[]}"#.into(),
        report: r#"{"cost":0.25,"conditions":["a","b"]}"#.into(),
    }
}

/// Joint fits are stored with their members in order and read back (also
/// after reopening), refused naming a missing member, and deleted with any
/// member recording or group, not with others.
async fn joint_fits_are_stored_with_their_members_and_go_with_them(backend: Backend) {
    let store = backend.open().await;
    let a = store
        .insert_recording(recording("s1", "c", 1))
        .await
        .unwrap()
        .id;
    let b = store
        .insert_recording(recording("s2", "c", 2))
        .await
        .unwrap()
        .id;
    let c = store
        .insert_recording(recording("s3", "c", 3))
        .await
        .unwrap()
        .id;
    let group = store
        .insert_group(NewGroup {
            label: "g".into(),
            recording_ids: vec![c.clone()],
            request: "{}".into(),
            created_by_token: None,
        })
        .await
        .unwrap();

    let members = vec![
        ("a".to_string(), FitTarget::Recording(a.clone())),
        ("g".to_string(), FitTarget::Group(group.id.clone())),
    ];
    let stored = store
        .insert_joint_fit(joint(members.clone()))
        .await
        .unwrap();
    assert_eq!(stored.members, members);
    let read = store.get_joint_fit(stored.id.clone()).await.unwrap();
    assert_eq!(read, stored);
    drop(store);
    let store = backend.open().await;
    assert_eq!(
        store.get_joint_fit(stored.id.clone()).await.unwrap(),
        stored
    );

    // A missing member: NotFound naming it, nothing stored.
    let missing = vec![
        ("a".to_string(), FitTarget::Recording(a.clone())),
        ("x".to_string(), FitTarget::Recording("nope".into())),
    ];
    match store.insert_joint_fit(joint(missing)).await {
        Err(StoreError::NotFound { entity, id }) => {
            assert_eq!((entity, id.as_str()), ("recording", "nope"))
        }
        other => panic!("{other:?}"),
    }

    // Deleting a member recording deletes the joint fits it is in, not others.
    let other = store
        .insert_joint_fit(joint(vec![(
            "b".to_string(),
            FitTarget::Recording(b.clone()),
        )]))
        .await
        .unwrap();
    store.delete_recording(a).await.unwrap();
    assert!(matches!(
        store.get_joint_fit(stored.id.clone()).await,
        Err(StoreError::NotFound {
            entity: "joint fit",
            ..
        })
    ));
    assert_eq!(store.get_joint_fit(other.id.clone()).await.unwrap(), other);
    // And a member group.
    let of_group = store
        .insert_joint_fit(joint(vec![(
            "g".to_string(),
            FitTarget::Group(group.id.clone()),
        )]))
        .await
        .unwrap();
    store.delete_group(group.id).await.unwrap();
    assert!(store.get_joint_fit(of_group.id).await.is_err());
    assert_eq!(store.get_joint_fit(other.id.clone()).await.unwrap(), other);
}

/// One point of a report's model FRF, in the report's field order.
#[derive(serde::Serialize)]
struct ModelPoint {
    f_hz: f64,
    re: f64,
    im: f64,
}

async fn a_fit_report_with_its_model_frf_reads_back_byte_for_byte(backend: Backend) {
    let store = backend.open().await;
    let recording = store
        .insert_recording(recording("s01", "c", 1))
        .await
        .unwrap();
    // 500 points as the fit writes them (shortest round-trip text), with
    // values of every kind: subnormal, negative zero, huge, many digits.
    let points: Vec<ModelPoint> = (0..500)
        .map(|k| ModelPoint {
            f_hz: 0.05 + 0.1 * k as f64,
            re: [(k as f64).sin(), -0.0, 2.5e-310, 1e300][k % 4],
            im: -1.0 / (k as f64 + 3.0),
        })
        .collect();
    let report = format!(
        r#"{{"model":"ic","cost":0.5,"frf_model":{},"warnings":[{{"code":"x"}}]}}"#,
        serde_json::to_string(&points).unwrap()
    );
    let fit = store
        .insert_fit(fit_of(FitTarget::Recording(recording.id.clone()), &report))
        .await
        .unwrap();
    assert_eq!(fit.report, report);
    drop(store);
    let store = backend.open().await;
    assert_eq!(store.get_fit(fit.id.clone()).await.unwrap(), fit);
    let listed = store
        .list_fits(FitTarget::Recording(recording.id.clone()))
        .await
        .unwrap();
    assert_eq!(listed, vec![fit]);
}
