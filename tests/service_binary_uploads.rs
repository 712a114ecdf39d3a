//! Recordings posted as arrays: raw little-endian float64 rows
//! (`application/octet-stream`, `format=f64le`) and NumPy `.npy`
//! (`application/x-npy`), their columns named by `columns=`. Each is checked
//! against the same recording posted as JSON: the stored document and the FRF
//! must be the same, and a bad body stores nothing.

use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, get, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::Value;

async fn total(server: &TestServer) -> u64 {
    get(server, "/v1/recordings").await.2["total"]
        .as_u64()
        .unwrap()
}

async fn post_bytes(
    server: &TestServer,
    media: &str,
    query: &str,
    body: Vec<u8>,
) -> (u16, String, Value) {
    let response = client()
        .post(server.url(&format!("/v1/recordings?{query}")))
        .header("content-type", media)
        .body(body)
        .send()
        .await
        .unwrap();
    json_response(response).await
}

/// A version 1.0 `.npy` file as `numpy.lib.format` lays it out: magic,
/// version, little-endian header length, the header dictionary padded with
/// spaces to a multiple of 64 bytes ending in '\n', the elements.
fn npy(descr: &str, fortran: bool, shape: (usize, usize), data: &[u8]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': ({}, {}), }}",
        if fortran { "True" } else { "False" },
        shape.0,
        shape.1
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend_from_slice(data);
    bytes
}

fn series(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

#[tokio::test]
async fn arrays_are_stored_as_the_same_recording_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // 3 cycles of prts-80 at 20 Hz, the response half the stimulus 3
    // samples later; one sample with a long shortest decimal.
    let mut recording = delayed_recording(20.0, 3, 0.5, 3);
    recording["response"][5] = (0.1f64 + 0.2).into();
    let stimulus = series(&recording["stimulus"]);
    let response = series(&recording["response"]);
    let n = stimulus.len();
    let (status, _, summary, _) = post(&server, "/v1/recordings", &recording).await;
    assert_eq!(status, 201, "{summary}");
    let json_id = summary["id"].as_str().unwrap().to_string();

    // Rows (response, stimulus) to show the names, not the order, decide.
    let rows: Vec<u8> = response
        .iter()
        .zip(&stimulus)
        .flat_map(|(r, s)| [*r, *s])
        .flat_map(f64::to_le_bytes)
        .collect();
    let fortran: Vec<u8> = stimulus
        .iter()
        .chain(&response)
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let query =
        "format=f64le&columns=response,stimulus&sample_rate_hz=20&cycle_samples=400&label=raw";
    let (status, media, raw) = post_bytes(&server, "application/octet-stream", query, rows).await;
    assert_eq!(status, 201, "{raw}");
    spec.check("POST", "/v1/recordings", status, &media, &raw);
    let query = "columns=stimulus,response&sample_rate_hz=20&cycle_samples=400";
    let (status, media, numpy) = post_bytes(
        &server,
        "application/x-npy",
        query,
        npy("<f8", true, (n, 2), &fortran),
    )
    .await;
    assert_eq!(status, 201, "{numpy}");
    spec.check("POST", "/v1/recordings", status, &media, &numpy);

    let (_, _, from_json) = get(&server, &format!("/v1/recordings/{json_id}")).await;
    let (_, _, frf_json) = get(&server, &format!("/v1/recordings/{json_id}/frf")).await;
    for (posted, label) in [(&raw, Some("raw")), (&numpy, None)] {
        let id = posted["id"].as_str().unwrap();
        let (status, media, stored) = get(&server, &format!("/v1/recordings/{id}")).await;
        assert_eq!(status, 200);
        spec.check("GET", "/v1/recordings/{id}", status, &media, &stored);
        let document = &stored["recording"];
        assert_eq!(series(&document["stimulus"]), stimulus);
        assert_eq!(series(&document["response"]), response);
        assert_eq!(document["sample_rate_hz"], 20.0);
        assert_eq!(document["label"].as_str(), label);
        assert_eq!(posted["summary"], from_json["summary"]);
        let (_, _, frf) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
        assert_eq!(frf, frf_json);
    }
    server.stop().await;
}

#[tokio::test]
async fn bad_array_bodies_are_refused_naming_the_problem_and_store_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let row: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    // Media type, query, body, status, field, part of the detail.
    type Case = (
        &'static str,
        &'static str,
        Vec<u8>,
        u16,
        &'static str,
        &'static str,
    );
    let cases: [Case; 6] = [
        (
            "application/octet-stream",
            "columns=stimulus,response&sample_rate_hz=100",
            row.clone(),
            400,
            "format",
            "needs format=f64le",
        ),
        (
            "application/octet-stream",
            "format=f64le&columns=stimulus,response&sample_rate_hz=100",
            row[..12].to_vec(),
            400,
            "file",
            "12 bytes is not a whole number of rows of 2 float64 values",
        ),
        (
            "application/octet-stream",
            "format=f32be&columns=stimulus,response",
            row.clone(),
            400,
            "format",
            "f32be",
        ),
        (
            "application/octet-stream",
            "format=f64le&sample_rate_hz=100",
            row.clone(),
            422,
            "columns",
            "columns=stimulus,response",
        ),
        (
            "application/x-npy",
            "columns=stimulus,response,time&sample_rate_hz=100",
            npy("<f8", false, (1, 2), &row),
            422,
            "columns",
            "3 column names given for an array of 2 columns",
        ),
        (
            "application/x-npy",
            "columns=stimulus,response&sample_rate_hz=100",
            npy("<f8", false, (2, 2), &row),
            400,
            "file",
            "does not match the 16 bytes after the header",
        ),
    ];
    for (media_type, query, body, code, field, text) in cases {
        let (status, media, problem) = post_bytes(&server, media_type, query, body).await;
        assert_eq!(status, code, "{query}: {problem}");
        spec.check("POST", "/v1/recordings", status, &media, &problem);
        assert_eq!(problem["field"], field, "{query}: {problem}");
        assert!(
            problem["detail"].as_str().unwrap().contains(text),
            "{query}: {problem}"
        );
    }
    assert_eq!(total(&server).await, 0);
    server.stop().await;
}
