//! Tidy results out: every CSV export (the FRF and group FRF long tables,
//! the fit parameter table, batch `results.csv`) read back and compared
//! field by field, bit for bit, with the JSON document of the same result
//! (and the web page's CSV downloads are the API's CSV answers);
//! `POST /v1/simulations`' summary answer; plots honouring `detrend`.

use crate::common::cli::{run_ok, scratch_dir, simulate_noisy_subject};
use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, get, get_text, json_response, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};
use std::collections::HashMap;

/// A CSV table as its header and rows of cells, read with a real CSV reader.
fn table(text: &str) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_string)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            headers
                .iter()
                .cloned()
                .zip(r.iter().map(str::to_string))
                .collect()
        })
        .collect();
    (headers, rows)
}

/// Asserts that a CSV cell holds exactly the JSON value: the same 64-bit
/// float (an empty cell for null), the same text, or the same boolean.
fn assert_cell(cell: &str, value: &Value, what: &str) {
    match value {
        Value::Null => assert_eq!(cell, "", "{what}: null in the JSON"),
        Value::Number(n) => {
            let parsed: f64 = cell
                .parse()
                .unwrap_or_else(|_| panic!("{what}: {cell:?} is not a number"));
            assert_eq!(
                parsed.to_bits(),
                n.as_f64().unwrap().to_bits(),
                "{what}: {cell} against {n}"
            );
        }
        Value::String(s) => assert_eq!(cell, s, "{what}"),
        Value::Bool(b) => assert_eq!(cell, b.to_string(), "{what}"),
        other => panic!("{what}: no CSV cell for {other}"),
    }
}

const FRF_COLUMNS: [&str; 13] = [
    "f_hz",
    "re",
    "im",
    "gain",
    "phase_deg",
    "coherence",
    "gain_ci95_lo",
    "gain_ci95_hi",
    "phase_ci95_lo_deg",
    "phase_ci95_hi_deg",
    "stimulus_psd",
    "response_psd",
    "harmonics_merged",
];

/// The long FRF table against the JSON points, field by field; `spread`
/// are the group's extra columns, named as in the JSON.
fn assert_frf_table(text: &str, points: &[Value], spread: &[&str]) {
    let (headers, rows) = table(text);
    let expected: Vec<&str> = FRF_COLUMNS.iter().chain(spread).copied().collect();
    assert_eq!(headers, expected);
    assert_eq!(rows.len(), points.len());
    assert!(!rows.is_empty());
    for (k, (row, point)) in rows.iter().zip(points).enumerate() {
        for name in ["f_hz", "re", "im", "gain", "phase_deg", "coherence"]
            .iter()
            .chain(["stimulus_psd", "response_psd"].iter())
            .chain(spread)
        {
            assert_cell(&row[*name], &point[*name], &format!("row {k} {name}"));
        }
        for (band, lo, hi) in [
            ("gain_ci95", "gain_ci95_lo", "gain_ci95_hi"),
            ("phase_ci95_deg", "phase_ci95_lo_deg", "phase_ci95_hi_deg"),
        ] {
            let (l, h) = match &point[band] {
                Value::Null => (Value::Null, Value::Null),
                pair => (pair[0].clone(), pair[1].clone()),
            };
            assert_cell(&row[lo], &l, &format!("row {k} {lo}"));
            assert_cell(&row[hi], &h, &format!("row {k} {hi}"));
        }
        let merged = point["harmonics"].as_array().unwrap().len() as f64;
        assert_cell(&row["harmonics_merged"], &json!(merged), "harmonics_merged");
    }
}

/// The tidy parameter table against the JSON report's parameters.
fn assert_parameter_table(text: &str, report: &Value) {
    let (headers, rows) = table(text);
    assert_eq!(
        headers,
        [
            "id",
            "value",
            "unit",
            "sem",
            "sem_residual",
            "rel_sem",
            "at_bound",
            "fixed"
        ]
    );
    let parameters = report["parameters"].as_object().unwrap();
    assert_eq!(rows.len(), parameters.len());
    for row in &rows {
        let p = &parameters[&row["id"]];
        for name in [
            "value",
            "unit",
            "sem",
            "sem_residual",
            "rel_sem",
            "at_bound",
            "fixed",
        ] {
            assert_cell(&row[name], &p[name], &format!("{} {name}", row["id"]));
        }
    }
}

