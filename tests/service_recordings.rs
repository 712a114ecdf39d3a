//! Recordings over HTTP: posting JSON and CSV, listing, fetching (losslessly,
//! also after a restart), deleting, the FRF, and a problem+json response for
//! each kind of bad input — none of which stores anything.

use crate::common::fixtures::{delayed_recording, rigid_sway_markers_csv};
use crate::common::http::{client, get, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};

async fn post_json(server: &TestServer, body: &Value) -> (u16, String, Value, Option<String>) {
    post(server, "/v1/recordings", body).await
}

async fn total(server: &TestServer) -> u64 {
    get(server, "/v1/recordings").await.2["total"]
        .as_u64()
        .unwrap()
}

#[tokio::test]
async fn a_posted_recording_comes_back_bit_for_bit_after_a_restart() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.db");
    let spec = Spec::load();
    let server = TestServer::start(&db).await;
    let mut recording = delayed_recording(20.0, 3, 0.5, 3);
    // Values whose shortest decimal form is long, and a subnormal.
    recording["response"][5] = json!(0.1 + 0.2);
    recording["response"][6] = json!(1.0 / 3.0);
    recording["response"][7] = json!(5e-324);
    recording["label"] = json!("s01");
    recording["condition"] = json!("eyes-closed");
    recording["subject"] = json!({"mass_kg": 75.0, "height_m": 1.8});
    recording["metadata"] = json!({"lab": "x", "trial": 3});

    let (status, media, summary, location) = post_json(&server, &recording).await;
    assert_eq!(status, 201, "{}", summary["detail"]);
    spec.check("POST", "/v1/recordings", status, &media, &summary);
    let id = summary["id"].as_str().unwrap().to_string();
    assert_eq!(
        location.as_deref(),
        Some(format!("/v1/recordings/{id}").as_str())
    );
    // prts-80 at 20 Hz: 400 samples per 20 s cycle, 3 cycles, 1 skipped.
    assert_eq!(summary["summary"]["samples"], 1200);
    assert_eq!(summary["summary"]["cycle_samples"], 400);
    assert_eq!(summary["summary"]["cycles_found"], 3);
    assert_eq!(summary["summary"]["cycles_analysed"], 2);
    assert_eq!(summary["summary"]["duration_s"], 60.0);
    assert_eq!(summary["label"], "s01");

    let path = format!("/v1/recordings/{id}");
    let (status, media, stored) = get(&server, &path).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/recordings/{id}", status, &media, &stored);
    for series in ["stimulus", "response"] {
        let posted: Vec<f64> = serde_json::from_value(recording[series].clone()).unwrap();
        let got: Vec<f64> = serde_json::from_value(stored["recording"][series].clone()).unwrap();
        assert_eq!(posted.len(), got.len());
        assert!(
            posted
                .iter()
                .zip(&got)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{series}"
        );
    }
    assert_eq!(stored["recording"]["subject"], recording["subject"]);
    assert_eq!(stored["recording"]["metadata"], recording["metadata"]);
    server.stop().await;

    let server = TestServer::start(&db).await;
    let (status, _, again) = get(&server, &path).await;
    assert_eq!(status, 200);
    assert_eq!(again, stored);
    server.stop().await;
}

