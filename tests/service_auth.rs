//! Access control end to end: real tokens made through the store (and by
//! `swayid token`), the real server on port 0, a real HTTP client. The scope
//! matrix (read ⊂ write ⊂ admin), 401 with a Bearer challenge for missing,
//! malformed and revoked tokens, 403 naming the scope needed, the open
//! probes, `created_by_token` on what a token stored, the Host check
//! against DNS rebinding, changes from pages of other origins refused, CORS preflights with and without `--cors-origin`,
//! the web login with its session cookie and CSRF tokens, and the binary's
//! refusal to listen on a non-loopback address without tokens.

use crate::common::cli::run;
use crate::common::fixtures::delayed_recording;
use crate::common::http::{client, json_response, TestServer};
use crate::common::spec::Spec;
use reqwest::header;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use swayid::auth::{new_token, Scope};
use swayid::service::auth::{AuthMode, Security};
use swayid::service::ServiceConfig;
use swayid::store::{NewToken, SqliteStore, Store};

/// A token of `scope` stored in the database at `db`: (token text, id).
pub async fn make_token(db: &Path, scope: Scope) -> (String, String) {
    let store = SqliteStore::open(db).unwrap();
    let new = new_token().unwrap();
    store
        .insert_token(NewToken {
            id: new.id.clone(),
            label: Some(format!("test {scope}")),
            scope: scope.name().into(),
            salt: new.salt,
            hash: new.hash,
        })
        .await
        .unwrap();
    (new.token, new.id)
}

pub fn tokens_on() -> Security {
    Security {
        auth: AuthMode::Tokens,
        ..Security::default()
    }
}

/// `method path` with an optional bearer token and JSON body: status, media
/// type, body and the `WWW-Authenticate` header.
async fn send(
    server: &TestServer,
    method: reqwest::Method,
    path: &str,
    token: Option<&str>,
    body: Option<&Value>,
) -> (u16, String, Value, Option<String>) {
    let mut request = client().request(method, server.url(path));
    if let Some(token) = token {
        request = request.bearer_auth(token);
    }
    if let Some(body) = body {
        request = request.json(body);
    }
    let response = request.send().await.unwrap();
    let challenge = response
        .headers()
        .get(header::WWW_AUTHENTICATE)
        .map(|v| v.to_str().unwrap().to_string());
    let (status, media, body) = json_response(response).await;
    (status, media, body, challenge)
}

