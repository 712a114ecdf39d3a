//! The input bounds of `swayid_core::limits` and the subject's human ranges,
//! over HTTP and on the command line: each out-of-bound input gets a precise
//! 4xx (or exit 2) naming its field, nothing is stored, and the server keeps
//! serving. The bounds are checked before any work: the requests that used
//! to take seconds and gigabytes are answered at once.

use crate::common::cli::{run, run_ok, scratch_dir};
use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, get, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};

/// prts-80 at 20 Hz, 3 cycles of 400 samples (1200 samples).
fn recording_with(edit: impl Fn(&mut Value)) -> Value {
    let mut recording = delayed_recording(20.0, 3, 0.5, 3);
    edit(&mut recording);
    recording
}

struct Case {
    name: &'static str,
    method: &'static str,
    /// Path as requested, and as openapi.yaml names it.
    path: String,
    spec_path: &'static str,
    body: Option<Value>,
    field: &'static str,
    /// A phrase the problem's detail must contain.
    detail: &'static str,
}

fn post_case(
    name: &'static str,
    path: &'static str,
    body: Value,
    field: &'static str,
    detail: &'static str,
) -> Case {
    Case {
        name,
        method: "POST",
        path: path.into(),
        spec_path: path,
        body: Some(body),
        field,
        detail,
    }
}

fn get_case(
    name: &'static str,
    path: String,
    spec_path: &'static str,
    field: &'static str,
    detail: &'static str,
) -> Case {
    Case {
        name,
        method: "GET",
        path,
        spec_path,
        body: None,
        field,
        detail,
    }
}

fn cases() -> Vec<Case> {
    let subject = json!({"mass_kg": 75, "height_m": 1.8});
    vec![
        post_case(
            "repeated cycle start",
            "/v1/recordings",
            recording_with(|r| r["cycle_starts"] = json!([0, 400, 400])),
            "cycle_starts[2]",
            "400 does not come after cycle_starts[1] = 400",
        ),
        post_case(
            "50 000 copies of one start",
            "/v1/recordings",
            recording_with(|r| r["cycle_starts"] = json!(vec![0; 50_000])),
            "cycle_starts[1]",
            "strictly increasing",
        ),
        post_case(
            "unsorted cycle starts",
            "/v1/recordings",
            recording_with(|r| r["cycle_starts"] = json!([400, 0])),
            "cycle_starts[1]",
            "0 does not come after cycle_starts[0] = 400",
        ),
        post_case(
            "height in cm",
            "/v1/recordings",
            recording_with(|r| r["subject"] = json!({"mass_kg": 75, "height_m": 175})),
            "subject.height_m",
            "175 m is outside the human range 0.5 to 2.5 m; did you give cm?",
        ),
        post_case(
            "mass in g",
            "/v1/recordings",
            recording_with(|r| r["subject"] = json!({"mass_kg": 75000, "height_m": 1.8})),
            "subject.mass_kg",
            "did you give g?",
        ),
        post_case(
            "a 1e308 kg pendulum",
            "/v1/recordings",
            recording_with(|r| r["subject"] = json!({"m_kg": 1e308, "h_m": 1.0, "J_kgm2": 80})),
            "subject.m_kg",
            "outside the human range 5 to 300 kg",
        ),
        post_case(
            "a 1e308 sample",
            "/v1/recordings",
            recording_with(|r| r["response"][5] = json!(-1e308)),
            "response[5]",
            "allowed: magnitudes up to 1000000 deg",
        ),
        post_case(
            "label of 257 characters",
            "/v1/recordings",
            recording_with(|r| r["label"] = json!("é".repeat(257))),
            "label",
            "257 characters is too long; allowed: at most 256",
        ),
        post_case(
            "metadata over 64 KiB",
            "/v1/recordings",
            recording_with(|r| r["metadata"] = json!({"notes": "n".repeat(70_000)})),
            "metadata",
            "allowed: at most 65536 bytes",
        ),
        post_case(
            "sample rate of 10 MHz",
            "/v1/recordings",
            recording_with(|r| r["sample_rate_hz"] = json!(1e7)),
            "sample_rate_hz",
            "allowed: 0.001 to 1000000",
        ),
        post_case(
            "simulation of 20 million samples",
            "/v1/simulations",
            json!({"subject": subject, "cycles": 1000, "sample_rate_hz": 1000}),
            "cycles",
            "20000000 samples (1000 cycles of 20000 samples) is too long; allowed: at most 1000000",
        ),
        post_case(
            "simulated subject in cm",
            "/v1/simulations",
            json!({"subject": {"mass_kg": 75, "height_m": 180}}),
            "subject.height_m",
            "did you give cm?",
        ),
        post_case(
            "simulated tilt of 1e300 deg",
            "/v1/simulations",
            json!({"subject": subject, "amplitude_pp": 1e300}),
            "amplitude_pp",
            "allowed: 0 to 1000000 deg",
        ),
        post_case(
            "torque noise of 1e300 N·m",
            "/v1/simulations",
            json!({"subject": subject, "noise_torque_rms_nm": 1e300}),
            "noise_torque_rms_nm",
            "allowed: 0 to 100000 N·m",
        ),
        post_case(
            "group label of 300 characters",
            "/v1/groups",
            json!({"recording_ids": ["a"], "label": "g".repeat(300)}),
            "label",
            "300 characters is too long",
        ),
        post_case(
            "group of 1001 members",
            "/v1/groups",
            json!({"recording_ids": (0..1001).map(|k| k.to_string()).collect::<Vec<_>>(), "label": "g"}),
            "recording_ids",
            "1001 items is too many; allowed: at most 1000",
        ),
        get_case(
            "PRTS of 20 million samples",
            "/v1/prts?preset=prts-80&sample_rate_hz=1000&amplitude_pp=1&cycles=1000".into(),
            "/v1/prts",
            "cycles",
            "20000000 samples (1000 cycles of 20000 samples) is too long; allowed: at most 2000000",
        ),
        get_case(
            "PRTS states longer than memory",
            "/v1/prts?order=7&state_duration_s=1e12&sample_rate_hz=1000000&amplitude_pp=1".into(),
            "/v1/prts",
            "cycles",
            "samples requested",
        ),
        get_case(
            "PRTS tilt of 1.85e306 deg (velocities were null)",
            "/v1/prts?preset=prts-242&sample_rate_hz=100&amplitude_pp=1.8539450660258474e306"
                .into(),
            "/v1/prts",
            "amplitude_pp",
            "allowed: 0 to 1000000 deg",
        ),
        get_case(
            "a page of 1001",
            "/v1/recordings?limit=1001".into(),
            "/v1/recordings",
            "limit",
            "allowed: 1 to 1000",
        ),
    ]
}