#[tokio::test]
async fn a_recording_with_two_stimuli_has_an_frf_for_each_on_its_lines() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // One 1 s period at 8 Hz, three cycles: the support a square wave
    // (harmonics 1 and 3), the scene a cosine on harmonic 2; the response
    // 0.5 × support + 0.25 × scene, so H = 0.5 and 0.25 on their lines.
    let support: Vec<f64> = (0..24)
        .map(|i| if i % 8 < 4 { 1.0 } else { -1.0 })
        .collect();
    let visual: Vec<f64> = (0..24)
        .map(|i| (2.0 * std::f64::consts::PI * 2.0 * (i % 8) as f64 / 8.0).cos())
        .collect();
    let response: Vec<f64> = support
        .iter()
        .zip(&visual)
        .map(|(s, v)| 0.5 * s + 0.25 * v)
        .collect();
    let recording = serde_json::json!({
        "sample_rate_hz": 8.0,
        "stimulus": support,
        "stimulus_visual": visual,
        "response": response,
        "stimulus_design": {"kind": "lines", "period_s": 1.0, "harmonics": [1, 3]},
        "stimulus_visual_design": {"kind": "lines", "period_s": 1.0, "harmonics": [2]},
    });
    let (status, _, summary, _) = post_json(&server, &recording).await;
    assert_eq!(status, 201, "{summary}");
    let id = summary["id"].as_str().unwrap();
    let (status, media, frf) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
    assert_eq!(status, 200, "{}", frf["detail"]);
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
    for (which, gain, lines) in [("support", 0.5, vec![1, 3]), ("visual", 0.25, vec![2])] {
        let points = frf["frfs"][which]["frequencies"].as_array().unwrap();
        let harmonics: Vec<u64> = points
            .iter()
            .map(|p| p["harmonics"][0].as_u64().unwrap())
            .collect();
        assert_eq!(harmonics, lines, "{which}");
        for p in points {
            assert!(
                (p["re"].as_f64().unwrap() - gain).abs() < 1e-12,
                "{which}: {p}"
            );
            assert!(p["im"].as_f64().unwrap().abs() < 1e-12, "{which}: {p}");
        }
    }
    // Lines both designs excite are refused, naming them.
    let mut overlapping = recording.clone();
    overlapping["stimulus_visual_design"]["harmonics"] = serde_json::json!([2, 3]);
    let (status, _, problem, _) = post_json(&server, &overlapping).await;
    assert_eq!(status, 422);
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("harmonics 3 are excited by both"),
        "{problem}"
    );
    server.stop().await;
}

#[tokio::test]
async fn the_frf_of_a_pure_delay_has_its_gain_and_phase() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // Response = 0.5 × stimulus delayed by 2 samples at 20 Hz (0.1 s):
    // H(f) = 0.5 e^{−i 2π f 0.1}, coherence 1.
    let (status, _, summary, _) = post_json(&server, &delayed_recording(20.0, 3, 0.5, 2)).await;
    assert_eq!(status, 201);
    let id = summary["id"].as_str().unwrap();
    for query in [
        "",
        "?binning=peterka",
        "?binning=log&points_per_decade=5&f_max_hz=2",
    ] {
        let (status, media, frf) = get(&server, &format!("/v1/recordings/{id}/frf{query}")).await;
        assert_eq!(status, 200, "{query}: {}", frf["detail"]);
        spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
        assert_eq!(frf["cycles_analysed"], 2);
        let points = frf["frequencies"].as_array().unwrap();
        assert!(!points.is_empty());
        if query.is_empty() {
            for p in points {
                let f = p["f_hz"].as_f64().unwrap();
                let expected =
                    num_complex::Complex64::from_polar(0.5, -2.0 * std::f64::consts::PI * f * 0.1);
                assert!(
                    (p["re"].as_f64().unwrap() - expected.re).abs() < 1e-9,
                    "f {f}"
                );
                assert!(
                    (p["im"].as_f64().unwrap() - expected.im).abs() < 1e-9,
                    "f {f}"
                );
                assert!((p["coherence"].as_f64().unwrap() - 1.0).abs() < 1e-9);
            }
        }
    }
    server.stop().await;
}

