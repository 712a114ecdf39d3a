//! FRF points over HTTP against the real server and a real SQLite file:
//! the JSON and CSV forms stored exactly as posted, the fit of the points
//! equal to the fit of the recording they came from (same band), the stored
//! fit read through /v1/fits/{id} with its frf_id, errors naming fields with
//! nothing stored, deletion taking the fits along, and every response
//! validated against openapi.yaml.

use crate::common::http::{client, delete, get, get_text, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};
use std::fmt::Write as _;

async fn post_csv(server: &TestServer, path: &str, body: String) -> (u16, String, Value) {
    let response = client()
        .post(server.url(path))
        .header("content-type", "text/csv")
        .body(body)
        .send()
        .await
        .unwrap();
    json_response(response).await
}

#[tokio::test]
async fn points_are_stored_fitted_and_deleted() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Spec::load();
    let server = TestServer::start(&dir.path().join("s.db")).await;

    // A simulated recording, its FRF, and its fit (default band).
    let simulation = json!({
        "cycles": 4, "sample_rate_hz": 40.0, "subject": {"mass_kg": 75, "height_m": 1.8},
        "noise_torque_rms_nm": 2.0, "seed": 5, "store": true
    });
    let (status, _, stored, _) = post(&server, "/v1/simulations", &simulation).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    let recording_id = stored["id"].as_str().unwrap().to_string();
    let (status, _, frf) = get(&server, &format!("/v1/recordings/{recording_id}/frf")).await;
    assert_eq!(status, 200);
    let fit_request = json!({"starts": 4});
    let (status, _, recording_fit, _) = post(
        &server,
        &format!("/v1/recordings/{recording_id}/fits"),
        &fit_request,
    )
    .await;
    assert_eq!(status, 201, "{}", recording_fit["detail"]);

    // Its points as the JSON document, with the subject.
    let frequencies = frf["frequencies"].as_array().unwrap();
    let points: Vec<Value> = frequencies
        .iter()
        .map(|p| json!({"f_hz": p["f_hz"], "re": p["re"], "im": p["im"], "coherence": p["coherence"]}))
        .collect();
    let document =
        json!({"points": points, "subject": {"mass_kg": 75.0, "height_m": 1.8}, "label": "sim"});
    let (status, media, created, location) = post(&server, "/v1/frfs", &document).await;
    assert_eq!(status, 201, "{}", created["detail"]);
    spec.check("POST", "/v1/frfs", status, &media, &created);
    let frf_id = created["id"].as_str().unwrap().to_string();
    assert_eq!(
        location.as_deref(),
        Some(format!("/v1/frfs/{frf_id}").as_str())
    );
    assert_eq!(created["summary"]["points"], frequencies.len());
    assert_eq!(created["summary"]["f_min_hz"], frequencies[0]["f_hz"]);
    assert_eq!(created["summary"]["coherence_given"], true);
    assert_eq!(created["label"], "sim");

    // Read back exactly as posted.
    let (status, media, read) = get(&server, &format!("/v1/frfs/{frf_id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/frfs/{id}", status, &media, &read);
    assert_eq!(read["frf"], document);

    // The fit of the points: the recording's parameters bit for bit.
    let path = format!("/v1/frfs/{frf_id}/fits");
    let (status, media, points_fit, location) = post(&server, &path, &fit_request).await;
    assert_eq!(status, 201, "{}", points_fit["detail"]);
    spec.check("POST", "/v1/frfs/{id}/fits", status, &media, &points_fit);
    assert_eq!(points_fit["parameters"], recording_fit["parameters"]);
    assert_eq!(points_fit["cost"], recording_fit["cost"]);
    assert_eq!(points_fit["frf_id"], frf_id.as_str());
    assert!(points_fit.get("recording_id").is_none());
    assert_eq!(points_fit["vaf_pct"], Value::Null);
    assert!(points_fit["vaf_note"].is_string());
    assert_eq!(points_fit["request"], json!({"starts": 4, "model": "ic"}));
    let fit_id = points_fit["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/fits/{fit_id}"));
    let (status, media, read_fit) = get(&server, &format!("/v1/fits/{fit_id}")).await;
    spec.check("GET", "/v1/fits/{id}", status, &media, &read_fit);
    assert_eq!(read_fit, points_fit);
    let (status, media, list) = get(&server, &path).await;
    spec.check("GET", "/v1/frfs/{id}/fits", status, &media, &list);
    assert_eq!(list["items"], json!([points_fit]));
    // Its Bode plot draws the points; it has no time series.
    let (status, _, svg) = get_text(&server, &format!("/v1/fits/{fit_id}/bode.svg")).await;
    assert_eq!(status, 200);
    assert!(
        svg.contains("FRF points sim"),
        "{}",
        &svg[..300.min(svg.len())]
    );
    let (status, media, problem) = get(&server, &format!("/v1/fits/{fit_id}/timeseries.svg")).await;
    assert_eq!(status, 404);
    spec.check(
        "GET",
        "/v1/fits/{id}/timeseries.svg",
        status,
        &media,
        &problem,
    );

    // A recording's FRF options are refused; a subject in the request wins.
    let (status, media, problem, _) = post(&server, &path, &json!({"binning": "peterka"})).await;
    assert_eq!((status, problem["field"].as_str()), (422, Some("binning")));
    spec.check("POST", "/v1/frfs/{id}/fits", status, &media, &problem);
    let heavier = json!({"starts": 4, "subject": {"mass_kg": 90, "height_m": 1.8}});
    let (status, _, heavier_fit, _) = post(&server, &path, &heavier).await;
    assert_eq!(status, 201);
    assert!(heavier_fit["subject"]["m_kg"].as_f64() > points_fit["subject"]["m_kg"].as_f64());

    // Deleting the points takes their fits along.
    let (status, _, _) = delete(&server, &format!("/v1/frfs/{frf_id}")).await;
    assert_eq!(status, 204);
    for gone in [format!("/v1/frfs/{frf_id}"), format!("/v1/fits/{fit_id}")] {
        let (status, media, problem) = get(&server, &gone).await;
        assert_eq!(status, 404, "{gone}");
        assert_eq!(media, "application/problem+json");
        assert_eq!(problem["field"], "id");
    }
    server.stop().await;
}

