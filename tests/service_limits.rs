//! The connection and load limits of a real server: slow headers, slow
//! bodies and idle connections are dropped after the (short, set here)
//! timeouts, connections above the cap wait, and a flood of heavy requests
//! is shed with 503 while light requests keep being answered correctly.
//! Outcomes are asserted; durations are only printed (the figures in
//! RELIABILITY.md) and every client waits a generous 30 s.

use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, json_response, post, TestServer};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use swayid::service::ServiceConfig;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// What a client sees of a connection: the response bytes until the server
/// closed it, or `None` if it stayed open for 30 s.
async fn until_closed(stream: &mut TcpStream) -> Option<Vec<u8>> {
    let mut seen = Vec::new();
    let mut buffer = [0u8; 4096];
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    loop {
        match tokio::time::timeout_at(deadline, stream.read(&mut buffer)).await {
            Err(_) => return None,
            Ok(Ok(0)) | Ok(Err(_)) => return Some(seen),
            Ok(Ok(n)) => seen.extend_from_slice(&buffer[..n]),
        }
    }
}

/// Sends `head` and then one byte of `trickle` every 100 ms until the
/// server closes the connection (or the bytes run out); returns what the
/// server sent.
async fn trickle(addr: SocketAddr, head: &[u8], trickle: &[u8]) -> Option<Vec<u8>> {
    let mut stream = TcpStream::connect(addr).await.unwrap();
    stream.write_all(head).await.unwrap();
    let (mut read, mut write) = stream.into_split();
    let trickle = trickle.to_vec();
    let writer = tokio::spawn(async move {
        for byte in trickle {
            tokio::time::sleep(Duration::from_millis(100)).await;
            if write.write_all(&[byte]).await.is_err() {
                return;
            }
        }
        // Keep the write side open: the server must end it.
        tokio::time::sleep(Duration::from_secs(60)).await;
        drop(write);
    });
    let mut seen = Vec::new();
    let mut buffer = [0u8; 4096];
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    let outcome = loop {
        match tokio::time::timeout_at(deadline, read.read(&mut buffer)).await {
            Err(_) => break None,
            Ok(Ok(0)) | Ok(Err(_)) => break Some(seen),
            Ok(Ok(n)) => seen.extend_from_slice(&buffer[..n]),
        }
    };
    writer.abort();
    outcome
}