#[tokio::test]
async fn csv_recordings_take_their_options_from_the_query() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let recording = delayed_recording(20.0, 3, 0.5, 2);
    let mut csv = String::from("t;platform;sway\n");
    for i in 0..1200 {
        csv.push_str(&format!(
            "{};{};{}\n",
            i as f64 / 20.0,
            recording["stimulus"][i],
            recording["response"][i]
        ));
    }
    let response = client()
        .post(server.url(
            "/v1/recordings?time_column=t&stimulus_column=platform&response_column=sway&preset=prts-80&skip_cycles=0&label=csv&mass_kg=70&height_m=1.7",
        ))
        .header("content-type", "text/csv")
        .body(csv)
        .send()
        .await
        .unwrap();
    let (status, media, summary) = json_response(response).await;
    assert_eq!(status, 201, "{}", summary["detail"]);
    Spec::load().check("POST", "/v1/recordings", status, &media, &summary);
    // Sample rate from the time column, cycle length from the preset.
    assert_eq!(summary["summary"]["sample_rate_hz"], 20.0);
    assert_eq!(summary["summary"]["cycle_samples"], 400);
    assert_eq!(summary["summary"]["cycles_analysed"], 3);
    assert_eq!(summary["label"], "csv");
    let id = summary["id"].as_str().unwrap();
    let (_, _, stored) = get(&server, &format!("/v1/recordings/{id}")).await;
    assert_eq!(stored["recording"]["response"], recording["response"]);
    assert_eq!(
        stored["recording"]["subject"],
        json!({"mass_kg": 70.0, "height_m": 1.7})
    );
    server.stop().await;
}

#[tokio::test]
async fn lists_filter_and_paginate_and_delete_removes() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let mut ids = Vec::new();
    for (label, condition) in [("a", "open"), ("a", "closed"), ("b", "closed")] {
        let mut r = delayed_recording(20.0, 2, 1.0, 1);
        r["label"] = json!(label);
        r["condition"] = json!(condition);
        let (status, _, summary, _) = post_json(&server, &r).await;
        assert_eq!(status, 201);
        ids.push(summary["id"].as_str().unwrap().to_string());
    }
    let list = |query: &str| {
        let path = format!("/v1/recordings{query}");
        let server = &server;
        async move { get(server, &path).await }
    };
    let (status, media, all) = list("").await;
    spec.check("GET", "/v1/recordings", status, &media, &all);
    let listed: Vec<&str> = all["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap())
        .collect();
    assert_eq!(listed, [ids[2].as_str(), ids[1].as_str(), ids[0].as_str()]);
    let (_, _, a) = list("?label=a").await;
    assert_eq!(a["total"], 2);
    let (_, _, closed_b) = list("?label=b&condition=closed").await;
    assert_eq!(closed_b["items"][0]["id"], ids[2].as_str());
    let (_, _, page) = list("?limit=1&offset=1").await;
    assert_eq!(
        (page["total"].as_u64(), page["items"][0]["id"].as_str()),
        (Some(3), Some(ids[1].as_str()))
    );

    let url = server.url(&format!("/v1/recordings/{}", ids[0]));
    let response = client().delete(&url).send().await.unwrap();
    assert_eq!(response.status(), 204);
    let (status, media, body) = json_response(client().get(&url).send().await.unwrap()).await;
    assert_eq!((status, media.as_str()), (404, "application/problem+json"));
    spec.check("GET", "/v1/recordings/{id}", status, &media, &body);
    let (status, _, _) = json_response(client().delete(&url).send().await.unwrap()).await;
    assert_eq!(status, 404);
    assert_eq!(total(&server).await, 2);
    server.stop().await;
}

