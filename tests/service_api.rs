//! The HTTP API end to end: the real server on an ephemeral port with a
//! SQLite file, a real HTTP client, responses validated against openapi.yaml.

use crate::common::cli::csv_table;
use crate::common::http::{client, delete, get, json_response, TestServer};
use crate::common::spec::Spec;
use serde_json::Value;

#[test]
fn every_route_is_in_the_spec_and_every_spec_operation_is_served() {
    let spec = Spec::load();
    let mut served: Vec<(String, String)> = swayid::service::routes()
        .into_iter()
        .map(|r| (r.method.to_string(), r.path.to_string()))
        .collect();
    served.sort();
    let documented = spec.operations();
    let missing: Vec<_> = served.iter().filter(|r| !documented.contains(r)).collect();
    let unserved: Vec<_> = documented.iter().filter(|r| !served.contains(r)).collect();
    assert!(
        missing.is_empty(),
        "served but not in openapi.yaml: {missing:?}"
    );
    assert!(
        unserved.is_empty(),
        "in openapi.yaml but not served: {unserved:?}"
    );
    assert!(served.len() >= 3);
}

#[tokio::test]
async fn healthz_and_openapi_are_served() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let http = client();

    let response = http.get(server.url("/healthz")).send().await.unwrap();
    assert!(response.headers().get("x-request-id").is_some());
    let (status, media, body) = json_response(response).await;
    assert_eq!((status, media.as_str()), (200, "application/json"));
    assert_eq!(body["status"], "ok");
    spec.check("GET", "/healthz", status, &media, &body);

    let response = http.get(server.url("/openapi.yaml")).send().await.unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "application/yaml");
    assert_eq!(
        response.text().await.unwrap(),
        swayid::service::OPENAPI_YAML
    );
    server.stop().await;
}

#[tokio::test]
async fn prts_json_matches_the_seed_papers_signal() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let response = client()
        .get(server.url("/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&cycles=2"))
        .send()
        .await
        .unwrap();
    let (status, media, body) = json_response(response).await;
    assert_eq!(status, 200, "{}", body["detail"]);
    Spec::load().check("GET", "/v1/prts", status, &media, &body);
    // 80 states × 0.25 s × 100 Hz = 2000 samples per 20 s period.
    assert_eq!(body["cycle_samples"], 2000);
    assert_eq!(body["samples"], 4000);
    assert_eq!(body["period_s"], 20.0);
    assert_eq!(body["fundamental_hz"], 0.05);
    assert_eq!(body["spec"]["order"], 4);
    let position: Vec<f64> = serde_json::from_value(body["position"].clone()).unwrap();
    assert_eq!(position.len(), 4000);
    let (lo, hi) = position
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    assert!((hi - lo - 1.0).abs() < 1e-12, "peak to peak {}", hi - lo);
    assert_eq!(position[0], 0.0);
    assert_eq!(position[2000], 0.0);
    // Odd harmonics of 0.05 Hz: 0.05, 0.15, 0.25, …
    assert_eq!(body["excited_frequencies_hz"][1], 3.0 / 20.0);
    server.stop().await;
}

#[tokio::test]
async fn prts_csv_is_the_same_signal_as_the_json() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let url = server
        .url("/v1/prts?order=2&state_duration_s=0.5&sample_rate_hz=4&amplitude_pp=2&unit=rad");
    let http = client();
    let (_, _, json) = json_response(http.get(&url).send().await.unwrap()).await;
    let response = http
        .get(&url)
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "text/csv");
    let text = response.text().await.unwrap();
    let (header, rows) = csv_table(&text);
    assert_eq!(header, "time,velocity,position");
    // Order 2: 3² − 1 = 8 states of 2 samples.
    assert_eq!(rows.len(), 16);
    assert_eq!(json["unit"], "rad");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], i as f64 / 4.0);
        assert_eq!(row[1], json["velocity"][i].as_f64().unwrap());
        assert_eq!(row[2], json["position"][i].as_f64().unwrap());
    }
    server.stop().await;
}

async fn problem(server: &TestServer, path: &str) -> (u16, Value) {
    let (status, media, body) = get(server, path).await;
    assert_eq!(media, "application/problem+json", "{path}: status {status}");
    assert_eq!(body["status"], status);
    (status, body)
}

#[tokio::test]
async fn bad_prts_requests_are_problems_naming_the_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let cases = [
        (
            "/v1/prts?preset=prts-80&amplitude_pp=1",
            400,
            "sample_rate_hz",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=abc&amplitude_pp=1",
            400,
            "sample_rate_hz",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&cycels=2",
            400,
            "cycels",
        ),
        ("/v1/prts?sample_rate_hz=100&amplitude_pp=1", 400, "preset"),
        (
            "/v1/prts?order=4&sample_rate_hz=100&amplitude_pp=1",
            400,
            "state_duration_s",
        ),
        (
            "/v1/prts?preset=prts-80&order=4&sample_rate_hz=100&amplitude_pp=1",
            400,
            "order",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&feedback=0,x",
            400,
            "feedback",
        ),
        (
            "/v1/prts?preset=prts-9&sample_rate_hz=100&amplitude_pp=1",
            422,
            "preset",
        ),
        (
            "/v1/prts?order=9&state_duration_s=0.25&sample_rate_hz=100&amplitude_pp=1",
            422,
            "order",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=-1",
            422,
            "amplitude_pp",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&cycles=0",
            422,
            "cycles",
        ),
        // 0.25 s × 3 Hz is not a whole number of samples per state.
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=3&amplitude_pp=1",
            422,
            "state_duration_s",
        ),
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&feedback=1,1,1,1",
            422,
            "feedback",
        ),
        // 2000 samples × 1001 cycles is over the 2 000 000 sample cap.
        (
            "/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&cycles=1001",
            422,
            "cycles",
        ),
    ];
    for (path, expected, field) in cases {
        let (status, body) = problem(&server, path).await;
        assert_eq!(status, expected, "{path}: {body}");
        assert_eq!(body["field"], field, "{path}: {body}");
        spec.check("GET", "/v1/prts", status, "application/problem+json", &body);
    }
    server.stop().await;
}

#[tokio::test]
async fn unknown_paths_and_methods_are_problems() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let (status, body) = problem(&server, "/v1/nothing").await;
    assert_eq!(status, 404);
    assert_eq!(body["type"], "urn:swayid:problem:not-found");
    let (status, media, body) = delete(&server, "/healthz").await;
    assert_eq!((status, media.as_str()), (405, "application/problem+json"));
    assert_eq!(body["type"], "urn:swayid:problem:method-not-allowed");
    server.stop().await;
}

#[test]
fn schema_validation_rejects_a_body_that_breaks_the_spec() {
    let spec = Spec::load();
    spec.check(
        "GET",
        "/healthz",
        200,
        "application/json",
        &serde_json::json!({"status": "ok", "version": "0.1.0"}),
    );
    for wrong in [
        serde_json::json!({"status": "down", "version": "0.1.0"}),
        serde_json::json!({"status": "ok"}),
    ] {
        let result = std::panic::catch_unwind(|| {
            spec.check("GET", "/healthz", 200, "application/json", &wrong)
        });
        assert!(result.is_err(), "{wrong} passed validation");
    }
    // An undocumented status is an error too.
    let result = std::panic::catch_unwind(|| {
        spec.check("GET", "/healthz", 418, "application/json", &Value::Null)
    });
    assert!(result.is_err());
}
