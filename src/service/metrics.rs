//! The service's own metrics, served at `GET /metrics` in the Prometheus
//! text format: requests by route (the matched path template, never the raw
//! URI, so ids do not make a series each) and status, latency histograms,
//! the heavy-work queue (running, waiting, refused), FRF and fit durations,
//! store errors by operation and kind, and the database's size.
//!
//! Each server has a registry of its own (the `prometheus` crate's
//! `Registry`, not a process-wide recorder), so several servers in one
//! process, as in the tests, count apart. Requests the web pages make
//! through the router on a user's behalf are not counted again. Gauges that
//! describe a state (queue depth, database size) are read when scraped.

use super::auth::Internal;
use super::jobs::Jobs;
use super::AppState;
use crate::store::{
    FitTarget, FrfMeta, NewFit, NewFrf, NewGroup, NewJointFit, NewRecording, NewToken, Page,
    RecordingMeta, RecordingQuery, Store, StoreError, StoreFuture, StoredFit, StoredFrf,
    StoredGroup, StoredJointFit, StoredRecording, StoredToken,
};
use axum::extract::{MatchedPath, Request, State};
use axum::http::{header, HeaderValue};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use prometheus::{
    exponential_buckets, Encoder, HistogramOpts, HistogramVec, IntCounter, IntCounterVec, IntGauge,
    Opts, Registry, TextEncoder,
};
use std::sync::Arc;
use std::time::Instant;

/// The metrics of one server.
pub struct Metrics {
    registry: Registry,
    requests: IntCounterVec,
    latency: HistogramVec,
    jobs_running: IntGauge,
    jobs_waiting: IntGauge,
    jobs_refused: IntCounter,
    frf_seconds: HistogramVec,
    fit_seconds: HistogramVec,
    store_errors: IntCounterVec,
    database_bytes: IntGauge,
}

/// Latency buckets: 1 ms to about 33 s, doubling.
fn seconds_buckets() -> Vec<f64> {
    exponential_buckets(0.001, 2.0, 16).unwrap_or_else(|_| prometheus::DEFAULT_BUCKETS.to_vec())
}

impl Metrics {
    /// A fresh registry with every metric at zero.
    pub fn new() -> Result<Metrics, prometheus::Error> {
        let registry = Registry::new();
        let requests = IntCounterVec::new(
            Opts::new(
                "swayid_http_requests_total",
                "HTTP requests answered, by route template, method and status.",
            ),
            &["route", "method", "status"],
        )?;
        let latency = HistogramVec::new(
            HistogramOpts::new(
                "swayid_http_request_duration_seconds",
                "Time from a request's arrival to its response head, in seconds, by route template and method.",
            )
            .buckets(seconds_buckets()),
            &["route", "method"],
        )?;
        let jobs_running = IntGauge::new(
            "swayid_heavy_jobs_running",
            "Heavy jobs (parsing, FRF, fit, simulation, plot) running now.",
        )?;
        let jobs_waiting = IntGauge::new(
            "swayid_heavy_jobs_waiting",
            "Heavy jobs admitted and waiting for a worker now (the queue depth).",
        )?;
        let jobs_refused = IntCounter::new(
            "swayid_heavy_jobs_refused_total",
            "Heavy jobs refused with 503 because the queue was full.",
        )?;
        let frf_seconds = HistogramVec::new(
            HistogramOpts::new(
                "swayid_frf_duration_seconds",
                "Time to compute an FRF (of a recording, or a group's average), in seconds.",
            )
            .buckets(seconds_buckets()),
            &["of"],
        )?;
        let fit_seconds = HistogramVec::new(
            HistogramOpts::new(
                "swayid_fit_duration_seconds",
                "Time to compute a fit (FRF, multi-start fit, SEM and VAF), in seconds, by target.",
            )
            .buckets(seconds_buckets()),
            &["target"],
        )?;
        let store_errors = IntCounterVec::new(
            Opts::new(
                "swayid_store_errors_total",
                "Store operations that failed for the server's reasons (not unknown ids or conflicts), by operation and kind.",
            ),
            &["operation", "kind"],
        )?;
        let database_bytes = IntGauge::new(
            "swayid_database_size_bytes",
            "Space the database takes, in bytes (SQLite: pages and WAL).",
        )?;
        registry.register(Box::new(requests.clone()))?;
        registry.register(Box::new(latency.clone()))?;
        registry.register(Box::new(jobs_running.clone()))?;
        registry.register(Box::new(jobs_waiting.clone()))?;
        registry.register(Box::new(jobs_refused.clone()))?;
        registry.register(Box::new(frf_seconds.clone()))?;
        registry.register(Box::new(fit_seconds.clone()))?;
        registry.register(Box::new(store_errors.clone()))?;
        registry.register(Box::new(database_bytes.clone()))?;
        Ok(Metrics {
            registry,
            requests,
            latency,
            jobs_running,
            jobs_waiting,
            jobs_refused,
            frf_seconds,
            fit_seconds,
            store_errors,
            database_bytes,
        })
    }

