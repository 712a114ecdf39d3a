//! Joint fits over HTTP against the real server: two stored simulations of
//! one subject with different Wp give back each Wp and the shared
//! controller; a group member; the stored joint fit reads back the same,
//! also after a restart; bad members are 422s naming the member's field;
//! deleting a member deletes the joint fit.

use crate::common::fixtures::pasma_parameters;
use crate::common::http::{delete, get, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};

async fn simulated(server: &TestServer, wp: f64, amplitude_pp: f64, seed: u64) -> String {
    let mut parameters = pasma_parameters();
    parameters["Wp"] = json!(wp);
    let body = json!({
        "cycles": 4, "sample_rate_hz": 40.0, "amplitude_pp": amplitude_pp,
        "subject": {"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0}, "parameters": parameters,
        "store": true, "noise_torque_rms_nm": 1.0, "seed": seed
    });
    let (status, _, stored, _) = post(server, "/v1/simulations", &body).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    stored["id"].as_str().unwrap().to_string()
}

fn value(report: &Value, path: &[&str]) -> f64 {
    let mut v = report;
    for key in path {
        v = &v[*key];
    }
    v.as_f64().unwrap_or_else(|| panic!("{path:?}: {v}"))
}

#[tokio::test]
async fn joint_fit_of_stored_recordings_and_groups() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("j.db");
    let spec = Spec::load();
    let server = TestServer::start(&db).await;
    let small = simulated(&server, 0.9, 0.5, 7).await;
    let large = simulated(&server, 0.6, 2.0, 8).await;
    let other = simulated(&server, 0.6, 2.0, 9).await;
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [other], "label": "2deg-b", "f_max_hz": 2.1}),
    )
    .await;
    assert_eq!(status, 201, "{}", group["detail"]);
    let group_id = group["id"].as_str().unwrap().to_string();

    let request = json!({
        "members": [
            {"recording_id": small, "condition": "0.5deg"},
            {"recording_id": large, "condition": "2deg"},
            {"group_id": group_id, "condition": "2deg-b"}
        ],
        "f_max_hz": 2.1,
        "starts": 6
    });
    let (status, media, fit, location) = post(&server, "/v1/joint-fits", &request).await;
    assert_eq!(status, 201, "{}", fit["detail"]);
    spec.check("POST", "/v1/joint-fits", status, &media, &fit);
    let id = fit["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/joint-fits/{id}"));
    assert_eq!(fit["conditions"], json!(["0.5deg", "2deg", "2deg-b"]));
    assert_eq!(
        fit["members"][2],
        json!({"condition": "2deg-b", "group_id": group_id})
    );
    assert_eq!(fit["request"]["model"], "ic");
    // The simulations' truth (noise 1 N·m: close, not exact).
    assert!((value(&fit, &["per_condition", "0.5deg", "Wp", "value"]) - 0.9).abs() < 0.08);
    assert!((value(&fit, &["per_condition", "2deg", "Wp", "value"]) - 0.6).abs() < 0.03);
    assert!((value(&fit, &["per_condition", "2deg-b", "Wp", "value"]) - 0.6).abs() < 0.03);
    assert!((value(&fit, &["parameters", "Kp", "value"]) - 944.0).abs() < 40.0);
    assert!((value(&fit, &["parameters", "tau_d", "value"]) - 0.097).abs() < 0.005);
    assert_eq!(fit["parameters"]["Kp"]["unit"], "N·m/rad");
    for condition in fit["condition_fits"].as_array().unwrap() {
        assert!(condition["vaf_pct"].as_f64().unwrap() > 90.0, "{condition}");
    }

    let (status, media, read) = get(&server, &format!("/v1/joint-fits/{id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/joint-fits/{id}", status, &media, &read);
    assert_eq!(read, fit);
    server.stop().await;
    let server = TestServer::start(&db).await;
    let (status, _, after_restart) = get(&server, &format!("/v1/joint-fits/{id}")).await;
    assert_eq!((status, &after_restart), (200, &fit));

    // Refusals name the member's field and store nothing.
    let (server_ref, spec_ref) = (&server, &spec);
    let refused = |members: Value, field: &'static str| {
        let (server, spec) = (server_ref, spec_ref);
        async move {
            let (status, media, body, _) =
                post(server, "/v1/joint-fits", &json!({"members": members})).await;
            assert_eq!(
                (status, body["field"].as_str()),
                (422, Some(field)),
                "{body}"
            );
            spec.check("POST", "/v1/joint-fits", status, &media, &body);
            body["detail"].as_str().unwrap().to_string()
        }
    };
    let detail = refused(json!([{"recording_id": small, "condition": "a"}, {"recording_id": "nope", "condition": "b"}]), "members[1].recording_id").await;
    assert!(detail.contains("does not exist"), "{detail}");
    let detail = refused(json!([{"recording_id": small, "condition": "a"}, {"recording_id": large, "condition": "a"}]), "members[1].condition").await;
    assert!(
        detail.contains("already the condition of members[0]"),
        "{detail}"
    );
    refused(
        json!([{"recording_id": small, "group_id": group_id, "condition": "a"}]),
        "members[0]",
    )
    .await;
    refused(
        json!([{"frf_id": small, "condition": "a"}]),
        "members[0].frf_id",
    )
    .await;
    let many: Vec<Value> = (0..17)
        .map(|k| json!({"recording_id": small, "condition": format!("c{k}")}))
        .collect();
    refused(json!(many), "members").await;
    let (status, _, body, _) = post(
        &server,
        "/v1/joint-fits",
        &json!({"members": [{"recording_id": small, "condition": "a"}], "per_condition": ["Wq"]}),
    )
    .await;
    assert_eq!(
        (status, body["field"].as_str()),
        (422, Some("per_condition[0]")),
        "{body}"
    );

    // A member goes, its joint fits go with it.
    let (status, _, _) = delete(&server, &format!("/v1/recordings/{large}")).await;
    assert_eq!(status, 204);
    let (status, _, _) = get(&server, &format!("/v1/joint-fits/{id}")).await;
    assert_eq!(status, 404);
}
