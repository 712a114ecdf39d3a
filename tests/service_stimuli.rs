//! `GET /v1/stimuli/…` on the real server: documents validated against
//! openapi.yaml, CSV equal to JSON, values against closed forms, errors
//! naming the parameter.

use crate::common::cli::csv_table;
use crate::common::http::{client, json_response, post, TestServer};
use crate::common::spec::Spec;
use std::f64::consts::{SQRT_2, TAU};

#[tokio::test]
async fn stimuli_are_served_as_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let http = client();

    let path = "/v1/stimuli/multisine?period_s=10&sample_rate_hz=20&lines=1,2,5&phases=optimised&amplitude_pp=2&cycles=2";
    let (status, media, body) =
        json_response(http.get(server.url(path)).send().await.unwrap()).await;
    assert_eq!(status, 200, "{body}");
    spec.check("GET", "/v1/stimuli/multisine", status, &media, &body);
    assert_eq!(body["samples"], 400);
    assert_eq!(
        body["excited_frequencies_hz"],
        serde_json::json!([0.1, 0.2, 0.5])
    );
    assert_eq!(
        body["design"]["lines"],
        serde_json::json!({"list": [1, 2, 5]})
    );
    let response = http
        .get(server.url(path))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    assert_eq!(response.headers()["content-type"], "text/csv");
    let text = response.text().await.unwrap();
    let (header, rows) = csv_table(&text);
    assert_eq!(header, "time,velocity,position");
    assert_eq!(rows.len(), 400);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], i as f64 / 20.0);
        assert_eq!(row[1], body["velocity"][i].as_f64().unwrap());
        assert_eq!(row[2], body["position"][i].as_f64().unwrap());
    }

    // One sine of 3 rad at 0.5 Hz with phase 90°: 3 cos(π t).
    let path = "/v1/stimuli/sum-of-sines?frequencies_hz=0.5&amplitudes=3&phases_deg=90&duration_s=4&sample_rate_hz=10&unit=rad";
    let (status, media, body) =
        json_response(http.get(server.url(path)).send().await.unwrap()).await;
    assert_eq!(status, 200, "{body}");
    spec.check("GET", "/v1/stimuli/sum-of-sines", status, &media, &body);
    assert_eq!(body["unit"], "rad");
    for i in 0..40 {
        let t = i as f64 / 10.0;
        let x = body["position"][i].as_f64().unwrap();
        assert!((x - 3.0 * (TAU * 0.5 * t).cos()).abs() < 1e-12);
    }
    assert!((body["crest_factor"].as_f64().unwrap() - SQRT_2).abs() < 1e-12);
    assert!((body["peak_acceleration"].as_f64().unwrap() - 3.0 * (TAU * 0.5).powi(2)).abs() < 1e-9);

    let path = "/v1/stimuli/stepped-sine?frequencies_hz=0.1:0.65:0.05&periods=2&ramp_periods=1&sample_rate_hz=10";
    let (status, media, body) =
        json_response(http.get(server.url(path)).send().await.unwrap()).await;
    assert_eq!(status, 200, "{body}");
    spec.check("GET", "/v1/stimuli/stepped-sine", status, &media, &body);
    let steps = body["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 12);
    assert_eq!(steps[11]["frequency_hz"], 0.65);
    // Step 2 starts after 2 periods at 0.1 Hz and a ramp of 2·1/(0.1 + 0.15) s.
    let start = steps[1]["start_s"].as_f64().unwrap();
    assert!((start - (20.0 + 8.0)).abs() < 1e-9, "{start}");
    server.stop().await;
}

#[tokio::test]
async fn bad_designs_are_refused_naming_the_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let http = client();
    let cases = [
        ("/v1/stimuli/multisine?period_s=20&sample_rate_hz=100&lines=odd&f_max_hz=2&max_velocity=0.5", 422, "max_velocity"),
        ("/v1/stimuli/multisine?period_s=20&sample_rate_hz=100&lines=evens&f_max_hz=2", 400, "lines"),
        ("/v1/stimuli/multisine?period_s=20&sample_rate_hz=100&lines=odd", 400, "f_max_hz"),
        ("/v1/stimuli/multisine?period_s=20&sample_rate_hz=100&f_max_hz=2&cycles=1001", 422, "cycles"),
        ("/v1/stimuli/sum-of-sines?frequencies_hz=1,2&amplitudes=1&duration_s=1&sample_rate_hz=100", 422, "amplitudes"),
        ("/v1/stimuli/sum-of-sines?frequencies_hz=1,x&amplitudes=1,1&duration_s=1&sample_rate_hz=100", 400, "frequencies_hz"),
        ("/v1/stimuli/stepped-sine?frequencies_hz=0.1,60&sample_rate_hz=100", 422, "frequencies_hz"),
        ("/v1/stimuli/stepped-sine?frequencies_hz=0.1&sample_rate_hz=100&max_acceleration=0.001", 422, "max_acceleration"),
    ];
    for (path, expected, field) in cases {
        let (status, media, body) =
            json_response(http.get(server.url(path)).send().await.unwrap()).await;
        assert_eq!(status, expected, "{path}: {body}");
        assert_eq!(body["field"], field, "{path}: {body}");
        let route = path.split('?').next().unwrap();
        spec.check("GET", route, status, &media, &body);
    }
    server.stop().await;
}