/// `GET path` with `Accept: text/csv`: status, media type, text.
async fn get_csv(server: &TestServer, path: &str) -> (u16, String, String) {
    let response = client()
        .get(server.url(path))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    let media = response.headers()["content-type"]
        .to_str()
        .unwrap()
        .to_string();
    (status, media, response.text().await.unwrap())
}

/// `POST path` (JSON body) with `Accept: text/csv`: status, media type,
/// Location, text.
async fn post_csv(server: &TestServer, path: &str, body: &Value) -> (u16, String, String, String) {
    let response = client()
        .post(server.url(path))
        .header("accept", "text/csv")
        .json(body)
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    let header = |name: &str| {
        response
            .headers()
            .get(name)
            .map_or_else(String::new, |v| v.to_str().unwrap().to_string())
    };
    let (media, location) = (header("content-type"), header("location"));
    (status, media, location, response.text().await.unwrap())
}

async fn simulate_stored(server: &TestServer, seed: u64) -> String {
    let body = json!({
        "subject": {"mass_kg": 75, "height_m": 1.8}, "cycles": 4,
        "noise_torque_rms_nm": 2, "seed": seed, "store": true
    });
    let (status, _, stored, _) = post(server, "/v1/simulations", &body).await;
    assert_eq!(status, 201, "{stored}");
    stored["id"].as_str().unwrap().to_string()
}

#[tokio::test]
async fn http_csv_answers_equal_the_json_field_by_field() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let (a, b) = (
        simulate_stored(&server, 1).await,
        simulate_stored(&server, 2).await,
    );

    // A recording's FRF, binned so that points merge several harmonics.
    let path = format!("/v1/recordings/{a}/frf?binning=peterka");
    let (status, media, text) = get_csv(&server, &path).await;
    assert_eq!((status, media.as_str()), (200, "text/csv"), "{text}");
    spec.check(
        "GET",
        "/v1/recordings/{id}/frf",
        status,
        &media,
        &json!(text),
    );
    let (_, _, frf) = get(&server, &path).await;
    let points = frf["frequencies"].as_array().unwrap();
    assert!(points
        .iter()
        .any(|p| p["harmonics"].as_array().unwrap().len() > 1));
    assert_frf_table(&text, points, &[]);

    // A fit posted with Accept: text/csv: 201, Location, the parameter table
    // of the stored fit (the same table GET gives).
    let request = json!({"starts": 3});
    let (status, media, location, text) =
        post_csv(&server, &format!("/v1/recordings/{a}/fits"), &request).await;
    assert_eq!((status, media.as_str()), (201, "text/csv"), "{text}");
    spec.check(
        "POST",
        "/v1/recordings/{id}/fits",
        status,
        &media,
        &json!(text),
    );
    assert!(location.starts_with("/v1/fits/"), "{location}");
    let (status, _, fit) = get(&server, &location).await;
    assert_eq!(status, 200);
    assert_parameter_table(&text, &fit);
    let (status, media, again) = get_csv(&server, &location).await;
    assert_eq!((status, media.as_str()), (200, "text/csv"));
    spec.check("GET", "/v1/fits/{id}", status, &media, &json!(again));
    assert_eq!(again, text);
    // The web page's downloads are these same answers, as files.
    let fit_id = location.rsplit('/').next().unwrap();
    let downloads = [
        (
            format!("/ui/fits/{fit_id}/parameters.csv"),
            location.clone(),
        ),
        (
            format!("/ui/recordings/{a}/frf.csv"),
            format!("/v1/recordings/{a}/frf"),
        ),
    ];
    for (page, api) in downloads {
        let (status, media, file) = get_text(&server, &page).await;
        assert_eq!(
            (status, media.as_str()),
            (200, "text/csv; charset=utf-8"),
            "{page}"
        );
        assert_eq!(file, get_csv(&server, &api).await.2, "{page}");
    }
    // A JSON Accept (or none) keeps the JSON document.
    let response = client()
        .get(server.url(&location))
        .header("accept", "application/json")
        .send()
        .await
        .unwrap();
    let (status, media, body) = json_response(response).await;
    assert_eq!((status, media.as_str()), (200, "application/json"));
    assert_eq!(body, fit);

    // A group's averaged FRF and its fit.
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [a, b], "label": "eo", "f_max_hz": 2.1}),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    let gid = group["id"].as_str().unwrap();
    let (status, media, text) = get_csv(&server, &format!("/v1/groups/{gid}")).await;
    assert_eq!((status, media.as_str()), (200, "text/csv"), "{text}");
    spec.check("GET", "/v1/groups/{id}", status, &media, &json!(text));
    let spread = ["gain_sd", "phase_sd_deg", "coherence_sd"];
    assert_frf_table(&text, group["frequencies"].as_array().unwrap(), &spread);
    let (_, _, file) = get_text(&server, &format!("/ui/groups/{gid}/frf.csv")).await;
    assert_eq!(file, text);
    let (status, media, location, text) =
        post_csv(&server, &format!("/v1/groups/{gid}/fits"), &request).await;
    assert_eq!((status, media.as_str()), (201, "text/csv"), "{text}");
    spec.check("POST", "/v1/groups/{id}/fits", status, &media, &json!(text));
    let (_, _, group_fit) = get(&server, &location).await;
    assert_eq!(group_fit["group_id"], gid);
    assert_parameter_table(&text, &group_fit);
    server.stop().await;
}

