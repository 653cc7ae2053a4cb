//! The worker's flags: `worker --join URL [--token T] [--jobs N] [--exit-when-idle]
//! [--cache-dir DIR]`, each also read from an environment variable where it says so.

use std::path::PathBuf;

use clap::Parser;

/// Command line of the worker.
#[derive(Debug, Clone, Parser)]
#[command(
    name = "worker",
    version,
    about = "moorfarm worker: simulates cases leased from a coordinator",
    after_help = "Examples (the worker token from the coordinator, by environment):\n  MOORFARM_WORKER_TOKEN=… worker --join http://127.0.0.1:8080\n  MOORFARM_WORKER_TOKEN=… worker --join http://coordinator:8080 --jobs 8 --exit-when-idle"
)]
pub struct Args {
    /// Coordinator URL, e.g. http://127.0.0.1:8080.
    #[arg(long, env = "MOORFARM_JOIN")]
    pub join: String,
    /// Worker (or admin) bearer token printed by the coordinator at its first start.
    #[arg(long, env = "MOORFARM_WORKER_TOKEN", hide_env_values = true)]
    pub token: String,
    /// Concurrent cases (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Exit when the coordinator has no unfinished case left.
    #[arg(long)]
    pub exit_when_idle: bool,
    /// Hydrodynamic databases and not-yet-accepted traces are kept here.
    #[arg(long, env = "MOORFARM_CACHE_DIR", default_value = ".moorfarm-worker")]
    pub cache_dir: PathBuf,
    /// Name shown by the coordinator (default: host name and process id).
    #[arg(long)]
    pub name: Option<String>,
    /// Log as JSON lines.
    #[arg(long)]
    pub log_json: bool,
}
