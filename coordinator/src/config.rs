//! The coordinator's resolved configuration.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// Default lease time-to-live: workers heartbeat every third of it.
pub const DEFAULT_LEASE_TTL: Duration = Duration::from_secs(30);
/// Default leases per case before it is failed.
pub const DEFAULT_MAX_ATTEMPTS: u32 = 3;
/// Largest JSON request body [bytes].
pub const JSON_BODY_LIMIT_BYTES: usize = 1 << 20;
/// Largest trace upload [bytes]: a 3 h record at 0.05 s is 7.8 MB.
pub const TRACE_BODY_LIMIT_BYTES: usize = 16 << 20;
/// Longest long-poll a lease request may ask for.
pub const MAX_LEASE_WAIT: Duration = Duration::from_secs(30);

/// Everything `coordinator serve` runs with.
#[derive(Debug, Clone)]
pub struct Config {
    /// SQLite database file.
    pub db: PathBuf,
    /// Listen address (loopback by default).
    pub listen: SocketAddr,
    /// Traces and the hydrodynamic cache live here.
    pub data_dir: PathBuf,
    /// Worker bearer token; generated at first start when absent.
    pub worker_token: Option<String>,
    /// Admin bearer token; generated at first start when absent.
    pub admin_token: Option<String>,
    /// Lease time-to-live.
    pub lease_ttl: Duration,
    /// Leases per case before it is failed.
    pub max_attempts: u32,
    /// The `coordinator` binary, to train each run in a process of its own
    /// (`coordinator train-run`; see `training::process`); `None` trains on a thread of
    /// this process (for a server embedded in another program).
    pub training_process: Option<PathBuf>,
}

impl Config {
    /// A configuration for `db` with defaults for the rest.
    pub fn new(db: PathBuf) -> Self {
        let data_dir = db
            .parent()
            .map(|p| p.join("moorfarm-data"))
            .unwrap_or_else(|| PathBuf::from("moorfarm-data"));
        Self {
            db,
            listen: SocketAddr::from(([127, 0, 0, 1], 8080)),
            data_dir,
            worker_token: None,
            admin_token: None,
            lease_ttl: DEFAULT_LEASE_TTL,
            max_attempts: DEFAULT_MAX_ATTEMPTS,
            training_process: None,
        }
    }
}
