//! 32 concurrent clients posting recordings and fitting them: no request
//! fails, none is lost or duplicated, and `/healthz` keeps answering while
//! the fits run. The normal run is short; the 30 s version is ignored (run it
//! with `cargo test -p swayid --test tests service_load -- --ignored`).

use crate::common::http::{client, recording_pages, TestServer};
use serde_json::{json, Value};
use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const CLIENTS: usize = 32;

/// Posts `body` on the client's own connection pool, asserts 201 (`what`
/// says which request failed) and returns the created id.
async fn created(http: &reqwest::Client, url: String, body: &Value, what: String) -> String {
    let response = http.post(url).json(body).send().await.unwrap();
    assert_eq!(response.status(), 201, "{what}");
    response.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

async fn load(duration: Duration) {
    let dir = tempfile::tempdir().unwrap();
    let server = Arc::new(TestServer::start(&dir.path().join("load.db")).await);
    // One realistic (simulated, noise-free) recording that every client posts.
    let response = client()
        .post(server.url("/v1/simulations?include=recording"))
        .json(&json!({"cycles": 3, "sample_rate_hz": 20.0, "subject": {"mass_kg": 75.0, "height_m": 1.8}}))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    let template: Value = response.json::<Value>().await.unwrap()["recording"].clone();

    let stop = Arc::new(AtomicBool::new(false));
    let health = {
        let (server, stop) = (server.clone(), stop.clone());
        tokio::spawn(async move {
            let http = client();
            let mut answered = 0usize;
            while !stop.load(Ordering::Relaxed) {
                let response = http.get(server.url("/healthz")).send().await.unwrap();
                assert_eq!(response.status(), 200);
                answered += 1;
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            answered
        })
    };
    let deadline = Instant::now() + duration;
    let clients: Vec<_> = (0..CLIENTS)
        .map(|c| {
            let (server, template) = (server.clone(), template.clone());
            tokio::spawn(async move {
                let http = client();
                let mut done: Vec<(String, String)> = Vec::new();
                let mut k = 0;
                while Instant::now() < deadline {
                    let mut recording = template.clone();
                    recording["label"] = json!(format!("client-{c}-{k}"));
                    let id = created(
                        &http,
                        server.url("/v1/recordings"),
                        &recording,
                        format!("client {c} post {k}"),
                    )
                    .await;
                    let fit = created(
                        &http,
                        server.url(&format!("/v1/recordings/{id}/fits")),
                        &json!({"starts": 2}),
                        format!("client {c} fit {k}"),
                    )
                    .await;
                    done.push((id, fit));
                    k += 1;
                }
                done
            })
        })
        .collect();
    let mut acknowledged: HashMap<String, String> = HashMap::new();
    for client in clients {
        for (recording, fit) in client.await.unwrap() {
            assert!(
                acknowledged.insert(recording, fit).is_none(),
                "duplicate id"
            );
        }
    }
    stop.store(true, Ordering::Relaxed);
    let answered = health.await.unwrap();
    eprintln!(
        "{CLIENTS} clients, {:?}: {} recordings posted and fitted, /healthz answered {answered} times",
        duration,
        acknowledged.len()
    );
    assert!(answered > 0);
    assert!(
        acknowledged.len() >= CLIENTS,
        "{} round trips",
        acknowledged.len()
    );

    // Exactly the acknowledged recordings are stored, each with its one fit.
    let http = client();
    let mut listed = HashSet::new();
    for page in recording_pages(&http, |path| server.url(path)).await {
        assert_eq!(page["total"].as_u64().unwrap() as usize, acknowledged.len());
        for item in page["items"].as_array().unwrap() {
            assert!(
                listed.insert(item["id"].as_str().unwrap().to_string()),
                "listed twice"
            );
        }
    }
    assert_eq!(listed, acknowledged.keys().cloned().collect::<HashSet<_>>());
    for (recording, fit) in acknowledged.iter().take(50) {
        let fits: Value = http
            .get(server.url(&format!("/v1/recordings/{recording}/fits")))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let ids: Vec<&str> = fits["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["id"].as_str().unwrap())
            .collect();
        assert_eq!(ids, [fit.as_str()]);
    }
    match Arc::try_unwrap(server) {
        Ok(server) => server.stop().await,
        Err(_) => panic!("server still shared"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn thirty_two_clients_for_a_few_seconds() {
    load(Duration::from_secs(3)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
#[ignore = "30 s soak; run with --ignored"]
async fn thirty_two_clients_for_thirty_seconds() {
    load(Duration::from_secs(30)).await;
}