#[tokio::test]
async fn scopes_nest_and_every_refusal_is_a_problem_with_a_challenge() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("auth.db");
    let (read, _) = make_token(&db, Scope::Read).await;
    let (write, write_id) = make_token(&db, Scope::Write).await;
    let (admin, admin_id) = make_token(&db, Scope::Admin).await;
    let server = TestServer::start_secured(&db, ServiceConfig::default(), tokens_on()).await;
    let spec = Spec::load();
    use reqwest::Method as M;

    // The probes and the contract stay open.
    for path in ["/healthz", "/readyz", "/openapi.yaml"] {
        let (status, ..) = send(&server, M::GET, path, None, None).await;
        assert_eq!(status, 200, "{path}");
    }

    // No token: 401 with a bare Bearer challenge (RFC 6750 §3.1).
    let (status, media, body, challenge) =
        send(&server, M::GET, "/v1/recordings", None, None).await;
    assert_eq!((status, media.as_str()), (401, "application/problem+json"));
    assert_eq!(challenge.as_deref(), Some("Bearer realm=\"swayid\""));
    assert_eq!(body["type"], "urn:swayid:problem:unauthorized");
    spec.check("GET", "/v1/recordings", status, &media, &body);
    // Not a bearer token, and a well-formed token that does not exist.
    let response = client()
        .get(server.url("/v1/recordings"))
        .header(header::AUTHORIZATION, "Basic YWxhZGRpbjpvcGVuc2VzYW1l")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 401);
    let forged = format!("swayid_{}_{}", "0".repeat(16), "1".repeat(64));
    let (status, _, _, challenge) =
        send(&server, M::GET, "/v1/recordings", Some(&forged), None).await;
    assert_eq!(status, 401);
    assert!(challenge.unwrap().contains("error=\"invalid_token\""));
    // A real token's id with another secret.
    let tampered = format!(
        "{}{}",
        &write[..write.len() - 1],
        if write.ends_with('0') { '1' } else { '0' }
    );
    let (status, ..) = send(&server, M::GET, "/v1/recordings", Some(&tampered), None).await;
    assert_eq!(status, 401);

    // read: GET only.
    let (status, ..) = send(&server, M::GET, "/v1/recordings", Some(&read), None).await;
    assert_eq!(status, 200);
    let recording = delayed_recording(20.0, 3, 0.5, 2);
    let (status, media, body, challenge) = send(
        &server,
        M::POST,
        "/v1/recordings",
        Some(&read),
        Some(&recording),
    )
    .await;
    assert_eq!(status, 403);
    assert_eq!(
        challenge.as_deref(),
        Some("Bearer realm=\"swayid\", error=\"insufficient_scope\", scope=\"write\"")
    );
    assert!(
        body["detail"].as_str().unwrap().contains("scope write"),
        "{body}"
    );
    spec.check("POST", "/v1/recordings", status, &media, &body);

    // write: POST, stamped with the token's id (never its secret).
    let (status, media, stored, _) = send(
        &server,
        M::POST,
        "/v1/recordings",
        Some(&write),
        Some(&recording),
    )
    .await;
    assert_eq!(status, 201, "{stored}");
    spec.check("POST", "/v1/recordings", status, &media, &stored);
    assert_eq!(stored["created_by_token"], write_id.as_str());
    assert!(
        !stored.to_string().contains(&write[23..]),
        "the secret leaked"
    );
    let id = stored["id"].as_str().unwrap().to_string();
    let (_, _, got, _) = send(
        &server,
        M::GET,
        &format!("/v1/recordings/{id}"),
        Some(&read),
        None,
    )
    .await;
    assert_eq!(got["created_by_token"], write_id.as_str());
    let (_, _, listed, _) = send(&server, M::GET, "/v1/recordings", Some(&read), None).await;
    assert_eq!(listed["items"][0]["created_by_token"], write_id.as_str());
    let fit_request =
        json!({"subject": {"mass_kg": 75, "height_m": 1.8}, "starts": 2, "fixed": {"Kf": 0}});
    let (status, media, fit, _) = send(
        &server,
        M::POST,
        &format!("/v1/recordings/{id}/fits"),
        Some(&admin),
        Some(&fit_request),
    )
    .await;
    assert_eq!(status, 201, "{fit}");
    spec.check("POST", "/v1/recordings/{id}/fits", status, &media, &fit);
    assert_eq!(fit["created_by_token"], admin_id.as_str());
    let (status, media, group, _) = send(
        &server,
        M::POST,
        "/v1/groups",
        Some(&write),
        Some(&json!({"recording_ids": [id], "label": "g"})),
    )
    .await;
    assert_eq!(status, 201, "{group}");
    spec.check("POST", "/v1/groups", status, &media, &group);
    assert_eq!(group["created_by_token"], write_id.as_str());
    let group_id = group["id"].as_str().unwrap();
    let (status, media, group_fit, _) = send(
        &server,
        M::POST,
        &format!("/v1/groups/{group_id}/fits"),
        Some(&write),
        Some(
            &json!({"subject": {"mass_kg": 75, "height_m": 1.8}, "starts": 2, "fixed": {"Kf": 0}}),
        ),
    )
    .await;
    assert_eq!(status, 201, "{group_fit}");
    spec.check("POST", "/v1/groups/{id}/fits", status, &media, &group_fit);
    assert_eq!(group_fit["created_by_token"], write_id.as_str());
    let (_, _, fits, _) = send(
        &server,
        M::GET,
        &format!("/v1/groups/{group_id}/fits"),
        Some(&read),
        None,
    )
    .await;
    assert_eq!(fits["items"][0]["created_by_token"], write_id.as_str());
    let simulation = json!({"cycles": 3, "sample_rate_hz": 20.0, "store": true,
                            "subject": {"mass_kg": 75, "height_m": 1.8}});
    let (status, media, simulated, _) = send(
        &server,
        M::POST,
        "/v1/simulations",
        Some(&admin),
        Some(&simulation),
    )
    .await;
    assert_eq!(status, 201, "{simulated}");
    spec.check("POST", "/v1/simulations", status, &media, &simulated);
    assert_eq!(simulated["created_by_token"], admin_id.as_str());

    // write cannot DELETE; admin can.
    let (status, media, body, _) = send(
        &server,
        M::DELETE,
        &format!("/v1/groups/{group_id}"),
        Some(&write),
        None,
    )
    .await;
    assert_eq!(status, 403);
    assert!(
        body["detail"].as_str().unwrap().contains("scope admin"),
        "{body}"
    );
    spec.check("DELETE", "/v1/groups/{id}", status, &media, &body);
    let (status, ..) = send(
        &server,
        M::DELETE,
        &format!("/v1/groups/{group_id}"),
        Some(&admin),
        None,
    )
    .await;
    assert_eq!(status, 204);

    // /metrics needs a read token.
    let (status, ..) = send(&server, M::GET, "/metrics", None, None).await;
    assert_eq!(status, 401);
    let response = client()
        .get(server.url("/metrics"))
        .bearer_auth(&read)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);

    // A revoked token authorises nothing, at once.
    let store = SqliteStore::open(&db).unwrap();
    let write_token_id = write[7..23].to_string();
    assert_eq!(write_token_id, write_id);
    store.revoke_token(write_id.clone()).await.unwrap();
    let (status, media, body, challenge) =
        send(&server, M::GET, "/v1/recordings", Some(&write), None).await;
    assert_eq!(status, 401);
    assert!(challenge.unwrap().contains("invalid_token"));
    spec.check("GET", "/v1/recordings", status, &media, &body);
    server.stop().await;
}