#[tokio::test]
async fn a_simulation_answers_with_its_summary_unless_the_recording_is_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // 3 cycles of prts-80 at 20 Hz: 400 samples per cycle, the first skipped.
    let body =
        json!({"subject": {"mass_kg": 75, "height_m": 1.8}, "cycles": 3, "sample_rate_hz": 20});

    let (status, media, answer, location) = post(&server, "/v1/simulations", &body).await;
    assert_eq!(status, 200, "{answer}");
    spec.check("POST", "/v1/simulations", status, &media, &answer);
    assert_eq!(location, None);
    assert_eq!(answer.as_object().unwrap().len(), 1, "{answer}");
    let summary = &answer["summary"];
    assert_eq!(
        (
            summary["samples"].as_u64(),
            summary["cycle_samples"].as_u64()
        ),
        (Some(1200), Some(400))
    );
    assert_eq!(summary["cycles_analysed"], 2);
    assert_eq!(summary["fundamental_hz"].as_f64(), Some(0.05));

    let path = "/v1/simulations?include=recording";
    let (status, media, answer, _) = post(&server, path, &body).await;
    assert_eq!(status, 200);
    spec.check("POST", "/v1/simulations", status, &media, &answer);
    assert_eq!(&answer["summary"], summary);
    assert_eq!(
        answer["recording"]["response"].as_array().unwrap().len(),
        1200
    );

    // Stored: 201, Location, the summary as a CSV upload answers; the
    // recording behind the Location.
    let mut stored_body = body.clone();
    stored_body["store"] = json!(true);
    stored_body["label"] = json!("sim");
    let (status, media, answer, location) = post(&server, "/v1/simulations", &stored_body).await;
    assert_eq!(status, 201, "{answer}");
    spec.check("POST", "/v1/simulations", status, &media, &answer);
    let id = answer["id"].as_str().unwrap();
    assert_eq!(
        location.as_deref(),
        Some(format!("/v1/recordings/{id}").as_str())
    );
    assert!(answer.get("recording").is_none(), "{answer}");
    assert_eq!(answer["label"], "sim");
    assert_eq!(&answer["summary"], summary);
    let (_, _, listed) = get(&server, "/v1/recordings").await;
    assert_eq!(listed["items"][0], answer);
    let (_, _, read) = get(&server, &format!("/v1/recordings/{id}")).await;
    assert_eq!(
        read["recording"]["response"].as_array().unwrap().len(),
        1200
    );
    let (status, media, answer, _) = post(&server, path, &stored_body).await;
    assert_eq!(status, 201);
    spec.check("POST", "/v1/simulations", status, &media, &answer);
    assert_eq!(
        answer["recording"]["stimulus"].as_array().unwrap().len(),
        1200
    );

    // Anything else to include is refused, naming the parameter; nothing stored.
    let (status, media, problem, _) =
        post(&server, "/v1/simulations?include=frf", &stored_body).await;
    assert_eq!((status, problem["field"].as_str()), (400, Some("include")));
    spec.check("POST", "/v1/simulations", status, &media, &problem);
    assert!(problem["detail"].as_str().unwrap().contains("recording"));
    let (_, _, listed) = get(&server, "/v1/recordings").await;
    assert_eq!(listed["total"], 2);
    server.stop().await;
}

