//! Hostile and unlucky requests against a real server on a real SQLite file:
//! each gets its precise answer (problem+json with the documented status and
//! type, checked against openapi.yaml), and the server keeps serving. Then
//! the in-memory cache against deletes by a racing request and by a second
//! server on the same database, and 500 bodies that carry no internals.

use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::json;
use std::time::Duration;
use swayid::service::ServiceConfig;

/// A GET whose heavy work (two million PRTS samples generated and written
/// as JSON) takes far longer than a millisecond on any machine.
const HEAVY_GET: &str = "/v1/prts?preset=prts-80&sample_rate_hz=1000&amplitude_pp=1&cycles=100";

/// One reproduction: the request, and the status and problem type it must get.
struct Case {
    name: &'static str,
    request: fn(&reqwest::Client, &TestServer) -> reqwest::RequestBuilder,
    /// The path as openapi.yaml names it, for the schema check.
    spec_path: &'static str,
    method: &'static str,
    status: u16,
    problem: &'static str,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "a 10 KiB query string",
            request: |http, s| {
                http.get(s.url(&format!("/v1/recordings?label={}", "a".repeat(10 * 1024))))
            },
            spec_path: "/v1/recordings",
            method: "GET",
            status: 414,
            problem: "uri-too-long",
        },
        Case {
            name: "40 KiB of headers",
            request: |http, s| {
                http.get(s.url("/v1/models"))
                    .header("x-padding", "p".repeat(40 * 1024))
            },
            spec_path: "/v1/models",
            method: "GET",
            status: 431,
            problem: "headers-too-large",
        },
        Case {
            name: "heavy work past a 1 ms budget",
            request: |http, s| http.get(s.url(HEAVY_GET)),
            spec_path: "/v1/prts",
            method: "GET",
            status: 504,
            problem: "job-timeout",
        },
    ]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn each_reproduction_gets_its_precise_answer_and_the_server_keeps_serving() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start_with(
        &dir.path().join("r.db"),
        ServiceConfig {
            job_timeout: Duration::from_millis(1),
            ..ServiceConfig::default()
        },
    )
    .await;
    let spec = Spec::load();
    let http = reqwest::Client::builder()
        .timeout(Duration::from_secs(30))
        .build()
        .unwrap();
    for case in cases() {
        let response = (case.request)(&http, &server).send().await.unwrap();
        let (status, media, body) = json_response(response).await;
        assert_eq!(status, case.status, "{}: {body}", case.name);
        assert_eq!(media, "application/problem+json", "{}", case.name);
        assert_eq!(
            body["type"],
            format!("urn:swayid:problem:{}", case.problem),
            "{}",
            case.name
        );
        spec.check(case.method, case.spec_path, status, &media, &body);
        // The server still answers, and says it is ready.
        let health = http.get(server.url("/healthz")).send().await.unwrap();
        assert_eq!(health.status(), 200, "after {}", case.name);
        let (status, _, ready) =
            json_response(http.get(server.url("/readyz")).send().await.unwrap()).await;
        assert_eq!(
            (status, &ready),
            (200, &json!({"status": "ready"})),
            "after {}",
            case.name
        );
    }
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_503_with_retry_after_and_readyz_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // One worker and no waiting room: one heavy request fills the queue.
    let server = std::sync::Arc::new(
        TestServer::start_with(
            &dir.path().join("q.db"),
            ServiceConfig {
                workers: 1,
                max_queued_jobs: 0,
                ..ServiceConfig::default()
            },
        )
        .await,
    );
    let spec = Spec::load();
    let running = {
        let server = server.clone();
        tokio::spawn(async move {
            client()
                .get(server.url(HEAVY_GET))
                .send()
                .await
                .unwrap()
                .status()
        })
    };
    // Wait (up to 30 s) until the heavy request holds the worker.
    let mut full = None;
    for _ in 0..3000 {
        let (status, media, body) =
            json_response(client().get(server.url("/readyz")).send().await.unwrap()).await;
        if status == 503 {
            full = Some((media, body));
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let (media, body) = full.expect("the heavy request never filled the queue");
    spec.check("GET", "/readyz", 503, &media, &body);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("heavy-work queue is full"),
        "{body}"
    );
    let refused = client().get(server.url(HEAVY_GET)).send().await.unwrap();
    assert_eq!(refused.status(), 503);
    assert_eq!(refused.headers()["retry-after"], "1");
    let (status, media, body) = json_response(refused).await;
    assert_eq!(body["type"], "urn:swayid:problem:overloaded");
    spec.check("GET", "/v1/prts", status, &media, &body);
    // Light requests are answered meanwhile.
    let (status, _, models) =
        json_response(client().get(server.url("/v1/models")).send().await.unwrap()).await;
    assert_eq!(status, 200);
    assert!(
        models["models"].as_array().is_some_and(|m| m.len() == 6),
        "{models}"
    );
    assert_eq!(running.await.unwrap(), 200);
    let (status, _, _) =
        json_response(client().get(server.url("/readyz")).send().await.unwrap()).await;
    assert_eq!(status, 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_clean_request_id_is_echoed_a_hostile_one_cut_and_cleaned() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("i.db")).await;
    let echoed = |id: String| {
        let url = server.url("/healthz");
        async move {
            let response = client()
                .get(url)
                .header("x-request-id", id)
                .send()
                .await
                .unwrap();
            assert_eq!(response.status(), 200);
            response.headers()["x-request-id"]
                .to_str()
                .unwrap()
                .to_string()
        }
    };
    assert_eq!(echoed("run-42.a:b_c".into()).await, "run-42.a:b_c");
    let hostile = format!("{}<script> {}", "x".repeat(100), "y".repeat(1000));
    assert_eq!(
        echoed(hostile).await,
        format!("{}script{}", "x".repeat(100), "y".repeat(22))
    );
    // 60 KB of id: cut to 128 characters before it is logged or echoed.
    assert_eq!(echoed("i".repeat(60_000)).await, "i".repeat(128));
    // Nothing usable left: a generated id (a UUID) instead.
    assert_eq!(echoed("<>{}".into()).await.len(), 36);
    server.stop().await;
}