#[tokio::test]
async fn every_kind_of_bad_input_is_a_problem_and_stores_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start_with_body_limit(&dir.path().join("s.db"), 64 * 1024).await;
    let spec = Spec::load();
    let good = delayed_recording(20.0, 2, 1.0, 1);
    let url = server.url("/v1/recordings");

    let send = |content_type: Option<&'static str>, body: Vec<u8>| {
        let mut request = client().post(&url).body(body);
        if let Some(ct) = content_type {
            request = request.header("content-type", ct);
        }
        async move { json_response(request.send().await.unwrap()).await }
    };
    let mut too_few = good.clone();
    too_few["response"] = json!(good["response"].as_array().unwrap()[..500]);
    too_few["stimulus"] = json!(good["stimulus"].as_array().unwrap()[..500]);
    let mut not_odd = good.clone();
    // A stimulus that repeats every half cycle puts its power on even
    // harmonics of the cycle.
    let half: Vec<f64> = (0..800)
        .map(|i| ((i % 200) as f64 / 200.0 * std::f64::consts::TAU).sin())
        .collect();
    not_odd["stimulus"] = json!(half);
    let mut nan_like = good.clone();
    nan_like["response"][3] = json!("NaN");
    let mut unequal = good.clone();
    unequal["response"] = json!(good["response"].as_array().unwrap()[..799]);
    let big = vec![b' '; 70 * 1024];

    // (content type, body, expected status, expected field)
    type Case = (Option<&'static str>, Vec<u8>, u16, Option<&'static str>);
    let cases: Vec<Case> = vec![
        (
            Some("application/json"),
            b"{\"sample_rate_hz\": 20, ".to_vec(),
            400,
            None,
        ),
        (Some("application/json"), big, 413, None),
        (
            Some("text/plain"),
            serde_json::to_vec(&good).unwrap(),
            415,
            Some("Content-Type"),
        ),
        (
            None,
            serde_json::to_vec(&good).unwrap(),
            415,
            Some("Content-Type"),
        ),
        (
            Some("application/json"),
            serde_json::to_vec(&too_few).unwrap(),
            422,
            Some("response"),
        ),
        (
            Some("application/json"),
            serde_json::to_vec(&not_odd).unwrap(),
            422,
            Some("stimulus"),
        ),
        (
            Some("application/json"),
            serde_json::to_vec(&unequal).unwrap(),
            422,
            Some("response"),
        ),
        (
            Some("text/csv"),
            b"stimulus,response\n1,x\n".to_vec(),
            422,
            Some("response[0]"),
        ),
    ];
    for (i, (content_type, body, expected, field)) in cases.into_iter().enumerate() {
        let (status, media, problem) = send(content_type, body).await;
        assert_eq!(status, expected, "case {i}: {}", problem["detail"]);
        assert_eq!(media, "application/problem+json", "case {i}");
        if let Some(field) = field {
            assert_eq!(problem["field"], field, "case {i}: {}", problem["detail"]);
        }
        spec.check("POST", "/v1/recordings", status, &media, &problem);
    }
    let (status, _, problem) = send(
        Some("application/json"),
        serde_json::to_vec(&nan_like).unwrap(),
    )
    .await;
    assert_eq!(status, 422);
    assert_eq!(problem["field"], "response[3]");
    assert_eq!(total(&server).await, 0, "a failed request stored something");

    for path in [
        "/v1/recordings/nope",
        "/v1/recordings/nope/frf",
        "/v1/recordings/nope/fits",
        "/v1/fits/nope",
    ] {
        let (status, media, problem) = get(&server, path).await;
        assert_eq!(
            (status, media.as_str()),
            (404, "application/problem+json"),
            "{path}"
        );
        assert_eq!(problem["field"], "id");
    }
    server.stop().await;
}

#[tokio::test]
async fn csv_markers_give_the_response() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    // H = 0.01 at both harmonics of the 8-sample square wave (see the fixture).
    let csv = rigid_sway_markers_csv("hip_ap", "shoulder_ap");
    let query = "cycle_samples=8&skip_cycles=0&unit=rad&hip_column=hip_ap&shoulder_column=shoulder_ap&hip_height_m=0.9&shoulder_height_m=1.45&mass_kg=75&height_m=1.8";
    let response = client()
        .post(server.url(&format!("/v1/recordings?{query}")))
        .header("content-type", "text/csv")
        .body(csv.clone())
        .send()
        .await
        .unwrap();
    let (status, media, summary) = json_response(response).await;
    assert_eq!(status, 201, "{summary}");
    Spec::load().check("POST", "/v1/recordings", status, &media, &summary);
    let id = summary["id"].as_str().unwrap();
    let (status, _, frf) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
    assert_eq!(status, 200, "{frf}");
    let points = frf["frequencies"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        let (re, im) = (p["re"].as_f64().unwrap(), p["im"].as_f64().unwrap());
        assert!((re - 0.01).abs() < 1e-12 && im.abs() < 1e-12, "{p}");
    }
    // One marker height without the other is refused, naming the missing one.
    let response = client()
        .post(server.url("/v1/recordings?cycle_samples=8&hip_height_m=0.9&height_m=1.8&mass_kg=75"))
        .header("content-type", "text/csv")
        .body(csv)
        .send()
        .await
        .unwrap();
    let (status, _, problem) = json_response(response).await;
    assert_eq!(
        (status, problem["field"].as_str()),
        (400, Some("shoulder_height_m"))
    );
}

