//! FRF statistics over HTTP against the real server: a comparison and a
//! distance of stored recordings give the numbers `swayid compare-frfs` and
//! `swayid frf-distance` give for the same recordings as files; a group
//! stands for its members; FRF points are members as given; bad members are
//! 422s naming the member's field; a read token may not ask (403).

use crate::common::cli::run_ok;
use crate::common::fixtures::pasma_parameters;
use crate::common::http::{client, json_response, post, TestServer};
use crate::common::spec::Spec;
use crate::service_auth::{make_token, tokens_on};
use serde_json::{json, Value};
use swayid::auth::Scope;
use swayid::service::ServiceConfig;

/// A stored simulation of a subject with sensory weight `wp`.
async fn simulated(server: &TestServer, wp: f64, seed: u64) -> String {
    let mut parameters = pasma_parameters();
    parameters["Wp"] = json!(wp);
    let body = json!({
        "cycles": 4, "sample_rate_hz": 40.0, "amplitude_pp": 1.0,
        "subject": {"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0}, "parameters": parameters,
        "store": true, "noise_torque_rms_nm": 1.0, "seed": seed
    });
    let (status, _, stored, _) = post(server, "/v1/simulations", &body).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    stored["id"].as_str().unwrap().to_string()
}

/// The stored recording written to `dir/name` as the JSON recording.
async fn to_file(server: &TestServer, id: &str, dir: &std::path::Path, name: &str) {
    let (status, _, got) = json_response(
        client()
            .get(server.url(&format!("/v1/recordings/{id}")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200);
    std::fs::write(dir.join(name), got["recording"].to_string()).unwrap();
}

fn close(a: &Value, b: &Value, what: &str) {
    let (x, y) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!(
        (x - y).abs() <= 1e-12 * x.abs().max(1.0),
        "{what}: {x} against {y}"
    );
}

/// Every number of two answers agrees (the names differ: files, ids).
fn same_numbers(http: &Value, cli: &Value, keys: &[&str]) {
    let (h, c) = (
        http["frequencies"].as_array().unwrap(),
        cli["frequencies"].as_array().unwrap(),
    );
    assert_eq!(h.len(), c.len());
    assert!(!h.is_empty());
    for (h, c) in h.iter().zip(c) {
        for key in keys {
            close(&h[*key], &c[*key], key);
        }
    }
}

#[tokio::test]
async fn frf_comparison_and_distance_agree_with_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Spec::load();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let mut ids = Vec::new();
    for (k, wp) in [0.95, 0.9, 0.7, 0.65].into_iter().enumerate() {
        let id = simulated(&server, wp, 11 + k as u64).await;
        to_file(&server, &id, dir.path(), &format!("r{k}.json")).await;
        ids.push(id);
    }

    let request = json!({
        "a": [{"recording_id": ids[0]}, {"recording_id": ids[1]}],
        "b": [{"recording_id": ids[2]}, {"recording_id": ids[3]}],
        "f_max_hz": 2.1, "permutations": 1000, "seed": 3
    });
    let (status, media, http, _) = post(&server, "/v1/frf-comparisons", &request).await;
    assert_eq!(status, 200, "{http}");
    spec.check("POST", "/v1/frf-comparisons", status, &media, &http);
    let out = run_ok(
        dir.path(),
        &[
            "compare-frfs",
            "--a",
            "r0.json",
            "r1.json",
            "--b",
            "r2.json",
            "r3.json",
            "--f-max",
            "2.1",
            "--permutations",
            "1000",
            "--seed",
            "3",
        ],
        b"",
    );
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(http["a"], json!([ids[0], ids[1]]));
    assert_eq!(cli["a"], json!(["r0.json", "r1.json"]));
    // 2 + 2 subjects: all C(4, 2) = 6 splits, p a multiple of 1/6.
    assert_eq!(http["exact"], true);
    assert_eq!(http["permutations"], 6);
    for key in ["permutations", "exact", "seed", "alpha"] {
        assert_eq!(http[key], cli[key], "{key}");
    }
    assert_eq!(http["band"]["reject"], cli["band"]["reject"]);
    for statistic in ["omnibus", "level"] {
        for key in ["statistic", "p_value", "p_holm"] {
            close(
                &http["band"][statistic][key],
                &cli["band"][statistic][key],
                &format!("band {statistic} {key}"),
            );
        }
    }
    same_numbers(
        &http,
        &cli,
        &[
            "f_hz",
            "gain_ratio",
            "phase_difference_deg",
            "statistic",
            "p_value",
            "p_holm",
            "q_bh",
        ],
    );
    // The higher sensory weights (a) follow the platform more at 0.05 Hz.
    assert!(
        http["frequencies"][0]["gain_ratio"].as_f64().unwrap() > 1.0,
        "{http}"
    );

    // A group stands for its members: the same test as naming them.
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [ids[0], ids[1]], "label": "high-wp", "f_max_hz": 2.1}),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    let group_id = group["id"].as_str().unwrap();
    let mut by_group = request.clone();
    by_group["a"] = json!([{"group_id": group_id}]);
    let (status, _, grouped, _) = post(&server, "/v1/frf-comparisons", &by_group).await;
    assert_eq!(status, 200, "{grouped}");
    assert_eq!(grouped, http);

    // FRF points are members as given: a recording's own FRF, posted as
    // points, gives the recording's numbers.
    let (status, _, frf) = json_response(
        client()
            .get(server.url(&format!("/v1/recordings/{}/frf?f_max_hz=2.1", ids[3])))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200, "{frf}");
    let points: Vec<Value> = frf["frequencies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| json!({"f_hz": p["f_hz"], "re": p["re"], "im": p["im"]}))
        .collect();
    let (status, _, stored, _) = post(&server, "/v1/frfs", &json!({"points": points})).await;
    assert_eq!(status, 201, "{stored}");
    let frf_id = stored["id"].as_str().unwrap();

    // The distance of the fourth to the other three, by the CLI's numbers.
    let request = json!({
        "frf": {"recording_id": ids[3]},
        "reference": [{"recording_id": ids[0]}, {"recording_id": ids[1]}, {"recording_id": ids[2]}],
        "f_max_hz": 2.1
    });
    let (status, media, http, _) = post(&server, "/v1/frf-distances", &request).await;
    assert_eq!(status, 200, "{http}");
    spec.check("POST", "/v1/frf-distances", status, &media, &http);
    let out = run_ok(
        dir.path(),
        &[
            "frf-distance",
            "r3.json",
            "--reference",
            "r0.json",
            "r1.json",
            "r2.json",
            "--f-max",
            "2.1",
        ],
        b"",
    );
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(http["frf"], ids[3].as_str());
    close(&http["distance"], &cli["distance"], "distance");
    same_numbers(
        &http,
        &cli,
        &["f_hz", "distance", "gain_ratio", "phase_difference_deg"],
    );
    let mut as_points = request.clone();
    as_points["frf"] = json!({"frf_id": frf_id});
    let (status, _, from_points, _) = post(&server, "/v1/frf-distances", &as_points).await;
    assert_eq!(status, 200, "{from_points}");
    assert_eq!(from_points["frf"], frf_id);
    let relative = (from_points["distance"].as_f64().unwrap() - http["distance"].as_f64().unwrap())
        .abs()
        / http["distance"].as_f64().unwrap();
    assert!(relative < 1e-9, "{from_points} against {http}");
    // Three points in two dimensions are an affine image of an equilateral
    // triangle, so each lies at the same Mahalanobis distance from their
    // mean, and the n − 1 = 2 degrees of freedom sum to 2·2: D² = 4/3 for a
    // member of its own three-member reference, at every frequency.
    let mut own = request.clone();
    own["reference"][2] = json!({"recording_id": ids[3]});
    let (status, _, own, _) = post(&server, "/v1/frf-distances", &own).await;
    assert_eq!(status, 200, "{own}");
    let expected = 2.0 / 3f64.sqrt();
    for f in own["frequencies"].as_array().unwrap() {
        let d = f["distance"].as_f64().unwrap();
        assert!((d - expected).abs() < 1e-9, "{f}");
    }
    assert!((own["distance"].as_f64().unwrap() - expected).abs() < 1e-9);
    server.stop().await;
}

#[tokio::test]
async fn frf_statistics_refuse_bad_members_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Spec::load();
    let server = TestServer::start(&dir.path().join("e.db")).await;
    let one = simulated(&server, 0.9, 1).await;
    let two = simulated(&server, 0.8, 2).await;
    // A group whose members' FRFs end at 1 Hz, against recordings' to 2.1 Hz.
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [one, two], "label": "short", "f_max_hz": 1.0}),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    let short = group["id"].as_str().unwrap();
    let cases = [
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one}, {"recording_id": two}], "b": [{"group_id": short}], "f_max_hz": 2.1}),
            "b[0].group_id",
            "b[0] is recording",
        ),
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one}, {"recording_id": "nope"}], "b": [{"recording_id": two}, {"recording_id": one}]}),
            "a[1].recording_id",
            "\"nope\" does not exist",
        ),
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one}], "b": [{"recording_id": one}, {"recording_id": two}]}),
            "a",
            "1 FRFs is too few",
        ),
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one}, {"recording_id": two}], "b": [{"group_id": "nogroup"}]}),
            "b[0].group_id",
            "group \"nogroup\" does not exist",
        ),
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one, "frf_id": "x"}], "b": []}),
            "a[0]",
            "exactly one of recording_id, frf_id, group_id",
        ),
        (
            "/v1/frf-comparisons",
            json!({"a": [{"recording_id": one}, {"recording_id": two}], "b": [{"recording_id": one}, {"recording_id": two}], "permutations": 0}),
            "permutations",
            "permutations",
        ),
        (
            "/v1/frf-distances",
            json!({"frf": {"group_id": "g"}, "reference": [{"recording_id": one}]}),
            "frf.group_id",
            "a group is several FRFs",
        ),
        (
            "/v1/frf-distances",
            json!({"frf": {"recording_id": one}, "reference": [{"recording_id": one}, {"recording_id": two}]}),
            "reference",
            "2 FRFs is too few; allowed: at least 3",
        ),
        (
            "/v1/frf-distances",
            json!({"frf": {"frf_id": "unknown"}, "reference": [{"recording_id": one}, {"recording_id": two}, {"recording_id": one}]}),
            "frf.frf_id",
            "frf \"unknown\" does not exist",
        ),
    ];
    for (path, body, field, detail) in cases {
        let (status, media, problem, _) = post(&server, path, &body).await;
        assert_eq!(status, 422, "{body}: {problem}");
        spec.check("POST", path, status, &media, &problem);
        assert_eq!(problem["field"], field, "{body}: {problem}");
        let text = problem["detail"].as_str().unwrap();
        assert!(text.contains(detail), "{body}: {text}");
    }
    server.stop().await;
}

#[tokio::test]
async fn frf_statistics_need_a_write_token() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("a.db");
    let (read, _) = make_token(&db, Scope::Read).await;
    let (write, _) = make_token(&db, Scope::Write).await;
    let server = TestServer::start_secured(&db, ServiceConfig::default(), tokens_on()).await;
    let body = json!({"frf": {"recording_id": "x"}, "reference": []});
    for path in ["/v1/frf-comparisons", "/v1/frf-distances"] {
        let send = |token: Option<&str>| {
            let mut request = client().post(server.url(path)).json(&body);
            if let Some(token) = token {
                request = request.bearer_auth(token);
            }
            request.send()
        };
        let (status, _, problem) = json_response(send(None).await.unwrap()).await;
        assert_eq!(status, 401, "{problem}");
        let (status, _, problem) = json_response(send(Some(&read)).await.unwrap()).await;
        assert_eq!(status, 403, "{problem}");
        assert!(
            problem["detail"].as_str().unwrap().contains("write"),
            "{problem}"
        );
        // With write the request reaches the handler: its body is judged.
        let (status, _, problem) = json_response(send(Some(&write)).await.unwrap()).await;
        assert_eq!(status, 422, "{problem}");
    }
    server.stop().await;
}
