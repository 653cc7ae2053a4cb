//! The flags of `coordinator serve`: `[--db moorfarm.db] [--listen 127.0.0.1:8080]
//! [--data-dir DIR] …`; every flag also reads an environment variable (`MOORFARM_DB`,
//! …). The binary's whole command line is the application's (`moorfarm::cli`).

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use crate::config::{
    Config, DEFAULT_BODY_TIMEOUT, DEFAULT_HEADER_TIMEOUT, DEFAULT_MAX_ATTEMPTS,
    DEFAULT_MAX_CONNECTIONS,
};

/// Flags of `coordinator serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// SQLite database file (created if missing).
    #[arg(long, env = "MOORFARM_DB", default_value = "moorfarm.db")]
    db: PathBuf,
    /// Listen address; loopback unless told otherwise.
    #[arg(long, env = "MOORFARM_LISTEN", default_value = "127.0.0.1:8080")]
    listen: SocketAddr,
    /// Traces and hydrodynamic caches (default: `moorfarm-data` beside the database).
    #[arg(long, env = "MOORFARM_DATA_DIR")]
    data_dir: Option<PathBuf>,
    /// Worker bearer token (default: generated at first start and printed once).
    #[arg(long, env = "MOORFARM_WORKER_TOKEN", hide_env_values = true)]
    worker_token: Option<String>,
    /// Admin bearer token (default: generated at first start and printed once).
    #[arg(long, env = "MOORFARM_ADMIN_TOKEN", hide_env_values = true)]
    admin_token: Option<String>,
    /// Lease time-to-live [s].
    #[arg(long, env = "MOORFARM_LEASE_TTL_S", default_value_t = 30)]
    lease_ttl_s: u64,
    /// Leases per case before it is failed.
    #[arg(long, env = "MOORFARM_MAX_ATTEMPTS", default_value_t = DEFAULT_MAX_ATTEMPTS)]
    max_attempts: u32,
    /// Seconds a client may take to send a request's headers, and an idle
    /// keep-alive connection is kept.
    #[arg(long, env = "MOORFARM_HEADER_TIMEOUT_S", default_value_t = DEFAULT_HEADER_TIMEOUT.as_secs(), value_parser = clap::value_parser!(u64).range(1..=3600))]
    header_timeout_s: u64,
    /// Seconds reading one request body may take.
    #[arg(long, env = "MOORFARM_BODY_TIMEOUT_S", default_value_t = DEFAULT_BODY_TIMEOUT.as_secs(), value_parser = clap::value_parser!(u64).range(1..=3600))]
    body_timeout_s: u64,
    /// Most connections served at once (also capped below the process's
    /// file-descriptor limit).
    #[arg(long, env = "MOORFARM_MAX_CONNECTIONS", default_value_t = DEFAULT_MAX_CONNECTIONS, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1_000_000))]
    max_connections: usize,
    /// Folder of hull meshes and WAMIT files that campaigns may name (by paths
    /// relative to it); without it, campaigns use the built-in hull only.
    #[arg(long, env = "MOORFARM_MODEL_DIR")]
    model_dir: Option<PathBuf>,
    /// Make the given tokens this database's tokens, replacing those it was first
    /// opened with.
    #[arg(long)]
    replace_tokens: bool,
}

impl ServeArgs {
    /// The server's configuration from these flags (the model folder canonicalised;
    /// no training process: the binary that can train sets it).
    ///
    /// # Errors
    /// A flag out of range, or a model folder that is not one.
    pub fn config(&self) -> anyhow::Result<Config> {
        anyhow::ensure!(self.lease_ttl_s >= 1, "--lease-ttl-s must be at least 1");
        anyhow::ensure!(self.max_attempts >= 1, "--max-attempts must be at least 1");
        let mut c = Config::new(self.db.clone());
        if let Some(d) = &self.data_dir {
            c.data_dir.clone_from(d);
        }
        c.listen = self.listen;
        c.worker_token.clone_from(&self.worker_token);
        c.admin_token.clone_from(&self.admin_token);
        c.lease_ttl = Duration::from_secs(self.lease_ttl_s);
        c.max_attempts = self.max_attempts;
        c.header_timeout = Duration::from_secs(self.header_timeout_s);
        c.body_timeout = Duration::from_secs(self.body_timeout_s);
        c.max_connections = self.max_connections;
        c.replace_tokens = self.replace_tokens;
        if let Some(dir) = &self.model_dir {
            let canonical = dir
                .canonicalize()
                .map_err(|e| anyhow::anyhow!("--model-dir {}: {e}", dir.display()))?;
            anyhow::ensure!(
                canonical.is_dir(),
                "--model-dir {} is not a folder",
                dir.display()
            );
            c.model_dir = Some(canonical);
        }
        Ok(c)
    }
}