#[tokio::test]
async fn detrend_is_a_query_option_with_a_named_error() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // 0.5 × the stimulus delayed 2 samples, plus a line of 0.01 per sample
    // (0.2 per second at 20 Hz): `linear` removes exactly that slope.
    let mut recording = delayed_recording(20.0, 4, 0.5, 2);
    let response: Vec<Value> = recording["response"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, v)| json!(v.as_f64().unwrap() + 0.01 * i as f64))
        .collect();
    recording["response"] = json!(response);
    let (status, _, summary, _) = post_json(&server, &recording).await;
    assert_eq!(status, 201);
    let id = summary["id"].as_str().unwrap();
    let path = format!("/v1/recordings/{id}/frf?detrend=linear");
    let (status, media, frf) = get(&server, &path).await;
    assert_eq!(status, 200, "{}", frf["detail"]);
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
    assert_eq!(frf["detrend"], "linear");
    let slope = frf["detrend_slope_per_s"].as_f64().unwrap();
    assert!((slope - 0.2).abs() < 1e-9, "{slope}");
    let (status, media, mean) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &mean);
    assert_eq!(
        (mean["detrend"].as_str(), &mean["detrend_slope_per_s"]),
        (Some("mean"), &Value::Null)
    );
    let codes: Vec<&str> = mean["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"drift"), "{codes:?}");
    let (status, media, problem) = get(
        &server,
        &format!("/v1/recordings/{id}/frf?detrend=quadratic"),
    )
    .await;
    assert_eq!(status, 400);
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &problem);
    let detail = problem["detail"].as_str().unwrap();
    assert!(
        detail.contains("detrend") && detail.contains("linear"),
        "{detail}"
    );
    server.stop().await;
}

/// A lab-style CSV: comment, header `time,platform_deg,cog_deg`, units row,
/// time in ms at 100 Hz; stimulus a square wave of 8 samples (odd harmonics
/// 1 and 3), response half of it, with one blank response cell inside a
/// flat run (so that the straight-line fill restores it exactly).
fn lab_csv() -> String {
    let mut csv = String::from("# trial 1\ntime,platform_deg,cog_deg\nms,deg,deg\n");
    for i in 0..32 {
        let s = if i % 8 < 4 { 1.0 } else { -1.0 };
        let r = if i == 9 {
            String::new()
        } else {
            format!("{}", 0.5 * s)
        };
        csv.push_str(&format!("{},{s},{r}\n", i * 10));
    }
    csv
}

