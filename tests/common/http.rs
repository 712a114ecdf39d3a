//! A real server on an ephemeral port backed by a SQLite file, and the
//! requests the service tests send it.

use serde_json::Value;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use swayid::service::auth::Security;
use swayid::service::{self, AppState, ServiceConfig};
use swayid::store::SqliteStore;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

/// A running in-process server.
pub struct TestServer {
    pub addr: SocketAddr,
    pub db: PathBuf,
    stop: Option<oneshot::Sender<()>>,
    task: Option<JoinHandle<std::io::Result<()>>>,
}

impl TestServer {
    pub async fn start(db: &Path) -> TestServer {
        Self::start_with(db, ServiceConfig::default()).await
    }

    pub async fn start_with(db: &Path, config: ServiceConfig) -> TestServer {
        Self::start_secured(db, config, Security::default()).await
    }

    /// With a body limit of `limit_bytes` (so that 413 needs no large body).
    pub async fn start_with_body_limit(db: &Path, limit_bytes: usize) -> TestServer {
        let config = ServiceConfig {
            body_limit_bytes: limit_bytes,
            ..ServiceConfig::default()
        };
        Self::start_with(db, config).await
    }

    /// With access settings (tokens, allowed hosts, CORS origins).
    pub async fn start_secured(db: &Path, config: ServiceConfig, security: Security) -> TestServer {
        let path = db.to_path_buf();
        let store = tokio::task::spawn_blocking(move || SqliteStore::open(&path))
            .await
            .unwrap()
            .unwrap();
        let state = AppState::new(Arc::new(store), config).with_security(security);
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let (stop, stopped) = oneshot::channel::<()>();
        let task = tokio::spawn(service::serve(listener, state, async move {
            let _ = stopped.await;
        }));
        TestServer {
            addr,
            db: db.to_path_buf(),
            stop: Some(stop),
            task: Some(task),
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{}", self.addr, path)
    }

    /// Graceful shutdown; returns once the server (and its store) is gone.
    pub async fn stop(mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(task) = self.task.take() {
            task.await.unwrap().unwrap();
        }
    }
}

pub fn client() -> reqwest::Client {
    reqwest::Client::builder().build().unwrap()
}

/// Status, media type (without parameters) and
/// the body parsed as JSON (Null if it is not JSON).
pub async fn json_response(response: reqwest::Response) -> (u16, String, Value) {
    let status = response.status().as_u16();
    let media_type = response
        .headers()
        .get(reqwest::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .unwrap_or("")
        .trim()
        .to_string();
    let bytes = response.bytes().await.unwrap();
    let body = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
    (status, media_type, body)
}

/// `GET path`: status, media type and JSON body.
pub async fn get(server: &TestServer, path: &str) -> (u16, String, Value) {
    json_response(client().get(server.url(path)).send().await.unwrap()).await
}

/// `DELETE path`: status, media type and JSON body.
pub async fn delete(server: &TestServer, path: &str) -> (u16, String, Value) {
    json_response(client().delete(server.url(path)).send().await.unwrap()).await
}

/// `POST path` with a JSON body: status, media type, JSON body and the
/// `Location` header.
pub async fn post(
    server: &TestServer,
    path: &str,
    body: &Value,
) -> (u16, String, Value, Option<String>) {
    let response = client()
        .post(server.url(path))
        .json(body)
        .send()
        .await
        .unwrap();
    let location = response
        .headers()
        .get("location")
        .map(|v| v.to_str().unwrap().to_string());
    let (status, media, body) = json_response(response).await;
    (status, media, body, location)
}

/// Status, media type and text of a non-JSON endpoint (SVG plots).
pub async fn get_text(server: &TestServer, path: &str) -> (u16, String, String) {
    let response = client().get(server.url(path)).send().await.unwrap();
    let status = response.status().as_u16();
    let media = response
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    (status, media, response.text().await.unwrap())
}

/// Every page of `GET /v1/recordings`, 1000 to a page, up to and including
/// the first empty one; `url` turns a path into the server's URL.
pub async fn recording_pages(http: &reqwest::Client, url: impl Fn(&str) -> String) -> Vec<Value> {
    let mut pages = Vec::new();
    let mut offset = 0;
    loop {
        let page: Value = http
            .get(url(&format!("/v1/recordings?limit=1000&offset={offset}")))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let items = page["items"].as_array().unwrap().len();
        pages.push(page);
        if items == 0 {
            return pages;
        }
        offset += items;
    }
}