#[tokio::test]
async fn a_foreign_host_header_is_refused_with_421_and_the_probes_are_not() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("h.db")).await;
    let port = server.addr.port();
    let spec = Spec::load();
    let with_host = |path: &str, host: String| {
        client()
            .get(server.url(path))
            .header(header::HOST, host)
            .send()
    };
    // A page on rebind.example whose name now resolves to 127.0.0.1.
    let (status, media, body) = json_response(
        with_host("/v1/recordings", format!("rebind.example:{port}"))
            .await
            .unwrap(),
    )
    .await;
    assert_eq!((status, media.as_str()), (421, "application/problem+json"));
    assert_eq!(body["field"], "Host");
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("--allowed-host rebind.example"),
        "{body}"
    );
    spec.check("GET", "/v1/recordings", status, &media, &body);
    let (status, ..) = json_response(with_host("/", "rebind.example".into()).await.unwrap()).await;
    assert_eq!(status, 421);
    // The server's own names pass, in any case and with any port.
    for host in [
        format!("localhost:{port}"),
        format!("127.0.0.1:{port}"),
        "LOCALHOST".into(),
    ] {
        let (status, ..) =
            json_response(with_host("/v1/recordings", host.clone()).await.unwrap()).await;
        assert_eq!(status, 200, "{host}");
    }
    // A form another site's page submits to the loopback service carries
    // the right Host but its own Origin: refused, nothing stored.
    let form_post = |origin: String| {
        client()
            .post(server.url("/ui/groups"))
            .header(header::ORIGIN, origin)
            .header(header::CONTENT_TYPE, FORM)
            .body(form(&[("label", "g")]))
            .send()
    };
    let (status, media, body) =
        json_response(form_post("https://evil.example".into()).await.unwrap()).await;
    assert_eq!((status, media.as_str()), (403, "application/problem+json"));
    assert_eq!(body["field"], "Origin");
    let own = form_post(format!("http://127.0.0.1:{port}")).await.unwrap();
    assert_eq!(
        own.status(),
        422,
        "the server's own page reaches the handler"
    );
    let api_post = client()
        .post(server.url("/v1/recordings"))
        .header(header::ORIGIN, "null")
        .json(&delayed_recording(20.0, 3, 0.5, 2))
        .send()
        .await
        .unwrap();
    let (status, media, body) = json_response(api_post).await;
    assert_eq!(status, 403);
    spec.check("POST", "/v1/recordings", status, &media, &body);
    let (_, _, list) = json_response(
        client()
            .get(server.url("/v1/recordings"))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(list["total"], 0);
    // Probes answer whatever the Host.
    let (status, ..) = json_response(with_host("/healthz", "10.1.2.3".into()).await.unwrap()).await;
    assert_eq!(status, 200);
    server.stop().await;

    // --allowed-host replaces the defaults.
    let server = TestServer::start_secured(
        &dir.path().join("h2.db"),
        ServiceConfig::default(),
        Security {
            allowed_hosts: vec!["swayid.lab.example".into()],
            ..Security::default()
        },
    )
    .await;
    let ok = client()
        .get(server.url("/v1/recordings"))
        .header(header::HOST, "swayid.lab.example:443")
        .send()
        .await
        .unwrap();
    assert_eq!(ok.status(), 200);
    let refused = client()
        .get(server.url("/v1/recordings"))
        .send()
        .await
        .unwrap();
    assert_eq!(refused.status(), 421);
    server.stop().await;
}

