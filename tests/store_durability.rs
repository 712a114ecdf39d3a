//! Nothing acknowledged that is not durable, on a real server and a real
//! SQLite file: on a filesystem that fills up (a tmpfs the test mounts),
//! every 201 reads back, every failure is a clean 507 and writes resume once
//! space is freed; and the WAL stays bounded while recordings are posted.

use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, json_response, TestServer};
use crate::common::spec::Spec;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use swayid::store::sqlite::DEFAULT_WAL_LIMIT_BYTES;

/// A tmpfs of `size` mounted for the test, unmounted when dropped.
struct SmallFilesystem {
    dir: tempfile::TempDir,
}

impl SmallFilesystem {
    /// `None` (with the reason) where mounting is not possible; in CI that
    /// is a failure.
    fn mount(size: &str) -> Option<SmallFilesystem> {
        let dir = tempfile::tempdir().unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .output();
        match mounted {
            Ok(out) if out.status.success() => Some(SmallFilesystem { dir }),
            other => {
                let why = match other {
                    Ok(out) => String::from_utf8_lossy(&out.stderr).into_owned(),
                    Err(e) => e.to_string(),
                };
                assert!(
                    std::env::var("CI").as_deref() != Ok("true"),
                    "cannot mount a tmpfs in CI (needs root): {why}"
                );
                eprintln!("skipped: cannot mount a tmpfs (needs root): {why}");
                None
            }
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for SmallFilesystem {
    fn drop(&mut self) {
        let _ = Command::new("umount")
            .arg("-l")
            .arg(self.dir.path())
            .status();
    }
}

fn write_file(path: &PathBuf, bytes: usize) {
    std::fs::write(path, vec![7u8; bytes]).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_acknowledges_only_what_it_stored_and_recovers() {
    let Some(fs) = SmallFilesystem::mount("6m") else {
        return;
    };
    let ballast = fs.path().join("ballast");
    write_file(&ballast, 1024 * 1024);
    let server = TestServer::start(&fs.path().join("full.db")).await;
    let spec = Spec::load();
    let template = delayed_recording(100.0, 2, 0.7, 1);
    let post = |k: usize| {
        let mut recording = template.clone();
        recording["label"] = json!(format!("tag-{k}"));
        let url = server.url("/v1/recordings");
        async move { json_response(client().post(url).json(&recording).send().await.unwrap()).await }
    };
    let (mut stored, mut refused, mut consecutive) = (Vec::new(), 0, 0);
    for k in 0..200 {
        let (status, media, body) = post(k).await;
        match status {
            201 => {
                stored.push((body["id"].as_str().unwrap().to_string(), format!("tag-{k}")));
                consecutive = 0;
            }
            507 => {
                assert_eq!(
                    body["type"], "urn:swayid:problem:insufficient-storage",
                    "{body}"
                );
                spec.check("POST", "/v1/recordings", status, &media, &body);
                refused += 1;
                consecutive += 1;
                if consecutive == 5 {
                    break;
                }
            }
            other => panic!("post {k}: {other} {body}"),
        }
    }
    eprintln!(
        "full disk: {} posts answered 201, {refused} answered 507",
        stored.len()
    );
    assert!(
        !stored.is_empty() && consecutive == 5,
        "the filesystem never filled"
    );

    // Every acknowledged recording reads back, and nothing else was stored.
    for (id, label) in &stored {
        let (status, _, body) = json_response(
            client()
                .get(server.url(&format!("/v1/recordings/{id}")))
                .send()
                .await
                .unwrap(),
        )
        .await;
        assert_eq!(status, 200, "acknowledged {id} is not readable");
        assert_eq!(body["label"], json!(label));
    }
    let (_, _, list) = json_response(
        client()
            .get(server.url("/v1/recordings?limit=1000"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(list["total"].as_u64().unwrap() as usize, stored.len());

    // Space freed: writes resume.
    std::fs::remove_file(&ballast).unwrap();
    let (status, _, body) = post(1000).await;
    assert_eq!(status, 201, "{body}");
    let id = body["id"].as_str().unwrap();
    let (status, _, _) = json_response(
        client()
            .get(server.url(&format!("/v1/recordings/{id}")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200);
    let (status, _, _) =
        json_response(client().get(server.url("/readyz")).send().await.unwrap()).await;
    assert_eq!(status, 200);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_wal_stays_bounded_while_recordings_are_posted() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("wal.db");
    let server = TestServer::start(&db).await;
    // A 1 kHz recording: 2 cycles of prts-80 (40 000 samples per series).
    let recording = delayed_recording(1000.0, 2, 0.7, 1);
    let samples = recording["response"].as_array().unwrap().len() as u64;
    let body = serde_json::to_vec(&recording).unwrap();
    let wal = PathBuf::from(format!("{}-wal", db.display()));
    let mut largest_wal = 0u64;
    for k in 0..100 {
        let response = client()
            .post(server.url("/v1/recordings"))
            .header("content-type", "application/json")
            .body(body.clone())
            .send()
            .await
            .unwrap();
        assert_eq!(response.status(), 201, "post {k}");
        largest_wal = largest_wal.max(std::fs::metadata(&wal).map_or(0, |m| m.len()));
    }
    let database = std::fs::metadata(&db).unwrap().len();
    let posted = body.len() as u64 * 100;
    eprintln!(
        "100 posts of {} bytes ({} MiB): database {} MiB, largest WAL {} MiB",
        body.len(),
        posted >> 20,
        database >> 20,
        largest_wal >> 20
    );
    // The bound: the limit plus one write (a stored recording is its
    // document and summary, less than the posted body: its two signals are
    // 8 bytes a sample).
    let bound = DEFAULT_WAL_LIMIT_BYTES + 2 * body.len() as u64;
    assert!(
        largest_wal <= bound,
        "WAL reached {largest_wal} bytes, bound {bound}"
    );
    assert!(posted > 2 * bound, "the test must post more than the bound");
    // The data went into the database file: two float64 BLOBs a recording.
    let signal_bytes = 100 * 2 * 8 * samples;
    assert!(
        database > signal_bytes / 2,
        "database is only {database} bytes"
    );
    server.stop().await;
}
