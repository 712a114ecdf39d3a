//! The lab workflow over HTTP: simulate → store → FRF → fit → read back, also
//! after a restart; the model listing; bad fit and simulation requests.

use crate::common::fixtures::{delayed_recording, pasma_parameters as truth};
use crate::common::http::{client, get, post, TestServer};
use crate::common::spec::Spec;
use serde_json::{json, Value};

#[tokio::test]
async fn simulate_store_frf_fit_and_read_back_after_restart() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.db");
    let spec = Spec::load();
    let server = TestServer::start(&db).await;

    // 4 cycles of prts-80 at 40 Hz, noise-free, m h J given directly.
    let simulation = json!({
        "cycles": 4, "sample_rate_hz": 40.0, "amplitude_pp": 1.0,
        "subject": {"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0},
        "parameters": truth(), "store": true, "label": "sim", "condition": "eyes-closed"
    });
    let (status, media, stored, location) =
        post(&server, "/v1/simulations?include=recording", &simulation).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    spec.check("POST", "/v1/simulations", status, &media, &stored);
    let id = stored["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/recordings/{id}"));
    assert_eq!(stored["summary"]["cycle_samples"], 800);
    assert_eq!(stored["summary"]["cycles_analysed"], 3);
    assert_eq!(
        stored["recording"]["response"].as_array().unwrap().len(),
        3200
    );

    let (status, media, frf) = get(&server, &format!("/v1/recordings/{id}/frf?f_max_hz=2.1")).await;
    assert_eq!(status, 200, "{}", frf["detail"]);
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
    // Odd harmonics of 0.05 Hz up to 2.1 Hz: 0.05, 0.15, …, 2.05 → 21 points.
    assert_eq!(frf["frequencies"].as_array().unwrap().len(), 21);

    let request = json!({"fixed": {"tau_f": 17.4}, "starts": 4});
    let (status, media, fit, location) =
        post(&server, &format!("/v1/recordings/{id}/fits"), &request).await;
    assert_eq!(status, 201, "{}", fit["detail"]);
    spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &fit);
    let fit_id = fit["id"].as_str().unwrap().to_string();
    assert_eq!(location.unwrap(), format!("/v1/fits/{fit_id}"));
    assert_eq!(fit["recording_id"], id.as_str());
    assert_eq!(fit["swayid_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        fit["request"],
        json!({"fixed": {"tau_f": 17.4}, "starts": 4, "model": "ic"})
    );
    assert_eq!(fit["model"], "ic");
    assert_eq!(fit["parameters"]["tau_f"]["fixed"], true);
    assert_eq!(fit["parameters"]["tau_f"]["value"], 17.4);
    assert_eq!(fit["parameters"]["Kp"]["unit"], "N·m/rad");
    // Noise-free simulation: the fit recovers the simulated loop.
    for (id, tolerance) in [("Kp", 0.02), ("Kd", 0.02), ("tau_d", 0.02), ("Wp", 0.02)] {
        let value = fit["parameters"][id]["value"].as_f64().unwrap();
        let true_value = truth()[id].as_f64().unwrap();
        assert!(
            ((value - true_value) / true_value).abs() < tolerance,
            "{id}: {value} vs {true_value}"
        );
    }
    assert!(
        fit["vaf_pct"].as_f64().unwrap() > 99.0,
        "VAF {}",
        fit["vaf_pct"]
    );

    let (status, media, got) = get(&server, &format!("/v1/fits/{fit_id}")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/fits/{id}", status, &media, &got);
    assert_eq!(got, fit);
    let (status, media, list) = get(&server, &format!("/v1/recordings/{id}/fits")).await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/recordings/{id}/fits", status, &media, &list);
    assert_eq!(list["items"], json!([fit.clone()]));
    let (_, _, recording) = get(&server, &format!("/v1/recordings/{id}")).await;
    server.stop().await;

    let server = TestServer::start(&db).await;
    assert_eq!(get(&server, &format!("/v1/fits/{fit_id}")).await.2, fit);
    assert_eq!(
        get(&server, &format!("/v1/recordings/{id}")).await.2,
        recording
    );
    assert_eq!(
        get(&server, &format!("/v1/recordings/{id}/frf?f_max_hz=2.1"))
            .await
            .2,
        frf
    );
    // Deleting the recording deletes its fits.
    let response = client()
        .delete(server.url(&format!("/v1/recordings/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 204);
    assert_eq!(get(&server, &format!("/v1/fits/{fit_id}")).await.0, 404);
    server.stop().await;
}

#[tokio::test]
async fn models_are_listed_with_units_and_subject_scaled_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let (status, media, reference) = get(&server, "/v1/models").await;
    assert_eq!(status, 200);
    spec.check("GET", "/v1/models", status, &media, &reference);
    let names: Vec<&str> = reference["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "ic",
            "ic-passive",
            "ic-pid",
            "ic-activation",
            "ic-dual",
            "impedance"
        ]
    );
    // Every parameter of every family carries its unit and the source of
    // its default start and bounds; every family its citation and outputs.
    for model in reference["models"].as_array().unwrap() {
        assert!(!model["citation"].as_str().unwrap().is_empty());
        assert!(!model["transfer_function"].as_str().unwrap().is_empty());
        for p in model["parameters"].as_array().unwrap() {
            assert!(!p["unit"].as_str().unwrap().is_empty(), "{p}");
            assert!(!p["source"].as_str().unwrap().is_empty(), "{p}");
        }
    }
    let family = |name: &str| -> Value {
        reference["models"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == name)
            .unwrap()
            .clone()
    };
    let ki = family("ic-pid")["parameters"][6].clone();
    assert_eq!(
        (ki["id"].as_str(), ki["unit"].as_str()),
        (Some("Ki"), Some("N·m/(rad·s)"))
    );
    let dual = family("ic-dual");
    assert_eq!(dual["outputs"][1]["id"], "visual");
    assert_eq!(dual["simulation"], false);
    let impedance = family("impedance");
    assert_eq!(impedance["outputs"][0]["unit"], "rad/(N·m)");
    assert_eq!(impedance["outputs"][0]["stimulus_kind"], "torque");
    assert_eq!(impedance["fixed"].as_array().unwrap().len(), 0);
    assert_eq!(family("ic-activation")["simulation"], true);
    let (_, _, doubled) = get(&server, "/v1/models?m_kg=150&h_m=0.83&J_kgm2=132").await;
    let kp = |doc: &Value| -> (f64, String) {
        let p = doc["models"][0]["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["id"] == "Kp")
            .unwrap()
            .clone();
        (
            p["upper_for_subject"].as_f64().unwrap(),
            p["scaling"].as_str().unwrap().to_string(),
        )
    };
    let (upper_ref, scaling) = kp(&reference);
    let (upper_doubled, _) = kp(&doubled);
    assert_eq!(scaling, "times_mgh");
    // Doubling m doubles m·g·h and so the stiffness bound.
    assert!((upper_doubled / upper_ref - 2.0).abs() < 1e-12);
    let (status, _, problem) = get(&server, "/v1/models?mass_kg=75").await;
    assert_eq!((status, problem["field"].as_str()), (400, Some("subject")));
    let (status, _, problem) = get(&server, "/v1/models?mass_kg=-75&height_m=1.8").await;
    assert_eq!(
        (status, problem["field"].as_str()),
        (422, Some("subject.mass_kg"))
    );
    server.stop().await;
}

#[tokio::test]
async fn bad_fit_and_simulation_requests_are_problems_and_store_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    // A stored recording without a subject.
    let recording = delayed_recording(20.0, 3, 0.5, 2);
    let (status, _, summary, _) = post(&server, "/v1/recordings", &recording).await;
    assert_eq!(status, 201);
    let id = summary["id"].as_str().unwrap();
    let fits = format!("/v1/recordings/{id}/fits");
    let subject = json!({"mass_kg": 75.0, "height_m": 1.8});
    let cases = [
        (json!({}), 422, "subject"),
        (json!({"subject": subject, "model": "pid"}), 422, "model"),
        (
            json!({"subject": subject, "fixed": {"Kq": 1.0}}),
            422,
            "fixed.Kq",
        ),
        (
            json!({"subject": subject, "band_hz": [2.0, 1.0]}),
            422,
            "band_hz",
        ),
        (json!({"subject": subject, "starts": "many"}), 422, "starts"),
        (json!({"subject": subject, "stars": 3}), 422, "stars"),
        (json!({"subject": {"mass_kg": 75.0}}), 422, "subject"),
        (
            json!({"subject": subject, "binning": "cubic"}),
            422,
            "binning",
        ),
        (
            json!({"subject": subject, "bootstrap": 0}),
            422,
            "bootstrap",
        ),
        (
            json!({"subject": subject, "bootstrap": 2001}),
            422,
            "bootstrap",
        ),
        (
            json!({"subject": subject, "bootstrap": "many"}),
            422,
            "bootstrap",
        ),
        (
            json!({"subject": subject, "bootstrap_seed": 1}),
            422,
            "bootstrap_seed",
        ),
    ];
    for (body, expected, field) in cases {
        let (status, media, problem, _) = post(&server, &fits, &body).await;
        assert_eq!(status, expected, "{body}: {}", problem["detail"]);
        assert_eq!(problem["field"], field, "{body}: {}", problem["detail"]);
        spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &problem);
    }
    let response = client()
        .post(server.url(&fits))
        .header("content-type", "text/plain")
        .body("{}")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 415);
    let (status, _, _, _) = post(
        &server,
        "/v1/recordings/nope/fits",
        &json!({"subject": subject}),
    )
    .await;
    assert_eq!(status, 404);
    assert_eq!(get(&server, &fits).await.2["items"], json!([]));

    let simulation_cases = [
        (json!({"cycles": 1}), 422, "subject"),
        (
            json!({"subject": subject, "parameters": {"Kp": 400.0, "Kf": 0.0}}),
            422,
            "parameters",
        ),
        (
            json!({"subject": subject, "parameters": {"Kq": 1.0}}),
            422,
            "parameters.Kq",
        ),
        (
            json!({"subject": subject, "preset": "prts-9"}),
            422,
            "preset",
        ),
        (json!({"subject": subject, "store": "yes"}), 422, "store"),
        (
            json!({"subject": {"mass_kg": 0.0, "height_m": 1.8}}),
            422,
            "subject.mass_kg",
        ),
    ];
    for (body, expected, field) in simulation_cases {
        let (status, media, problem, _) = post(&server, "/v1/simulations", &body).await;
        assert_eq!(status, expected, "{body}: {}", problem["detail"]);
        assert_eq!(problem["field"], field, "{body}: {}", problem["detail"]);
        spec.check("POST", "/v1/simulations", status, &media, &problem);
    }
    let (_, _, list) = get(&server, "/v1/recordings").await;
    assert_eq!(list["total"], 1, "a failed request stored something");
    server.stop().await;
}

