//! moorfarm, the application: what the `coordinator` and `worker` binaries run.
//!
//! The libraries do the work — `sim` the physics, `train` the network, `coordinator`
//! the server, `worker` the lease–simulate–upload loop, `proto` the contract between
//! them. This package owns what only a whole program needs:
//!
//! - [`cli`]: the two command lines (`coordinator serve | run | export`, `worker`) and
//!   the hidden subcommands the pipeline and the server start as child processes
//!   (`coordinator worker`, `coordinator train-run`);
//! - [`pipeline`]: `coordinator run`, the whole study on one machine — a server in
//!   this process, local worker processes, campaign, training, cross-validation, LHS
//!   test and report, resumable;
//! - [`export`]: `coordinator export`, a campaign's dataset for numpy or pandas;
//! - [`runtime`]: logging set-up and the shutdown signals, once for every binary.

pub mod cli;
pub mod export;
pub(crate) mod pipeline;
pub(crate) mod runtime;
