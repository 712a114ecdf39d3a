//! HTTP load generator behind `bench/compare`: `clients` concurrent
//! clients, each repeating one operation for a fixed time against a running
//! `swayid serve`: POST the recording (`POST /v1/recordings`), then fit it
//! (`POST /v1/recordings/{id}/fits` with `{}`, the default IC fit). Prints
//! JSON: operations per second and latency percentiles of the operation and
//! of each request. Part of the `swayid-bench` crate (not a default member).
//!
//! Usage: `bench_http BASE_URL[,BASE_URL…] RECORDING.json SECONDS CLIENTS…`
//! (e.g. `bench_http http://127.0.0.1:8089 rec.json 8 1 4 16`). Several
//! base URLs (instances of one service on one PostgreSQL database) share the
//! clients round robin: client k talks to URL k mod n only.
//!
//! The clients run on one thread (a current-thread runtime), so that of the
//! machine's cores as many as possible are left to the server.

use anyhow::{bail, Context};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// Latencies of one client, seconds.
#[derive(Default)]
struct Samples {
    operation: Vec<f64>,
    post_recording: Vec<f64>,
    post_fit: Vec<f64>,
    errors: u64,
}

async fn one_operation(
    client: &reqwest::Client,
    base: &str,
    body: &'static [u8],
    samples: &mut Samples,
) -> anyhow::Result<()> {
    let started = Instant::now();
    let response = client
        .post(format!("{base}/v1/recordings"))
        .header("content-type", "application/json")
        .body(body)
        .send()
        .await?;
    if response.status().as_u16() != 201 {
        bail!("POST /v1/recordings: {}", response.status());
    }
    let location = response
        .headers()
        .get("location")
        .and_then(|v| v.to_str().ok())
        .context("no Location header")?
        .to_owned();
    let _ = response.bytes().await?;
    let posted = Instant::now();
    let response = client
        .post(format!("{base}{location}/fits"))
        .header("content-type", "application/json")
        .body("{}")
        .send()
        .await?;
    if response.status().as_u16() != 201 {
        bail!("POST {location}/fits: {}", response.status());
    }
    let _ = response.bytes().await?;
    let done = Instant::now();
    samples.operation.push((done - started).as_secs_f64());
    samples
        .post_recording
        .push((posted - started).as_secs_f64());
    samples.post_fit.push((done - posted).as_secs_f64());
    Ok(())
}

fn percentiles(values: &mut [f64]) -> Value {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| {
        if values.is_empty() {
            f64::NAN
        } else {
            values[((values.len() as f64 - 1.0) * q).round() as usize]
        }
    };
    json!({"p50_ms": at(0.5) * 1e3, "p99_ms": at(0.99) * 1e3, "max_ms": at(1.0) * 1e3})
}

async fn level(bases: &[String], body: &'static [u8], seconds: f64, clients: usize) -> Value {
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    let started = Instant::now();
    let mut tasks = Vec::new();
    for k in 0..clients {
        let base = bases[k % bases.len()].clone();
        tasks.push(tokio::spawn(async move {
            let client = reqwest::Client::new();
            let mut samples = Samples::default();
            while Instant::now() < deadline {
                if one_operation(&client, &base, body, &mut samples)
                    .await
                    .is_err()
                {
                    samples.errors += 1;
                }
            }
            samples
        }));
    }
    let mut all = Samples::default();
    for task in tasks {
        if let Ok(s) = task.await {
            all.operation.extend(s.operation);
            all.post_recording.extend(s.post_recording);
            all.post_fit.extend(s.post_fit);
            all.errors += s.errors;
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    json!({
        "clients": clients,
        "instances": bases.len(),
        "seconds": elapsed,
        "operations": all.operation.len(),
        "errors": all.errors,
        "operations_per_s": all.operation.len() as f64 / elapsed,
        "operation": percentiles(&mut all.operation),
        "post_recording": percentiles(&mut all.post_recording),
        "post_fit": percentiles(&mut all.post_fit),
    })
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        bail!("usage: bench_http BASE_URL[,BASE_URL…] RECORDING.json SECONDS CLIENTS…");
    }
    let bases: Vec<String> = args[0]
        .split(',')
        .map(|base| base.trim_end_matches('/').to_owned())
        .collect();
    // Leaked once so that every request sends the same bytes without a copy.
    let body: &'static [u8] = Vec::leak(std::fs::read(&args[1]).context("reading the recording")?);
    let seconds: f64 = args[2].parse().context("SECONDS")?;
    let levels: Vec<usize> = args[3..]
        .iter()
        .map(|c| c.parse().context("CLIENTS"))
        .collect::<anyhow::Result<_>>()?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let results: Vec<Value> = runtime.block_on(async {
        let mut out = Vec::new();
        for clients in levels {
            out.push(level(&bases, body, seconds, clients).await);
        }
        out
    });
    println!("{}", serde_json::to_string(&json!({ "levels": results }))?);
    Ok(())
}
