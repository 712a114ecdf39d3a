//! The HTTP service (`swayid serve`): a thin shell that parses requests,
//! calls the science core, stores results and serialises them. It computes
//! nothing itself.
//!
//! [`router`] builds the whole application from the one route table
//! ([`routes`]), which the OpenAPI contract test reads too, wrapped in the
//! per-request limits of [`limits`]; [`serve`] runs it with the connection
//! limits of [`server`] until a shutdown signal. CPU-heavy work goes through
//! the bounded queue of [`jobs`] ([`AppState::heavy`]).

use crate::store::{Store, StoreError};
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, HeaderValue, Method, Request};
use axum::response::{IntoResponse, Response};
use axum::routing::{on, MethodFilter, MethodRouter};
use axum::{Json, Router};
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;
use swayid_core::cancel::Cancel;
use tokio::sync::Semaphore;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use tower_http::LatencyUnit;
use tracing::Level;

pub mod auth;
pub mod cache;
pub mod coordination;
pub mod error;
pub mod extract;
pub mod fits;
pub mod frf_stats;
pub mod frfs;
pub mod groups;
pub mod jobs;
pub mod joint_fits;
pub mod limits;
pub mod members;
pub mod metrics;
pub mod plots;
pub mod prts;
pub mod recordings;
pub mod server;
pub mod simulations;
pub mod stimuli;
pub mod web;

pub use error::ApiError;

/// The API contract, served at `/openapi.yaml`.
pub const OPENAPI_YAML: &str = include_str!("../../openapi.yaml");

/// Default request body limit, in bytes (64 MiB).
pub const DEFAULT_BODY_LIMIT_BYTES: usize = 64 * 1024 * 1024;

/// Settings of one server; every one is a `swayid serve` flag, and the
/// defaults here are the flags' defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceConfig {
    /// Larger request bodies are refused with 413 (`--body-limit-mib`, 64).
    pub body_limit_bytes: usize,
    /// A request head must arrive within this (`--header-timeout-s`, 10).
    pub header_timeout: Duration,
    /// A request body must arrive within this after its head
    /// (`--body-timeout-s`, 60); 408 otherwise.
    pub body_timeout: Duration,
    /// A connection idle between requests for longer is closed
    /// (`--idle-timeout-s`, 60).
    pub idle_timeout: Duration,
    /// Time budget of one heavy job, from its admission (`--job-timeout-s`,
    /// 30); 504 otherwise.
    pub job_timeout: Duration,
    /// On SIGTERM, requests in flight get this long before their work is
    /// cancelled and the server exits (`--shutdown-timeout-s`, 30).
    pub shutdown_timeout: Duration,
    /// Connections open at once; more wait in the listen backlog
    /// (`--max-connections`, 512).
    pub max_connections: usize,
    /// Heavy jobs run at once (`--workers`, the number of CPU cores).
    pub workers: usize,
    /// Heavy jobs waiting for a worker; beyond them 503 (`--max-queued-jobs`,
    /// 32).
    pub max_queued_jobs: usize,
    /// Request bodies held in memory at once (`--max-buffered-bodies`, 16).
    pub max_buffered_bodies: usize,
}

/// The number of CPU cores (1 if unknown): heavy jobs run at once.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

impl Default for ServiceConfig {
    fn default() -> Self {
        ServiceConfig {
            body_limit_bytes: DEFAULT_BODY_LIMIT_BYTES,
            header_timeout: Duration::from_secs(10),
            body_timeout: Duration::from_secs(60),
            idle_timeout: Duration::from_secs(60),
            job_timeout: Duration::from_secs(30),
            shutdown_timeout: Duration::from_secs(30),
            max_connections: 512,
            workers: default_workers(),
            max_queued_jobs: 32,
            max_buffered_bodies: 16,
        }
    }
}

/// What every handler can reach: the store, the settings, the cache of
/// parsed recordings, the heavy-work queue, the access settings and the
/// metrics.
#[derive(Clone)]
pub struct AppState {
    pub store: Arc<dyn Store>,
    pub config: ServiceConfig,
    pub recordings: Arc<cache::RecordingCache>,
    pub jobs: Arc<jobs::Jobs>,
    pub security: Arc<auth::Security>,
    pub metrics: Arc<metrics::Metrics>,
}