/// A CORS preflight for `POST /v1/recordings` from `origin`.
async fn preflight(server: &TestServer, origin: &str) -> reqwest::Response {
    client()
        .request(reqwest::Method::OPTIONS, server.url("/v1/recordings"))
        .header(header::ORIGIN, origin)
        .header(header::ACCESS_CONTROL_REQUEST_METHOD, "POST")
        .header(
            header::ACCESS_CONTROL_REQUEST_HEADERS,
            "authorization,content-type",
        )
        .send()
        .await
        .unwrap()
}

#[tokio::test]
async fn cors_is_off_unless_an_origin_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let server = TestServer::start(&dir.path().join("c.db")).await;
    let response = preflight(&server, "https://lab.example").await;
    assert!(response
        .headers()
        .get(header::ACCESS_CONTROL_ALLOW_ORIGIN)
        .is_none());
    assert_eq!(response.status(), 405);
    server.stop().await;

    // Named origin, with tokens on: the preflight carries no token and is
    // answered; the actual request still needs one.
    let db = dir.path().join("c2.db");
    let (read, _) = make_token(&db, Scope::Read).await;
    let security = Security {
        cors_origins: vec![header::HeaderValue::from_static("https://lab.example")],
        ..tokens_on()
    };
    let server = TestServer::start_secured(&db, ServiceConfig::default(), security).await;
    let response = preflight(&server, "https://lab.example").await;
    assert_eq!(response.status(), 200);
    let headers = response.headers();
    assert_eq!(
        headers[header::ACCESS_CONTROL_ALLOW_ORIGIN],
        "https://lab.example"
    );
    let methods = headers[header::ACCESS_CONTROL_ALLOW_METHODS]
        .to_str()
        .unwrap();
    assert!(
        methods.contains("POST") && methods.contains("DELETE"),
        "{methods}"
    );
    let allowed = headers[header::ACCESS_CONTROL_ALLOW_HEADERS]
        .to_str()
        .unwrap();
    assert!(allowed.contains("authorization"), "{allowed}");
    let other = preflight(&server, "https://elsewhere.example").await;
    assert!(other
        .headers()
        .get(header::ACCESS_CONTROL_ALLOW_ORIGIN)
        .is_none());
    let response = client()
        .get(server.url("/v1/recordings"))
        .header(header::ORIGIN, "https://lab.example")
        .bearer_auth(&read)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(
        response.headers()[header::ACCESS_CONTROL_ALLOW_ORIGIN],
        "https://lab.example"
    );
    server.stop().await;
}