#[tokio::test]
async fn csv_input_options_from_the_query_read_a_lab_file_and_record_the_filled_gap() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let post = |query: &'static str| {
        let url = server.url(&format!("/v1/recordings?{query}"));
        async move {
            let response = client()
                .post(url)
                .header("content-type", "text/csv")
                .body(lab_csv())
                .send()
                .await
                .unwrap();
            json_response(response).await
        }
    };
    // Without gaps=interpolate the blank cell is refused, naming its line.
    let (status, media, problem) = post(
        "comment=%23&units_row=true&stimulus_column=platform_deg&response_column=3&cycle_samples=8&skip_cycles=0",
    )
    .await;
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["field"], "cog_deg[9]");
    assert!(
        problem["detail"].as_str().unwrap().contains("line 13"),
        "{problem}"
    );
    spec.check("POST", "/v1/recordings", status, &media, &problem);
    assert_eq!(total(&server).await, 0);

    let (status, media, summary) = post(
        "comment=%23&units_row=true&stimulus_column=platform_deg&response_column=3&cycle_samples=8&skip_cycles=0&gaps=interpolate",
    )
    .await;
    assert_eq!(status, 201, "{summary}");
    spec.check("POST", "/v1/recordings", status, &media, &summary);
    assert_eq!(summary["summary"]["sample_rate_hz"], 100.0);
    let id = summary["id"].as_str().unwrap();
    let (status, media, stored) = get(&server, &format!("/v1/recordings/{id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/recordings/{id}", status, &media, &stored);
    assert_eq!(stored["recording"]["input"]["gaps_filled"], 1);
    assert_eq!(stored["recording"]["response"][9], 0.5);
    let (status, media, frf) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
    assert_eq!(status, 200, "{frf}");
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
    assert_eq!(frf["input"]["gaps_filled"], 1);
    for p in frf["frequencies"].as_array().unwrap() {
        assert!((p["re"].as_f64().unwrap() - 0.5).abs() < 1e-12, "{p}");
    }
    // An unknown option is 400 naming it.
    let (status, _, problem) = post("time_units=ms").await;
    assert_eq!(status, 400, "{problem}");
    assert!(
        problem["detail"].as_str().unwrap().contains("time_units"),
        "{problem}"
    );
    server.stop().await;
}

#[tokio::test]
async fn mat_files_are_posted_with_options_in_the_query_and_stored_decoded() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/mat/comtest_struct.mat"),
    )
    .unwrap();
    let post = |query: &'static str, body: Vec<u8>| {
        let url = server.url(&format!("/v1/recordings?{query}"));
        async move {
            let response = client()
                .post(url)
                .header("content-type", "application/x-matlab-data")
                .body(body)
                .send()
                .await
                .unwrap();
            json_response(response).await
        }
    };
    // Truncated: 400 naming the variable's element, nothing stored.
    let (status, media, problem) = post("variable=trial", bytes[..300].to_vec()).await;
    assert_eq!(status, 400, "{problem}");
    spec.check("POST", "/v1/recordings", status, &media, &problem);
    assert_eq!(total(&server).await, 0);

    let (status, media, summary) = post(
        "variable=trial&stimulus_column=platform&response_column=sway&cycle_samples=8&skip_cycles=0&label=s01",
        bytes,
    )
    .await;
    assert_eq!(status, 201, "{summary}");
    spec.check("POST", "/v1/recordings", status, &media, &summary);
    let id = summary["id"].as_str().unwrap();
    let (_, _, stored) = get(&server, &format!("/v1/recordings/{id}")).await;
    let recording = &stored["recording"];
    // The decoded signals (fixtures/make_mat.py): time i/100, a square wave
    // of 8 samples, half of it plus i/1000; the subject from `info`.
    assert_eq!(recording["sample_rate_hz"], 100.0);
    assert_eq!(recording["stimulus"][4], -1.0);
    assert_eq!(recording["response"][3], 0.5 + 0.003);
    assert_eq!(
        recording["subject"],
        json!({"mass_kg": 75.0, "height_m": 1.8})
    );
    assert_eq!(recording["label"], "s01");
    server.stop().await;
}

#[tokio::test]
async fn c3d_files_are_posted_with_options_in_the_query() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/c3d/trial.c3d"),
    )
    .unwrap();
    // 32 analog samples at 200 Hz: a square wave of 16 samples, 2 cycles.
    let response = client()
        .post(server.url(
            "/v1/recordings?stimulus_column=platform&response_column=sway&cycle_samples=16&skip_cycles=0",
        ))
        .header("content-type", "application/x-c3d")
        .body(bytes)
        .send()
        .await
        .unwrap();
    let (status, media, summary) = json_response(response).await;
    assert_eq!(status, 201, "{summary}");
    Spec::load().check("POST", "/v1/recordings", status, &media, &summary);
    assert_eq!(summary["summary"]["sample_rate_hz"], 200.0);
    assert_eq!(summary["summary"]["samples"], 32);
    server.stop().await;
}

