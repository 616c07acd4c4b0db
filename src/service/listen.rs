//! The HTTP listener: accepts connections up to a cap, gives each a header-read timeout, and
//! on shutdown stops accepting and lets open requests finish for a grace period.
//!
//! The cap keeps a flood of slow clients (2,000 half-sent requests) from holding as many
//! file descriptors: past it, connections wait in the kernel's backlog, not in the process.
//! The header timeout closes a connection that has not sent a whole request head in time,
//! idle keep-alive connections included, so the cap cannot be held for long either.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;

/// How long open requests (an event stream, say) may go on after shutdown began.
const GRACE: Duration = Duration::from_secs(3);
/// Pause after a failed accept (out of file descriptors, say), so it is not retried in a spin.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(100);

/// The connection limits of the listener.
#[derive(Clone, Copy, Debug)]
pub struct ConnectionLimits {
    /// Most connections open at once; more wait to be accepted. Default 256.
    pub max_connections: usize,
    /// Longest a connection may take to send a request head, waiting for its next request on
    /// a kept-alive connection included. Default 10 s.
    pub header_timeout: Duration,
}

impl Default for ConnectionLimits {
    fn default() -> ConnectionLimits {
        ConnectionLimits { max_connections: 256, header_timeout: Duration::from_secs(10) }
    }
}

/// Serves `app` on `listener` until `shutdown` resolves, then waits up to [`GRACE`] for the
/// open connections.
pub async fn run(
    listener: TcpListener,
    app: Router,
    limits: ConnectionLimits,
    shutdown: impl Future<Output = ()>,
) -> std::io::Result<()> {
    let permits = Arc::new(Semaphore::new(limits.max_connections.max(1)));
    let graceful = GracefulShutdown::new();
    let mut builder = auto::Builder::new(TokioExecutor::new());
    builder.http1().timer(TokioTimer::new()).header_read_timeout(limits.header_timeout);
    let builder = builder.http1_only();
    let service = TowerToHyperService::new(app);
    tokio::pin!(shutdown);
    loop {
        let permit = tokio::select! {
            permit = permits.clone().acquire_owned() => permit.expect("the semaphore is never closed"),
            () = &mut shutdown => break,
        };
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) => {
                    tracing::warn!("accepting a connection: {e}");
                    tokio::time::sleep(ACCEPT_BACKOFF).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let connection = builder.serve_connection_with_upgrades(TokioIo::new(stream), service.clone());
        let connection = graceful.watch(connection.into_owned());
        tokio::spawn(async move {
            if let Err(e) = connection.await {
                tracing::debug!("connection: {e}");
            }
            drop(permit);
        });
    }
    drop(listener);
    if tokio::time::timeout(GRACE, graceful.shutdown()).await.is_err() {
        tracing::info!("open connections dropped after the {GRACE:?} grace period");
    }
    Ok(())
}
