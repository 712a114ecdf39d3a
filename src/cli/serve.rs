//! `swayid serve`: run the HTTP service on a SQLite database (or a shared
//! PostgreSQL one, for several instances) until SIGINT or SIGTERM, with the
//! limits and timeouts its flags set.

use anyhow::Context;
use clap::Args;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;
use swayid::service::auth::{allowed_host, AuthMode, Security};
use swayid::service::{self, AppState, ServiceConfig};
use swayid::store::postgres::{self, check_schema_name, is_postgres_url, redacted};
use swayid::store::{PgStore, SqliteStore, Store};

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on (port 0 picks a free port; the bound address is
    /// printed on stdout as `listening on ADDR`).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// SQLite database file; created with the current schema if missing,
    /// migrated if older. Or a PostgreSQL URL (`postgres://user@host:port/dbname`,
    /// libpq's parameters after `?`), for several instances on one database.
    #[arg(long, default_value = "./swayid.db")]
    pub db: PathBuf,
    /// PostgreSQL only: the schema to keep the tables in (created if
    /// missing; 1 to 63 of a-z, 0-9 and _) [default: the server's
    /// search_path, usually `public`].
    #[arg(long = "db-schema", value_name = "NAME", value_parser = schema_name)]
    pub db_schema: Option<String>,
    /// PostgreSQL only: connections this instance keeps open at most.
    #[arg(long = "db-pool-size", value_name = "N", default_value_t = postgres::DEFAULT_POOL_SIZE as u32, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub db_pool_size: u32,
    /// The SQLite write-ahead log is checkpointed and truncated once it is
    /// larger than this, in MiB; it stays below this plus one write.
    #[arg(long = "wal-limit-mib", value_name = "MIB", default_value_t = 32, value_parser = clap::value_parser!(u64).range(1..=65_536))]
    pub wal_limit_mib: u64,
    /// Largest accepted request body, in MiB (larger ones get 413).
    #[arg(long = "body-limit-mib", value_name = "MIB", default_value_t = 64)]
    pub body_limit_mib: usize,
    /// Seconds a client may take to send a request head (from its first
    /// byte); the connection is closed after that.
    #[arg(long = "header-timeout-s", value_name = "S", default_value = "10", value_parser = seconds)]
    pub header_timeout: Duration,
    /// Seconds a client may take to send a request body (after its head);
    /// 408 after that.
    #[arg(long = "body-timeout-s", value_name = "S", default_value = "60", value_parser = seconds)]
    pub body_timeout: Duration,
    /// Seconds a connection may sit idle between requests before it is
    /// closed.
    #[arg(long = "idle-timeout-s", value_name = "S", default_value = "60", value_parser = seconds)]
    pub idle_timeout: Duration,
    /// Time budget in seconds of one heavy job (parsing, FRF, fit,
    /// simulation, plot), from its admission; it is cancelled and the
    /// request answered 504 after that.
    #[arg(long = "job-timeout-s", value_name = "S", default_value = "30", value_parser = seconds)]
    pub job_timeout: Duration,
    /// Seconds requests in flight get to finish after SIGTERM or SIGINT;
    /// their heavy work is then cancelled and the server exits.
    #[arg(long = "shutdown-timeout-s", value_name = "S", default_value = "30", value_parser = seconds)]
    pub shutdown_timeout: Duration,
    /// Connections open at once; further clients wait until one closes.
    #[arg(long = "max-connections", value_name = "N", default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub max_connections: u32,
    /// Heavy jobs running at once [default: the number of CPU cores].
    #[arg(long = "workers", value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub workers: Option<u32>,
    /// Heavy jobs waiting for a worker; a heavy request beyond them gets
    /// 503 with Retry-After at once.
    #[arg(long = "max-queued-jobs", value_name = "N", default_value_t = 32, value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub max_queued_jobs: u32,
    /// Request bodies held in memory at once (each up to --body-limit-mib);
    /// further bodies wait for one, within --body-timeout-s, then 503.
    #[arg(long = "max-buffered-bodies", value_name = "N", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub max_buffered_bodies: u32,
    /// `tokens`: every /v1 request and /metrics need `Authorization: Bearer
    /// <token>` (read for GET, write for POST, admin for DELETE; tokens from
    /// `swayid token create`), and the web pages a login. `none`: anyone who
    /// reaches the address may read and delete everything.
    #[arg(long, value_enum, default_value = "none")]
    pub auth: AuthFlag,
    /// Allow listening on a non-loopback address with --auth none (only on
    /// a network where everyone who can reach it may delete every
    /// recording).
    #[arg(long = "insecure-no-auth")]
    pub insecure_no_auth: bool,
    /// A host name (or address) requests may carry in their Host header;
    /// repeat for several. Others get 421, which keeps pages on other sites
    /// out by DNS rebinding. Default: localhost and the --addr address.
    #[arg(long = "allowed-host", value_name = "HOST", value_parser = allowed_host_flag)]
    pub allowed_hosts: Vec<String>,
    /// An origin (`https://lab.example` or `http://host:port`) whose pages
    /// may call the API from a browser (CORS); repeat for several. Default:
    /// none, and no CORS headers are sent.
    #[arg(long = "cors-origin", value_name = "ORIGIN", value_parser = cors_origin)]
    pub cors_origins: Vec<axum::http::HeaderValue>,
    /// Also serve /metrics on this loopback address, without a token (for a
    /// Prometheus on the same machine).
    #[arg(long = "metrics-addr", value_name = "ADDR")]
    pub metrics_addr: Option<SocketAddr>,
}

