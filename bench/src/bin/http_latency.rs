//! End-to-end latency of the lab workflow against a running `swayid serve`
//! (start it with `bench/http_latency.sh`, which also builds this):
//! POST a 2-minute 1 kHz recording as JSON (2 × 120 000 samples), POST a fit
//! of it with the default options, GET the fit. Prints p50/p99 per step and
//! end to end. Then, per iteration: the same recording as raw float64 rows
//! (`application/octet-stream`, `format=f64le`; skipped when the server
//! answers 415, as servers before binary uploads do) and fits with 1 and 12
//! starts. With `--pid` the server's peak resident memory before and after
//! the first binary upload; with `--db` the database's growth per stored
//! recording (the SQLite file and its WAL), both against the decoded size
//! (2 × 8 bytes per sample), and SQLite's own time to commit the same
//! signals on the same disk (`SQLite floor`, [`sqlite_floor`]).
//!
//!   http_latency --addr 127.0.0.1:8080 [--iterations 50] [--warmup 3] [--pid PID] [--db FILE]

use serde_json::Value;
use std::time::{Duration, Instant};
use swayid_core::anthropometrics::{BodySize, Subject};
use swayid_core::app::simulation::SimulationRequest;

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

fn report(name: &str, mut samples: Vec<Duration>) {
    samples.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{name:<14} p50 {:>8.2} ms   p99 {:>8.2} ms   min {:>8.2} ms   max {:>8.2} ms",
        ms(percentile(&samples, 50.0)),
        ms(percentile(&samples, 99.0)),
        ms(samples[0]),
        ms(samples[samples.len() - 1]),
    );
}

