//! Several `swayid serve` processes on one PostgreSQL schema behave as one
//! service: what one stores the other reads, fits and deletes; a group's
//! members cannot be deleted through either; neither serves a recording
//! from its cache that the other deleted; and with clients spread over both,
//! SIGKILL of one mid-stream loses no acknowledged write and duplicates
//! none (the clients never retry).

use crate::common::fixtures::{delayed_recording, pasma_parameters as truth};
use crate::common::http::recording_pages;
use crate::common::postgres::TestSchema;
use crate::serve_binary::ServeProcess;
use serde_json::{json, Value};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// `swayid serve` on the test schema.
fn instance(schema: &TestSchema) -> ServeProcess {
    ServeProcess::start_with(Path::new(&schema.url), &schema.serve_flags())
}

async fn send(request: reqwest::RequestBuilder) -> (u16, Value) {
    let response = request.send().await.unwrap();
    let status = response.status().as_u16();
    let text = response.text().await.unwrap();
    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_instances_on_one_database_are_one_service() {
    let Some(schema) = TestSchema::new("two_instances_on_one_database_are_one_service") else {
        return;
    };
    // Both start at once on the empty schema: the migrations run once.
    let mut starting: Vec<_> = (0..2)
        .map(|_| {
            let (url, name) = (schema.url.clone(), schema.name.clone());
            std::thread::spawn(move || {
                ServeProcess::start_with(Path::new(&url), &["--db-schema", &name])
            })
        })
        .collect();
    let b = starting.pop().unwrap().join().unwrap();
    let a = starting.pop().unwrap().join().unwrap();
    let http = reqwest::Client::new();
    for server in [&a, &b] {
        assert_eq!(send(http.get(server.url("/readyz"))).await.0, 200);
    }

    // A pure delay posted to A: B reads it back and computes its FRF: the
    // gain is the 0.7 it was scaled by and the phase that of one sample's
    // delay at 20 Hz, -360° · f / 20 Hz.
    let (status, posted) = send(
        http.post(a.url("/v1/recordings"))
            .json(&delayed_recording(20.0, 3, 0.7, 1)),
    )
    .await;
    assert_eq!(status, 201, "{posted}");
    let delayed = posted["id"].as_str().unwrap().to_string();
    let (status, from_a) = send(http.get(a.url(&format!("/v1/recordings/{delayed}")))).await;
    assert_eq!(status, 200);
    let (status, from_b) = send(http.get(b.url(&format!("/v1/recordings/{delayed}")))).await;
    assert_eq!(status, 200);
    assert_eq!(from_a, from_b);
    let (status, frf) = send(http.get(b.url(&format!("/v1/recordings/{delayed}/frf")))).await;
    assert_eq!(status, 200, "{frf}");
    let points = frf["frequencies"].as_array().unwrap();
    assert!(points.len() > 10, "{}", points.len());
    for point in points {
        let f_hz = point["f_hz"].as_f64().unwrap();
        assert!(
            (point["gain"].as_f64().unwrap() - 0.7).abs() < 1e-9,
            "{point}"
        );
        if f_hz < 4.0 {
            let phase = point["phase_deg"].as_f64().unwrap();
            assert!((phase + 18.0 * f_hz).abs() < 1e-6, "{point}");
        }
    }

    // A noise-free simulation stored through A, fitted on B: the fit
    // recovers the simulated parameters; A lists the fit.
    let (status, simulated) = send(http.post(a.url("/v1/simulations")).json(&json!({
        "cycles": 4, "sample_rate_hz": 40.0, "amplitude_pp": 1.0,
        "subject": {"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0},
        "parameters": truth(), "store": true, "label": "sim"
    })))
    .await;
    assert_eq!(status, 201, "{simulated}");
    let sim = simulated["id"].as_str().unwrap().to_string();
    let (status, fit) = send(
        http.post(b.url(&format!("/v1/recordings/{sim}/fits")))
            .json(&json!({"fixed": {"tau_f": 17.4}, "starts": 4})),
    )
    .await;
    assert_eq!(status, 201, "{fit}");
    for id in ["Kp", "Kd", "tau_d"] {
        let value = fit["parameters"][id]["value"].as_f64().unwrap();
        let true_value = truth()[id].as_f64().unwrap();
        assert!(
            ((value - true_value) / true_value).abs() < 0.02,
            "{id}: {value} vs {true_value}"
        );
    }
    let (status, listed) = send(http.get(a.url(&format!("/v1/recordings/{sim}/fits")))).await;
    assert_eq!(status, 200);
    assert_eq!(listed["items"], json!([fit.clone()]));

    // A group made on A holds its members against deletes through B.
    let (status, group) = send(
        http.post(a.url("/v1/groups"))
            .json(&json!({"recording_ids": [delayed], "label": "g"})),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    let group_id = group["id"].as_str().unwrap().to_string();
    let (status, problem) = send(http.delete(b.url(&format!("/v1/recordings/{delayed}")))).await;
    assert_eq!(status, 409, "{problem}");
    assert!(
        problem["detail"].as_str().unwrap().contains(&group_id),
        "{problem}"
    );
    assert_eq!(
        send(http.get(a.url(&format!("/v1/recordings/{delayed}"))))
            .await
            .0,
        200
    );
    assert_eq!(
        send(http.delete(b.url(&format!("/v1/groups/{group_id}"))))
            .await
            .0,
        204
    );
    assert_eq!(
        send(http.get(a.url(&format!("/v1/groups/{group_id}"))))
            .await
            .0,
        404
    );

    // B has the simulated recording parsed in its cache (it fitted it);
    // once A deletes it, B answers 404 for it and its fit, not a cached copy.
    assert_eq!(
        send(http.delete(a.url(&format!("/v1/recordings/{sim}"))))
            .await
            .0,
        204
    );
    let fit_id = fit["id"].as_str().unwrap();
    for path in [
        format!("/v1/recordings/{sim}/frf"),
        format!("/v1/recordings/{sim}"),
        format!("/v1/fits/{fit_id}"),
    ] {
        assert_eq!(send(http.get(b.url(&path))).await.0, 404, "{path}");
    }
    let (status, _) = send(
        http.post(b.url(&format!("/v1/recordings/{sim}/fits")))
            .json(&json!({"starts": 1})),
    )
    .await;
    assert_eq!(status, 404);
}

/// A small valid recording, recognisable by its label.
fn tagged_recording(tag: &str) -> Value {
    let mut recording = delayed_recording(20.0, 2, 0.7, 1);
    recording["label"] = json!(tag);
    recording
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_of_one_instance_mid_stream_loses_and_duplicates_nothing() {
    let Some(schema) =
        TestSchema::new("sigkill_of_one_instance_mid_stream_loses_and_duplicates_nothing")
    else {
        return;
    };
    let mut doomed = instance(&schema);
    let survivor = instance(&schema);
    let urls = [doomed.url("/v1/recordings"), survivor.url("/v1/recordings")];
    let stop = Arc::new(AtomicBool::new(false));
    // Eight clients, four on each instance, each posting until its
    // instance fails it or the test stops it; a client never retries.
    let clients: Vec<_> = (0..8)
        .map(|c| {
            let url = urls[c % 2].clone();
            let stop = Arc::clone(&stop);
            tokio::spawn(async move {
                let http = reqwest::Client::new();
                let mut acknowledged = Vec::new();
                for k in 0..10_000 {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let tag = format!("c{c}-{k}");
                    let Ok(response) = http.post(&url).json(&tagged_recording(&tag)).send().await
                    else {
                        break; // the instance is gone
                    };
                    if response.status() != 201 {
                        break;
                    }
                    let Ok(body) = response.json::<Value>().await else {
                        break;
                    };
                    acknowledged.push((tag, body["id"].as_str().unwrap().to_string()));
                }
                (c, acknowledged)
            })
        })
        .collect();
    tokio::time::sleep(std::time::Duration::from_millis(2000)).await;
    doomed.child.kill().unwrap(); // SIGKILL
    doomed.child.wait().unwrap();
    // The survivor's clients keep writing a little after the kill.
    tokio::time::sleep(std::time::Duration::from_millis(500)).await;
    stop.store(true, Ordering::Relaxed);
    let mut acknowledged: HashMap<String, String> = HashMap::new();
    let mut per_instance = [0usize; 2];
    for client in clients {
        let (c, writes) = client.await.unwrap();
        per_instance[c % 2] += writes.len();
        acknowledged.extend(writes);
    }
    assert!(
        per_instance[0] >= 4 && per_instance[1] >= 4,
        "too few writes before the kill: {per_instance:?}"
    );

    let http = reqwest::Client::new();
    for id in acknowledged.values() {
        let (status, _) = send(http.get(survivor.url(&format!("/v1/recordings/{id}")))).await;
        assert_eq!(status, 200, "acknowledged recording {id} lost");
    }
    let pages = recording_pages(&http, |path| survivor.url(path)).await;
    let total = pages.last().unwrap()["total"].as_u64().unwrap() as usize;
    let mut labels = HashSet::new();
    for page in &pages {
        for item in page["items"].as_array().unwrap() {
            let label = item["label"].as_str().unwrap().to_string();
            if let Some(id) = acknowledged.get(&label) {
                assert_eq!(item["id"].as_str().unwrap(), id, "{label} stored twice");
            }
            assert!(labels.insert(label), "a write was duplicated");
        }
    }
    eprintln!(
        "SIGKILL of one of two instances: {per_instance:?} acknowledged writes (killed, survivor), {total} stored"
    );
    // At most one unacknowledged write per client of the killed instance
    // may have committed.
    assert!(
        total >= acknowledged.len() && total <= acknowledged.len() + 4,
        "{total} stored for {} acknowledged",
        acknowledged.len()
    );
    assert_eq!(labels.len(), total);
}

/// `swayid serve`'s exit status and stderr for `args`, which must make it
/// exit before it listens.
fn serve_refused(args: &[&str]) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swayid"))
        .arg("serve")
        .args(["--addr", "127.0.0.1:0"])
        .args(args)
        .env("RUST_LOG", "off")
        .output()
        .unwrap();
    assert!(
        !String::from_utf8_lossy(&out.stdout).contains("listening on"),
        "{args:?} started serving"
    );
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_database_settings_are_refused_naming_the_flag() {
    // A schema name that would need quoting.
    let (code, stderr) = serve_refused(&[
        "--db",
        "postgres://postgres@127.0.0.1:5432/test",
        "--db-schema",
        "Lab-1",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("--db-schema") && stderr.contains("allowed: 1 to 63 of a-z, 0-9 and _"),
        "{stderr}"
    );
    // A schema for a SQLite file.
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.db");
    let (code, stderr) = serve_refused(&["--db", db.to_str().unwrap(), "--db-schema", "lab"]);
    assert_ne!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("--db-schema is for a PostgreSQL --db"),
        "{stderr}"
    );
    assert!(!db.exists(), "the SQLite file was created");
    // No server on port 1: the error says so, without the password.
    let (code, stderr) = serve_refused(&["--db", "postgres://lab:s3cret-pw@127.0.0.1:1/swayid"]);
    assert_ne!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("connecting to PostgreSQL postgres://lab:***@127.0.0.1:1/swayid"),
        "{stderr}"
    );
    assert!(!stderr.contains("s3cret-pw"), "{stderr}");
}
