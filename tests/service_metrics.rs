//! `GET /metrics` on the real server: the Prometheus text parsed, and each
//! counter checked to move by exactly the number of requests, fits, FRFs
//! and refusals the test caused; route labels are path templates, not raw
//! URIs; the pages' own API calls are not counted twice; the heavy-work
//! gauges show a running and a refused job; `--metrics-addr` serves the
//! same metrics on a loopback port of its own without a token.

use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, get, post, TestServer};
use crate::common::spec::Spec;
use serde_json::json;
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;
use swayid::service::ServiceConfig;

/// One exposition: `name{labels}` → value, with labels in the order written.
fn parse(text: &str) -> HashMap<String, f64> {
    let mut samples = HashMap::new();
    for line in text.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let (series, value) = line.rsplit_once(' ').expect("`series value`");
        samples.insert(series.to_string(), value.parse().expect("a number"));
    }
    samples
}

async fn scrape(url: String) -> HashMap<String, f64> {
    let response = client().get(url).send().await.unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(
        response.headers()["content-type"],
        "text/plain; version=0.0.4; charset=utf-8"
    );
    let text = response.text().await.unwrap();
    // Every sample line is `name{labels} value` or `name value`.
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        assert!(line.starts_with("swayid_"), "{line}");
    }
    parse(&text)
}

fn value(samples: &HashMap<String, f64>, series: &str) -> f64 {
    samples.get(series).copied().unwrap_or(0.0)
}

fn requests(samples: &HashMap<String, f64>, route: &str, method: &str, status: u16) -> f64 {
    value(
        samples,
        &format!("swayid_http_requests_total{{method=\"{method}\",route=\"{route}\",status=\"{status}\"}}"),
    )
}

#[tokio::test]
async fn counters_move_by_what_the_requests_did() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("m.db");
    let server = TestServer::start(&db).await;
    let before = scrape(server.url("/metrics")).await;
    assert_eq!(requests(&before, "/healthz", "GET", 200), 0.0);

    for _ in 0..3 {
        assert_eq!(get(&server, "/healthz").await.0, 200);
    }
    let mut ids = Vec::new();
    for gain in [0.5, 0.25] {
        let (status, _, body, _) = post(
            &server,
            "/v1/recordings",
            &delayed_recording(20.0, 3, gain, 2),
        )
        .await;
        assert_eq!(status, 201, "{body}");
        ids.push(body["id"].as_str().unwrap().to_string());
    }
    for id in &ids {
        assert_eq!(get(&server, &format!("/v1/recordings/{id}")).await.0, 200);
    }
    assert_eq!(get(&server, "/v1/recordings/no-such-id").await.0, 404);
    assert_eq!(
        get(&server, &format!("/v1/recordings/{}/frf", ids[0]))
            .await
            .0,
        200
    );
    let fit = json!({"subject": {"mass_kg": 75, "height_m": 1.8}, "starts": 2, "fixed": {"Kf": 0}});
    let (status, ..) = post(&server, &format!("/v1/recordings/{}/fits", ids[1]), &fit).await;
    assert_eq!(status, 201);
    // The index page reads /v1/recordings through the router: one page
    // request, no API request counted.
    assert_eq!(
        client().get(server.url("/")).send().await.unwrap().status(),
        200
    );

    let after = scrape(server.url("/metrics")).await;
    assert_eq!(requests(&after, "/healthz", "GET", 200), 3.0);
    assert_eq!(requests(&after, "/v1/recordings", "POST", 201), 2.0);
    // Both ids and the unknown one under the one template.
    assert_eq!(requests(&after, "/v1/recordings/{id}", "GET", 200), 2.0);
    assert_eq!(requests(&after, "/v1/recordings/{id}", "GET", 404), 1.0);
    assert_eq!(requests(&after, "/", "GET", 200), 1.0);
    assert_eq!(requests(&after, "/v1/recordings", "GET", 200), 0.0);
    // The first scrape itself is counted once.
    assert_eq!(requests(&after, "/metrics", "GET", 200), 1.0);
    assert!(
        after.keys().all(|k| !k.contains(&ids[0])),
        "a raw URI became a label"
    );
    // Latency histograms count the same requests.
    assert_eq!(
        value(&after, "swayid_http_request_duration_seconds_count{method=\"GET\",route=\"/v1/recordings/{id}\"}"),
        3.0
    );
    assert_eq!(
        value(&after, "swayid_http_request_duration_seconds_bucket{method=\"GET\",route=\"/healthz\",le=\"+Inf\"}"),
        3.0
    );
    // One FRF request; the fit's own FRF is inside the fit's time.
    assert_eq!(
        value(
            &after,
            "swayid_frf_duration_seconds_count{of=\"recording\"}"
        ),
        1.0
    );
    assert_eq!(
        value(
            &after,
            "swayid_fit_duration_seconds_count{target=\"recording\"}"
        ),
        1.0
    );
    assert!(
        value(
            &after,
            "swayid_fit_duration_seconds_sum{target=\"recording\"}"
        ) > 0.0
    );
    assert_eq!(value(&after, "swayid_heavy_jobs_running"), 0.0);
    assert_eq!(value(&after, "swayid_heavy_jobs_refused_total"), 0.0);
    // The database size is what SQLite says, read independently.
    let conn = rusqlite::Connection::open(&db).unwrap();
    let pages: i64 = conn
        .query_row("PRAGMA page_count", [], |r| r.get(0))
        .unwrap();
    let page_size: i64 = conn
        .query_row("PRAGMA page_size", [], |r| r.get(0))
        .unwrap();
    let wal = std::fs::metadata(dir.path().join("m.db-wal")).map_or(0, |m| m.len());
    assert_eq!(
        value(&after, "swayid_database_size_bytes"),
        (pages * page_size) as f64 + wal as f64
    );
    assert!(pages > 1);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn the_queue_gauges_show_a_running_job_and_count_a_refused_one() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start_with(
        &dir.path().join("q.db"),
        ServiceConfig {
            workers: 1,
            max_queued_jobs: 0,
            ..ServiceConfig::default()
        },
    )
    .await;
    // A long simulation holds the one worker (200 000 samples).
    let long = json!({"cycles": 10, "sample_rate_hz": 1000.0, "amplitude_pp": 1.0,
                      "subject": {"mass_kg": 75, "height_m": 1.8}});
    let busy = {
        let url = server.url("/v1/simulations");
        let long = long.clone();
        tokio::spawn(async move {
            client()
                .post(url)
                .json(&long)
                .send()
                .await
                .unwrap()
                .status()
        })
    };
    let mut running = 0.0;
    for _ in 0..200 {
        running = value(
            &scrape(server.url("/metrics")).await,
            "swayid_heavy_jobs_running",
        );
        if running == 1.0 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert_eq!(running, 1.0, "the simulation never started");
    let (status, ..) = post(&server, "/v1/simulations", &long).await;
    assert_eq!(status, 503);
    let (status, ..) = post(&server, "/v1/simulations", &long).await;
    assert_eq!(status, 503);
    let during = scrape(server.url("/metrics")).await;
    assert_eq!(value(&during, "swayid_heavy_jobs_refused_total"), 2.0);
    assert_eq!(value(&during, "swayid_heavy_jobs_waiting"), 0.0);
    assert_eq!(requests(&during, "/v1/simulations", "POST", 503), 2.0);
    assert_eq!(busy.await.unwrap(), 200);
    let after = scrape(server.url("/metrics")).await;
    assert_eq!(value(&after, "swayid_heavy_jobs_running"), 0.0);
    assert_eq!(requests(&after, "/v1/simulations", "POST", 200), 1.0);
    server.stop().await;
}

