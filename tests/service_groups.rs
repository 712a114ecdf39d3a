//! Groups and plots over HTTP against the real server: the averaged FRF
//! against the complex mean computed here from each member's GET …/frf, the
//! group fit against the simulated truth, grid mismatch and bad member ids,
//! the 409 on deleting a member, SVG plots that parse with their axes, and
//! everything read back identically after a restart.

use crate::common::fixtures::{delayed_recording, pasma_parameters as truth};
use crate::common::http::{delete, get, get_text, post, TestServer};
use crate::common::spec::Spec;
use crate::common::svg::Svg;
use serde_json::{json, Value};

fn assert_has(texts: &[String], wanted: &[&str]) {
    for w in wanted {
        assert!(
            texts.iter().any(|t| t.contains(w)),
            "no text {w:?} in {texts:?}"
        );
    }
}

/// Stores a noise-free simulated subject (prts-80, 4 cycles at 40 Hz) and
/// returns its id.
async fn simulated(server: &TestServer, subject: Value, sample_rate_hz: f64) -> String {
    let body = json!({
        "cycles": 4, "sample_rate_hz": sample_rate_hz, "amplitude_pp": 1.0,
        "subject": subject, "parameters": truth(), "store": true,
        "noise_torque_rms_nm": 1.0, "seed": 3, "condition": "eyes-closed"
    });
    let (status, _, stored, _) = post(server, "/v1/simulations", &body).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    stored["id"].as_str().unwrap().to_string()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[tokio::test]
async fn group_average_fit_plots_and_persistence() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.db");
    let spec = Spec::load();
    let server = TestServer::start(&db).await;

    // Three subjects of different build, the same controller.
    let subjects = [
        json!({"m_kg": 70.0, "h_m": 0.80, "J_kgm2": 60.0}),
        json!({"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0}),
        json!({"m_kg": 80.0, "h_m": 0.86, "J_kgm2": 72.0}),
    ];
    let mut ids = Vec::new();
    for subject in &subjects {
        ids.push(simulated(&server, subject.clone(), 40.0).await);
    }

    let request = json!({"recording_ids": ids, "label": "eyes-closed", "f_max_hz": 2.1});
    let (status, media, group, location) = post(&server, "/v1/groups", &request).await;
    assert_eq!(status, 201, "{}", group["detail"]);
    spec.check("POST", "/v1/groups", status, &media, &group);
    let group_id = group["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/groups/{group_id}"));
    assert_eq!(group["members"], json!(ids));
    assert_eq!(group["request"], request);
    assert_eq!(group["label"], "eyes-closed");

    // The averaged FRF, computed here from each member's FRF: complex mean
    // of H, mean coherence, sample SD of the gains (n − 1 = 2).
    let mut members = Vec::new();
    for id in &ids {
        let (status, _, frf) = get(&server, &format!("/v1/recordings/{id}/frf?f_max_hz=2.1")).await;
        assert_eq!(status, 200);
        members.push(frf["frequencies"].as_array().unwrap().clone());
    }
    let points = group["frequencies"].as_array().unwrap();
    // Odd harmonics of 0.05 Hz up to 2.1 Hz: 21 points.
    assert_eq!(points.len(), 21);
    for (k, point) in points.iter().enumerate() {
        let n = members.len() as f64;
        let re = members.iter().map(|m| f(&m[k]["re"])).sum::<f64>() / n;
        let im = members.iter().map(|m| f(&m[k]["im"])).sum::<f64>() / n;
        let coherence = members.iter().map(|m| f(&m[k]["coherence"])).sum::<f64>() / n;
        let gains: Vec<f64> = members.iter().map(|m| f(&m[k]["gain"])).collect();
        let mean_gain = gains.iter().sum::<f64>() / n;
        let gain_sd = (gains.iter().map(|g| (g - mean_gain).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((f(&point["re"]) - re).abs() < 1e-12, "re at {k}");
        assert!((f(&point["im"]) - im).abs() < 1e-12, "im at {k}");
        assert!(
            (f(&point["gain"]) - re.hypot(im)).abs() < 1e-12,
            "gain at {k}"
        );
        assert!(
            (f(&point["coherence"]) - coherence).abs() < 1e-12,
            "γ² at {k}"
        );
        assert!(
            (f(&point["gain_sd"]) - gain_sd).abs() < 1e-12,
            "gain SD at {k}"
        );
        let f_hz = members.iter().map(|m| f(&m[k]["f_hz"])).sum::<f64>() / n;
        assert!((f(&point["f_hz"]) - f_hz).abs() < 1e-12, "f at {k}");
        assert!((f_hz - 0.05 * (2 * k + 1) as f64).abs() < 1e-12, "f at {k}");
    }
    let (status, media, got) = get(&server, &format!("/v1/groups/{group_id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/groups/{id}", status, &media, &got);
    assert_eq!(got, group);

    // The fit on the averaged FRF, with the mean body (m, h, J averaged).
    let fit_request = json!({"fixed": {"tau_f": 17.4}, "starts": 4});
    let (status, media, fit, location) = post(
        &server,
        &format!("/v1/groups/{group_id}/fits"),
        &fit_request,
    )
    .await;
    assert_eq!(status, 201, "{}", fit["detail"]);
    spec.check("POST", "/v1/groups/{id}/fits", status, &media, &fit);
    let fit_id = fit["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/fits/{fit_id}"));
    assert_eq!(fit["group_id"], group_id.as_str());
    assert!(fit.get("recording_id").is_none());
    assert_eq!(fit["swayid_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        fit["request"],
        json!({"fixed": {"tau_f": 17.4}, "starts": 4, "model": "ic"})
    );
    for (key, mean) in [("m_kg", 75.0), ("h_m", 0.83), ("J_kgm2", 66.0)] {
        assert!((f(&fit["subject"][key]) - mean).abs() < 1e-12, "{key}");
    }
    // The members' bodies differ by ±7 % around the mean and carry torque
    // noise, so the averaged FRF is close to, not exactly, the mean
    // subject's: the controller comes back within 10 %.
    let mut recovered = Vec::new();
    for id in ["Kp", "Kd", "tau_d", "Wp"] {
        let value = f(&fit["parameters"][id]["value"]);
        let true_value = f(&truth()[id]);
        recovered.push(format!("{id} {value:.4} ({true_value})"));
        assert!(
            ((value - true_value) / true_value).abs() < 0.10,
            "{id}: {value} vs {true_value}"
        );
    }
    println!(
        "group fit: {}; VAF {}",
        recovered.join(", "),
        fit["vaf_pct"]
    );
    assert!(f(&fit["vaf_pct"]) > 90.0, "VAF {}", fit["vaf_pct"]);
    let (status, media, got) = get(&server, &format!("/v1/fits/{fit_id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/fits/{id}", status, &media, &got);
    assert_eq!(got, fit);
    let (status, media, list) = get(&server, &format!("/v1/groups/{group_id}/fits")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/groups/{id}/fits", status, &media, &list);
    assert_eq!(list["items"], json!([fit.clone()]));

    // A fit of one member, for the recording plots.
    let (status, _, member_fit, _) = post(
        &server,
        &format!("/v1/recordings/{}/fits", ids[0]),
        &json!({"starts": 2, "f_max_hz": 2.1}),
    )
    .await;
    assert_eq!(status, 201, "{}", member_fit["detail"]);
    let member_fit_id = member_fit["id"].as_str().unwrap().to_string();

    // SVG plots parse and carry their axes, series and the parameter table.
    let bode_axes = [
        "Frequency (Hz)",
        "Gain (BS/SS, unitless)",
        "Phase (deg)",
        "Coherence γ²",
    ];
    let mut svgs = Vec::new();
    for (path, template, wanted) in [
        (
            format!("/v1/recordings/{}/frf.svg?f_max_hz=2.1", ids[0]),
            "/v1/recordings/{id}/frf.svg",
            vec!["measured", "95 % band"],
        ),
        (
            format!("/v1/groups/{group_id}/frf.svg"),
            "/v1/groups/{id}/frf.svg",
            vec!["Group eyes-closed (n = 3)"],
        ),
        (
            format!("/v1/fits/{fit_id}/bode.svg"),
            "/v1/fits/{id}/bode.svg",
            vec![
                "fitted model",
                "Kp = ",
                "VAF = ",
                "Fit of group eyes-closed (n = 3)",
            ],
        ),
        (
            format!("/v1/fits/{member_fit_id}/bode.svg"),
            "/v1/fits/{id}/bode.svg",
            vec!["fitted model", "tau_d = ", "Fit of recording"],
        ),
    ] {
        let (status, media, svg) = get_text(&server, &path).await;
        assert_eq!(status, 200, "{path}: {svg}");
        assert_eq!(media, "image/svg+xml", "{path}");
        spec.check("GET", template, status, &media, &Value::String(svg.clone()));
        let texts = Svg::parse(&svg).texts;
        assert_has(&texts, &bode_axes);
        assert_has(&texts, &wanted);
        svgs.push(svg);
    }
    for id in [&fit_id, &member_fit_id] {
        let (status, media, svg) =
            get_text(&server, &format!("/v1/fits/{id}/timeseries.svg")).await;
        assert_eq!((status, media.as_str()), (200, "image/svg+xml"), "{svg}");
        spec.check(
            "GET",
            "/v1/fits/{id}/timeseries.svg",
            status,
            &media,
            &Value::String(svg.clone()),
        );
        assert_has(
            &Svg::parse(&svg).texts,
            &[
                "Time in cycle (s)",
                "Support surface SS (deg)",
                "Body sway BS (deg)",
                "measured BS (cycle average)",
                "fitted model",
            ],
        );
        svgs.push(svg);
    }
    let (status, _, problem) = get(&server, "/v1/fits/nope/bode.svg").await;
    assert_eq!((status, problem["field"].as_str()), (404, Some("id")));

    // PNG and PDF siblings, sized by the query.
    let bytes = |path: String| {
        let url = server.url(&path);
        async move {
            let response = crate::common::http::client().get(url).send().await.unwrap();
            let status = response.status().as_u16();
            let media = response.headers()["content-type"]
                .to_str()
                .unwrap()
                .to_string();
            (status, media, response.bytes().await.unwrap().to_vec())
        }
    };
    let (status, media, png) =
        bytes(format!("/v1/fits/{fit_id}/bode.png?size=480x360&dpi=192")).await;
    assert_eq!((status, media.as_str()), (200, "image/png"));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, after the 8-byte signature and 8 bytes of chunk header.
    let dimension =
        |at: usize| u32::from_be_bytes([png[at], png[at + 1], png[at + 2], png[at + 3]]);
    assert_eq!((dimension(16), dimension(20)), (960, 720));
    let (status, media, pdf) = bytes(format!("/v1/fits/{member_fit_id}/timeseries.pdf")).await;
    assert_eq!((status, media.as_str()), (200, "application/pdf"));
    assert!(pdf.starts_with(b"%PDF-"));
    // Several results overlaid in one figure, with a legend entry each.
    let (status, media, svg) = get_text(
        &server,
        &format!(
            "/v1/plots/bode.svg?fits={member_fit_id}&groups={group_id}&recordings={}&spread=ci95",
            ids[1]
        ),
    )
    .await;
    assert_eq!((status, media.as_str()), (200, "image/svg+xml"), "{svg}");
    spec.check(
        "GET",
        "/v1/plots/bode.svg",
        status,
        &media,
        &Value::String(svg.clone()),
    );
    let overlay = Svg::parse(&svg);
    assert_has(
        &overlay.texts,
        &[
            "eyes-closed",
            "95 % CI of the mean (n = 3)",
            "fit of recording",
        ],
    );
    assert_eq!(
        overlay.polygons.iter().filter(|c| *c == "spread").count(),
        2
    );
    assert!(
        overlay.collisions().is_empty(),
        "{:?}",
        overlay.collisions()
    );
    for (query, field) in [
        ("size=10x10", "size"),
        ("dpi=5000", "dpi"),
        ("font_size=90", "font_size"),
        ("f_max=-2", "f_max"),
    ] {
        let (status, _, problem) =
            get(&server, &format!("/v1/fits/{fit_id}/bode.png?{query}")).await;
        assert_eq!(
            (status, problem["field"].as_str()),
            (422, Some(field)),
            "{query}: {problem}"
        );
    }
    let (status, _, problem) = get(&server, "/v1/plots/bode.svg").await;
    assert_eq!(
        (status, problem["field"].as_str()),
        (422, Some("fits")),
        "{problem}"
    );

    // A member cannot be deleted while the group uses it.
    let (status, media, problem) = delete(&server, &format!("/v1/recordings/{}", ids[1])).await;
    assert_eq!(status, 409, "{problem}");
    spec.check("DELETE", "/v1/recordings/{id}", status, &media, &problem);
    assert!(problem["detail"].as_str().unwrap().contains(&group_id));
    assert_eq!(
        get(&server, &format!("/v1/recordings/{}", ids[1])).await.0,
        200
    );
    server.stop().await;

    // After a restart: the same group, fit and plots.
    let server = TestServer::start(&db).await;
    assert_eq!(
        get(&server, &format!("/v1/groups/{group_id}")).await.2,
        group
    );
    assert_eq!(get(&server, &format!("/v1/fits/{fit_id}")).await.2, fit);
    let again = get_text(&server, &format!("/v1/fits/{fit_id}/bode.svg"))
        .await
        .2;
    assert!(
        again == svgs[2],
        "the group fit's Bode plot changed after a restart"
    );

    // Deleting the group deletes its fits and frees its members.
    let (status, _, _) = delete(&server, &format!("/v1/groups/{group_id}")).await;
    assert_eq!(status, 204);
    assert_eq!(get(&server, &format!("/v1/fits/{fit_id}")).await.0, 404);
    assert_eq!(get(&server, &format!("/v1/groups/{group_id}")).await.0, 404);
    let (status, media, problem) = get(&server, &format!("/v1/groups/{group_id}/fits")).await;
    assert_eq!(status, 404);
    spec.check("GET", "/v1/groups/{id}/fits", status, &media, &problem);
    assert_eq!(
        delete(&server, &format!("/v1/recordings/{}", ids[1]))
            .await
            .0,
        204
    );
    server.stop().await;
}

#[tokio::test]
async fn bad_groups_are_problems_naming_the_member() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let subject = json!({"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0});
    let at_40 = simulated(&server, subject.clone(), 40.0).await;
    let at_40_b = simulated(&server, subject.clone(), 40.0).await;
    // The same signal sampled at 20 Hz: 400 samples per cycle, not 800.
    let at_20 = simulated(&server, subject.clone(), 20.0).await;

    let cases = [
        (
            json!({"recording_ids": [at_40, at_20, at_40_b], "label": "g", "f_max_hz": 2.1}),
            422,
            "recording_ids",
            Some(at_20.clone()),
        ),
        (
            json!({"recording_ids": [at_40, "no-such-id"], "label": "g"}),
            422,
            "recording_ids[1]",
            Some("no-such-id".to_string()),
        ),
        (
            json!({"recording_ids": [at_40, at_40_b, at_40], "label": "g"}),
            422,
            "recording_ids[2]",
            Some(at_40.clone()),
        ),
        (
            json!({"recording_ids": [], "label": "g"}),
            422,
            "recording_ids",
            None,
        ),
        (json!({"recording_ids": [at_40]}), 422, "label", None),
        (
            json!({"recording_ids": [at_40], "label": "g", "binning": "cubic"}),
            422,
            "binning",
            None,
        ),
        (
            json!({"recording_ids": [at_40], "label": "g", "members": []}),
            422,
            "members",
            None,
        ),
    ];
    for (body, expected, field, named) in cases {
        let (status, media, problem, _) = post(&server, "/v1/groups", &body).await;
        assert_eq!(status, expected, "{body}: {problem}");
        assert_eq!(problem["field"], field, "{body}: {problem}");
        spec.check("POST", "/v1/groups", status, &media, &problem);
        if let Some(id) = named {
            assert!(
                problem["detail"].as_str().unwrap().contains(&id),
                "{problem}"
            );
        }
    }
    assert_eq!(get(&server, "/v1/groups/no-such-group").await.0, 404);
    let (status, _, _, _) = post(&server, "/v1/groups/no-such-group/fits", &json!({})).await;
    assert_eq!(status, 404);

    // Group fits take the group's FRF options, and need every member's
    // subject unless the request gives one.
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [at_40, at_40_b], "label": "g"}),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    let fits = format!("/v1/groups/{}/fits", group["id"].as_str().unwrap());
    let (status, media, problem, _) = post(&server, &fits, &json!({"f_max_hz": 1.0})).await;
    assert_eq!((status, problem["field"].as_str()), (422, Some("f_max_hz")));
    spec.check("POST", "/v1/groups/{id}/fits", status, &media, &problem);
    let bare = delayed_recording(40.0, 3, 0.5, 2);
    let (status, _, bare_summary, _) = post(&server, "/v1/recordings", &bare).await;
    assert_eq!(status, 201);
    let bare_id = bare_summary["id"].as_str().unwrap().to_string();
    let (status, _, mixed, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [at_40, bare_id], "label": "mixed"}),
    )
    .await;
    assert_eq!(status, 201, "{mixed}");
    let mixed_fits = format!("/v1/groups/{}/fits", mixed["id"].as_str().unwrap());
    let (status, _, problem, _) = post(&server, &mixed_fits, &json!({"starts": 1})).await;
    assert_eq!((status, problem["field"].as_str()), (422, Some("subject")));
    assert!(
        problem["detail"].as_str().unwrap().contains(&bare_id),
        "{problem}"
    );
    assert_eq!(get(&server, &mixed_fits).await.2["items"], json!([]));
    // With a subject in the request the group is fitted.
    let (status, _, fit, _) = post(
        &server,
        &mixed_fits,
        &json!({"starts": 1, "subject": subject}),
    )
    .await;
    assert_eq!(status, 201, "{fit}");
    server.stop().await;
}