/// The measured points a Bode plot draws: every `measured` polyline's points
/// and circle's centre, in document order.
fn measured_marks(svg: &str) -> Vec<String> {
    let document = roxmltree::Document::parse(svg).unwrap();
    document
        .descendants()
        .filter(|n| n.attribute("class") == Some("measured"))
        .map(|n| match n.tag_name().name() {
            "circle" => format!(
                "{},{}",
                n.attribute("cx").unwrap(),
                n.attribute("cy").unwrap()
            ),
            _ => n.attribute("points").unwrap_or("").to_string(),
        })
        .collect()
}

#[tokio::test]
async fn plots_draw_the_frf_of_the_detrend_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    // The same periodic trial without and with a drift of 0.01 deg per
    // sample: `linear` takes exactly that line out (the README's bound: the
    // FRF within 1e-9 relative of the drift-free one), so its plot draws the
    // drift-free points, and `mean` does not.
    let mut clean = delayed_recording(20.0, 4, 0.5, 2);
    clean["label"] = json!("trial");
    let mut drifting = clean.clone();
    let response: Vec<Value> = clean["response"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, v)| json!(v.as_f64().unwrap() + 0.01 * i as f64))
        .collect();
    drifting["response"] = json!(response);
    let mut ids = Vec::new();
    for recording in [&clean, &drifting] {
        let (status, _, stored, _) = post(&server, "/v1/recordings", recording).await;
        assert_eq!(status, 201, "{stored}");
        ids.push(stored["id"].as_str().unwrap().to_string());
    }
    let marks = |path: String| {
        let server = &server;
        async move {
            let (status, media, svg) = get_text(server, &path).await;
            assert_eq!(
                (status, media.as_str()),
                (200, "image/svg+xml"),
                "{path}: {svg}"
            );
            measured_marks(&svg)
        }
    };
    for base in [
        "/v1/recordings/{}/frf.svg?f_max_hz=2.1",
        "/v1/plots/bode.svg?recordings={}&f_max_hz=2.1",
    ] {
        let url = |id: &str, detrend: &str| format!("{}&detrend={detrend}", base.replace("{}", id));
        let reference = marks(url(&ids[0], "mean")).await;
        assert!(reference.len() > 10, "{reference:?}");
        assert_eq!(marks(url(&ids[1], "linear")).await, reference, "{base}");
        assert_ne!(marks(url(&ids[1], "mean")).await, reference, "{base}");
        let (status, _, problem) = get(&server, &url(&ids[1], "quadratic")).await;
        assert_eq!((status, problem["field"].as_str()), (400, Some("detrend")));
    }
    server.stop().await;
}