/// A urlencoded form body.
fn form(pairs: &[(&str, &str)]) -> String {
    serde_urlencoded::to_string(pairs).unwrap()
}

const FORM: &str = "application/x-www-form-urlencoded";

/// A multipart/form-data body with the text fields and one file, as a
/// browser sends an upload form.
fn multipart(fields: &[(&str, &str)], file_name: &str, file: &str) -> (String, String) {
    let boundary = "swayid-test-boundary-7f3a";
    let mut body = String::new();
    for (name, value) in fields {
        body += &format!(
            "--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"\r\n\r\n{value}\r\n"
        );
    }
    body += &format!(
        "--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"{file_name}\"\r\nContent-Type: application/json\r\n\r\n{file}\r\n--{boundary}--\r\n"
    );
    (format!("multipart/form-data; boundary={boundary}"), body)
}

/// The value of the hidden `csrf` field of a page.
fn csrf_of(html: &str) -> String {
    let marker = "name=\"csrf\" value=\"";
    let start = html.find(marker).expect("a csrf field") + marker.len();
    html[start..start + 64].to_string()
}

#[tokio::test]
async fn the_pages_log_in_with_a_token_and_check_csrf() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("w.db");
    let (read, _) = make_token(&db, Scope::Read).await;
    let (write, write_id) = make_token(&db, Scope::Write).await;
    let server = TestServer::start_secured(&db, ServiceConfig::default(), tokens_on()).await;
    let http = reqwest::Client::builder()
        .redirect(reqwest::redirect::Policy::none())
        .build()
        .unwrap();
    // Every page but the login sends the browser there.
    for path in ["/", "/ui/recordings/x", "/ui/fits/y"] {
        let response = http.get(server.url(path)).send().await.unwrap();
        assert_eq!(response.status(), 303, "{path}");
        assert_eq!(response.headers()[header::LOCATION], "/login");
    }
    let login = http.get(server.url("/login")).send().await.unwrap();
    assert_eq!(login.status(), 200);
    // The login form's nonce, also set as a SameSite=Strict cookie.
    let nonce_cookie = login.headers()[header::SET_COOKIE]
        .to_str()
        .unwrap()
        .to_string();
    assert!(nonce_cookie.contains("HttpOnly") && nonce_cookie.contains("SameSite=Strict"));
    let nonce_cookie = nonce_cookie.split(';').next().unwrap().to_string();
    let login_page = login.text().await.unwrap();
    assert!(login_page.contains("name=\"token\""));
    let marker = "name=\"csrf\" value=\"";
    let start = login_page.find(marker).unwrap() + marker.len();
    let nonce = login_page[start..start + 32].to_string();
    assert_eq!(nonce_cookie, format!("swayid_login={nonce}"));
    let log_in = |token: &str, with_cookie: bool, csrf: &str| {
        let mut request = http
            .post(server.url("/login"))
            .header(header::CONTENT_TYPE, FORM)
            .body(form(&[("token", token), ("csrf", csrf)]));
        if with_cookie {
            request = request.header(header::COOKIE, &nonce_cookie);
        }
        request.send()
    };
    // A login posted from another site (no nonce cookie) is refused, even
    // with a good token.
    let forged = log_in(&write, false, &nonce).await.unwrap();
    assert_eq!(forged.status(), 403);
    assert!(forged
        .headers()
        .get_all(header::SET_COOKIE)
        .iter()
        .all(|c| !c.to_str().unwrap().starts_with("swayid_session")));
    assert_eq!(log_in(&write, true, "0123").await.unwrap().status(), 403);
    // A wrong token: the form again, with the error at its field.
    let wrong = log_in("swayid_nope", true, &nonce).await.unwrap();
    assert_eq!(wrong.status(), 401);
    assert!(wrong.headers().get(header::SET_COOKIE).is_none());
    assert!(wrong.text().await.unwrap().contains("id=\"f-token-error\""));
    // The token for a cookie no script can read and no other site sends.
    let cookie = |token: &str| {
        let token = token.to_string();
        let response = log_in(&token, true, &nonce);
        async move {
            let response = response.await.unwrap();
            assert_eq!(response.status(), 303);
            let set = response.headers()[header::SET_COOKIE]
                .to_str()
                .unwrap()
                .to_string();
            assert!(
                set.contains("HttpOnly") && set.contains("SameSite=Strict"),
                "{set}"
            );
            assert!(!set.contains(&token[23..]), "the secret is in the cookie");
            set.split(';').next().unwrap().to_string()
        }
    };
    let session = cookie(&write).await;
    let index = http
        .get(server.url("/"))
        .header(header::COOKIE, &session)
        .send()
        .await
        .unwrap();
    assert_eq!(index.status(), 200);
    let page = index.text().await.unwrap();
    let csrf = csrf_of(&page);
    // The page's images may read the API with the cookie alone; the API's
    // writes still need a bearer token.
    let (status, ..) = json_response(
        http.get(server.url("/v1/recordings"))
            .header(header::COOKIE, &session)
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 200);
    let post_with_cookie = http
        .post(server.url("/v1/recordings"))
        .header(header::COOKIE, &session)
        .json(&delayed_recording(20.0, 3, 0.5, 2))
        .send()
        .await
        .unwrap();
    assert_eq!(post_with_cookie.status(), 401);
    // A form without the CSRF token, or with another's, changes nothing.
    let recording = delayed_recording(20.0, 3, 0.5, 2).to_string();
    let upload = |csrf: Option<String>| {
        let fields: Vec<(&str, &str)> = csrf.iter().map(|c| ("csrf", c.as_str())).collect();
        let (media, body) = multipart(&fields, "trial.json", &recording);
        http.post(server.url("/ui/recordings"))
            .header(header::COOKIE, &session)
            .header(header::CONTENT_TYPE, media)
            .body(body)
            .send()
    };
    assert_eq!(upload(None).await.unwrap().status(), 403);
    assert_eq!(upload(Some("0".repeat(64))).await.unwrap().status(), 403);
    let store = SqliteStore::open(&db).unwrap();
    let empty = store.list_recordings(Default::default()).await.unwrap();
    assert_eq!(empty.total, 0);
    // With it: stored, by the session's token.
    let done = upload(Some(csrf.clone())).await.unwrap();
    assert_eq!(done.status(), 303);
    let listed = store.list_recordings(Default::default()).await.unwrap();
    assert_eq!(listed.total, 1);
    assert_eq!(
        listed.items[0].created_by_token.as_deref(),
        Some(write_id.as_str())
    );
    // A read session may look but not submit.
    let reader = cookie(&read).await;
    let page = http
        .get(server.url("/"))
        .header(header::COOKIE, &reader)
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let reader_csrf = csrf_of(&page);
    assert_ne!(reader_csrf, csrf);
    let refused = http
        .post(server.url("/ui/groups"))
        .header(header::COOKIE, &reader)
        .header(header::CONTENT_TYPE, FORM)
        .body(form(&[("csrf", reader_csrf.as_str()), ("label", "g")]))
        .send()
        .await
        .unwrap();
    assert_eq!(refused.status(), 403);
    // Revoking the token ends its sessions.
    store.revoke_token(write_id).await.unwrap();
    let after = http
        .get(server.url("/"))
        .header(header::COOKIE, &session)
        .send()
        .await
        .unwrap();
    assert_eq!(after.status(), 303);
    server.stop().await;
}

