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
/// Largest trace upload [bytes] (also the largest prediction input): a campaign whose
/// traces would not fit is refused at creation (`SimSettings::validate`).
pub const TRACE_BODY_LIMIT_BYTES: usize = proto::settings::MAX_TRACE_BYTES;
/// Default for how long a connection may take to send a request's headers, and how
/// long an idle keep-alive connection is kept (hyper starts the same timer when a
/// connection goes idle). Workers keep idle connections for less (see
/// `worker::client`), so they never reuse one the server is closing.
pub const DEFAULT_HEADER_TIMEOUT: Duration = Duration::from_secs(20);
/// Default for how long reading one request body may take: a 16 MiB trace at
/// 1 MB/s, with room to spare.
pub const DEFAULT_BODY_TIMEOUT: Duration = Duration::from_secs(60);
/// How long a stopping server waits for requests in progress before it closes every
/// connection, stalled or not.
pub const SHUTDOWN_DEADLINE: Duration = Duration::from_secs(10);
/// Default cap on concurrent connections (lowered to fit the file-descriptor limit:
/// see `server::connection_cap`).
pub const DEFAULT_MAX_CONNECTIONS: usize = 1024;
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
    /// Time allowed for a request's headers, and for an idle keep-alive connection.
    pub header_timeout: Duration,
    /// Time allowed for reading one request body.
    pub body_timeout: Duration,
    /// Most connections served at once (further ones wait in the listen backlog).
    pub max_connections: usize,
    /// The folder whose files (hull meshes, WAMIT output) campaigns may name; `None`:
    /// campaigns can use the built-in hull only (a spec that arrives over HTTP never
    /// names an arbitrary server file).
    pub model_dir: Option<PathBuf>,
    /// Make the configured tokens this database's tokens, replacing the stored ones
    /// (otherwise a configured token that differs from the stored one is an error).
    pub replace_tokens: bool,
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
            header_timeout: DEFAULT_HEADER_TIMEOUT,
            body_timeout: DEFAULT_BODY_TIMEOUT,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            model_dir: None,
            replace_tokens: false,
        }
    }
}
