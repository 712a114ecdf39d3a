//! `swayid serve` as a process: it creates its database (also when ten
//! start at once on a fresh file), prints where it listens, on SIGTERM
//! finishes the requests in flight and exits (also when heavy work would
//! run on), and SIGKILL, also in the middle of WAL checkpoints, loses no
//! acknowledged write.

use crate::common::fixtures::delayed_recording;
use crate::common::http::recording_pages;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// A running `swayid serve` and the address it bound.
pub struct ServeProcess {
    pub child: Child,
    pub addr: String,
}

impl ServeProcess {
    pub fn start(db: &Path) -> ServeProcess {
        Self::start_with(db, &[])
    }

    /// With extra `swayid serve` flags.
    pub fn start_with(db: &Path, flags: &[&str]) -> ServeProcess {
        let mut child = Command::new(env!("CARGO_BIN_EXE_swayid"))
            .args(["serve", "--addr", "127.0.0.1:0", "--db"])
            .arg(db)
            .args(flags)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let addr = line
            .trim()
            .strip_prefix("listening on ")
            .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
            .to_string();
        ServeProcess { child, addr }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{}", self.addr, path)
    }

    pub fn signal(&self, name: &str) {
        let status = Command::new("kill")
            .args([&format!("-{name}"), &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
    }
}

impl Drop for ServeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[tokio::test]
async fn serve_creates_the_database_and_answers() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("fresh.db");
    let server = ServeProcess::start(&db);
    assert!(db.exists());
    let response = reqwest::get(server.url("/healthz")).await.unwrap();
    assert_eq!(response.status(), 200);
}

#[tokio::test]
async fn sigterm_lets_the_request_in_flight_finish() {
    let dir = tempfile::tempdir().unwrap();
    let mut server = ServeProcess::start(&dir.path().join("s.db"));
    // 250 periods of 2000 samples: long enough to still be in flight when
    // the signal arrives.
    let url = server.url("/v1/prts?preset=prts-80&sample_rate_hz=100&amplitude_pp=1&cycles=250");
    let request = tokio::spawn(async move {
        let response = reqwest::get(url).await.unwrap();
        let status = response.status().as_u16();
        let body: serde_json::Value = response.json().await.unwrap();
        (status, body["samples"].as_u64())
    });
    tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    server.signal("TERM");
    let (status, samples) = request.await.unwrap();
    assert_eq!((status, samples), (200, Some(500_000)));
    let exit = server.child.wait().unwrap();
    assert!(exit.success(), "{exit:?}");
    // Nothing listens any more.
    assert!(reqwest::get(server.url("/healthz")).await.is_err());
}

/// A small valid recording (prts-80 at 20 Hz, 2 cycles, response = stimulus
/// delayed by one sample), tagged so that it can be recognised.
fn small_recording(tag: usize) -> serde_json::Value {
    let mut recording = delayed_recording(20.0, 2, 0.7, 1);
    recording["label"] = serde_json::json!(format!("tag-{tag}"));
    recording
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ten_simultaneous_starts_on_a_fresh_database_all_serve() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("fresh.db");
    let starts: Vec<_> = (0..10)
        .map(|_| {
            let db = db.clone();
            std::thread::spawn(move || ServeProcess::start(&db))
        })
        .collect();
    let servers: Vec<ServeProcess> = starts.into_iter().map(|s| s.join().unwrap()).collect();
    for server in &servers {
        let response = reqwest::get(server.url("/readyz")).await.unwrap();
        assert_eq!(response.status(), 200);
    }
    for mut server in servers {
        server.signal("TERM");
        assert!(server.child.wait().unwrap().success());
    }
}

#[tokio::test]
async fn sigterm_exits_within_the_shutdown_timeout_while_heavy_work_runs_on() {
    let dir = tempfile::tempdir().unwrap();
    let mut server =
        ServeProcess::start_with(&dir.path().join("t.db"), &["--shutdown-timeout-s", "1"]);
    // Heavy work that does not end by itself unless the parameters are
    // refused up front: either way the process must exit.
    let url = server.url("/v1/simulations");
    let requests: Vec<_> = (0..4)
        .map(|_| {
            let url = url.clone();
            tokio::spawn(async move {
                let _ = reqwest::Client::new()
                    .post(url)
                    .json(
                        &serde_json::json!({"model": "ic-passive", "parameters": {"Kpas": 1e300}, "subject": {"mass_kg": 75.0, "height_m": 1.8}}),
                    )
                    .send()
                    .await;
            })
        })
        .collect();
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    server.signal("TERM");
    let signalled = std::time::Instant::now();
    let deadline = signalled + std::time::Duration::from_secs(30);
    let exit = loop {
        if let Some(exit) = server.child.try_wait().unwrap() {
            break exit;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "still running 30 s after SIGTERM"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    eprintln!(
        "SIGTERM with 4 endless simulations in flight: exited after {:?} (shutdown timeout 1 s)",
        signalled.elapsed()
    );
    assert!(exit.success(), "{exit:?}");
    for request in requests {
        request.await.unwrap();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_mid_load_loses_no_acknowledged_write() {
    sigkill_mid_load(&[], 1).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_during_wal_checkpoints_loses_no_acknowledged_write() {
    // A 1 MiB WAL limit: the writer checkpoints and truncates after every
    // few posts, so the kills land among checkpoints. Three kills at
    // different moments, each followed by a restart on the same file.
    for round in 0..3 {
        sigkill_mid_load(&["--wal-limit-mib", "1"], round).await;
    }
}

/// Eight clients post until the server is killed 1.5 s (plus `round` × 0.3
/// s) in; then every acknowledged write reads back from a restarted server
/// and none is duplicated.
async fn sigkill_mid_load(flags: &[&str], round: u64) {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.db");
    let mut server = ServeProcess::start_with(&db, flags);
    let url = server.url("/v1/recordings");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let clients: Vec<_> = (0..8)
        .map(|c| {
            let url = url.clone();
            let stop = stop.clone();
            tokio::spawn(async move {
                let http = reqwest::Client::new();
                let mut acknowledged = Vec::new();
                for k in 0..10_000 {
                    if stop.load(std::sync::atomic::Ordering::Relaxed) {
                        break;
                    }
                    let Ok(response) = http
                        .post(&url)
                        .json(&small_recording(c * 10_000 + k))
                        .send()
                        .await
                    else {
                        break; // the server is gone
                    };
                    if response.status() != 201 {
                        break;
                    }
                    let Ok(body) = response.json::<serde_json::Value>().await else {
                        break;
                    };
                    acknowledged.push(body["id"].as_str().unwrap().to_string());
                }
                acknowledged
            })
        })
        .collect();
    tokio::time::sleep(std::time::Duration::from_millis(1500 + 300 * round)).await;
    server.child.kill().unwrap(); // SIGKILL
    server.child.wait().unwrap();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let mut acknowledged = Vec::new();
    for client in clients {
        acknowledged.extend(client.await.unwrap());
    }
    assert!(
        acknowledged.len() >= 8,
        "too few writes before the kill: {}",
        acknowledged.len()
    );

    let server = ServeProcess::start_with(&db, flags);
    let http = reqwest::Client::new();
    for id in &acknowledged {
        let response = http
            .get(server.url(&format!("/v1/recordings/{id}")))
            .send()
            .await
            .unwrap();
        assert_eq!(response.status(), 200, "acknowledged recording {id} lost");
    }
    let mut labels = std::collections::HashSet::new();
    let pages = recording_pages(&http, |path| server.url(path)).await;
    let total = pages.last().unwrap()["total"].as_u64().unwrap() as usize;
    for page in &pages {
        for item in page["items"].as_array().unwrap() {
            assert!(
                labels.insert(item["label"].as_str().unwrap().to_string()),
                "a write was duplicated"
            );
        }
    }
    eprintln!(
        "SIGKILL ({flags:?}, round {round}) after {} acknowledged writes; {total} stored; database {} bytes",
        acknowledged.len(),
        std::fs::metadata(&db).map_or(0, |m| m.len())
    );
    // At most one unacknowledged write per client may have committed.
    assert!(
        total >= acknowledged.len() && total <= acknowledged.len() + 8,
        "{total}"
    );
    assert_eq!(labels.len(), total);
}
