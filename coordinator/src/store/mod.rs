//! The SQLite store: campaigns, cases, leases, traces, workers, training runs and
//! settings, one file per resource.
//!
//! Two pools on one WAL database: a single-connection writer (every state change goes
//! through it, so claims and uploads are serialised without busy-waiting) and a reader
//! pool for listings and lookups. Each state change is one statement or one
//! transaction; the lease claim is a single `UPDATE … RETURNING` on the oldest queued
//! case.
//!
//! Rows are read into named structs (`sqlx::FromRow`) and converted to the domain
//! types of `proto` in one place per resource; a row that does not convert is
//! [`StoreError::Corrupt`]. Storage errors are the only errors here: whether a lease
//! is still live is an answer (`Option`/`bool`), and the API decides what it means
//! for the protocol.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::{Arc, RwLock};
use std::time::Duration;

use proto::CaseKind;
use proto::api::CaseStatus;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use thiserror::Error;

mod audit;
mod campaigns;
mod cases;
mod hydro;
mod leases;
mod settings;
mod traces;
mod training;
mod workers;

pub use audit::TraceAudit;
pub use campaigns::CampaignMeta;
pub use cases::CaseFilter;
pub use leases::LeaseHolder;
pub use traces::{StoredTrace, TraceRecord};

/// How long a statement waits for a lock held by another process [s].
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);
/// Reader connections.
const READERS: u32 = 8;

/// Store errors.
#[derive(Debug, Error)]
pub enum StoreError {
    /// SQL failure.
    #[error("database: {0}")]
    Sql(#[from] sqlx::Error),
    /// Migration failure.
    #[error("migration: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// File system failure.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Stored data that does not parse (a bug or a foreign database).
    #[error("corrupt row: {0}")]
    Corrupt(String),
}

/// The store.
#[derive(Debug, Clone)]
pub struct Store {
    write: SqlitePool,
    read: SqlitePool,
    maintenance: SqlitePool,
    data_dir: PathBuf,
    campaigns: Arc<RwLock<HashMap<i64, Arc<CampaignMeta>>>>,
}

impl Store {
    /// Opens (creating if needed) the database at `db`, applies the migrations and
    /// prepares `data_dir`.
    ///
    /// # Errors
    /// The database cannot be opened or migrated, or the folder cannot be made.
    pub async fn open(db: &Path, data_dir: &Path) -> Result<Self, StoreError> {
        std::fs::create_dir_all(data_dir.join("traces")).map_err(|source| StoreError::Io {
            path: data_dir.to_owned(),
            source,
        })?;
        let url = format!("sqlite://{}", db.display());
        let options = SqliteConnectOptions::from_str(&url)?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            // FULL: a commit is on disk when it returns. With NORMAL (the WAL default)
            // a power loss can drop the last commits, and an accepted upload — which a
            // worker has then deleted — would be lost.
            .synchronous(SqliteSynchronous::Full)
            .busy_timeout(BUSY_TIMEOUT)
            .foreign_keys(true);
        // The writer never checkpoints inside a commit (a checkpoint fsyncs, stalling
        // every write behind it): a background task checkpoints passively instead.
        let write = SqlitePoolOptions::new()
            .max_connections(1)
            .connect_with(options.clone().pragma("wal_autocheckpoint", "0"))
            .await?;
        sqlx::migrate!("../migrations").run(&write).await?;
        let maintenance = SqlitePoolOptions::new()
            .max_connections(1)
            .connect_with(options.clone())
            .await?;
        let read = SqlitePoolOptions::new()
            .max_connections(READERS)
            .connect_with(options.read_only(true))
            .await?;
        Ok(Self {
            write,
            read,
            maintenance,
            data_dir: data_dir.to_owned(),
            campaigns: Arc::default(),
        })
    }

    /// The data directory.
    pub fn data_dir(&self) -> &Path {
        &self.data_dir
    }

    /// Copies committed WAL pages into the database without blocking writers (run
    /// periodically; the writer's own automatic checkpoints are off).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn checkpoint(&self) -> Result<(), StoreError> {
        sqlx::query("PRAGMA wal_checkpoint(PASSIVE)")
            .execute(&self.maintenance)
            .await?;
        Ok(())
    }

    /// Closes the pools (a final truncating checkpoint on the way).
    pub async fn close(&self) {
        let _ = sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)")
            .execute(&self.maintenance)
            .await;
        self.read.close().await;
        self.maintenance.close().await;
        self.write.close().await;
    }
}

/// The columns that say which case a row is: its campaign, design position and
/// stiffness reductions.
#[derive(sqlx::FromRow)]
struct CaseKeyRow {
    id: i64,
    campaign_id: i64,
    kind: String,
    idx: i64,
    r1: f64,
    r2: f64,
    r3: f64,
}

/// A stored case status.
fn status_of(s: &str) -> Result<CaseStatus, StoreError> {
    CaseStatus::parse(s).ok_or_else(|| StoreError::Corrupt(format!("status {s}")))
}

/// A stored design kind.
fn kind_of(s: &str) -> Result<CaseKind, StoreError> {
    match s {
        "grid" => Ok(CaseKind::Grid),
        "lhs" => Ok(CaseKind::Lhs),
        _ => Err(StoreError::Corrupt(format!("kind {s}"))),
    }
}

/// A stored case index (an `INTEGER` column).
fn index_of(i: i64) -> Result<u32, StoreError> {
    u32::try_from(i).map_err(|_| StoreError::Corrupt(format!("case index {i}")))
}

/// Unix ms `ttl` from now.
fn expiry_after(now_ms: i64, ttl: Duration) -> i64 {
    now_ms + i64::try_from(ttl.as_millis()).unwrap_or(i64::MAX / 2)
}

/// `n` random bytes as lowercase hex (tokens, ids).
pub fn random_hex(n: usize) -> String {
    use rand::RngCore;
    let mut bytes = vec![0u8; n];
    rand::rng().fill_bytes(&mut bytes);
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
