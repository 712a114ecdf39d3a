//! Joint fits in the real SQLite store: stored with their members in order
//! and read back byte for byte (also after reopening), refused naming a
//! missing member with nothing kept, and deleted with any member recording
//! or group.

use swayid::store::{
    FitTarget, NewGroup, NewJointFit, NewRecording, SqliteStore, Store, StoreError,
};

fn recording(n: usize) -> NewRecording {
    NewRecording {
        label: Some(format!("s{n}")),
        condition: None,
        summary: format!(r#"{{"samples":{n}}}"#),
        document: format!(r#"{{"response":[0.1,{n}],"sample_rate_hz":100.0}}"#),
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

#[tokio::test]
async fn joint_fits_are_stored_with_their_members_and_go_with_them() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("joint.db");
    let store = SqliteStore::open(&path).unwrap();
    let a = store.insert_recording(recording(1)).await.unwrap().id;
    let b = store.insert_recording(recording(2)).await.unwrap().id;
    let c = store.insert_recording(recording(3)).await.unwrap().id;
    let group = store
        .insert_group(NewGroup {
            label: "g".into(),
            recording_ids: vec![c.clone()],
            request: "{}".into(),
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
    let store = SqliteStore::open(&path).unwrap();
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