#[test]
fn the_binary_refuses_an_open_address_without_tokens() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("b.db");
    let db_text = db.to_str().unwrap();
    let out = run(
        dir.path(),
        &["serve", "--addr", "0.0.0.0:0", "--db", db_text],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--addr 0.0.0.0:0")
            && stderr.contains("non-loopback")
            && stderr.contains("--auth tokens")
            && stderr.contains("--insecure-no-auth"),
        "{stderr}"
    );
    assert!(!db.exists(), "nothing was created");
    let out = run(
        dir.path(),
        &["serve", "--metrics-addr", "0.0.0.0:0", "--db", db_text],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("--metrics-addr 0.0.0.0:0: must be a loopback address"));
    // Bad access flags: named, with what is allowed, before anything starts.
    for (flag, value, says) in [
        ("--allowed-host", "", "is not a host name"),
        ("--cors-origin", "lab.example", "write scheme://host[:port]"),
        ("--auth", "password", "[possible values: none, tokens]"),
    ] {
        let out = run(dir.path(), &["serve", flag, value, "--db", db_text], &[]);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(flag) && stderr.contains(says), "{stderr}");
    }
    assert!(!db.exists(), "nothing was created");
    // With tokens, or the explicit opt-out, it listens.
    for flags in [["--auth", "tokens"], ["--insecure-no-auth", "--auth=none"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_swayid"))
            .args(["serve", "--addr", "0.0.0.0:0", "--db", db_text])
            .args(flags)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(
            line.starts_with("listening on 0.0.0.0:"),
            "{flags:?}: {line:?}"
        );
    }
}