#[tokio::test]
async fn metrics_addr_serves_the_metrics_without_a_token() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_swayid"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--auth",
            "tokens",
            "--metrics-addr",
            "127.0.0.1:0",
            "--db",
        ])
        .arg(dir.path().join("p.db"))
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let main = lines.next().unwrap().unwrap();
    let metrics = lines.next().unwrap().unwrap();
    let main = main.strip_prefix("listening on ").unwrap().to_string();
    let metrics = metrics.strip_prefix("metrics on ").unwrap().to_string();
    assert_ne!(main, metrics);
    let refused = client()
        .get(format!("http://{main}/metrics"))
        .send()
        .await
        .unwrap();
    assert_eq!(refused.status(), 401);
    let (status, media, body) = crate::common::http::json_response(refused).await;
    Spec::load().check("GET", "/metrics", status, &media, &body);
    let _ = client()
        .get(format!("http://{main}/healthz"))
        .send()
        .await
        .unwrap();
    let samples = scrape(format!("http://{metrics}/metrics")).await;
    // The two listeners share one set of metrics.
    assert_eq!(requests(&samples, "/metrics", "GET", 401), 1.0);
    assert_eq!(requests(&samples, "/healthz", "GET", 200), 1.0);
    child.kill().unwrap();
    child.wait().unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn store_errors_are_counted_by_operation_and_kind() {
    let Some(fs) = crate::store_durability::SmallFilesystem::mount("4m") else {
        return;
    };
    let server = TestServer::start(&fs.path().join("full.db")).await;
    let template = delayed_recording(100.0, 2, 0.7, 1);
    let mut refused = 0;
    for k in 0..200 {
        let mut recording = template.clone();
        recording["label"] = json!(format!("tag-{k}"));
        let (status, ..) = post(&server, "/v1/recordings", &recording).await;
        match status {
            201 => {}
            507 => {
                refused += 1;
                if refused == 3 {
                    break;
                }
            }
            other => panic!("post {k}: {other}"),
        }
    }
    assert_eq!(refused, 3, "the filesystem never filled");
    let samples = scrape(server.url("/metrics")).await;
    assert_eq!(
        value(
            &samples,
            "swayid_store_errors_total{kind=\"full\",operation=\"insert_recording\"}"
        ),
        3.0
    );
    assert_eq!(requests(&samples, "/v1/recordings", "POST", 507), 3.0);
    // An unknown id is the caller's mistake, not a store error.
    assert_eq!(get(&server, "/v1/recordings/none").await.0, 404);
    let samples = scrape(server.url("/metrics")).await;
    let store_errors: f64 = samples
        .iter()
        .filter(|(k, _)| k.starts_with("swayid_store_errors_total"))
        .map(|(_, v)| v)
        .sum();
    assert_eq!(store_errors, 3.0);
    server.stop().await;
}
