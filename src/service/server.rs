//! Connections: the accept loop of `swayid serve` on hyper's HTTP/1
//! server, with the limits that belong to a connection rather than to a
//! request. At most `--max-connections` are open at once (further clients
//! wait in the listen backlog); a connection that has sent part of a request
//! head for longer than `--header-timeout-s`, or sat idle between requests
//! for longer than `--idle-timeout-s`, is closed; so is one whose client went
//! away while its request was being answered (hyper does not read while it
//! waits for the handler, so the watchdog looks for the end of the stream),
//! which drops the request and so sets its heavy job's cancel flag. A client
//! that half-closes its side after sending a request counts as gone. On
//! shutdown the listener
//! closes, idle connections close, requests in flight get until
//! `--shutdown-timeout-s` to finish, and then their heavy work is cancelled
//! and the server returns.

use super::jobs::Jobs;
use super::ServiceConfig;
use axum::body::Body;
use axum::Router;
use hyper::body::Incoming;
use hyper_util::rt::TokioIo;
use hyper_util::server::graceful::GracefulShutdown;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::Semaphore;
use tower::ServiceExt;

/// "No head is being received" in [`Activity::head_since_ms`].
const NO_HEAD: u64 = u64::MAX;

/// What a connection's watchdog needs to know: when bytes last moved, since
/// when a request head has been arriving, and how many requests are being
/// answered. Times are milliseconds since the connection opened.
struct Activity {
    opened: Instant,
    last_io_ms: AtomicU64,
    head_since_ms: AtomicU64,
    in_flight: AtomicUsize,
}

impl Activity {
    fn new() -> Activity {
        Activity {
            opened: Instant::now(),
            last_io_ms: AtomicU64::new(0),
            head_since_ms: AtomicU64::new(NO_HEAD),
            in_flight: AtomicUsize::new(0),
        }
    }

    fn now_ms(&self) -> u64 {
        u64::try_from(self.opened.elapsed().as_millis()).unwrap_or(u64::MAX - 1)
    }

    fn bytes_read(&self) {
        let now = self.now_ms();
        self.last_io_ms.store(now, Ordering::Relaxed);
        if self.in_flight.load(Ordering::Relaxed) == 0 {
            // The first bytes of a new request head start its clock.
            let _ = self.head_since_ms.compare_exchange(
                NO_HEAD,
                now,
                Ordering::Relaxed,
                Ordering::Relaxed,
            );
        }
    }

    fn bytes_written(&self) {
        self.last_io_ms.store(self.now_ms(), Ordering::Relaxed);
    }

    fn request_started(self: &Arc<Self>) -> InFlight {
        self.in_flight.fetch_add(1, Ordering::Relaxed);
        self.head_since_ms.store(NO_HEAD, Ordering::Relaxed);
        InFlight(Arc::clone(self))
    }

    /// Resolves when the connection has broken the header or idle timeout,
    /// or its client has gone while a request is being answered.
    async fn expired(&self, stream: &TcpStream, header_timeout: Duration, idle_timeout: Duration) {
        let tick = (header_timeout.min(idle_timeout) / 4)
            .clamp(Duration::from_millis(10), Duration::from_secs(1));
        let header_ms = u64::try_from(header_timeout.as_millis()).unwrap_or(u64::MAX);
        let idle_ms = u64::try_from(idle_timeout.as_millis()).unwrap_or(u64::MAX);
        loop {
            tokio::time::sleep(tick).await;
            if self.in_flight.load(Ordering::Relaxed) > 0 {
                let mut byte = [0u8; 1];
                let peeked =
                    tokio::time::timeout(Duration::from_millis(1), stream.peek(&mut byte)).await;
                if matches!(peeked, Ok(Ok(0)) | Ok(Err(_))) {
                    tracing::debug!("client went away while its request was being answered");
                    return;
                }
                continue;
            }
            let now = self.now_ms();
            let head_since = self.head_since_ms.load(Ordering::Relaxed);
            if head_since != NO_HEAD {
                if now.saturating_sub(head_since) > header_ms {
                    tracing::debug!("closing a connection: request head not complete in time");
                    return;
                }
            } else if now.saturating_sub(self.last_io_ms.load(Ordering::Relaxed)) > idle_ms {
                tracing::debug!("closing an idle connection");
                return;
            }
        }
    }
}

