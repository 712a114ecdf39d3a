//! End-to-end latency of the lab workflow against a running `swayid serve`
//! (start it with `bench/http_latency.sh`, which also builds this):
//! POST a 2-minute 1 kHz recording as JSON (2 × 120 000 samples), POST a fit
//! of it with the default options, GET the fit. Prints p50/p99 per step and
//! end to end.
//!
//!   http_latency --addr 127.0.0.1:8080 [--iterations 50] [--warmup 3]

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
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        match flag.as_str() {
            "--addr" => addr = value,
            "--iterations" => iterations = value.parse().expect("--iterations N"),
            "--warmup" => warmup = value.parse().expect("--warmup N"),
            other => panic!("unknown flag {other}; allowed: --addr, --iterations, --warmup"),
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
    let (mut post_recording, mut post_fit, mut get_fit, mut total) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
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
        if i >= warmup {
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
}
