//! The HTTP service (`swayid serve`): a thin shell that parses requests,
//! calls the science core, stores results and serialises them. It computes
//! nothing itself.
//!
//! [`router`] builds the whole application from the one route table
//! ([`routes`]), which the OpenAPI contract test reads too; [`serve`] runs it
//! until a shutdown signal, letting in-flight requests finish.

use crate::store::Store;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, HeaderValue, Method, Request};
use axum::response::{IntoResponse, Response};
use axum::routing::{on, MethodFilter, MethodRouter};
use axum::{Json, Router};
use std::future::Future;
use std::sync::Arc;
use swayid_core::recording::Recording;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use tower_http::LatencyUnit;
use tracing::Level;

pub mod cache;
pub mod error;
pub mod extract;
pub mod fits;
pub mod groups;
pub mod plots;
pub mod prts;
pub mod recordings;
pub mod simulations;

pub use error::ApiError;

/// The API contract, served at `/openapi.yaml`.
pub const OPENAPI_YAML: &str = include_str!("../../openapi.yaml");

/// Default request body limit, in bytes (64 MiB).
pub const DEFAULT_BODY_LIMIT_BYTES: usize = 64 * 1024 * 1024;

/// Settings of one server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceConfig {
    /// Larger request bodies are refused with 413.
    pub body_limit_bytes: usize,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        ServiceConfig {
            body_limit_bytes: DEFAULT_BODY_LIMIT_BYTES,
        }
    }
}

/// What every handler can reach: the store and the settings.
#[derive(Clone)]
pub struct AppState {
    pub store: Arc<dyn Store>,
    pub config: ServiceConfig,
    pub recordings: Arc<cache::RecordingCache>,
}

impl AppState {
    pub fn new(store: Arc<dyn Store>, config: ServiceConfig) -> Self {
        AppState {
            store,
            config,
            recordings: Arc::default(),
        }
    }

    /// A stored recording, parsed: from the cache, else from the store.
    pub async fn recording(&self, id: String) -> Result<Arc<Recording>, ApiError> {
        if let Some(recording) = self.recordings.get(&id) {
            return Ok(recording);
        }
        let stored = self.store.get_recording(id).await?;
        let recording = run_blocking(move || {
            recordings::stored_recording(&stored.meta.id, &stored.document)
                .map(|r| (stored.meta.id, Arc::new(r)))
        })
        .await?;
        self.recordings
            .insert(recording.0, Arc::clone(&recording.1));
        Ok(recording.1)
    }
}

/// One served endpoint: method and path template (`{id}` for parameters, as
/// in OpenAPI).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Route {
    pub method: Method,
    pub path: &'static str,
}

type Handler = MethodRouter<AppState>;

