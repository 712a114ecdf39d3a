//! The web pages in a real headless Chromium (Debian's `chromium` and
//! `chromium-driver`, installed by `.ci/browser.sh`), driven over WebDriver:
//! upload a trial through the form, see its Bode plot, run a fit, read the
//! VAF and parameters from the page's `data-value`s and compare them with
//! the JSON API's, upload a bad trial and find the error at its field, and
//! a bad file whose error is shown at the top of the form with its field
//! named once.
//! Screenshots of every page go to `$CARGO_TARGET_TMPDIR/browser/`.
//! With `--auth tokens`: the login page takes a token, the session cookie
//! it sets is invisible to scripts, the pages and their images work through
//! it, what is uploaded carries the token's id, and logging out ends it.
//! Without chromedriver the tests are skipped with a message, except in CI
//! (`CI=true`), where they fail.

use crate::common::cli::{run_ok, scratch_dir};
use crate::common::http::{get, TestServer};
use fantoccini::{ClientBuilder, Locator};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const CHROMEDRIVER: &str = "/usr/bin/chromedriver";
const CHROMIUM: &str = "/usr/bin/chromium";

/// chromedriver on a free port, ended when dropped.
struct Driver {
    child: Child,
    port: u16,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

async fn start_driver() -> Driver {
    let port = free_port();
    let mut child = Command::new(CHROMEDRIVER)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromedriver starts");
    for _ in 0..100 {
        if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
            return Driver { child, port };
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("chromedriver did not listen on port {port}");
}

fn available() -> bool {
    let present = Path::new(CHROMEDRIVER).exists() && Path::new(CHROMIUM).exists();
    if !present {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("{CHROMEDRIVER} or {CHROMIUM} missing in CI: .ci/browser.sh installs them");
        }
        eprintln!("browser test skipped: {CHROMEDRIVER} or {CHROMIUM} missing (apt-get install chromium chromium-driver)");
    }
    present
}

/// Waits for the image `id` on the current page and returns its natural
/// width in pixels (0 while it has not loaded).
async fn image_width(client: &fantoccini::Client, id: &str) -> f64 {
    client.wait().for_element(Locator::Id(id)).await.unwrap();
    client
        .execute(
            &format!("return document.getElementById('{id}').naturalWidth"),
            vec![],
        )
        .await
        .unwrap()
        .as_f64()
        .unwrap_or(0.0)
}

/// A WebDriver session of headless Chromium with its profile in `profile`.
async fn headless_chromium(driver: &Driver, profile: &Path) -> fantoccini::Client {
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": CHROMIUM,
            "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run",
                "--window-size=1280,1800",
                format!("--user-data-dir={}", profile.display()),
            ],
        }),
    );
    ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{}", driver.port))
        .await
        .expect("a WebDriver session")
}

