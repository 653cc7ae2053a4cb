//! Serving HTTP/1 connections with the limits a public endpoint needs.
//!
//! `axum::serve` sets no header-read timeout, no idle timeout and no connection cap: a
//! client that sends half a request header holds its connection (and blocks a graceful
//! shutdown) forever, and enough idle connections exhaust the process's file
//! descriptors, after which even `/healthz` goes unanswered. This accept loop drives
//! hyper directly:
//!
//! - **header timeout**: a connection must finish each request's headers within
//!   `Config::header_timeout` of connecting or of going idle after a response (hyper
//!   starts the same timer for an idle keep-alive connection), else it is closed;
//! - **connection cap**: at most [`connection_cap`] connections are served; further
//!   ones wait in the kernel's listen backlog (costing no descriptor) until one ends;
//! - **shutdown deadline**: on shutdown the listener closes, idle connections close at
//!   once, requests in progress get [`SHUTDOWN_DEADLINE`] to finish, then every
//!   remaining connection — stalled mid-header or mid-body — is dropped.
//!
//! - **body inactivity**: a request body that delivers nothing for
//!   `Config::body_timeout` fails (the large uploads also have a total deadline:
//!   `api::body`).

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tower_http::timeout::RequestBodyTimeout;

use crate::config::SHUTDOWN_DEADLINE;

/// Descriptors kept free of connections: the database (writer, maintenance and
/// reader connections with their WAL and shm files), trace files being read or
/// written, the training child's pipes, stdio.
pub const RESERVED_DESCRIPTORS: usize = 64;
/// Pause after a failed `accept` (e.g. out of descriptors) before the next one.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);

/// The soft limit on open files of this process, from `/proc/self/limits` (Linux);
/// `None` where it cannot be read or is unlimited.
fn open_file_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// How many connections to serve at once: `configured`, lowered so that connections
/// leave [`RESERVED_DESCRIPTORS`] of the open-file limit free (at least one).
pub fn connection_cap(configured: usize) -> usize {
    match open_file_limit() {
        Some(limit) => configured.min(limit.saturating_sub(RESERVED_DESCRIPTORS).max(1)),
        None => configured,
    }
}

/// Serves `app` on `listener` until `shutdown` completes, then drains as described in
/// the module documentation.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    header_timeout: Duration,
    body_timeout: Duration,
    max_connections: usize,
    shutdown: impl Future<Output = ()>,
) {
    let cap = connection_cap(max_connections);
    tracing::info!(
        max_connections = cap,
        header_timeout_s = header_timeout.as_secs_f64(),
        "serving"
    );
    let slots = Arc::new(Semaphore::new(cap));
    let graceful = GracefulShutdown::new();
    let mut connections = tokio::task::JoinSet::new();
    tokio::pin!(shutdown);
    loop {
        while connections.try_join_next().is_some() {}
        let slot = tokio::select! {
            slot = slots.clone().acquire_owned() => match slot {
                Ok(s) => s,
                Err(_) => break,
            },
            () = &mut shutdown => break,
        };
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _peer)) => stream,
                Err(e) => {
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(ACCEPT_BACKOFF).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let _ = stream.set_nodelay(true);
        let connection = hyper::server::conn::http1::Builder::new()
            .timer(TokioTimer::new())
            .header_read_timeout(header_timeout)
            .serve_connection(
                TokioIo::new(stream),
                TowerToHyperService::new(RequestBodyTimeout::new(app.clone(), body_timeout)),
            );
        let watched = graceful.watch(connection);
        connections.spawn(async move {
            if let Err(e) = watched.await {
                tracing::debug!(error = %e, "connection ended with an error");
            }
            drop(slot);
        });
    }
    drop(listener);
    let open = graceful.count();
    if tokio::time::timeout(SHUTDOWN_DEADLINE, graceful.shutdown())
        .await
        .is_err()
    {
        tracing::warn!(
            deadline_s = SHUTDOWN_DEADLINE.as_secs(),
            "connections still open at the shutdown deadline are closed"
        );
    } else {
        tracing::debug!(connections = open, "connections drained");
    }
    connections.shutdown().await;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_leaves_descriptors_free() {
        let limit = open_file_limit();
        let cap = connection_cap(1_000_000);
        match limit {
            Some(l) => assert_eq!(cap, l.saturating_sub(RESERVED_DESCRIPTORS).max(1)),
            None => assert_eq!(cap, 1_000_000),
        }
        assert_eq!(connection_cap(3), 3.min(cap));
    }
}
