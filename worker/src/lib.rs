//! moorfarm's worker: joins a coordinator over HTTP, leases cases, simulates them with
//! `sim` on a blocking thread pool, heartbeats while it simulates, uploads the traces.
//!
//! Robustness rules:
//! - a finished trace is written to `cache-dir/pending/` before it is uploaded and
//!   deleted only once the coordinator has accepted it (or refused it for good: stale
//!   lease); uploads retry with exponential backoff while the coordinator is
//!   unreachable, and pending traces of an earlier run are retried at start;
//! - a lost lease (heartbeat 409) is not an error: the case belongs to someone else now;
//! - the shutdown future (SIGTERM/SIGINT in the binary) stops leasing, releases the leases in flight and exits;
//! - `--exit-when-idle` exits once the coordinator has no unfinished case left (a
//!   Kubernetes Job or a Slurm array task).
//!
//! # Layout
//! - [`args`]: flags and environment variables (the binary is the application's,
//!   `moorfarm::cli`).
//! - [`client`]: the coordinator's API with retries.
//! - [`models`]: hydrodynamic databases and case models per campaign, cached.
//! - [`run`]: the lease–simulate–upload loop.

pub mod args;
pub mod client;
pub(crate) mod models;
pub mod run;