fn endpoint<H, T>(method: Method, path: &'static str, handler: H) -> (Route, Handler)
where
    H: axum::handler::Handler<T, AppState>,
    T: 'static,
{
    // Every method in the table is one MethodFilter knows.
    let filter = MethodFilter::try_from(method.clone()).unwrap_or(MethodFilter::GET);
    (Route { method, path }, on(filter, handler))
}

/// The route table: the single list of what the service serves.
fn table() -> Vec<(Route, Handler)> {
    vec![
        endpoint(Method::GET, "/healthz", healthz),
        endpoint(Method::GET, "/openapi.yaml", openapi),
        endpoint(Method::GET, "/v1/prts", prts::get_prts),
        endpoint(Method::POST, "/v1/recordings", recordings::post_recording),
        endpoint(Method::GET, "/v1/recordings", recordings::list_recordings),
        endpoint(
            Method::GET,
            "/v1/recordings/{id}",
            recordings::get_recording,
        ),
        endpoint(
            Method::DELETE,
            "/v1/recordings/{id}",
            recordings::delete_recording,
        ),
        endpoint(Method::GET, "/v1/recordings/{id}/frf", recordings::get_frf),
        endpoint(
            Method::GET,
            "/v1/recordings/{id}/frf.svg",
            plots::recording_frf_svg,
        ),
        endpoint(Method::POST, "/v1/recordings/{id}/fits", fits::post_fit),
        endpoint(Method::GET, "/v1/recordings/{id}/fits", fits::list_fits),
        endpoint(Method::POST, "/v1/groups", groups::post_group),
        endpoint(Method::GET, "/v1/groups/{id}", groups::get_group),
        endpoint(Method::DELETE, "/v1/groups/{id}", groups::delete_group),
        endpoint(Method::GET, "/v1/groups/{id}/frf.svg", plots::group_frf_svg),
        endpoint(Method::POST, "/v1/groups/{id}/fits", groups::post_group_fit),
        endpoint(Method::GET, "/v1/groups/{id}/fits", groups::list_group_fits),
        endpoint(Method::GET, "/v1/fits/{id}", fits::get_fit),
        endpoint(Method::GET, "/v1/fits/{id}/bode.svg", plots::fit_bode_svg),
        endpoint(
            Method::GET,
            "/v1/fits/{id}/timeseries.svg",
            plots::fit_timeseries_svg,
        ),
        endpoint(Method::GET, "/v1/models", fits::list_models),
        endpoint(
            Method::POST,
            "/v1/simulations",
            simulations::post_simulation,
        ),
    ]
}

/// Every served (method, path), from the route table.
pub fn routes() -> Vec<Route> {
    table().into_iter().map(|(route, _)| route).collect()
}

/// The whole application: routes, problem+json fallbacks, body limit, a
/// request id (`x-request-id`, taken from the client or generated) and one
/// log line per request carrying it.
pub fn router(state: AppState) -> Router {
    let mut router = Router::new();
    for (route, handler) in table() {
        router = router.route(route.path, handler);
    }
    router
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(state.config.body_limit_bytes))
        .layer(PropagateRequestIdLayer::x_request_id())
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|request: &Request<_>| {
                    let id = request
                        .headers()
                        .get("x-request-id")
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("-");
                    tracing::info_span!(
                        "request",
                        id = %id,
                        method = %request.method(),
                        uri = %request.uri()
                    )
                })
                .on_request(())
                .on_response(
                    DefaultOnResponse::new()
                        .level(Level::INFO)
                        .latency_unit(LatencyUnit::Micros),
                ),
        )
        .layer(SetRequestIdLayer::x_request_id(MakeRequestUuid))
        .with_state(state)
}

/// Serves `router(state)` on `listener` until `shutdown` resolves; requests
/// already in flight then finish before this returns.
pub async fn serve(
    listener: tokio::net::TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    axum::serve(listener, router(state))
        .with_graceful_shutdown(shutdown)
        .await
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM.
pub async fn shutdown_signal() {
    let interrupt = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut signal) => {
                signal.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = interrupt => tracing::info!("SIGINT received, finishing in-flight requests"),
        () = terminate => tracing::info!("SIGTERM received, finishing in-flight requests"),
    }
}

/// Runs CPU-bound work (parsing large documents, FRFs, fits, simulations)
/// on tokio's blocking pool so the executor keeps answering other requests.
pub async fn run_blocking<T, F>(work: F) -> Result<T, ApiError>
where
    T: Send + 'static,
    F: FnOnce() -> Result<T, ApiError> + Send + 'static,
{
    tokio::task::spawn_blocking(work)
        .await
        .map_err(|e| ApiError::internal(format!("worker task failed: {e}")))?
}

async fn healthz() -> Json<serde_json::Value> {
    Json(serde_json::json!({
        "status": "ok",
        "version": crate::store::SWAYID_VERSION,
    }))
}

async fn openapi(State(_): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/yaml"),
        )],
        OPENAPI_YAML,
    )
        .into_response()
}

async fn not_found(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::not_found(format!("no resource at {method} {}", uri.path()))
}

async fn method_not_allowed(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::method_not_allowed(format!("{method} is not served at {}", uri.path()))
}
