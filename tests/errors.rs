//! The error contract seen from outside: the command line names its flags,
//! the service names the JSON field of the same error, no message repeats
//! itself, a misspelt subject key names `subject` and the key sets allowed,
//! and one status table holds for every kind of request body (400: cannot
//! be parsed; 422: parses but has wrong types, unknown fields or values out
//! of range).

use crate::common::cli::{scratch_dir, swayid, swayid_in};
use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};
use std::path::Path;

/// `swayid args` is refused; its standard error.
fn refused(dir: &Path, args: &[&str]) -> String {
    let out = swayid_in(dir, args);
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8(out.stderr).unwrap()
}

/// A simulated recording document (JSON, 100 Hz, prts-80) in `dir`, with
/// `edit` applied.
fn simulated_recording(dir: &Path, name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let out = swayid(&[
        "simulate", "--mass", "75", "--height", "1.8", "--cycles", "3", "--format", "json",
    ]);
    assert!(out.status.success());
    let mut doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    edit(&mut doc);
    let path = dir.join(name);
    std::fs::write(&path, doc.to_string()).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn the_command_line_names_its_flags() {
    let dir = scratch_dir("errors_flags");
    let recording = simulated_recording(&dir, "r.json", |_| {});
    let cases: [(&[&str], &str); 5] = [
        (
            &["simulate", "--mass", "75", "--height", "1.8", "--sample-rate", "0"],
            "swayid: --sample-rate: 0 Hz is out of range; allowed: 0.001 to 1000000 Hz\n",
        ),
        (
            &["simulate", "--mass", "0", "--height", "1.8"],
            "swayid: --mass: 0 kg is outside the human range 10 to 300 kg\n",
        ),
        (
            &["frf", &recording, "--cycle-samples", "2"],
            "--cycle-samples: 2 does not match the PRTS period, which is 2000 samples (20 s at 100 Hz)\n",
        ),
        (
            &["fit", &recording, "--height", "0", "--mass", "75"],
            "--height: 0 m is outside the human range 0.5 to 2.5 m\n",
        ),
        (
            &["prts", "--preset", "prts-80", "--sample-rate", "0", "--amplitude-pp", "1"],
            "swayid: --sample-rate: 0 Hz is out of range; allowed: 0.001 to 1000000 Hz\n",
        ),
    ];
    for (args, expected) in cases {
        let stderr = refused(&dir, args);
        assert!(stderr.ends_with(expected), "{args:?}: {stderr}");
        for json_name in ["sample_rate_hz", "cycle_samples", "mass_kg", "height_m"] {
            assert!(!stderr.contains(json_name), "{args:?}: {stderr}");
        }
    }
}

#[test]
fn messages_do_not_repeat_themselves() {
    let dir = scratch_dir("errors_repeat");
    let recording = simulated_recording(&dir, "r.json", |_| {});
    let stderr = refused(
        &dir,
        &[
            "simulate", "--mass", "75", "--height", "1.8", "--preset", "prts80",
        ],
    );
    assert_eq!(
        stderr,
        "swayid: --preset: unknown preset \"prts80\"; allowed: prts-80, prts-242\n"
    );
    let stderr = refused(&dir, &["frf", &recording, "--prts", "prts80"]);
    assert_eq!(stderr.matches("unknown preset").count(), 1, "{stderr}");
    assert!(stderr.contains("--prts: "), "{stderr}");
    // Kp below m·g·h (≈ 700 N·m/rad for this subject): the body falls.
    let stderr = refused(
        &dir,
        &[
            "simulate", "--mass", "75", "--height", "1.8", "--param", "Kp=500",
        ],
    );
    assert_eq!(
        stderr.matches("unstable closed loop").count(),
        1,
        "{stderr}"
    );
    assert!(
        stderr.starts_with("swayid: unstable closed loop: "),
        "{stderr}"
    );
    let stderr = refused(
        &dir,
        &["fit", &recording, "--mass", "-1", "--height", "1.8"],
    );
    assert_eq!(
        stderr.matches("is outside the human range").count(),
        1,
        "{stderr}"
    );
}

#[tokio::test]
async fn the_service_names_the_json_field_of_the_same_errors() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let subject = json!({"mass_kg": 75.0, "height_m": 1.8});
    let cases = [
        (
            json!({"subject": subject, "preset": "prts80"}),
            "preset",
            "preset: unknown preset \"prts80\"; allowed: prts-80, prts-242",
        ),
        (
            json!({"subject": subject, "sample_rate_hz": 0.0}),
            "sample_rate_hz",
            "sample_rate_hz: 0 Hz is out of range; allowed: 0.001 to 1000000 Hz",
        ),
        (
            json!({"subject": {"mass_kg": 0.0, "height_m": 1.8}}),
            "subject.mass_kg",
            "subject.mass_kg: 0 kg is outside the human range 10 to 300 kg",
        ),
    ];
    for (body, field, detail) in cases {
        let (status, _, problem, _) = post(&server, "/v1/simulations", &body).await;
        assert_eq!(status, 422, "{problem}");
        assert_eq!(problem["field"], field, "{problem}");
        assert_eq!(problem["detail"], detail, "{problem}");
    }
    let (_, _, problem, _) = post(
        &server,
        "/v1/simulations",
        &json!({"subject": subject, "parameters": {"Kp": 500.0}}),
    )
    .await;
    let detail = problem["detail"].as_str().unwrap();
    assert_eq!(
        detail.matches("unstable closed loop").count(),
        1,
        "{detail}"
    );
    server.stop().await;
}