impl AppState {
    /// A server without tokens, answering to localhost and the address it
    /// is bound to, without CORS.
    pub fn new(store: Arc<dyn Store>, config: ServiceConfig) -> Self {
        // The names are constants, each registered once: this cannot fail.
        let metrics = Arc::new(metrics::Metrics::new().expect("metric names are valid and unique"));
        AppState {
            store: Arc::new(metrics::MeteredStore::new(store, &metrics)),
            config,
            recordings: Arc::default(),
            jobs: Arc::new(jobs::Jobs::new(
                config.workers,
                config.max_queued_jobs,
                config.job_timeout,
            )),
            security: Arc::default(),
            metrics,
        }
    }

    /// The same state with these access settings.
    pub fn with_security(mut self, security: auth::Security) -> Self {
        self.security = Arc::new(security);
        self
    }

    /// Runs CPU-bound work (parsing large documents, FRFs, fits,
    /// simulations, plots) through the heavy-work queue: off the executor,
    /// at most `workers` at once, 503 when the queue is full, 504 past the
    /// time budget. `work` gets the job's cancel flag.
    pub async fn heavy<T, F>(&self, work: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce(&Cancel) -> Result<T, ApiError> + Send + 'static,
    {
        self.jobs.run(work).await
    }

    /// A stored recording, validated, with its default FRF: from the cache
    /// if the store still has it (another request or another server on the
    /// same database may have deleted it), else from the store.
    pub async fn recording(&self, id: String) -> Result<Arc<cache::CachedRecording>, ApiError> {
        if let Some(recording) = self.recordings.get(&id) {
            if self.store.recording_exists(id.clone()).await? {
                return Ok(recording);
            }
            self.recordings.remove(&id);
            return Err(StoreError::NotFound {
                entity: "recording",
                id,
            }
            .into());
        }
        let stored = self.store.get_recording(id).await?;
        let recording = self
            .heavy(move |_| {
                let id = stored.meta.id.clone();
                let valid = recordings::stored_valid_recording(stored)?;
                Ok((id, Arc::new(cache::CachedRecording::new(valid, None))))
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

pub(crate) type Handler = MethodRouter<AppState>;

pub(crate) fn endpoint<H, T>(method: Method, path: &'static str, handler: H) -> (Route, Handler)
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
    let mut table = vec![
        endpoint(Method::GET, "/healthz", healthz),
        endpoint(Method::GET, "/readyz", readyz),
        endpoint(Method::GET, "/openapi.yaml", openapi),
        endpoint(Method::GET, "/metrics", metrics::get_metrics),
        endpoint(Method::GET, "/v1/prts", prts::get_prts),
        endpoint(Method::GET, "/v1/stimuli/multisine", stimuli::get_multisine),
        endpoint(
            Method::GET,
            "/v1/stimuli/sum-of-sines",
            stimuli::get_sum_of_sines,
        ),
        endpoint(
            Method::GET,
            "/v1/stimuli/stepped-sine",
            stimuli::get_stepped_sine,
        ),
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
        endpoint(Method::POST, "/v1/recordings/{id}/fits", fits::post_fit),
        endpoint(Method::GET, "/v1/recordings/{id}/fits", fits::list_fits),
        endpoint(Method::POST, "/v1/groups", groups::post_group),
        endpoint(Method::GET, "/v1/groups/{id}", groups::get_group),
        endpoint(Method::DELETE, "/v1/groups/{id}", groups::delete_group),
        endpoint(Method::POST, "/v1/groups/{id}/fits", groups::post_group_fit),
        endpoint(Method::GET, "/v1/groups/{id}/fits", groups::list_group_fits),
        endpoint(Method::GET, "/v1/fits/{id}", fits::get_fit),
        endpoint(Method::POST, "/v1/frfs", frfs::post_frf),
        endpoint(Method::GET, "/v1/frfs/{id}", frfs::get_frf),
        endpoint(Method::DELETE, "/v1/frfs/{id}", frfs::delete_frf),
        endpoint(Method::POST, "/v1/frfs/{id}/fits", frfs::post_frf_fit),
        endpoint(Method::GET, "/v1/frfs/{id}/fits", frfs::list_frf_fits),
        endpoint(Method::GET, "/v1/models", fits::list_models),
        endpoint(Method::POST, "/v1/joint-fits", joint_fits::post_joint_fit),
        endpoint(
            Method::GET,
            "/v1/joint-fits/{id}",
            joint_fits::get_joint_fit,
        ),
        endpoint(
            Method::POST,
            "/v1/frf-comparisons",
            frf_stats::post_frf_comparison,
        ),
        endpoint(
            Method::POST,
            "/v1/frf-distances",
            frf_stats::post_frf_distance,
        ),
        endpoint(
            Method::POST,
            "/v1/coordination",
            coordination::post_coordination,
        ),
        endpoint(
            Method::POST,
            "/v1/simulations",
            simulations::post_simulation,
        ),
    ];
    table.extend(plots::routes());
    table
}

/// Every served (method, path), from the route table.
pub fn routes() -> Vec<Route> {
    table().into_iter().map(|(route, _)| route).collect()
}

/// The whole application: routes, problem+json fallbacks, the request
/// limits (URI and header size, body size, time and buffers), a caught
/// panic as a 500, a request id (`x-request-id`, the client's sanitised or
/// a generated one) and one log line per request carrying it.
pub fn router(state: AppState) -> Router {
    let mut router = Router::new();
    for (route, handler) in table() {
        router = router.route(route.path, handler);
    }
    let body_limits = limits::BodyLimits {
        buffered: Arc::new(Semaphore::new(state.config.max_buffered_bodies.max(1))),
        limit_bytes: state.config.body_limit_bytes,
        timeout: state.config.body_timeout,
    };
    // Layers listed innermost first. The Host check runs once the body is
    // in (a slow body is a 408 whatever its Host); the token check before
    // (an unauthenticated client cannot make the server hold a body); CORS
    // answers preflights before either, and the metrics see every answer.
    let mut router = router
        .merge(web::router())
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(CatchPanicLayer::custom(limits::panic_response))
        .layer(DefaultBodyLimit::max(state.config.body_limit_bytes))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::check_host,
        ))
        .layer(axum::middleware::from_fn_with_state(
            body_limits,
            limits::buffer_body,
        ))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::authenticate,
        ));
    if let Some(cors) = auth::cors_layer(&state.security) {
        router = router.layer(cors);
    }
    router
        .layer(axum::middleware::from_fn_with_state(
            Arc::clone(&state.metrics),
            metrics::track,
        ))
        .layer(axum::middleware::from_fn(limits::check_request_size))
        .layer(axum::middleware::from_fn(limits::hide_internal_errors))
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
        .layer(axum::middleware::from_fn(limits::sanitise_request_id))
        .with_state(state)
}

/// Serves `router(state)` on `listener` until `shutdown` resolves; requests
/// already in flight then get up to the shutdown timeout to finish, after
/// which their heavy work is cancelled and this returns.
pub async fn serve(
    listener: tokio::net::TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let bound = listener.local_addr()?.ip();
    let security = (*state.security).clone().with_default_hosts(bound);
    let state = state.with_security(security);
    let (config, jobs) = (state.config, Arc::clone(&state.jobs));
    server::serve(listener, router(state), config, jobs, shutdown).await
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

/// Readiness: 200 while the heavy-work queue takes jobs and the store takes
/// writes; 503 (problem+json, `Retry-After`) naming what is not ready.
/// `/healthz` stays the liveness check.
async fn readyz(State(state): State<AppState>) -> Response {
    let mut not_ready = Vec::new();
    if state.jobs.is_full() {
        not_ready.push("the heavy-work queue is full".to_string());
    }
    if let Err(e) = state.store.check_writable().await {
        not_ready.push(format!("the store does not take writes: {e}"));
    }
    if not_ready.is_empty() {
        Json(serde_json::json!({ "status": "ready" })).into_response()
    } else {
        ApiError::overloaded(format!("not ready: {}", not_ready.join("; "))).into_response()
    }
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