/// `--auth`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AuthFlag {
    None,
    Tokens,
}

/// An `--allowed-host`: a host name or address, optionally with a port
/// (ignored), nothing else.
fn allowed_host_flag(text: &str) -> Result<String, String> {
    let host = allowed_host(text);
    if host.is_empty() || host.contains(['/', '?', '#', '@', ' ']) || !host.is_ascii() {
        return Err(format!(
            "{text:?} is not a host name; write a name or address such as swayid.lab.example or 10.0.0.5 (a port is ignored)"
        ));
    }
    Ok(host)
}

/// A CORS origin: scheme, host and optional port, nothing else.
fn cors_origin(text: &str) -> Result<axum::http::HeaderValue, String> {
    let rest = text
        .strip_prefix("https://")
        .or_else(|| text.strip_prefix("http://"));
    let valid = rest.is_some_and(|host| {
        !host.is_empty() && !host.contains(['/', '?', '#', '@', ' ']) && host.is_ascii()
    });
    if !valid {
        return Err(format!(
            "{text:?} is not an origin; write scheme://host[:port] with scheme http or https and no path, e.g. https://lab.example"
        ));
    }
    axum::http::HeaderValue::from_str(text).map_err(|e| format!("{text:?}: {e}"))
}

/// Why a non-loopback address needs tokens.
fn refuse_open_address(addr: SocketAddr) -> anyhow::Error {
    anyhow::anyhow!(
        "--addr {addr}: refusing to listen on a non-loopback address without --auth tokens: anyone who can reach it could read and delete every recording. Create tokens with `swayid token create --scope read|write|admin --db …` and start with --auth tokens, or give --insecure-no-auth if everyone on this network may do that"
    )
}

/// `--db-schema`: a name that needs no quoting in SQL.
fn schema_name(text: &str) -> Result<String, String> {
    check_schema_name(text).map(|()| text.to_string())
}

/// A duration flag in seconds: finite, above 0 and at most a day.
fn seconds(text: &str) -> Result<Duration, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number of seconds"))?;
    if value.is_finite() && value > 0.0 && value <= 86_400.0 {
        Ok(Duration::from_secs_f64(value))
    } else {
        Err(format!(
            "{text:?} is out of range; allowed: more than 0 and at most 86400 seconds"
        ))
    }
}

pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
    let auth = match args.auth {
        AuthFlag::None => AuthMode::Off,
        AuthFlag::Tokens => AuthMode::Tokens,
    };
    if auth == AuthMode::Off && !args.addr.ip().is_loopback() && !args.insecure_no_auth {
        return Err(refuse_open_address(args.addr));
    }
    if let Some(metrics_addr) = args.metrics_addr {
        if !metrics_addr.ip().is_loopback() {
            anyhow::bail!(
                "--metrics-addr {metrics_addr}: must be a loopback address (127.0.0.1 or [::1]): it serves /metrics without a token"
            );
        }
    }
    let security = Security {
        auth,
        allowed_hosts: args.allowed_hosts.clone(),
        cors_origins: args.cors_origins.clone(),
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let db = args.db.to_string_lossy().into_owned();
    let store: Arc<dyn Store> = if is_postgres_url(&db) {
        let store = runtime
            .block_on(PgStore::connect(
                &db,
                args.db_schema.as_deref(),
                args.db_pool_size as usize,
            ))
            .with_context(|| format!("connecting to PostgreSQL {}", redacted(&db)))?;
        Arc::new(store)
    } else {
        if args.db_schema.is_some() {
            anyhow::bail!(
                "--db-schema is for a PostgreSQL --db (postgres://…); {} is a SQLite file",
                args.db.display()
            );
        }
        let store = SqliteStore::open_with_wal_limit(&args.db, args.wal_limit_mib * 1024 * 1024)
            .with_context(|| format!("opening database {}", args.db.display()))?;
        Arc::new(store)
    };
    let body_limit_bytes = args
        .body_limit_mib
        .checked_mul(1024 * 1024)
        .context("--body-limit-mib is too large")?;
    let config = ServiceConfig {
        body_limit_bytes,
        header_timeout: args.header_timeout,
        body_timeout: args.body_timeout,
        idle_timeout: args.idle_timeout,
        job_timeout: args.job_timeout,
        shutdown_timeout: args.shutdown_timeout,
        max_connections: args.max_connections as usize,
        workers: args
            .workers
            .map_or_else(service::default_workers, |n| n as usize),
        max_queued_jobs: args.max_queued_jobs as usize,
        max_buffered_bodies: args.max_buffered_bodies as usize,
    };
    let state = AppState::new(store, config).with_security(security);
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(args.addr)
            .await
            .with_context(|| format!("binding {}", args.addr))?;
        let bound = listener.local_addr()?;
        if auth == AuthMode::Tokens {
            match state.store.list_tokens().await {
                Ok(tokens) if tokens.iter().all(|t| t.revoked_at.is_some()) => tracing::warn!(
                    "--auth tokens, but the database has no live token: create one with `swayid token create --scope admin --db {}`",
                    redacted(&db)
                ),
                Ok(_) => {}
                Err(e) => tracing::warn!(error = %e, "could not list the tokens"),
            }
        }
        tracing::info!(addr = %bound, db = %redacted(&db), auth = ?auth, "swayid serving");
        println!("listening on {bound}");
        if let Some(metrics_addr) = args.metrics_addr {
            let metrics_listener = tokio::net::TcpListener::bind(metrics_addr)
                .await
                .with_context(|| format!("binding --metrics-addr {metrics_addr}"))?;
            println!("metrics on {}", metrics_listener.local_addr()?);
            let router = service::metrics::metrics_only_router(state.clone());
            // Ends with the process; scrapes are short and read-only.
            tokio::spawn(async move {
                if let Err(e) = axum::serve(metrics_listener, router).await {
                    tracing::error!(error = %e, "the metrics listener failed");
                }
            });
        }

        service::serve(listener, state, service::shutdown_signal())
            .await
            .context("serving")
    })?;
    // Work that ignored its cancel flag must not keep the process alive:
    // the shutdown timeout has already passed for it.
    runtime.shutdown_timeout(Duration::from_secs(1));
    tracing::info!("stopped");
    Ok(ExitCode::SUCCESS)
}