/// The key sets a subject may have, all named in the message.
fn names_the_subject_key_sets(message: &str) {
    for key in ["mass_kg", "height_m", "m_kg", "h_m", "J_kgm2"] {
        assert!(message.contains(key), "{key}: {message}");
    }
    assert!(message.contains("\"mass\""), "{message}");
    assert!(!message.contains("untagged"), "{message}");
}

#[tokio::test]
async fn a_misspelt_subject_key_names_subject_and_the_key_sets() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let mut recording = delayed_recording(20.0, 3, 0.5, 2);
    let (status, _, summary, _) = post(&server, "/v1/recordings", &recording).await;
    assert_eq!(status, 201);
    let fits = format!("/v1/recordings/{}/fits", summary["id"].as_str().unwrap());
    recording["subject"] = json!({"mass": 75});
    let cases = [
        ("/v1/recordings", recording),
        (fits.as_str(), json!({"subject": {"mass": 75}})),
        ("/v1/simulations", json!({"subject": {"mass": 75}})),
    ];
    for (path, body) in cases {
        let (status, media, problem, _) = post(&server, path, &body).await;
        assert_eq!(
            (status, problem["field"].as_str()),
            (422, Some("subject")),
            "{path}: {problem}"
        );
        names_the_subject_key_sets(problem["detail"].as_str().unwrap());
        let template = if path == fits {
            "/v1/recordings/{id}/fits"
        } else {
            path
        };
        spec.check("POST", template, status, &media, &problem);
    }
    server.stop().await;

    // The same document read by the command line, and a batch config.
    let dir = scratch_dir("errors_subject");
    let path = simulated_recording(&dir, "r.json", |doc| doc["subject"] = json!({"mass": 75}));
    let stderr = refused(&dir, &["fit", &path]);
    assert!(stderr.contains("subject: "), "{stderr}");
    names_the_subject_key_sets(&stderr);
    std::fs::create_dir_all(dir.join("study")).unwrap();
    std::fs::write(
        dir.join("study/study.toml"),
        "[defaults]\nsubject = { mass = 75 }\n",
    )
    .unwrap();
    let stderr = refused(&dir, &["batch", "study"]);
    assert!(stderr.contains("subject"), "{stderr}");
    names_the_subject_key_sets(&stderr);
}