#[tokio::test]
async fn every_bound_is_a_precise_422_that_stores_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("bounds.db")).await;
    let spec = Spec::load();
    let http = client();
    for case in cases() {
        let request = match case.method {
            "POST" => http
                .post(server.url(&case.path))
                .json(case.body.as_ref().unwrap()),
            _ => http.get(server.url(&case.path)),
        };
        let (status, media, problem) = json_response(request.send().await.unwrap()).await;
        assert_eq!(status, 422, "{}: {problem}", case.name);
        assert_eq!(media, "application/problem+json", "{}", case.name);
        spec.check(case.method, case.spec_path, status, &media, &problem);
        assert_eq!(problem["field"], case.field, "{}: {problem}", case.name);
        let detail = problem["detail"].as_str().unwrap();
        assert!(
            detail.contains(case.detail),
            "{}: {detail:?} lacks {:?}",
            case.name,
            case.detail
        );
        // Nothing stored, and the server answers the next request.
        let (status, _, list) = get(&server, "/v1/recordings").await;
        assert_eq!(
            (status, list["total"].as_u64()),
            (200, Some(0)),
            "{}",
            case.name
        );
        assert_eq!(get(&server, "/v1/models").await.0, 200, "{}", case.name);
    }
    // Windows that overlap are allowed as long as the starts increase.
    let overlapping = recording_with(|r| r["cycle_starts"] = json!([0, 200, 400, 800]));
    let (status, _, created, _) = post(&server, "/v1/recordings", &overlapping).await;
    assert_eq!(status, 201, "{created}");
    assert_eq!(created["summary"]["cycles_analysed"], 4);
    // The edges of the subject ranges are inside them.
    let edge = recording_with(|r| r["subject"] = json!({"mass_kg": 300, "height_m": 0.5}));
    assert_eq!(post(&server, "/v1/recordings", &edge).await.0, 201);
    server.stop().await;
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs a command that must fail with exit 2 and an error containing `phrase`.
fn refused(dir: &std::path::Path, args: &[&str], phrase: &str) {
    let out = run(dir, args, &[]);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    assert!(stderr(&out).contains(phrase), "{args:?}: {}", stderr(&out));
    assert!(out.stdout.is_empty(), "{args:?} wrote output");
}

#[test]
fn the_command_line_refuses_the_same_bounds() {
    let dir = scratch_dir("input_bounds_cli");
    let recording = recording_with(|_| {});
    std::fs::write(dir.join("r.json"), recording.to_string()).unwrap();
    let repeated = recording_with(|r| r["cycle_starts"] = json!([0, 400, 400]));
    std::fs::write(dir.join("repeated.json"), repeated.to_string()).unwrap();
    refused(
        &dir,
        &["simulate", "--mass", "75", "--height", "1.8", "--cycles", "1000", "--sample-rate", "1000"],
        "cycles: 20000000 samples (1000 cycles of 20000 samples) is too long; allowed: at most 1000000 samples",
    );
    refused(
        &dir,
        &[
            "prts",
            "--preset",
            "prts-80",
            "--sample-rate",
            "1000",
            "--amplitude-pp",
            "1",
            "--cycles",
            "1000",
        ],
        "allowed: at most 2000000 samples",
    );
    refused(
        &dir,
        &["fit", "r.json", "--mass", "75", "--height", "175"],
        "175 m is outside the human range 0.5 to 2.5 m; did you give cm?",
    );
    refused(
        &dir,
        &["frf", "repeated.json"],
        "cycle_starts[2]: 400 does not come after",
    );
    refused(
        &dir,
        &["group", "r.json", "r.json"],
        "RECORDINGS[1]: r.json is the same file as RECORDINGS[0] (r.json)",
    );
    // Another path to the same file is the same file.
    refused(
        &dir,
        &["group", "r.json", "./r.json"],
        "is the same file as",
    );
    let label = "x".repeat(257);
    refused(
        &dir,
        &["group", "r.json", "--label", &label],
        "label: 257 characters is too long",
    );
    // Two copies of one recording under two names are two files.
    std::fs::copy(dir.join("r.json"), dir.join("copy.json")).unwrap();
    run_ok(&dir, &["group", "r.json", "copy.json"], &[]);
}