#[test]
fn cli_frf_and_group_tables_equal_their_json() {
    let dir = scratch_dir("exports-cli");
    for seed in ["1", "2"] {
        std::fs::write(
            dir.join(format!("s{seed}.csv")),
            simulate_noisy_subject(&dir, seed, &[]),
        )
        .unwrap();
    }
    let frf = |format: &str| {
        let args = [
            "frf",
            "s1.csv",
            "--cycle-samples",
            "2000",
            "--binning",
            "peterka",
            "--format",
            format,
        ];
        String::from_utf8(run_ok(&dir, &args, &[]).stdout).unwrap()
    };
    let document: Value = serde_json::from_str(&frf("json")).unwrap();
    assert_frf_table(
        &frf("csv"),
        document["frequencies"].as_array().unwrap(),
        &[],
    );

    let group = |extra: &[&str]| {
        let mut args = vec!["group", "s1.csv", "s2.csv", "--cycle-samples", "2000"];
        args.extend(extra);
        String::from_utf8(run_ok(&dir, &args, &[]).stdout).unwrap()
    };
    let document: Value = serde_json::from_str(&group(&[])).unwrap();
    assert_eq!(document["fit"], Value::Null);
    let spread = ["gain_sd", "phase_sd_deg", "coherence_sd"];
    assert_frf_table(
        &group(&["--format", "csv"]),
        document["group"]["frequencies"].as_array().unwrap(),
        &spread,
    );
    let fit = ["--fit", "--mass", "75", "--height", "1.8", "--starts", "3"];
    let document: Value = serde_json::from_str(&group(&fit)).unwrap();
    let csv = group(&[&fit[..], &["--format", "csv"]].concat());
    assert_parameter_table(&csv, &document["fit"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn batch_results_carry_subject_body_both_sems_and_vafs_with_a_units_row() {
    let dir = scratch_dir("exports-batch");
    let study = dir.join("study");
    std::fs::create_dir_all(&study).unwrap();
    for seed in ["1", "2"] {
        std::fs::write(
            study.join(format!("s0{seed}.csv")),
            simulate_noisy_subject(&dir, seed, &[]),
        )
        .unwrap();
    }
    // s01 has a subject id in the table; s02 is given as m, h, J in the config.
    std::fs::write(
        study.join("subjects.csv"),
        "file,mass_kg,height_m,condition,subject\ns01.csv,75,1.8,eo,P01\n",
    )
    .unwrap();
    std::fs::write(
        study.join("study.toml"),
        "subjects_csv = \"subjects.csv\"\n[defaults.recording]\npreset = \"prts-80\"\n[defaults.fit]\nstarts = 3\n\
         [files.\"s02.csv\"]\ncondition = \"ec\"\nsubject = { m_kg = 72, h_m = 0.95, J_kgm2 = 70 }\n",
    )
    .unwrap();
    run_ok(&dir, &["batch", "study", "--out", "r", "--units-row"], &[]);
    let text = std::fs::read_to_string(dir.join("r/results.csv")).unwrap();
    let (headers, rows) = table(&text);
    let (units, rows) = rows.split_first().unwrap();
    assert_eq!(rows.len(), 2);
    let unit = |name: &str| units[name].as_str();
    assert_eq!(
        [
            unit("mass_kg"),
            unit("J_kgm2"),
            unit("Kp"),
            unit("Kp_sem_residual"),
            unit("Wp")
        ],
        ["kg", "kg·m²", "N·m/rad", "N·m/rad", "1"]
    );
    assert_eq!(
        [unit("vaf_pct"), unit("vaf_measured_pct"), unit("file")],
        ["%", "%", ""]
    );
    for name in [
        "subject",
        "condition",
        "m_kg",
        "h_m",
        "Kd_sem",
        "Kd_sem_residual",
        "warnings",
    ] {
        assert!(
            headers.iter().any(|h| h == name),
            "{name} missing: {headers:?}"
        );
    }
    for (row, file) in rows.iter().zip(["s01.csv", "s02.csv"]) {
        assert_eq!(row["file"], file);
        let document: Value =
            serde_json::from_slice(&std::fs::read(dir.join(format!("r/{file}.json"))).unwrap())
                .unwrap();
        let fit = &document["fit"];
        assert_eq!(row["condition"], document["condition"].as_str().unwrap());
        for (column, field) in [("m_kg", "m_kg"), ("h_m", "h_m"), ("J_kgm2", "J_kgm2")] {
            assert_cell(&row[column], &fit["subject"][field], column);
        }
        for name in ["vaf_pct", "vaf_measured_pct", "cost"] {
            assert_cell(&row[name], &fit[name], name);
        }
        for (id, p) in fit["parameters"].as_object().unwrap() {
            assert_cell(&row[id.as_str()], &p["value"], id);
            assert_cell(&row[&format!("{id}_sem")], &p["sem"], id);
            assert_cell(&row[&format!("{id}_sem_residual")], &p["sem_residual"], id);
        }
        let codes: Vec<&str> = fit["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap())
            .collect();
        assert_eq!(row["warnings"], codes.join(";"));
    }
    // The body size is the one the file was fitted with: s01's from the
    // subjects table, none for s02 (given as m, h, J); Winter's segment
    // fractions turn 75 kg, 1.8 m into s01's pendulum, whatever they are,
    // and s02's is exactly what the config gave.
    assert_eq!(
        [
            rows[0]["subject"].as_str(),
            rows[0]["mass_kg"].as_str(),
            rows[0]["height_m"].as_str()
        ],
        ["P01", "75.0", "1.8"]
    );
    assert_eq!(
        [
            rows[1]["subject"].as_str(),
            rows[1]["mass_kg"].as_str(),
            rows[1]["m_kg"].as_str(),
            rows[1]["h_m"].as_str()
        ],
        ["", "", "72.0", "0.95"]
    );
    assert_eq!(rows[1]["condition"], "ec");
    // Without the flag there is no units row: the first row is s01's.
    run_ok(&dir, &["batch", "study", "--out", "plain"], &[]);
    let plain = std::fs::read_to_string(dir.join("plain/results.csv")).unwrap();
    assert_eq!(plain.lines().nth(1), text.lines().nth(2));
    std::fs::remove_dir_all(&dir).unwrap();
}