/// `POST path` with `body` as raw JSON text.
async fn post_text(server: &TestServer, path: &str, body: &str) -> (u16, Value) {
    let response = client()
        .post(server.url(path))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let (status, _, problem) = json_response(response).await;
    (status, problem)
}

#[tokio::test]
async fn one_status_table_for_every_body() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let recording = delayed_recording(20.0, 3, 0.5, 2);
    let (status, _, summary, _) = post(&server, "/v1/recordings", &recording).await;
    assert_eq!(status, 201);
    let id = summary["id"].as_str().unwrap().to_string();
    let fits = format!("/v1/recordings/{id}/fits");
    let subject = json!({"mass_kg": 75.0, "height_m": 1.8});
    let with = |base: &Value, key: &str, value: Value| {
        let mut doc = base.clone();
        doc[key] = value;
        doc.to_string()
    };
    let fit = json!({"subject": subject});
    let group = json!({"recording_ids": [id], "label": "g"});
    let simulation = json!({"subject": subject, "cycles": 2});
    // (path, body, status, field)
    let cases: Vec<(&str, String, u16, Option<&str>)> = vec![
        // Cannot be parsed at all.
        ("/v1/recordings", "{\"sample_rate_hz\": ".into(), 400, None),
        (&fits, "{\"subject\": ".into(), 400, None),
        ("/v1/groups", "{\"label\": \"g\",".into(), 400, None),
        ("/v1/simulations", "{\"cycles\": 2,, }".into(), 400, None),
        // Wrong types.
        (
            "/v1/recordings",
            with(&recording, "sample_rate_hz", json!("fast")),
            422,
            Some("sample_rate_hz"),
        ),
        (
            &fits,
            with(&fit, "starts", json!("many")),
            422,
            Some("starts"),
        ),
        (
            "/v1/groups",
            with(&group, "label", json!(7)),
            422,
            Some("label"),
        ),
        (
            "/v1/simulations",
            with(&simulation, "cycles", json!("two")),
            422,
            Some("cycles"),
        ),
        // Unknown fields.
        (
            "/v1/recordings",
            with(&recording, "sample_rate", json!(20)),
            422,
            Some("sample_rate"),
        ),
        (&fits, with(&fit, "stars", json!(3)), 422, Some("stars")),
        (
            "/v1/groups",
            with(&group, "lable", json!("g")),
            422,
            Some("lable"),
        ),
        (
            "/v1/simulations",
            with(&simulation, "cylces", json!(2)),
            422,
            Some("cylces"),
        ),
        // Top-level arrays.
        ("/v1/recordings", "[20, [0, 1], [0, 1]]".into(), 422, None),
        (&fits, "[]".into(), 422, None),
        ("/v1/groups", format!("[[\"{id}\"], \"g\"]"), 422, None),
        ("/v1/simulations", "[]".into(), 422, None),
        // Values out of range.
        (
            "/v1/recordings",
            with(&recording, "sample_rate_hz", json!(-20)),
            422,
            Some("sample_rate_hz"),
        ),
        (
            &fits,
            with(&fit, "band_hz", json!([2.0, 1.0])),
            422,
            Some("band_hz"),
        ),
        (
            "/v1/groups",
            with(&group, "recording_ids", json!([])),
            422,
            Some("recording_ids"),
        ),
        (
            "/v1/simulations",
            with(&simulation, "cycles", json!(0)),
            422,
            Some("cycles"),
        ),
    ];
    for (path, body, expected, field) in cases {
        let (status, problem) = post_text(&server, path, &body).await;
        assert_eq!(status, expected, "{path} {body:.80}: {problem}");
        if let Some(field) = field {
            assert_eq!(problem["field"], field, "{path} {body:.80}: {problem}");
        }
    }
    let (status, _, listed) = crate::common::http::get(&server, "/v1/recordings").await;
    assert_eq!(status, 200);
    assert_eq!(
        listed["items"].as_array().unwrap().len(),
        1,
        "a refused body was stored"
    );
    server.stop().await;
}