#[tokio::main(flavor = "current_thread")]
async fn main() {
    let mut addr = "127.0.0.1:8080".to_string();
    let mut iterations = 50usize;
    let mut warmup = 3usize;
    let mut pid: Option<String> = None;
    let mut db: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        match flag.as_str() {
            "--addr" => addr = value,
            "--iterations" => iterations = value.parse().expect("--iterations N"),
            "--warmup" => warmup = value.parse().expect("--warmup N"),
            "--pid" => pid = Some(value),
            "--db" => db = Some(value),
            other => {
                panic!("unknown flag {other}; allowed: --addr, --iterations, --warmup, --pid, --db")
            }
        }
    }

    // prts-80 at 1 kHz: 20 000 samples per 20 s period, 6 periods = 2 min,
    // with torque noise so that the fit is not trivially exact.
    let mut request = SimulationRequest::new(Subject::Size(BodySize {
        mass_kg: 75.0,
        height_m: 1.8,
    }));
    request.sample_rate_hz = 1000.0;
    request.cycles = 6;
    request.noise_torque_rms_nm = 2.0;
    request.seed = 7;
    let recording = request
        .run(&swayid_core::cancel::Cancel::never())
        .expect("simulation")
        .recording;
    let body = serde_json::to_vec(&recording).expect("JSON");
    println!(
        "recording: {} samples × 2 at {} Hz, {:.1} MB of JSON; {iterations} iterations after {warmup} warm-up",
        recording.response.len(),
        recording.sample_rate_hz,
        body.len() as f64 / 1e6
    );

    let http = reqwest::Client::new();
    let base = format!("http://{addr}");
    // The same samples as rows of (stimulus, response), and the rest of the
    // recording as query parameters.
    let stimulus = recording.stimulus.clone().expect("simulated stimulus");
    let rows: Vec<u8> = stimulus
        .iter()
        .zip(&recording.response)
        .flat_map(|(s, r)| [*s, *r])
        .flat_map(f64::to_le_bytes)
        .collect();
    let decoded = rows.len() as f64;
    let binary_url = format!(
        "{base}/v1/recordings?format=f64le&columns=stimulus,response&sample_rate_hz={}&preset=prts-80&mass_kg=75&height_m=1.8",
        recording.sample_rate_hz
    );
    let post_binary = || async {
        let t = Instant::now();
        let response = http
            .post(&binary_url)
            .header("content-type", "application/octet-stream")
            .body(rows.clone())
            .send()
            .await
            .expect("POST binary");
        let status = response.status().as_u16();
        let _ = response.bytes().await;
        (status, t.elapsed())
    };
    let peak_kib = |pid: &str| {
        std::fs::read_to_string(format!("/proc/{pid}/status"))
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("VmHWM:"))
                    .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            })
            .unwrap_or(f64::NAN)
    };
    let db_bytes = |db: &str| {
        ["", "-wal"]
            .iter()
            .filter_map(|suffix| std::fs::metadata(format!("{db}{suffix}")).ok())
            .map(|m| m.len() as f64)
            .sum::<f64>()
    };
    if let Some(pid) = &pid {
        let before = peak_kib(pid);
        let (status, _) = post_binary().await;
        let after = peak_kib(pid);
        println!(
            "first binary upload ({status}): server VmHWM {:.1} → {:.1} MiB, +{:.2} × the decoded {:.2} MB",
            before / 1024.0,
            after / 1024.0,
            (after - before) * 1024.0 / decoded,
            decoded / 1e6
        );
    }
    // Growth of the database per stored recording (no fits): ten posts, as
    // raw rows where the server takes them, else as JSON.
    if let Some(db) = db.as_deref() {
        let before = db_bytes(db);
        let mut how = "raw rows";
        for _ in 0..10 {
            let (status, _) = post_binary().await;
            if status != 201 {
                how = "JSON";
                let response = http
                    .post(format!("{base}/v1/recordings"))
                    .header("content-type", "application/json")
                    .body(body.clone())
                    .send()
                    .await
                    .expect("POST /v1/recordings");
                assert_eq!(response.status(), 201);
                let _ = response.bytes().await;
            }
        }
        let grown = db_bytes(db) - before;
        println!(
            "database (file + WAL): +{:.2} MB for 10 recordings posted as {how}: {:.3} × the decoded size per recording",
            grown / 1e6,
            grown / 10.0 / decoded
        );
    }
    let (mut post_recording, mut post_fit, mut get_fit, mut total) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut binary, mut fit_1, mut fit_12) = (Vec::new(), Vec::new(), Vec::new());
    let mut binary_supported = true;
    for i in 0..warmup + iterations {
        let t0 = Instant::now();
        let response = http
            .post(format!("{base}/v1/recordings"))
            .header("content-type", "application/json")
            .body(body.clone())
            .send()
            .await
            .expect("POST /v1/recordings");
        assert_eq!(
            response.status(),
            201,
            "{}",
            response.text().await.unwrap_or_default()
        );
        let id = response.json::<Value>().await.expect("JSON")["id"]
            .as_str()
            .expect("id")
            .to_string();
        let t1 = Instant::now();
        let response = http
            .post(format!("{base}/v1/recordings/{id}/fits"))
            .header("content-type", "application/json")
            .body("{}")
            .send()
            .await
            .expect("POST fit");
        assert_eq!(
            response.status(),
            201,
            "{}",
            response.text().await.unwrap_or_default()
        );
        let fit: Value = response.json().await.expect("JSON");
        let fit_id = fit["id"].as_str().expect("fit id").to_string();
        let t2 = Instant::now();
        let response = http
            .get(format!("{base}/v1/fits/{fit_id}"))
            .send()
            .await
            .expect("GET fit");
        assert_eq!(response.status(), 200);
        let _: Value = response.json().await.expect("JSON");
        let t3 = Instant::now();
        if i == 0 {
            println!(
                "fit: Kp {:.1} N·m/rad, Kd {:.1} N·m·s/rad, tau_d {:.4} s, VAF {:.2} %",
                fit["parameters"]["Kp"]["value"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                fit["parameters"]["Kd"]["value"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                fit["parameters"]["tau_d"]["value"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                fit["vaf_pct"].as_f64().unwrap_or(f64::NAN),
            );
        }
        let fit_with = |starts: usize| {
            let url = format!("{base}/v1/recordings/{id}/fits");
            let http = &http;
            async move {
                let t = Instant::now();
                let response = http
                    .post(url)
                    .header("content-type", "application/json")
                    .body(format!("{{\"starts\":{starts}}}"))
                    .send()
                    .await
                    .expect("POST fit");
                assert_eq!(response.status(), 201);
                let _ = response.bytes().await;
                t.elapsed()
            }
        };
        let one = fit_with(1).await;
        let twelve = fit_with(12).await;
        let raw = if binary_supported {
            let (status, elapsed) = post_binary().await;
            if status == 415 {
                binary_supported = false;
            } else {
                assert_eq!(status, 201, "POST binary");
            }
            Some(elapsed)
        } else {
            None
        };
        if i >= warmup {
            fit_1.push(one);
            fit_12.push(twelve);
            if let (Some(raw), true) = (raw, binary_supported) {
                binary.push(raw);
            }
            post_recording.push(t1 - t0);
            post_fit.push(t2 - t1);
            get_fit.push(t3 - t2);
            total.push(t3 - t0);
        }
    }
    report("POST recording", post_recording);
    report("POST fit", post_fit);
    report("GET fit", get_fit);
    report("end to end", total);
    report("POST fit 1", fit_1);
    report("POST fit 12", fit_12);
    if binary.is_empty() {
        println!("POST binary    not supported by this server (415)");
    } else {
        report("POST binary", binary);
    }
    if let Some(db) = db.as_deref() {
        let floor = sqlite_floor(db, &stimulus, &recording.response, iterations);
        report("SQLite floor", floor);
    }
}

/// SQLite alone committing what a binary upload stores (its two signals as
/// float64 BLOBs and a row of text), in a fresh file beside the server's
/// `db` on the same disk, with the store's durability (WAL,
/// `synchronous=FULL`, the WAL checkpointed apart from the commits): the
/// floor under the upload on this machine at this moment, which moves with
/// the disk's speed and says how much of the upload is the server's own.
fn sqlite_floor(db: &str, stimulus: &[f64], response: &[f64], commits: usize) -> Vec<Duration> {
    let path = format!("{db}.floor");
    let remove = || {
        for suffix in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{path}{suffix}"));
        }
    };
    remove();
    let blob = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let (stimulus, response) = (blob(stimulus), blob(response));
    let conn = rusqlite::Connection::open(&path).expect("floor database");
    conn.execute_batch(
        "PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL; PRAGMA wal_autocheckpoint = 0;
         CREATE TABLE r (seq INTEGER PRIMARY KEY, id TEXT, summary TEXT, document TEXT,
                         stimulus BLOB, response BLOB);",
    )
    .expect("floor schema");
    let text = "x".repeat(600);
    let mut times = Vec::with_capacity(commits);
    for i in 0..commits {
        let t = Instant::now();
        conn.execute_batch("BEGIN IMMEDIATE").expect("BEGIN");
        conn.execute(
            "INSERT INTO r (id, summary, document, stimulus, response) VALUES (?1, ?2, ?3, ?4, ?5)",
            rusqlite::params![i.to_string(), text, text, stimulus, response],
        )
        .expect("INSERT");
        conn.execute_batch("COMMIT").expect("COMMIT");
        times.push(t.elapsed());
        if i % 8 == 7 {
            conn.query_row("PRAGMA wal_checkpoint(TRUNCATE)", [], |_| Ok(()))
                .expect("checkpoint");
        }
    }
    drop(conn);
    remove();
    times
}