#[tokio::test]
async fn token_commands_make_list_and_revoke_tokens_the_server_honours() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("t.db");
    let db_text = db.to_str().unwrap();
    let out = run(
        dir.path(),
        &[
            "token",
            "create",
            "--scope",
            "write",
            "--label",
            "ci upload",
            "--db",
            db_text,
        ],
        &[],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let token = String::from_utf8(out.stdout).unwrap().trim().to_string();
    assert!(
        token.starts_with("swayid_") && token.len() == 7 + 16 + 1 + 64,
        "{token}"
    );
    let id = &token[7..23];
    // Only the salted hash is stored: the secret is nowhere in the file.
    let bytes = std::fs::read(&db).unwrap();
    let secret = &token[24..];
    assert!(!bytes.windows(secret.len()).any(|w| w == secret.as_bytes()));
    let out = run(dir.path(), &["token", "list", "--db", db_text], &[]);
    let listed = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = listed.lines().collect();
    assert_eq!(lines[0], "id,scope,label,created_at,revoked_at");
    assert!(
        lines[1].starts_with(&format!("{id},write,ci upload,")) && lines[1].ends_with(','),
        "{listed}"
    );
    assert!(!listed.contains(secret));

    let server = TestServer::start_secured(&db, ServiceConfig::default(), tokens_on()).await;
    let (status, ..) = send(
        &server,
        reqwest::Method::GET,
        "/v1/recordings",
        Some(&token),
        None,
    )
    .await;
    assert_eq!(status, 200);
    let out = run(dir.path(), &["token", "revoke", id, "--db", db_text], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (status, ..) = send(
        &server,
        reqwest::Method::GET,
        "/v1/recordings",
        Some(&token),
        None,
    )
    .await;
    assert_eq!(status, 401);
    let out = run(dir.path(), &["token", "list", "--db", db_text], &[]);
    let revoked_line = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .to_string();
    assert!(revoked_line.ends_with('Z'), "{revoked_line}");
    server.stop().await;

    // Bad input: a precise error, exit 2, nothing stored.
    let out = run(
        dir.path(),
        &["token", "create", "--scope", "owner", "--db", db_text],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("allowed: read, write, admin"));
    let out = run(
        dir.path(),
        &["token", "revoke", "0123456789abcdef", "--db", db_text],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no token \"0123456789abcdef\""));
    let long = "x".repeat(257);
    let out = run(
        dir.path(),
        &[
            "token", "create", "--scope", "read", "--label", &long, "--db", db_text,
        ],
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("--label: 257 characters; allowed: at most 256"));
    let out = run(dir.path(), &["token", "list", "--db", db_text], &[]);
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 2);
}
