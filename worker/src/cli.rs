//! `worker --join URL [--token T] [--jobs N] [--exit-when-idle] [--cache-dir DIR]`.

use std::path::PathBuf;

use clap::Parser;

/// Command line of the worker.
#[derive(Debug, Clone, Parser)]
#[command(
    name = "worker",
    version,
    about = "moorfarm worker: simulates cases leased from a coordinator"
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

/// Entry point of the `worker` binary.
///
/// # Errors
/// Registration fails for good, or the cache folder cannot be made.
pub fn main() -> anyhow::Result<()> {
    run(Args::parse())
}

/// Runs a worker with parsed `args` (also `coordinator worker`, which `coordinator run`
/// starts as its local workers).
///
/// # Errors
/// Registration fails for good, or the cache folder cannot be made.
pub fn run(args: Args) -> anyhow::Result<()> {
    init_tracing(args.log_json);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(crate::run::run(args))
}

fn init_tracing(json: bool) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    if json {
        builder.json().init();
    } else {
        builder.init();
    }
}