/// A multipart form body as a browser sends it: text fields, then the file.
fn multipart_form(
    boundary: &str,
    fields: &[(&str, &str)],
    file_name: &str,
    file: &[u8],
) -> Vec<u8> {
    let mut body = Vec::new();
    for (name, value) in fields {
        body.extend_from_slice(
            format!("--{boundary}\r\ncontent-disposition: form-data; name=\"{name}\"\r\n\r\n{value}\r\n")
                .as_bytes(),
        );
    }
    body.extend_from_slice(
        format!(
            "--{boundary}\r\ncontent-disposition: form-data; name=\"file\"; filename=\"{file_name}\"\r\n\
             content-type: application/octet-stream\r\n\r\n"
        )
        .as_bytes(),
    );
    body.extend_from_slice(file);
    body.extend_from_slice(format!("\r\n--{boundary}--\r\n").as_bytes());
    body
}

#[tokio::test]
async fn the_web_upload_form_takes_a_mat_file_and_stores_its_decoded_signals() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/mat/comtest_struct.mat"),
    )
    .unwrap();
    let boundary = "swayid-test-boundary";
    let body = multipart_form(
        boundary,
        &[
            ("label", "web-mat"),
            ("variable", "trial"),
            ("stimulus_column", "platform"),
            ("response_column", "sway"),
            ("cycle_samples", "8"),
        ],
        "trial.mat",
        &bytes,
    );
    let response = reqwest::Client::builder()
        .redirect(reqwest::redirect::Policy::none())
        .build()
        .unwrap()
        .post(server.url("/ui/recordings"))
        .header(
            "content-type",
            format!("multipart/form-data; boundary={boundary}"),
        )
        .body(body)
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    let location = response
        .headers()
        .get("location")
        .map(|v| v.to_str().unwrap().to_string());
    let text = response.text().await.unwrap();
    assert_eq!(status, 303, "{text}");
    let id = location
        .as_deref()
        .and_then(|l| l.strip_prefix("/ui/recordings/"))
        .expect("redirected to the recording's page")
        .to_string();
    let (status, _, stored) = get(&server, &format!("/v1/recordings/{id}")).await;
    assert_eq!(status, 200);
    // The fixture (fixtures/make_mat.py): a square wave of 8 samples.
    let stimulus = stored["recording"]["stimulus"].as_array().unwrap();
    let first: Vec<f64> = stimulus[..8].iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(first, [1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0]);
    assert_eq!(stored["label"], "web-mat");
    server.stop().await;
}

#[tokio::test]
async fn the_web_upload_form_names_a_reader_errors_field_once() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    // A MAT file cut short inside its first variable: the reader's error
    // names `variable 1`, a field the form has no input for, so the page
    // shows it at the top of the form, prefixed with its field once.
    let whole = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/mat/matrix.mat"),
    )
    .unwrap();
    let boundary = "swayid-test-boundary";
    let body = multipart_form(
        boundary,
        &[("cycle_samples", "8")],
        "cut.mat",
        &whole[..200],
    );
    let response = client()
        .post(server.url("/ui/recordings"))
        .header(
            "content-type",
            format!("multipart/form-data; boundary={boundary}"),
        )
        .body(body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status().as_u16(), 400);
    let page = response.text().await.unwrap();
    let shown = "variable 1: element: 176 bytes announced, 64 left in the file (truncated?)";
    assert_eq!(page.matches(shown).count(), 1, "{page}");
    assert!(!page.contains("variable 1: variable 1"), "{page}");
    assert_eq!(total(&server).await, 0);
    server.stop().await;
}