#[tokio::test]
async fn coordination_of_a_posted_trial() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let http = client();
    // Two steps of 4 periods at 0.25 and 0.5 Hz (200 and 100 samples a
    // period at 50 Hz): ankle 2 sin(ωt + 30°), hip sin(ωt) at the first
    // (relative phase 30°); ankle sin(ωt + 90°), hip sin(ωt − 100°) at the
    // second (190° → −170°).
    let (mut ankle, mut hip) = (Vec::new(), Vec::new());
    for i in 0..(800 + 400) {
        let t = i as f64 / 50.0;
        if i < 800 {
            let w = TAU * 0.25 * t;
            ankle.push(2.0 * (w + 30f64.to_radians()).sin());
            hip.push(w.sin());
        } else {
            let w = TAU * 0.5 * (t - 16.0);
            ankle.push((w + 90f64.to_radians()).sin());
            hip.push((w - 100f64.to_radians()).sin());
        }
    }
    let body = serde_json::json!({
        "sample_rate_hz": 50, "ankle": ankle, "hip": hip,
        "steps": "0.25,0.5", "periods": 4, "skip_periods": 1
    });
    let (status, media, doc, _) = post(&server, "/v1/coordination", &body).await;
    assert_eq!(status, 200, "{doc}");
    spec.check("POST", "/v1/coordination", status, &media, &doc);
    let first = doc["steps"][0]["relative_phase_deg"].as_f64().unwrap();
    let second = doc["steps"][1]["relative_phase_deg"].as_f64().unwrap();
    assert!((first - 30.0).abs() < 1e-9, "{first}");
    assert!((second + 170.0).abs() < 1e-9, "{second}");
    assert!((doc["steps"][0]["ankle"]["amplitude"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert_eq!(doc["steps"][1]["mode"], "anti-phase");
    assert_eq!(doc["transition_frequency_hz"], 0.5);

    let mut bad = body.clone();
    bad["hip"][3] = serde_json::json!(2e6);
    let (status, media, problem, _) = post(&server, "/v1/coordination", &bad).await;
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["field"], "hip[3]");
    spec.check("POST", "/v1/coordination", status, &media, &problem);

    // The same trial as hip and shoulder markers (forward kinematics here:
    // body 1.8 m, hip joint 0.491 · 1.8 = 0.8838 m above the ankle, hip
    // marker 0.9 m up the legs, shoulder marker 1.45 m up): the legs' angle
    // is the ankle's, the trunk's relative to the legs the hip's, in deg.
    let (mut hip_ap, mut shoulder_ap) = (Vec::new(), Vec::new());
    for (a, h) in ankle.iter().zip(&hip) {
        let (legs, trunk) = (a.to_radians(), (a + h).to_radians());
        hip_ap.push(0.9 * legs.sin());
        shoulder_ap.push(0.8838 * legs.sin() + (1.45 - 0.8838) * trunk.sin());
    }
    let markers = serde_json::json!({
        "sample_rate_hz": 50, "steps": "0.25,0.5", "periods": 4, "skip_periods": 1,
        "markers": {
            "hip_ap_m": hip_ap, "shoulder_ap_m": shoulder_ap,
            "hip_height_m": 0.9, "shoulder_height_m": 1.45, "height_m": 1.8
        }
    });
    let (status, media, doc, _) = post(&server, "/v1/coordination", &markers).await;
    assert_eq!(status, 200, "{doc}");
    spec.check("POST", "/v1/coordination", status, &media, &doc);
    let first = doc["steps"][0]["relative_phase_deg"].as_f64().unwrap();
    let second = doc["steps"][1]["relative_phase_deg"].as_f64().unwrap();
    assert!((first - 30.0).abs() < 1e-6, "{first}");
    assert!((second + 170.0).abs() < 1e-6, "{second}");
    assert!((doc["steps"][0]["ankle"]["amplitude"].as_f64().unwrap() - 2.0).abs() < 1e-9);

    // Markers and angle series together, and a marker beyond its lever arm.
    let mut both = markers.clone();
    both["ankle"] = serde_json::json!([0.0]);
    let mut far = markers.clone();
    far["markers"]["hip_ap_m"][5] = serde_json::json!(2.0);
    for (body, field) in [(both, "markers"), (far, "markers.hip_ap_m[5]")] {
        let (status, media, problem, _) = post(&server, "/v1/coordination", &body).await;
        assert_eq!(status, 422, "{problem}");
        assert_eq!(problem["field"], field, "{problem}");
        spec.check("POST", "/v1/coordination", status, &media, &problem);
    }

    // The figure (relative phase against frequency with ± SD bars): one
    // marker per step; and the same figure as PNG.
    let response = http
        .post(server.url("/v1/plots/coordination.svg"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "image/svg+xml");
    let svg = response.text().await.unwrap();
    let tree = roxmltree::Document::parse(&svg).unwrap();
    let marks: Vec<f64> = tree
        .descendants()
        .filter(|n| n.has_tag_name("circle") && n.attribute("class") == Some("mean"))
        .map(|n| n.attribute("cy").unwrap().parse().unwrap())
        .collect();
    assert_eq!(marks.len(), 2);
    let response = http
        .post(server.url("/v1/plots/coordination.png"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "image/png");
    assert!(response.bytes().await.unwrap().starts_with(b"\x89PNG"));
    server.stop().await;
}
