//! moorfarm's coordinator: the farm's single source of truth, and only the server.
//!
//! It persists campaigns and their cases in SQLite (WAL mode, schema in
//! `migrations/`), solves each campaign's hydrodynamic database once, and hands cases
//! out over HTTP to any number of workers under leases:
//!
//! ```text
//! queued ──lease──► leased ──upload (valid token, trace validated)──► done
//!   ▲                 │ expiry / failure report (attempt counted)
//!   └─────────────────┘ … until max attempts ──► failed (all reasons kept)
//! ```
//!
//! A lease is a random token with an expiry that heartbeats extend. Every state change
//! is one SQL statement or transaction on a single writer connection, so a claim is
//! atomic and a killed worker, a dropped network or a restarted coordinator loses
//! nothing: an expired lease simply returns its case to the queue. Uploads are
//! idempotent: the token that won a case keeps it, the same bytes again are
//! acknowledged, anything from a stale lease is refused with 409.
//!
//! Traces are stored as files (the packed form of `proto::packed` as workers upload
//! it, ≈ 1.8× smaller, or the plain binary layout of `proto::trace`) under the data
//! directory, one per accepted case, with shape and checksum in the database: 1,100
//! full-size traces are 0.7 GB, which would make every SQLite checkpoint and backup
//! carry them; as files they are written in parallel outside the single writer, and the
//! database stays small. Every upload attempt writes a file of its own (named by its
//! case and a random attempt id), synced with its folder before the commit that makes
//! it the case's trace; an attempt that loses (a concurrent or retried upload of the
//! same lease, a stale lease) deletes only its own file, never the accepted one. A
//! crash leaves at most an unreferenced file, which the next start deletes after
//! checking every stored trace against its row (`store::TraceAudit`).
//!
//! This crate owns the server: API, store, dashboard, hydrodynamic solves, training
//! runs and the report it serves. The programs around it — the binaries' command
//! lines, the one-command pipeline `coordinator run`, the dataset export — are the
//! application package's (`moorfarm`), which depends on this crate, never the other
//! way round.
//!
//! # Layout
//! - [`cli`]: `coordinator serve` flags and environment variables.
//! - [`config`]: the resolved configuration.
//! - [`store`]: the SQLite store — campaigns, cases, leases, traces, workers, tokens.
//! - [`hydro`]: the per-campaign hydrodynamic database (solved off the async runtime).
//! - [`api`]: the axum router: auth, errors, endpoints, metrics, OpenAPI.
//! - [`metrics`]: counters and latency histograms in Prometheus text format.
//! - [`redact`]: server paths taken out of the errors clients read.
//! - [`trace_file`]: reading a stored trace, packed or plain.
//! - [`training`]: CNN training runs off the request path, and served models.
//! - [`report`]: a training run's report (Markdown and self-contained HTML), also
//!   served by the dashboard.
//! - [`dashboard`]: the server-rendered pages.
//! - [`server`]: start-up, background tasks and graceful shutdown.
//! - [`listener`]: the accept loop: header/idle timeouts, connection cap, shutdown
//!   deadline.

pub(crate) mod api;
pub mod cli;
pub mod config;
pub(crate) mod dashboard;
pub(crate) mod hydro;
pub(crate) mod listener;
pub(crate) mod metrics;
pub(crate) mod redact;
pub mod report;
pub mod server;
pub mod store;
pub(crate) mod trace_file;
pub mod training;

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX))
}