/// A torque-perturbation recording over HTTP: the JSON recording says
/// `stimulus_kind: torque` (N·m); its FRF is angle over torque in
/// rad/(N·m) (a response of 0.5 deg per N·m, in phase, is 0.5·π/180
/// rad/(N·m) at every point); `impedance` fits it without a subject, and a
/// balance family is a 422 naming `model`.
#[tokio::test]
async fn a_torque_recording_has_its_frf_in_rad_per_newton_metre_and_fits_the_impedance() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let mut recording = delayed_recording(20.0, 3, 0.5, 0);
    recording["stimulus_kind"] = json!("torque");
    let (status, media, stored, _) = post(&server, "/v1/recordings", &recording).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    spec.check("POST", "/v1/recordings", status, &media, &stored);
    let id = stored["id"].as_str().unwrap().to_string();
    let (status, media, frf) = get(&server, &format!("/v1/recordings/{id}/frf")).await;
    assert_eq!(status, 200, "{}", frf["detail"]);
    spec.check("GET", "/v1/recordings/{id}/frf", status, &media, &frf);
    assert_eq!(frf["unit"], "rad/(N·m)");
    assert_eq!(frf["stimulus_kind"], "torque");
    let expected = 0.5 * std::f64::consts::PI / 180.0;
    for point in frf["frequencies"].as_array().unwrap() {
        let gain = point["gain"].as_f64().unwrap();
        assert!((gain - expected).abs() < 1e-9 * expected, "{gain}");
    }
    let (status, media, problem, _) = post(
        &server,
        &format!("/v1/recordings/{id}/fits"),
        &json!({"model": "ic", "subject": {"mass_kg": 75.0, "height_m": 1.8}}),
    )
    .await;
    assert_eq!(status, 422);
    spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &problem);
    assert_eq!(problem["field"], "model");
    let (status, media, fit, _) = post(
        &server,
        &format!("/v1/recordings/{id}/fits"),
        &json!({"model": "impedance", "fixed": {"tau_d": 0.0}}),
    )
    .await;
    assert_eq!(status, 201, "{}", fit["detail"]);
    spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &fit);
    // A pure gain: the stiffness is 1/gain (N·m/rad); the inertia and
    // viscosity go to their lower bounds, where they change |H| by < 0.1 %.
    let k = fit["parameters"]["K"]["value"].as_f64().unwrap();
    assert!((k * expected - 1.0).abs() < 2e-3, "K = {k}");
    assert_eq!(fit["parameters"]["K"]["unit"], "N·m/rad");
    server.stop().await;
}