    /// Records how long an FRF took (`of`: `recording` or `group`).
    pub fn observe_frf(&self, of: &str, started: Instant) {
        self.frf_seconds
            .with_label_values(&[of])
            .observe(started.elapsed().as_secs_f64());
    }

    /// Records how long a fit took.
    pub fn observe_fit(&self, target: &FitTarget, started: Instant) {
        let target = match target {
            FitTarget::Recording(_) => "recording",
            FitTarget::Group(_) => "group",
            FitTarget::Frf(_) => "frf",
        };
        self.fit_seconds
            .with_label_values(&[target])
            .observe(started.elapsed().as_secs_f64());
    }

    /// The text exposition, with the state gauges read now.
    async fn render(&self, jobs: &Jobs, store: &dyn Store) -> Result<String, String> {
        self.jobs_running.set(jobs.running() as i64);
        self.jobs_waiting.set(jobs.waiting() as i64);
        let refused = jobs.refused();
        self.jobs_refused
            .inc_by(refused.saturating_sub(self.jobs_refused.get()));
        // A store that cannot say its size keeps the last value; the error
        // is counted by the metered store.
        if let Ok(bytes) = store.size_bytes().await {
            self.database_bytes
                .set(i64::try_from(bytes).unwrap_or(i64::MAX));
        }
        let mut text = Vec::new();
        TextEncoder::new()
            .encode(&self.registry.gather(), &mut text)
            .map_err(|e| e.to_string())?;
        String::from_utf8(text).map_err(|e| e.to_string())
    }
}

/// Counts and times every request but those the web pages make through the
/// router (they are counted as the page request that made them).
pub async fn track(State(metrics): State<Arc<Metrics>>, request: Request, next: Next) -> Response {
    if request.extensions().get::<Internal>().is_some() {
        return next.run(request).await;
    }
    let route = request
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_string(), |p| p.as_str().to_string());
    let method = request.method().as_str().to_string();
    let started = Instant::now();
    let response = next.run(request).await;
    metrics
        .latency
        .with_label_values(&[route.as_str(), method.as_str()])
        .observe(started.elapsed().as_secs_f64());
    metrics
        .requests
        .with_label_values(&[route.as_str(), method.as_str(), response.status().as_str()])
        .inc();
    response
}

/// Media type of the Prometheus text format.
pub const PROMETHEUS_TEXT: &str = "text/plain; version=0.0.4; charset=utf-8";

/// `GET /metrics`.
pub async fn get_metrics(State(state): State<AppState>) -> Response {
    metrics_response(&state).await
}

pub(crate) async fn metrics_response(state: &AppState) -> Response {
    match state
        .metrics
        .render(&state.jobs, state.store.as_ref())
        .await
    {
        Ok(text) => (
            [(
                header::CONTENT_TYPE,
                HeaderValue::from_static(PROMETHEUS_TEXT),
            )],
            text,
        )
            .into_response(),
        Err(e) => super::ApiError::internal(format!("writing metrics: {e}")).into_response(),
    }
}

/// `/metrics` alone, without authentication, for `--metrics-addr` (a
/// loopback address of its own that a local Prometheus scrapes).
pub fn metrics_only_router(state: AppState) -> axum::Router {
    axum::Router::new()
        .route("/metrics", axum::routing::get(get_metrics))
        .with_state(state)
}

/// A [`Store`] that counts the errors of the one it wraps.
pub struct MeteredStore {
    inner: Arc<dyn Store>,
    errors: IntCounterVec,
}

impl MeteredStore {
    pub fn new(inner: Arc<dyn Store>, metrics: &Metrics) -> MeteredStore {
        MeteredStore {
            inner,
            errors: metrics.store_errors.clone(),
        }
    }