/// One request being answered on a connection.
struct InFlight(Arc<Activity>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.bytes_written();
        self.0.in_flight.fetch_sub(1, Ordering::Relaxed);
    }
}

/// A TCP stream that reports its traffic to [`Activity`]. The stream is
/// shared with the connection's watchdog, which peeks at it.
struct Tracked {
    stream: Arc<TcpStream>,
    activity: Arc<Activity>,
}

impl AsyncRead for Tracked {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        loop {
            std::task::ready!(self.stream.poll_read_ready(cx))?;
            // Into the unfilled part as it is: hyper hands over its read
            // buffer's spare capacity, often hundreds of kB, and zeroing it
            // first on every read cost more than the bytes read.
            match self.stream.try_read_buf(buf) {
                Ok(n) => {
                    if n > 0 {
                        self.activity.bytes_read();
                    }
                    return Poll::Ready(Ok(()));
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => continue,
                Err(e) => return Poll::Ready(Err(e)),
            }
        }
    }
}

impl AsyncWrite for Tracked {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        loop {
            std::task::ready!(self.stream.poll_write_ready(cx))?;
            match self.stream.try_write(buf) {
                Ok(n) => {
                    if n > 0 {
                        self.activity.bytes_written();
                    }
                    return Poll::Ready(Ok(n));
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => continue,
                Err(e) => return Poll::Ready(Err(e)),
            }
        }
    }

    fn poll_flush(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        // Writes go straight to the socket.
        Poll::Ready(Ok(()))
    }

    fn poll_shutdown(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        // The socket closes when the connection task drops it.
        Poll::Ready(Ok(()))
    }
}

/// Serves `app` on `listener` until `shutdown` resolves, then shuts down as
/// the module documentation says.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    config: ServiceConfig,
    jobs: Arc<Jobs>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let connections = Arc::new(Semaphore::new(config.max_connections.max(1)));
    let graceful = GracefulShutdown::new();
    tokio::pin!(shutdown);
    loop {
        let permit = tokio::select! {
            permit = Arc::clone(&connections).acquire_owned() => match permit {
                Ok(permit) => permit,
                Err(_) => break, // never closed; ends the loop if it were
            },
            () = &mut shutdown => break,
        };
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) => {
                    // Out of file descriptors or a connection reset before
                    // it was accepted: wait a little instead of spinning.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let _ = stream.set_nodelay(true);
        serve_connection(stream, app.clone(), config, &graceful, permit);
    }
    drop(listener);
    tokio::select! {
        () = graceful.shutdown() => {}
        () = tokio::time::sleep(config.shutdown_timeout) => {
            tracing::warn!(
                jobs = jobs.in_flight(),
                "shutdown timeout reached; cancelling the heavy work still in flight"
            );
        }
    }
    jobs.cancel_all();
    Ok(())
}

fn serve_connection(
    stream: TcpStream,
    app: Router,
    config: ServiceConfig,
    graceful: &GracefulShutdown,
    permit: tokio::sync::OwnedSemaphorePermit,
) {
    let activity = Arc::new(Activity::new());
    let stream = Arc::new(stream);
    let io = TokioIo::new(Tracked {
        stream: Arc::clone(&stream),
        activity: Arc::clone(&activity),
    });
    let service = {
        let activity = Arc::clone(&activity);
        hyper::service::service_fn(move |request: hyper::Request<Incoming>| {
            let in_flight = activity.request_started();
            let app = app.clone();
            async move {
                let response = app.oneshot(request.map(Body::new)).await;
                drop(in_flight);
                response
            }
        })
    };
    let connection = hyper::server::conn::http1::Builder::new()
        .keep_alive(true)
        .serve_connection(io, service);
    let connection = graceful.watch(connection);
    tokio::spawn(async move {
        let _permit = permit;
        tokio::select! {
            result = connection => {
                if let Err(e) = result {
                    tracing::debug!(error = %e, "connection ended with an error");
                }
            }
            () = activity.expired(&stream, config.header_timeout, config.idle_timeout) => {}
        }
    });
}