fn short_timeouts() -> ServiceConfig {
    ServiceConfig {
        header_timeout: Duration::from_millis(500),
        body_timeout: Duration::from_millis(500),
        idle_timeout: Duration::from_millis(1000),
        max_connections: 16,
        ..ServiceConfig::default()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn slow_headers_slow_bodies_and_idle_connections_are_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let server = Arc::new(TestServer::start_with(&dir.path().join("l.db"), short_timeouts()).await);
    let addr = server.addr;
    let started = Instant::now();
    // 16 slowloris heads, one byte every 100 ms for 30 s: all closed
    // without an answer.
    let slow_heads: Vec<_> = (0..16)
        .map(|_| {
            tokio::spawn(async move {
                trickle(
                    addr,
                    b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ",
                    &[b'a'; 300],
                )
                .await
            })
        })
        .collect();
    // Meanwhile a normal client, above the cap of 16, gets its answer once
    // the slow ones are gone.
    let http = reqwest::Client::builder()
        .timeout(Duration::from_secs(30))
        .build()
        .unwrap();
    let health = http.get(server.url("/healthz")).send().await.unwrap();
    assert_eq!(health.status(), 200);
    for slow in slow_heads {
        let seen = slow
            .await
            .unwrap()
            .expect("a slow head was kept open for 30 s");
        assert!(
            seen.is_empty(),
            "a slow head got an answer: {:?}",
            String::from_utf8_lossy(&seen)
        );
    }
    eprintln!(
        "16 slow heads closed after {:?} (header timeout 0.5 s)",
        started.elapsed()
    );

    // A body announced as 1000 bytes and sent one byte per 100 ms: 408.
    let head = b"POST /v1/recordings HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n[";
    let seen = trickle(addr, head, &[b'1'; 300])
        .await
        .expect("a slow body was kept open for 30 s");
    let text = String::from_utf8_lossy(&seen);
    assert!(text.starts_with("HTTP/1.1 408 "), "{text}");
    assert!(
        text.contains("application/problem+json")
            && text.contains("urn:swayid:problem:request-timeout"),
        "{text}"
    );

    // An idle connection, and one idle after a request, are closed.
    let mut idle = TcpStream::connect(addr).await.unwrap();
    assert_eq!(until_closed(&mut idle).await, Some(Vec::new()));
    let mut kept = TcpStream::connect(addr).await.unwrap();
    kept.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .unwrap();
    let seen = until_closed(&mut kept)
        .await
        .expect("an idle keep-alive connection stayed open for 30 s");
    assert!(String::from_utf8_lossy(&seen).starts_with("HTTP/1.1 200 "));

    // And the service answers again.
    let (status, _, body) =
        json_response(http.get(server.url("/readyz")).send().await.unwrap()).await;
    assert_eq!((status, body), (200, json!({"status": "ready"})));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn connections_above_the_cap_wait_until_one_closes() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start_with(
        &dir.path().join("c.db"),
        ServiceConfig {
            max_connections: 4,
            ..ServiceConfig::default()
        },
    )
    .await;
    // Four keep-alive connections, each answered once and then idle (the
    // idle timeout is the default 60 s).
    let mut open = Vec::new();
    for _ in 0..4 {
        let mut stream = TcpStream::connect(server.addr).await.unwrap();
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
            .await
            .unwrap();
        let mut buffer = [0u8; 1024];
        let n = stream.read(&mut buffer).await.unwrap();
        assert!(buffer[..n].starts_with(b"HTTP/1.1 200 "));
        open.push(stream);
    }
    // A fifth is not served while they are open (it would be in
    // milliseconds)…
    let waiting = {
        let url = server.url("/healthz");
        tokio::spawn(async move {
            reqwest::Client::builder()
                .timeout(Duration::from_secs(30))
                .build()
                .unwrap()
                .get(url)
                .send()
                .await
                .map(|r| r.status().as_u16())
        })
    };
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(
        !waiting.is_finished(),
        "a fifth connection was served above the cap of 4"
    );
    // …and is, once one closes.
    drop(open.pop());
    assert_eq!(waiting.await.unwrap().unwrap(), 200);
    drop(open);
    server.stop().await;
}

/// Peak resident memory of this process (server and clients), in MiB.
fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn two_hundred_heavy_requests_are_shed_while_light_ones_are_answered() {
    let dir = tempfile::tempdir().unwrap();
    let server = Arc::new(
        TestServer::start_with(
            &dir.path().join("h.db"),
            ServiceConfig {
                workers: 2,
                max_queued_jobs: 32,
                ..ServiceConfig::default()
            },
        )
        .await,
    );
    let (status, _, body, _) = post(
        &server,
        "/v1/recordings",
        &delayed_recording(100.0, 4, 0.7, 1),
    )
    .await;
    assert_eq!(status, 201);
    let recording = body["id"].as_str().unwrap().to_string();

    let stop = Arc::new(AtomicBool::new(false));
    let light = {
        let (server, stop, recording) = (server.clone(), stop.clone(), recording.clone());
        tokio::spawn(async move {
            let http = reqwest::Client::builder()
                .timeout(Duration::from_secs(30))
                .build()
                .unwrap();
            let mut latencies = Vec::new();
            while !stop.load(Ordering::Relaxed) {
                let started = Instant::now();
                let (status, _, list) =
                    json_response(http.get(server.url("/v1/recordings")).send().await.unwrap())
                        .await;
                assert_eq!(status, 200);
                assert_eq!(list["items"][0]["id"], json!(recording));
                let (status, _, health) =
                    json_response(http.get(server.url("/healthz")).send().await.unwrap()).await;
                assert_eq!((status, &health["status"]), (200, &json!("ok")));
                latencies.push(started.elapsed() / 2);
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
            latencies
        })
    };
    let heavy: Vec<_> = (0..200)
        .map(|_| {
            let (server, recording) = (server.clone(), recording.clone());
            tokio::spawn(async move {
                let response = reqwest::Client::builder()
                    .timeout(Duration::from_secs(60))
                    .build()
                    .unwrap()
                    .post(server.url(&format!("/v1/recordings/{recording}/fits")))
                    .json(&json!({"starts": 16, "subject": {"mass_kg": 75.0, "height_m": 1.8}}))
                    .send()
                    .await
                    .unwrap();
                let retry_after = response.headers().get("retry-after").cloned();
                let (status, _, body) = json_response(response).await;
                (status, retry_after, body)
            })
        })
        .collect();
    let (mut created, mut shed) = (Vec::new(), 0);
    for request in heavy {
        let (status, retry_after, body) = request.await.unwrap();
        match status {
            201 => created.push(body["id"].as_str().unwrap().to_string()),
            503 => {
                assert_eq!(body["type"], "urn:swayid:problem:overloaded");
                assert_eq!(retry_after.unwrap(), "1");
                shed += 1;
            }
            other => panic!("heavy request answered {other}: {body}"),
        }
    }
    stop.store(true, Ordering::Relaxed);
    let mut latencies = light.await.unwrap();
    latencies.sort();
    let p99 = latencies[(latencies.len() * 99 / 100).min(latencies.len() - 1)];
    eprintln!(
        "200 heavy: {} created, {shed} shed with 503; {} light requests answered, p99 {p99:?}; peak RSS {:.0} MiB",
        created.len(),
        latencies.len() * 2,
        peak_rss_mib()
    );
    // Two workers and 32 places take 34 of 200 simultaneous requests; the
    // rest can only be taken as places free up, which a fit of a 100 Hz
    // recording with 16 starts does not do fast enough for all of them.
    assert!(!created.is_empty() && shed > 0 && !latencies.is_empty());
    // Every acknowledged fit is stored.
    let (status, _, fits) = json_response(
        client()
            .get(server.url(&format!("/v1/recordings/{recording}/fits")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200);
    let mut stored: Vec<String> = fits["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f: &Value| f["id"].as_str().unwrap().to_string())
        .collect();
    stored.sort();
    created.sort();
    assert_eq!(stored, created);
    assert!(peak_rss_mib() < 2048.0, "peak RSS {} MiB", peak_rss_mib());
}

/// Sends `request` on a new connection and returns what the server answered
/// before closing it (the server may answer and close before all of
/// `request` is written).
async fn exchange(addr: SocketAddr, request: &[u8]) -> String {
    let mut stream = TcpStream::connect(addr).await.unwrap();
    let _ = stream.write_all(request).await;
    let answer = until_closed(&mut stream).await.expect("answered");
    String::from_utf8_lossy(&answer).into_owned()
}

/// A body is read within the body limit however it is framed: one that
/// declares a larger `Content-Length` is refused before any of it is sent,
/// one sent in chunks without a length is refused once it passes the
/// limit, and a chunked body within it is read whole. Nothing refused is
/// stored.
#[tokio::test]
async fn bodies_are_bounded_with_a_length_and_without_one() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start_with_body_limit(&dir.path().join("s.db"), 64 * 1024).await;
    let head = |framing: &str| {
        format!(
            "POST /v1/recordings HTTP/1.1\r\nhost: {}\r\ncontent-type: application/json\r\nconnection: close\r\n{framing}\r\n\r\n",
            server.addr
        )
    };
    let status = |answer: &str| answer.get(9..12).and_then(|code| code.parse::<u16>().ok());
    // Only the headers: the answer must come without the body.
    let declared = head(&format!("content-length: {}", 70 * 1024));
    let answer = exchange(server.addr, declared.as_bytes()).await;
    assert_eq!(status(&answer), Some(413), "{answer}");
    assert!(answer.contains("65536 bytes, --body-limit-mib"), "{answer}");

    // 1 KiB chunks, no length.
    let chunked = |body: &[u8]| {
        let mut request = head("transfer-encoding: chunked").into_bytes();
        for chunk in body.chunks(1024) {
            request.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
            request.extend_from_slice(chunk);
            request.extend_from_slice(b"\r\n");
        }
        request.extend_from_slice(b"0\r\n\r\n");
        request
    };
    let answer = exchange(server.addr, &chunked(&vec![b' '; 70 * 1024])).await;
    assert_eq!(status(&answer), Some(413), "{answer}");

    let recording = serde_json::to_vec(&delayed_recording(20.0, 2, 1.0, 1)).unwrap();
    assert!(recording.len() > 4 * 1024 && recording.len() < 64 * 1024);
    let answer = exchange(server.addr, &chunked(&recording)).await;
    assert_eq!(status(&answer), Some(201), "{answer}");

    let (code, _, listed) = crate::common::http::get(&server, "/v1/recordings").await;
    assert_eq!(code, 200);
    assert_eq!(listed["total"], json!(1), "{listed}");
    server.stop().await;
}