#[tokio::test]
async fn csv_points_and_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Spec::load();
    let server = TestServer::start(&dir.path().join("s.db")).await;

    let mut csv = String::from("f_hz;gain;phase_deg\n");
    for k in 0..12 {
        let f = (2 * k + 1) as f64 / 20.0;
        writeln!(
            csv,
            "{};{};{}",
            f.to_string().replace('.', ","),
            1.0 / (1.0 + f),
            -60.0 * f
        )
        .unwrap();
    }
    let (status, media, created) = post_csv(
        &server,
        "/v1/frfs?label=normative&mass_kg=70&height_m=1.7",
        csv,
    )
    .await;
    assert_eq!(status, 201, "{}", created["detail"]);
    spec.check("POST", "/v1/frfs", status, &media, &created);
    let id = created["id"].as_str().unwrap();
    let (_, _, read) = get(&server, &format!("/v1/frfs/{id}")).await;
    assert_eq!(
        read["frf"]["points"][3],
        json!({"f_hz": 0.35, "gain": 1.0 / 1.35, "phase_deg": -60.0 * 0.35})
    );
    assert_eq!(
        read["frf"]["subject"],
        json!({"mass_kg": 70.0, "height_m": 1.7})
    );
    assert_eq!(read["summary"]["coherence_given"], false);
    let (status, _, fit, _) = post(
        &server,
        &format!("/v1/frfs/{id}/fits"),
        &json!({"starts": 2, "fixed": {"Kf": 0}}),
    )
    .await;
    assert_eq!(status, 201, "{}", fit["detail"]);

    // Errors name the field; nothing is stored.
    let cases: [(&str, &str, &str, u16, &str); 6] = [
        (
            "text/csv",
            "",
            "f_hz,re,im\n0.1,1,0\n0.2,1,zero\n",
            422,
            "im[1]",
        ),
        ("text/csv", "", "f_hz,real,imag\n0.1,1,0\n", 422, "csv"),
        ("text/csv", "?mass=70", "f_hz,re,im\n0.1,1,0\n", 400, "mass"),
        (
            "application/json",
            "",
            r#"{"points": [{"f_hz": 0.1, "re": 1}]}"#,
            422,
            "points[0].im",
        ),
        (
            "application/json",
            "",
            r#"{"points": [{"f_hz": 0.1, "re": 1, "im": 0}], "label": 3}"#,
            422,
            "label",
        ),
        (
            "application/json",
            "?label=x",
            r#"{"points": [{"f_hz": 0.1, "re": 1, "im": 0}]}"#,
            400,
            "query",
        ),
    ];
    for (media_type, query, body, expected, field) in cases {
        let response = client()
            .post(server.url(&format!("/v1/frfs{query}")))
            .header("content-type", media_type)
            .body(body.to_string())
            .send()
            .await
            .unwrap();
        let (status, media, problem) = json_response(response).await;
        assert_eq!(
            (status, problem["field"].as_str()),
            (expected, Some(field)),
            "{body}: {problem}"
        );
        spec.check("POST", "/v1/frfs", status, &media, &problem);
    }
    let (status, _, _) = get(&server, "/v1/frfs/no-such-id").await;
    assert_eq!(status, 404);
    let (status, _, _, _) = post(&server, "/v1/frfs/no-such-id/fits", &json!({})).await;
    assert_eq!(status, 404);
    let stored: i64 = rusqlite::Connection::open(dir.path().join("s.db"))
        .unwrap()
        .query_row("SELECT count(*) FROM frfs", [], |r| r.get(0))
        .unwrap();
    assert_eq!(stored, 1);
    server.stop().await;
}