#[tokio::test]
async fn a_bootstrap_fit_reports_its_intervals_and_only_recordings_take_one() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("s.db")).await;
    let spec = Spec::load();
    let simulation = json!({
        "cycles": 4, "sample_rate_hz": 40.0, "amplitude_pp": 1.0, "noise_torque_rms_nm": 2.0,
        "subject": {"m_kg": 75.0, "h_m": 0.83, "J_kgm2": 66.0},
        "parameters": truth(), "store": true
    });
    let (status, _, stored, _) = post(&server, "/v1/simulations", &simulation).await;
    assert_eq!(status, 201, "{}", stored["detail"]);
    let id = stored["id"].as_str().unwrap();
    let fits = format!("/v1/recordings/{id}/fits");
    let request = json!({"starts": 2, "bootstrap": 10, "bootstrap_seed": 7});
    let (status, media, fit, _) = post(&server, &fits, &request).await;
    assert_eq!(status, 201, "{}", fit["detail"]);
    spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &fit);
    assert_eq!(
        fit["bootstrap"],
        json!({"resamples": 10, "seed": 7, "failed": 0})
    );
    let intervals = fit["ci95_bootstrap"].as_object().unwrap();
    assert_eq!(intervals.len(), 6);
    // Stored as computed, and the same seed gives the same intervals.
    let (status, _, again, _) = post(&server, &fits, &request).await;
    assert_eq!(status, 201);
    assert_eq!(again["ci95_bootstrap"], fit["ci95_bootstrap"]);
    assert_eq!(fit["ci95_bootstrap_basic"].as_object().unwrap().len(), 6);
    assert_eq!(fit["ci95_bootstrap_expanded"].as_object().unwrap().len(), 6);
    assert_eq!(fit["bootstrap_bias"].as_object().unwrap().len(), 6);
    let (status, _, read) = get(
        &server,
        &format!("/v1/fits/{}", fit["id"].as_str().unwrap()),
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(read["ci95_bootstrap"], fit["ci95_bootstrap"]);
    // Without bootstrap the report has neither member.
    let (_, _, plain, _) = post(&server, &fits, &json!({"starts": 2})).await;
    for member in [
        "ci95_bootstrap",
        "ci95_bootstrap_basic",
        "ci95_bootstrap_expanded",
        "bootstrap_bias",
        "bootstrap",
    ] {
        assert!(plain.get(member).is_none(), "{member}");
    }
    // A group's mean FRF has no cycles to resample.
    let (status, _, group, _) = post(
        &server,
        "/v1/groups",
        &json!({"recording_ids": [id], "label": "g"}),
    )
    .await;
    assert_eq!(status, 201, "{}", group["detail"]);
    let group_fits = format!("/v1/groups/{}/fits", group["id"].as_str().unwrap());
    let (status, media, problem, _) = post(&server, &group_fits, &json!({"bootstrap": 10})).await;
    assert_eq!(status, 422);
    assert_eq!(problem["field"], "bootstrap");
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("a group's mean FRF has none"),
        "{}",
        problem["detail"]
    );
    spec.check("POST", "/v1/groups/{id}/fits", status, &media, &problem);
}