    fn observe<'a, T: Send + 'a>(
        &'a self,
        operation: &'static str,
        future: StoreFuture<'a, T>,
    ) -> StoreFuture<'a, T> {
        Box::pin(async move {
            let result = future.await;
            if let Err(error) = &result {
                let kind = match error {
                    // The caller's mistakes, not the store's.
                    StoreError::NotFound { .. } | StoreError::InUse { .. } => None,
                    StoreError::Database(_) => Some("database"),
                    StoreError::SchemaTooNew { .. } => Some("schema"),
                    StoreError::Corrupt { .. } => Some("corrupt"),
                    StoreError::Full(_) => Some("full"),
                    StoreError::Unavailable(_) => Some("unavailable"),
                    StoreError::Worker(_) => Some("worker"),
                };
                if let Some(kind) = kind {
                    self.errors.with_label_values(&[operation, kind]).inc();
                }
            }
            result
        })
    }
}

impl Store for MeteredStore {
    fn check_writable(&self) -> StoreFuture<'_, ()> {
        self.observe("check_writable", self.inner.check_writable())
    }
    fn recording_exists(&self, id: String) -> StoreFuture<'_, bool> {
        self.observe("recording_exists", self.inner.recording_exists(id))
    }
    fn insert_recording(&self, new: NewRecording) -> StoreFuture<'_, RecordingMeta> {
        self.observe("insert_recording", self.inner.insert_recording(new))
    }
    fn get_recording(&self, id: String) -> StoreFuture<'_, StoredRecording> {
        self.observe("get_recording", self.inner.get_recording(id))
    }
    fn list_recordings(&self, query: RecordingQuery) -> StoreFuture<'_, Page<RecordingMeta>> {
        self.observe("list_recordings", self.inner.list_recordings(query))
    }
    fn delete_recording(&self, id: String) -> StoreFuture<'_, ()> {
        self.observe("delete_recording", self.inner.delete_recording(id))
    }
    fn insert_group(&self, new: NewGroup) -> StoreFuture<'_, StoredGroup> {
        self.observe("insert_group", self.inner.insert_group(new))
    }
    fn get_group(&self, id: String) -> StoreFuture<'_, StoredGroup> {
        self.observe("get_group", self.inner.get_group(id))
    }
    fn delete_group(&self, id: String) -> StoreFuture<'_, ()> {
        self.observe("delete_group", self.inner.delete_group(id))
    }
    fn insert_fit(&self, new: NewFit) -> StoreFuture<'_, StoredFit> {
        self.observe("insert_fit", self.inner.insert_fit(new))
    }
    fn get_fit(&self, id: String) -> StoreFuture<'_, StoredFit> {
        self.observe("get_fit", self.inner.get_fit(id))
    }
    fn list_fits(&self, target: FitTarget) -> StoreFuture<'_, Vec<StoredFit>> {
        self.observe("list_fits", self.inner.list_fits(target))
    }
    fn insert_joint_fit(&self, new: NewJointFit) -> StoreFuture<'_, StoredJointFit> {
        self.observe("insert_joint_fit", self.inner.insert_joint_fit(new))
    }
    fn get_joint_fit(&self, id: String) -> StoreFuture<'_, StoredJointFit> {
        self.observe("get_joint_fit", self.inner.get_joint_fit(id))
    }
    fn insert_frf(&self, new: NewFrf) -> StoreFuture<'_, FrfMeta> {
        self.observe("insert_frf", self.inner.insert_frf(new))
    }
    fn get_frf(&self, id: String) -> StoreFuture<'_, StoredFrf> {
        self.observe("get_frf", self.inner.get_frf(id))
    }
    fn delete_frf(&self, id: String) -> StoreFuture<'_, ()> {
        self.observe("delete_frf", self.inner.delete_frf(id))
    }
    fn insert_token(&self, new: NewToken) -> StoreFuture<'_, StoredToken> {
        self.observe("insert_token", self.inner.insert_token(new))
    }
    fn get_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        self.observe("get_token", self.inner.get_token(id))
    }
    fn list_tokens(&self) -> StoreFuture<'_, Vec<StoredToken>> {
        self.observe("list_tokens", self.inner.list_tokens())
    }
    fn revoke_token(&self, id: String) -> StoreFuture<'_, StoredToken> {
        self.observe("revoke_token", self.inner.revoke_token(id))
    }
    fn size_bytes(&self) -> StoreFuture<'_, u64> {
        self.observe("size_bytes", self.inner.size_bytes())
    }
}