/// `GET /v1/recordings/{id}/frf` status on `server`.
async fn frf_status(server: &TestServer, id: &str) -> u16 {
    client()
        .get(server.url(&format!("/v1/recordings/{id}/frf")))
        .send()
        .await
        .unwrap()
        .status()
        .as_u16()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_deleted_recording_is_never_served_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("c.db");
    let first = std::sync::Arc::new(TestServer::start(&db).await);
    let second = TestServer::start(&db).await;
    let recording = delayed_recording(20.0, 2, 0.7, 1);
    // Deleted through the other server: the first has it cached (posted
    // there, its FRF read there).
    let (status, _, body, _) = post(&first, "/v1/recordings", &recording).await;
    assert_eq!(status, 201);
    let id = body["id"].as_str().unwrap().to_string();
    assert_eq!(frf_status(&first, &id).await, 200);
    let deleted = client()
        .delete(second.url(&format!("/v1/recordings/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(deleted.status(), 204);
    assert_eq!(frf_status(&first, &id).await, 404);
    assert_eq!(frf_status(&second, &id).await, 404);

    // GETs racing a DELETE on the same server: once the DELETE is
    // answered, neither server serves the FRF.
    for trial in 0..27 {
        let (status, _, body, _) = post(&first, "/v1/recordings", &recording).await;
        assert_eq!(status, 201, "trial {trial}");
        let id = body["id"].as_str().unwrap().to_string();
        let readers: Vec<_> = (0..4)
            .map(|_| {
                let (first, id) = (first.clone(), id.clone());
                tokio::spawn(async move { frf_status(&first, &id).await })
            })
            .collect();
        let deleted = client()
            .delete(first.url(&format!("/v1/recordings/{id}")))
            .send()
            .await
            .unwrap();
        assert_eq!(deleted.status(), 204, "trial {trial}");
        for reader in readers {
            let status = reader.await.unwrap();
            assert!(status == 200 || status == 404, "trial {trial}: {status}");
        }
        assert_eq!(frf_status(&first, &id).await, 404, "trial {trial}");
        assert_eq!(frf_status(&second, &id).await, 404, "trial {trial}");
    }
    second.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_500_says_internal_error_with_the_request_id_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("e.db");
    let server = TestServer::start(&db).await;
    let (status, _, body, _) = post(
        &server,
        "/v1/recordings",
        &delayed_recording(20.0, 2, 0.7, 1),
    )
    .await;
    assert_eq!(status, 201);
    let id = body["id"].as_str().unwrap().to_string();
    server.stop().await;
    // Damage the stored document behind the service's back, then read it
    // through a fresh server (nothing cached).
    let conn = rusqlite::Connection::open(&db).unwrap();
    conn.execute(
        "UPDATE recordings SET document = '{\"sample_rate_hz\": \"SECRET-SQLITE-TEXT\"}' WHERE id = ?1",
        [&id],
    )
    .unwrap();
    drop(conn);
    let server = TestServer::start(&db).await;
    let response = client()
        .get(server.url(&format!("/v1/recordings/{id}/frf")))
        .header("x-request-id", "trace-500")
        .send()
        .await
        .unwrap();
    let (status, media, body) = json_response(response).await;
    assert_eq!((status, media.as_str()), (500, "application/problem+json"));
    assert_eq!(
        body,
        json!({
            "type": "urn:swayid:problem:internal",
            "title": "Internal Server Error",
            "status": 500,
            "detail": "internal error (request id trace-500)",
            "request_id": "trace-500",
        })
    );
    Spec::load().check(
        "GET",
        "/v1/recordings/{id}/frf",
        500,
        "application/problem+json",
        &body,
    );
    assert_eq!(
        client()
            .get(server.url("/healthz"))
            .send()
            .await
            .unwrap()
            .status(),
        200
    );
    server.stop().await;
}