fn shots_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn upload_plot_fit_and_field_errors_in_a_real_browser() {
    if !available() {
        return;
    }
    let dir = scratch_dir("browser");
    // A simulated trial: prts-80 at 100 Hz (2000 samples per cycle), 4 cycles, as CSV.
    let csv = run_ok(
        &dir,
        &[
            "simulate",
            "--mass",
            "75",
            "--height",
            "1.8",
            "--cycles",
            "4",
            "--noise-torque",
            "2",
            "--seed",
            "5",
        ],
        &[],
    )
    .stdout;
    let trial = dir.join("trial.csv");
    std::fs::write(&trial, csv).unwrap();
    let server = TestServer::start(&dir.join("web.db")).await;
    let driver = start_driver().await;
    let profile = tempfile::tempdir().unwrap();
    let client = headless_chromium(&driver, profile.path()).await;
    let shots = shots_dir();
    let shoot = |name: &'static str| {
        let client = client.clone();
        let path = shots.join(name);
        async move {
            let png = client.screenshot().await.unwrap();
            std::fs::write(&path, png).unwrap();
        }
    };
    let url = |path: &str| format!("http://{}{}", server.addr, path);

    // The upload form, with the column mapping and the subject.
    client.goto(&url("/")).await.unwrap();
    shoot("1-index.png").await;
    let fill = |id: &'static str, text: String| {
        let client = client.clone();
        async move {
            client
                .find(Locator::Id(id))
                .await
                .unwrap()
                .send_keys(&text)
                .await
                .unwrap();
        }
    };
    fill("f-file", trial.display().to_string()).await;
    fill("f-label", "S01".into()).await;
    fill("f-condition", "eyes-open".into()).await;
    fill("f-mass_kg", "75".into()).await;
    fill("f-height_m", "1.8".into()).await;
    fill("f-stimulus_column", "stimulus".into()).await;
    fill("f-cycle_samples", "2000".into()).await;
    let submit = |form: &'static str| {
        let client = client.clone();
        async move {
            client
                .find(Locator::Css(&format!(
                    "form[aria-label='{form}'] button[type=submit]"
                )))
                .await
                .unwrap()
                .click()
                .await
                .unwrap();
        }
    };
    submit("Upload a trial").await;
    // The recording's page shows its Bode plot, loaded.
    let plot = client
        .wait()
        .for_element(Locator::Id("frf-plot"))
        .await
        .unwrap();
    let width = client
        .execute(
            "return document.getElementById('frf-plot').naturalWidth",
            vec![],
        )
        .await
        .unwrap();
    assert!(
        width.as_f64().unwrap_or(0.0) > 100.0,
        "plot not loaded: {width}"
    );
    assert!(plot
        .attr("src")
        .await
        .unwrap()
        .unwrap()
        .ends_with("/frf.svg"));
    shoot("2-recording.png").await;

    // Run a fit with a fixed parameter and read the results off the page.
    fill("f-fixed", "Kf=0".into()).await;
    submit("Run a fit").await;
    let vaf = client.wait().for_element(Locator::Id("vaf")).await.unwrap();
    let fit_id = client
        .current_url()
        .await
        .unwrap()
        .path()
        .rsplit('/')
        .next()
        .unwrap()
        .to_string();
    let (status, _, api) = get(&server, &format!("/v1/fits/{fit_id}")).await;
    assert_eq!(status, 200);
    let page_vaf: f64 = vaf
        .attr("data-value")
        .await
        .unwrap()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(page_vaf, api["vaf_pct"].as_f64().unwrap());
    let rows = client
        .find_all(Locator::Css("tr[data-parameter]"))
        .await
        .unwrap();
    assert_eq!(rows.len(), api["parameters"].as_object().unwrap().len());
    for row in rows {
        let id = row.attr("data-parameter").await.unwrap().unwrap();
        let value: f64 = row
            .find(Locator::Css("td.value"))
            .await
            .unwrap()
            .attr("data-value")
            .await
            .unwrap()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(
            value,
            api["parameters"][&id]["value"].as_f64().unwrap(),
            "{id}"
        );
        let sem = row.find(Locator::Css("td.sem")).await.unwrap();
        let shown = sem.text().await.unwrap();
        if id == "Kf" {
            assert_eq!(shown, "fixed");
            assert_eq!(value, 0.0);
        } else if let Some(s) = api["parameters"][&id]["sem"].as_f64() {
            let page_sem: f64 = sem
                .attr("data-value")
                .await
                .unwrap()
                .unwrap()
                .parse()
                .unwrap();
            assert_eq!(page_sem, s, "{id}");
            assert!(shown.starts_with("± "), "{id}: {shown}");
        }
    }
    for img in ["bode-plot", "timeseries-plot"] {
        let loaded = image_width(&client, img).await;
        assert!(loaded > 100.0, "{img}: {loaded}");
    }
    shoot("3-fit.png").await;

    // A group of the one recording: its page shows the averaged FRF.
    client.goto(&url("/")).await.unwrap();
    client
        .find(Locator::Css("input[name=recording_ids]"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    fill("g-label", "eyes-open".into()).await;
    submit("Build a group").await;
    let loaded = image_width(&client, "group-plot").await;
    assert!(loaded > 100.0, "group plot: {loaded}");
    shoot("4-group.png").await;

    // A bad upload (no cycle length): the error sits at the samples-per-cycle field.
    client.goto(&url("/")).await.unwrap();
    fill("f-file", trial.display().to_string()).await;
    submit("Upload a trial").await;
    let error = client
        .wait()
        .for_element(Locator::Id("f-cycle_samples-error"))
        .await
        .unwrap();
    assert!(error.text().await.unwrap().contains("cycle_samples"));
    let invalid = client
        .find(Locator::Id("f-cycle_samples"))
        .await
        .unwrap()
        .attr("aria-invalid")
        .await
        .unwrap();
    assert_eq!(invalid.as_deref(), Some("true"));
    shoot("5-upload-error.png").await;
    // Nothing was stored by the bad upload.
    let (_, _, list) = get(&server, "/v1/recordings").await;
    assert_eq!(list["total"], 1);

    // A reader error on a field the form has no input for (a MAT file cut
    // short names `variable 1`) sits at the top of the form, its field
    // named once.
    let cut = dir.join("cut.mat");
    let whole =
        std::fs::read(crate::common::cli::package_root().join("fixtures/mat/matrix.mat")).unwrap();
    std::fs::write(&cut, &whole[..200]).unwrap();
    client.goto(&url("/")).await.unwrap();
    fill("f-file", cut.display().to_string()).await;
    fill("f-cycle_samples", "8".into()).await;
    submit("Upload a trial").await;
    let error = client
        .wait()
        .for_element(Locator::Css("p.error[data-field='variable 1']"))
        .await
        .unwrap();
    let text = error.text().await.unwrap();
    assert!(text.starts_with("variable 1: element:"), "{text}");
    assert!(!text.contains("variable 1: variable 1"), "{text}");
    shoot("6-form-error.png").await;
    let (_, _, list) = get(&server, "/v1/recordings").await;
    assert_eq!(list["total"], 1);

    client.close().await.unwrap();
    drop(driver);
    server.stop().await;
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn log_in_with_a_token_upload_and_log_out_in_a_real_browser() {
    if !available() {
        return;
    }
    let dir = scratch_dir("browser-login");
    let trial = dir.join("trial.json");
    std::fs::write(
        &trial,
        crate::common::fixtures::delayed_recording(20.0, 3, 0.5, 2).to_string(),
    )
    .unwrap();
    let db = dir.join("login.db");
    let (token, token_id) = crate::service_auth::make_token(&db, swayid::auth::Scope::Write).await;
    let server = TestServer::start_secured(
        &db,
        swayid::service::ServiceConfig::default(),
        crate::service_auth::tokens_on(),
    )
    .await;
    let driver = start_driver().await;
    let profile = tempfile::tempdir().unwrap();
    let client = headless_chromium(&driver, profile.path()).await;
    let shots = shots_dir();
    let url = |path: &str| format!("http://{}{}", server.addr, path);
    let type_into = |id: &'static str, text: String| {
        let client = client.clone();
        async move {
            client
                .find(Locator::Id(id))
                .await
                .unwrap()
                .send_keys(&text)
                .await
                .unwrap();
        }
    };
    let submit = |form: &'static str| {
        let client = client.clone();
        async move {
            client
                .find(Locator::Css(&format!(
                    "form[aria-label='{form}'] button[type=submit]"
                )))
                .await
                .unwrap()
                .click()
                .await
                .unwrap();
        }
    };

    // The pages send a stranger to the login; a wrong token is refused there.
    client.goto(&url("/")).await.unwrap();
    assert_eq!(client.current_url().await.unwrap().path(), "/login");
    type_into("f-token", "swayid_not-a-token".into()).await;
    submit("Log in").await;
    let error = client
        .wait()
        .for_element(Locator::Id("f-token-error"))
        .await
        .unwrap();
    assert!(error.text().await.unwrap().contains("not a swayid token"));
    std::fs::write(
        shots.join("login-1-refused.png"),
        client.screenshot().await.unwrap(),
    )
    .unwrap();

    // The right token: the recordings page, and a cookie no script can read.
    type_into("f-token", token.clone()).await;
    submit("Log in").await;
    client
        .wait()
        .for_element(Locator::Css("form[aria-label='Upload a trial']"))
        .await
        .unwrap();
    assert_eq!(client.current_url().await.unwrap().path(), "/");
    let cookies = client
        .execute("return document.cookie", vec![])
        .await
        .unwrap();
    assert_eq!(
        cookies,
        json!(""),
        "the session cookie is visible to scripts"
    );
    let session = client.get_named_cookie("swayid_session").await.unwrap();
    assert_eq!(session.http_only(), Some(true));
    assert_eq!(
        session.same_site().map(|s| s.to_string()).as_deref(),
        Some("Strict")
    );
    assert!(!session.value().contains(&token[24..]));

    // Upload through the form (it carries the CSRF token): the recording's
    // page and its plot, loaded with the session.
    type_into("f-file", trial.display().to_string()).await;
    type_into("f-label", "S02".into()).await;
    submit("Upload a trial").await;
    let width = image_width(&client, "frf-plot").await;
    assert!(width > 100.0, "plot not loaded: {width}");
    std::fs::write(
        shots.join("login-2-recording.png"),
        client.screenshot().await.unwrap(),
    )
    .unwrap();
    let id = client
        .current_url()
        .await
        .unwrap()
        .path()
        .rsplit('/')
        .next()
        .unwrap()
        .to_string();
    let (status, _, stored) = crate::common::http::json_response(
        crate::common::http::client()
            .get(url(&format!("/v1/recordings/{id}")))
            .bearer_auth(&token)
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(
        (
            stored["label"].as_str(),
            stored["created_by_token"].as_str()
        ),
        (Some("S02"), Some(token_id.as_str()))
    );

    // Logging out ends the session: the pages send to the login again.
    submit("Log out").await;
    client
        .wait()
        .for_element(Locator::Id("f-token"))
        .await
        .unwrap();
    client.goto(&url("/")).await.unwrap();
    assert_eq!(client.current_url().await.unwrap().path(), "/login");

    client.close().await.unwrap();
    drop(driver);
    server.stop().await;
    std::fs::remove_dir_all(&dir).unwrap();
}
