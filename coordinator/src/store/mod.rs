//! The SQLite store: campaigns, cases, leases, traces, workers and tokens.
//!
//! Two pools on one WAL database: a single-connection writer (every state change goes
//! through it, so claims and uploads are serialised without busy-waiting) and a reader
//! pool for listings and lookups. Each state change is one statement or one
//! transaction; the lease claim is a single `UPDATE … RETURNING` on the oldest queued
//! case.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::{Arc, RwLock};
use std::time::Duration;

use proto::api::{
    CampaignInfo, CampaignSpec, CaseInfo, CasePage, CaseStatus, LeaseGrant, StatusCounts,
};
use proto::{Case, CaseKind, Reductions};
use sqlx::Row;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use thiserror::Error;

use crate::now_ms;

mod audit;
pub use audit::TraceAudit;

/// How long a statement waits for a lock held by another process [s].
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);
/// Reader connections.
const READERS: u32 = 8;
/// Window of the throughput estimate [ms].
const THROUGHPUT_WINDOW_MS: i64 = 300_000;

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

/// Why a lease operation was refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum LeaseError {
    /// The token is unknown, expired or was superseded.
    #[error("lease is not held (expired, released or superseded)")]
    Stale,
    /// The case already has a different accepted trace.
    #[error("case already has a different accepted trace")]
    Conflict,
}

/// A campaign's immutable facts, cached in memory for lease grants.
#[derive(Debug, Clone)]
pub struct CampaignMeta {
    /// The spec (model filled in).
    pub spec: CampaignSpec,
    /// The model JSON.
    pub model: serde_json::Value,
    /// Hash of its hydrodynamic database.
    pub hydro_hash: String,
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

/// What the lease lookup of an upload found.
#[derive(Debug, Clone)]
pub struct LeaseHolder {
    /// Case id.
    pub case_id: i64,
    /// Campaign id.
    pub campaign_id: i64,
    /// Status.
    pub status: CaseStatus,
    /// Expiry [Unix ms].
    pub expires_ms: Option<i64>,
}

/// A filter of the case listing.
#[derive(Debug, Clone, Default)]
pub struct CaseFilter {
    /// Only this campaign.
    pub campaign: Option<i64>,
    /// Only this status.
    pub status: Option<CaseStatus>,
    /// Only this kind.
    pub kind: Option<CaseKind>,
    /// Page size.
    pub limit: u32,
    /// Cases with id greater than this.
    pub after: Option<i64>,
}

/// A stored trace's location and checksum.
#[derive(Debug, Clone)]
pub struct StoredTrace {
    /// File.
    pub path: PathBuf,
    /// CRC-32.
    pub crc32: u32,
}

fn status_of(s: &str) -> Result<CaseStatus, StoreError> {
    CaseStatus::parse(s).ok_or_else(|| StoreError::Corrupt(format!("status {s}")))
}

fn kind_of(s: &str) -> Result<CaseKind, StoreError> {
    match s {
        "grid" => Ok(CaseKind::Grid),
        "lhs" => Ok(CaseKind::Lhs),
        _ => Err(StoreError::Corrupt(format!("kind {s}"))),
    }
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
        let store = Self {
            write,
            read,
            maintenance,
            data_dir: data_dir.to_owned(),
            campaigns: Arc::default(),
        };
        Ok(store)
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

    /// A stored setting.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn setting(&self, key: &str) -> Result<Option<String>, StoreError> {
        Ok(
            sqlx::query_scalar("SELECT value FROM settings WHERE key = ?")
                .bind(key)
                .fetch_optional(&self.write)
                .await?,
        )
    }

    /// Stores a setting.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn set_setting(&self, key: &str, value: &str) -> Result<(), StoreError> {
        sqlx::query("INSERT INTO settings (key, value) VALUES (?, ?) ON CONFLICT (key) DO UPDATE SET value = excluded.value")
            .bind(key)
            .bind(value)
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// Creates a campaign and all its cases in one transaction.
    ///
    /// # Errors
    /// SQL failure (nothing is stored then).
    pub async fn create_campaign(
        &self,
        spec: &CampaignSpec,
        hydro_hash: &str,
    ) -> Result<(i64, u64), StoreError> {
        let cases = spec.design.cases();
        let json = serde_json::to_string(spec).map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let mut tx = self.write.begin().await?;
        let id: i64 = sqlx::query_scalar(
            "INSERT INTO campaigns (name, spec_json, created_ms, hydro_hash) VALUES (?, ?, ?, ?) RETURNING id",
        )
        .bind(&spec.name)
        .bind(&json)
        .bind(now_ms())
        .bind(hydro_hash)
        .fetch_one(&mut *tx)
        .await?;
        for chunk in cases.chunks(200) {
            let mut q =
                sqlx::QueryBuilder::new("INSERT INTO cases (campaign_id, kind, idx, r1, r2, r3) ");
            q.push_values(chunk, |mut b, c| {
                let r = c.reductions.as_fractions();
                b.push_bind(id)
                    .push_bind(c.kind.as_str())
                    .push_bind(i64::from(c.index))
                    .push_bind(r[0])
                    .push_bind(r[1])
                    .push_bind(r[2]);
            });
            q.build().execute(&mut *tx).await?;
        }
        tx.commit().await?;
        Ok((id, cases.len() as u64))
    }

    /// The cached facts of campaign `id`.
    ///
    /// # Errors
    /// SQL failure or a corrupt spec; `Ok(None)` when there is no such campaign.
    pub async fn campaign_meta(&self, id: i64) -> Result<Option<Arc<CampaignMeta>>, StoreError> {
        if let Some(m) = self.campaigns.read().ok().and_then(|c| c.get(&id).cloned()) {
            return Ok(Some(m));
        }
        let Some(row) = sqlx::query("SELECT spec_json, hydro_hash FROM campaigns WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.read)
            .await?
        else {
            return Ok(None);
        };
        let json: String = row.get(0);
        let hydro_hash: Option<String> = row.get(1);
        let spec: CampaignSpec =
            serde_json::from_str(&json).map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let model = spec.model.clone().unwrap_or(serde_json::Value::Null);
        let meta = Arc::new(CampaignMeta {
            spec,
            model,
            hydro_hash: hydro_hash.unwrap_or_default(),
        });
        if let Ok(mut c) = self.campaigns.write() {
            c.insert(id, meta.clone());
        }
        Ok(Some(meta))
    }

    /// Campaigns whose hydrodynamic database is still pending.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn pending_hydro(&self) -> Result<Vec<i64>, StoreError> {
        Ok(sqlx::query_scalar(
            "SELECT id FROM campaigns WHERE hydro_status = 'pending' ORDER BY id",
        )
        .fetch_all(&self.read)
        .await?)
    }

    /// The stored hydrodynamic payload with `hash`.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn hydro_payload(&self, hash: &str) -> Result<Option<String>, StoreError> {
        Ok(
            sqlx::query_scalar("SELECT payload_json FROM hydro WHERE hash = ?")
                .bind(hash)
                .fetch_optional(&self.read)
                .await?,
        )
    }

    /// The hash and status of campaign `id`'s database.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn campaign_hydro(&self, id: i64) -> Result<Option<(String, String)>, StoreError> {
        let row = sqlx::query("SELECT hydro_hash, hydro_status FROM campaigns WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.read)
            .await?;
        Ok(row.map(|r| (r.get::<String, _>(0), r.get::<String, _>(1))))
    }

    /// Stores a solved database and marks every campaign waiting for it ready.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn hydro_ready(&self, hash: &str, payload_json: &str) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        sqlx::query("INSERT INTO hydro (hash, payload_json, created_ms) VALUES (?, ?, ?) ON CONFLICT (hash) DO NOTHING")
            .bind(hash)
            .bind(payload_json)
            .bind(now_ms())
            .execute(&mut *tx)
            .await?;
        sqlx::query(
            "UPDATE campaigns SET hydro_status = 'ready', hydro_error = NULL WHERE hydro_hash = ?",
        )
        .bind(hash)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(())
    }

    /// Marks campaign `id`'s database failed: its cases fail with `reason`.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn hydro_failed(&self, id: i64, reason: &str) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        sqlx::query("UPDATE campaigns SET hydro_status = 'failed', hydro_error = ? WHERE id = ?")
            .bind(reason)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        let now = now_ms();
        sqlx::query("INSERT INTO case_failures (case_id, attempt, reason, at_ms) SELECT id, attempts, ?, ? FROM cases WHERE campaign_id = ? AND status = 'queued'")
            .bind(format!("hydrodynamic database failed: {reason}"))
            .bind(now)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        sqlx::query("UPDATE cases SET status = 'failed', finished_ms = ? WHERE campaign_id = ? AND status = 'queued'")
            .bind(now)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(())
    }

    /// Registers a worker and returns its id.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn register_worker(&self, name: &str, jobs: u32) -> Result<String, StoreError> {
        let id = format!("w-{}", random_hex(8));
        let now = now_ms();
        sqlx::query("INSERT INTO workers (id, name, jobs, registered_ms, last_seen_ms) VALUES (?, ?, ?, ?, ?)")
            .bind(&id)
            .bind(name)
            .bind(i64::from(jobs))
            .bind(now)
            .bind(now)
            .execute(&self.write)
            .await?;
        Ok(id)
    }

    /// Whether worker `id` is registered.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn worker_exists(&self, id: &str) -> Result<bool, StoreError> {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM workers WHERE id = ?")
            .bind(id)
            .fetch_one(&self.read)
            .await?;
        Ok(n > 0)
    }

    /// Claims the oldest queued case of a campaign whose database is ready.
    ///
    /// # Errors
    /// SQL failure or corrupt rows.
    pub async fn lease(
        &self,
        worker_id: &str,
        ttl: Duration,
    ) -> Result<Option<LeaseGrant>, StoreError> {
        let token = random_hex(16);
        let now = now_ms();
        let expires = now + i64::try_from(ttl.as_millis()).unwrap_or(i64::MAX / 2);
        let row = sqlx::query(
            "UPDATE cases SET status = 'leased', attempts = attempts + 1, lease_token = ?1, \
             lease_expires_ms = ?2, worker_id = ?3, leased_ms = ?4 \
             WHERE id = (SELECT c.id FROM cases c JOIN campaigns p ON p.id = c.campaign_id \
                         WHERE c.status = 'queued' AND p.hydro_status = 'ready' ORDER BY c.id LIMIT 1) \
             RETURNING id, campaign_id, kind, idx, r1, r2, r3",
        )
        .bind(&token)
        .bind(expires)
        .bind(worker_id)
        .bind(now)
        .fetch_optional(&self.write)
        .await?;
        let Some(row) = row else {
            return Ok(None);
        };
        let case_id: i64 = row.get(0);
        let campaign_id: i64 = row.get(1);
        let kind = kind_of(row.get::<&str, _>(2))?;
        let index =
            u32::try_from(row.get::<i64, _>(3)).map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let reductions = Reductions::from_fractions([row.get(4), row.get(5), row.get(6)])
            .map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let meta = self
            .campaign_meta(campaign_id)
            .await?
            .ok_or_else(|| StoreError::Corrupt(format!("campaign {campaign_id} missing")))?;
        Ok(Some(LeaseGrant {
            token,
            expires_ms: expires,
            case_id,
            campaign_id,
            case: Case {
                kind,
                index,
                reductions,
            },
            model: meta.model.clone(),
            sea_state: meta.spec.sea_state.for_case(kind, index),
            settings: meta.spec.settings,
            hydro_hash: meta.hydro_hash.clone(),
        }))
    }

    /// Extends a live lease.
    ///
    /// # Errors
    /// [`LeaseError::Stale`] inside `Ok(Err(..))` when the lease is not live.
    pub async fn heartbeat(
        &self,
        token: &str,
        ttl: Duration,
    ) -> Result<Result<i64, LeaseError>, StoreError> {
        let now = now_ms();
        let expires = now + i64::try_from(ttl.as_millis()).unwrap_or(i64::MAX / 2);
        let done = sqlx::query(
            "UPDATE cases SET lease_expires_ms = ? WHERE lease_token = ? AND status = 'leased' AND lease_expires_ms > ?",
        )
        .bind(expires)
        .bind(token)
        .bind(now)
        .execute(&self.write)
        .await?;
        Ok(if done.rows_affected() == 1 {
            Ok(expires)
        } else {
            Err(LeaseError::Stale)
        })
    }

    /// The case a token refers to (current lease or accepted trace).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn lease_holder(&self, token: &str) -> Result<Option<LeaseHolder>, StoreError> {
        let row = sqlx::query(
            "SELECT id, campaign_id, status, lease_expires_ms FROM cases WHERE lease_token = ?",
        )
        .bind(token)
        .fetch_optional(&self.write)
        .await?;
        row.map(|r| {
            Ok(LeaseHolder {
                case_id: r.get(0),
                campaign_id: r.get(1),
                status: status_of(r.get::<&str, _>(2))?,
                expires_ms: r.get(3),
            })
        })
        .transpose()
    }

    /// The accepted trace of a case.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn trace_of(&self, case_id: i64) -> Result<Option<StoredTrace>, StoreError> {
        let row = sqlx::query("SELECT path, crc32 FROM traces WHERE case_id = ?")
            .bind(case_id)
            .fetch_optional(&self.read)
            .await?;
        Ok(row.map(|r| StoredTrace {
            path: self.data_dir.join(r.get::<String, _>(0)),
            crc32: u32::try_from(r.get::<i64, _>(1)).unwrap_or(0),
        }))
    }

    /// Accepts the trace written at `relative` for the lease `token`, if the lease is
    /// still live: the case becomes done and the trace row is stored, atomically.
    ///
    /// # Errors
    /// `Ok(Err(Stale))` when the lease is no longer live (nothing is changed).
    #[allow(clippy::too_many_arguments)]
    pub async fn accept_trace(
        &self,
        token: &str,
        case_id: i64,
        relative: &str,
        (samples, dt_s): (usize, f64),
        crc32: u32,
        bytes: usize,
        sim_wall_s: Option<f64>,
    ) -> Result<Result<(), LeaseError>, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(
            "UPDATE cases SET status = 'done', finished_ms = ?, sim_wall_s = ?, lease_expires_ms = NULL \
             WHERE id = ? AND lease_token = ? AND status = 'leased' AND lease_expires_ms > ?",
        )
        .bind(now)
        .bind(sim_wall_s)
        .bind(case_id)
        .bind(token)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() != 1 {
            return Ok(Err(LeaseError::Stale));
        }
        sqlx::query("INSERT INTO traces (case_id, channels, samples, dt_s, crc32, bytes, path, uploaded_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
            .bind(case_id)
            .bind(proto::trace::CHANNELS as i64)
            .bind(samples as i64)
            .bind(dt_s)
            .bind(i64::from(crc32))
            .bind(bytes as i64)
            .bind(relative)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Ok(()))
    }

    /// Records a failed attempt reported by the lease holder; the case is queued again
    /// or, after `max_attempts`, failed.
    ///
    /// # Errors
    /// `Ok(Err(Stale))` when the lease is not live.
    pub async fn report_failure(
        &self,
        token: &str,
        reason: &str,
        max_attempts: u32,
    ) -> Result<Result<CaseStatus, LeaseError>, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let row = sqlx::query(
            "UPDATE cases SET status = CASE WHEN attempts >= ?1 THEN 'failed' ELSE 'queued' END, \
             finished_ms = CASE WHEN attempts >= ?1 THEN ?2 ELSE NULL END, \
             lease_token = NULL, lease_expires_ms = NULL \
             WHERE lease_token = ?3 AND status = 'leased' AND lease_expires_ms > ?2 \
             RETURNING id, attempts, worker_id, status",
        )
        .bind(i64::from(max_attempts))
        .bind(now)
        .bind(token)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else {
            return Ok(Err(LeaseError::Stale));
        };
        sqlx::query("INSERT INTO case_failures (case_id, attempt, worker_id, reason, at_ms) VALUES (?, ?, ?, ?, ?)")
            .bind(row.get::<i64, _>(0))
            .bind(row.get::<i64, _>(1))
            .bind(row.get::<Option<String>, _>(2))
            .bind(reason)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Ok(status_of(row.get::<&str, _>(3))?))
    }

    /// Gives a live lease back without counting the attempt (worker shutting down).
    ///
    /// # Errors
    /// `Ok(Err(Stale))` when the lease is not live.
    pub async fn release(&self, token: &str) -> Result<Result<(), LeaseError>, StoreError> {
        let done = sqlx::query(
            "UPDATE cases SET status = 'queued', attempts = MAX(attempts - 1, 0), lease_token = NULL, \
             lease_expires_ms = NULL WHERE lease_token = ? AND status = 'leased'",
        )
        .bind(token)
        .execute(&self.write)
        .await?;
        Ok(if done.rows_affected() == 1 {
            Ok(())
        } else {
            Err(LeaseError::Stale)
        })
    }

    /// Returns every expired lease's case to the queue (or fails it after
    /// `max_attempts`), recording the expiry as a failure reason. Returns how many.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn reap_expired(&self, max_attempts: u32) -> Result<u64, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let rows = sqlx::query(
            "UPDATE cases SET status = CASE WHEN attempts >= ?1 THEN 'failed' ELSE 'queued' END, \
             finished_ms = CASE WHEN attempts >= ?1 THEN ?2 ELSE NULL END, \
             lease_token = NULL, lease_expires_ms = NULL \
             WHERE status = 'leased' AND lease_expires_ms <= ?2 \
             RETURNING id, attempts, worker_id",
        )
        .bind(i64::from(max_attempts))
        .bind(now)
        .fetch_all(&mut *tx)
        .await?;
        for r in &rows {
            let worker: Option<String> = r.get(2);
            sqlx::query("INSERT INTO case_failures (case_id, attempt, worker_id, reason, at_ms) VALUES (?, ?, ?, ?, ?)")
                .bind(r.get::<i64, _>(0))
                .bind(r.get::<i64, _>(1))
                .bind(&worker)
                .bind(format!(
                    "lease expired (worker {} stopped heartbeating)",
                    worker.as_deref().unwrap_or("?")
                ))
                .bind(now)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(rows.len() as u64)
    }

    /// Case counts by status, for one campaign or all.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn counts(&self, campaign: Option<i64>) -> Result<StatusCounts, StoreError> {
        let rows = sqlx::query(
            "SELECT status, COUNT(*) FROM cases WHERE (?1 IS NULL OR campaign_id = ?1) GROUP BY status",
        )
        .bind(campaign)
        .fetch_all(&self.read)
        .await?;
        let mut c = StatusCounts::default();
        for r in rows {
            let n = u64::try_from(r.get::<i64, _>(1)).unwrap_or(0);
            match status_of(r.get::<&str, _>(0))? {
                CaseStatus::Queued => c.queued = n,
                CaseStatus::Leased => c.leased = n,
                CaseStatus::Done => c.done = n,
                CaseStatus::Failed => c.failed = n,
            }
        }
        Ok(c)
    }

    /// One campaign with its progress.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn campaign(&self, id: i64) -> Result<Option<CampaignInfo>, StoreError> {
        let Some(row) = sqlx::query(
            "SELECT id, name, created_ms, hydro_status, hydro_error FROM campaigns WHERE id = ?",
        )
        .bind(id)
        .fetch_optional(&self.read)
        .await?
        else {
            return Ok(None);
        };
        let meta = self
            .campaign_meta(id)
            .await?
            .ok_or_else(|| StoreError::Corrupt(format!("campaign {id}")))?;
        let counts = self.counts(Some(id)).await?;
        let now = now_ms();
        let recent = sqlx::query(
            "SELECT COUNT(*), MIN(finished_ms) FROM cases WHERE campaign_id = ? AND status IN ('done', 'failed') AND finished_ms > ?",
        )
        .bind(id)
        .bind(now - THROUGHPUT_WINDOW_MS)
        .fetch_one(&self.read)
        .await?;
        let n: i64 = recent.get(0);
        let first: Option<i64> = recent.get(1);
        let throughput = match first {
            Some(f) if n > 1 && now > f => (n - 1) as f64 / ((now - f) as f64 / 1000.0),
            _ => 0.0,
        };
        let remaining = counts.queued + counts.leased;
        let eta_s = if remaining == 0 {
            Some(0.0)
        } else if throughput > 0.0 {
            Some(remaining as f64 / throughput)
        } else {
            None
        };
        let status: String = row.get(3);
        let error: Option<String> = row.get(4);
        Ok(Some(CampaignInfo {
            id: row.get(0),
            name: row.get(1),
            created_ms: row.get(2),
            spec: meta.spec.clone(),
            hydro: match error {
                Some(e) if status == "failed" => format!("failed: {e}"),
                _ => status,
            },
            counts,
            throughput_cases_per_s: throughput,
            eta_s,
        }))
    }

    /// Every campaign, newest first.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn campaigns(&self) -> Result<Vec<CampaignInfo>, StoreError> {
        let ids: Vec<i64> = sqlx::query_scalar("SELECT id FROM campaigns ORDER BY id DESC")
            .fetch_all(&self.read)
            .await?;
        let mut out = Vec::with_capacity(ids.len());
        for id in ids {
            if let Some(c) = self.campaign(id).await? {
                out.push(c);
            }
        }
        Ok(out)
    }

    /// A page of cases.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn cases(&self, f: &CaseFilter) -> Result<CasePage, StoreError> {
        let limit = i64::from(f.limit.clamp(1, 1000));
        let rows = sqlx::query(
            "SELECT id, campaign_id, kind, idx, r1, r2, r3, status, attempts, worker_id, leased_ms, finished_ms, sim_wall_s \
             FROM cases WHERE (?1 IS NULL OR campaign_id = ?1) AND (?2 IS NULL OR status = ?2) \
             AND (?3 IS NULL OR kind = ?3) AND id > ?4 ORDER BY id LIMIT ?5",
        )
        .bind(f.campaign)
        .bind(f.status.map(CaseStatus::as_str))
        .bind(f.kind.map(CaseKind::as_str))
        .bind(f.after.unwrap_or(0))
        .bind(limit + 1)
        .fetch_all(&self.read)
        .await?;
        let more = rows.len() as i64 > limit;
        let mut cases = Vec::with_capacity(rows.len());
        for r in rows.iter().take(limit as usize) {
            cases.push(self.case_from_row(r).await?);
        }
        let next_after = if more {
            cases.last().map(|c| c.id)
        } else {
            None
        };
        Ok(CasePage { cases, next_after })
    }

    /// One case.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn case(&self, id: i64) -> Result<Option<CaseInfo>, StoreError> {
        let row = sqlx::query(
            "SELECT id, campaign_id, kind, idx, r1, r2, r3, status, attempts, worker_id, leased_ms, finished_ms, sim_wall_s \
             FROM cases WHERE id = ?",
        )
        .bind(id)
        .fetch_optional(&self.read)
        .await?;
        match row {
            Some(r) => Ok(Some(self.case_from_row(&r).await?)),
            None => Ok(None),
        }
    }

    async fn case_from_row(&self, r: &sqlx::sqlite::SqliteRow) -> Result<CaseInfo, StoreError> {
        let id: i64 = r.get(0);
        let attempts: i64 = r.get(8);
        let failures: Vec<String> = if attempts > 0 {
            sqlx::query_scalar("SELECT reason FROM case_failures WHERE case_id = ? ORDER BY id")
                .bind(id)
                .fetch_all(&self.read)
                .await?
        } else {
            Vec::new()
        };
        let campaign_id: i64 = r.get(1);
        let kind = kind_of(r.get::<&str, _>(2))?;
        let index = u32::try_from(r.get::<i64, _>(3)).unwrap_or(0);
        let meta = self
            .campaign_meta(campaign_id)
            .await?
            .ok_or_else(|| StoreError::Corrupt(format!("case {id}: no campaign {campaign_id}")))?;
        Ok(CaseInfo {
            id,
            campaign_id,
            kind,
            index,
            reductions: [r.get(4), r.get(5), r.get(6)],
            wave_seed: meta.spec.sea_state.for_case(kind, index).seed,
            status: status_of(r.get::<&str, _>(7))?,
            attempts: u32::try_from(attempts).unwrap_or(0),
            worker: r.get(9),
            leased_ms: r.get(10),
            finished_ms: r.get(11),
            sim_wall_s: r.get(12),
            failures,
        })
    }

    /// Live leases (for metrics).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn live_leases(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM cases WHERE status = 'leased'")
            .fetch_one(&self.read)
            .await?;
        Ok(u64::try_from(n).unwrap_or(0))
    }
}

/// `n` random bytes as lowercase hex (tokens, ids).
pub fn random_hex(n: usize) -> String {
    use rand::RngCore;
    let mut bytes = vec![0u8; n];
    rand::rng().fill_bytes(&mut bytes);
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A training run as stored.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
pub struct TrainingRunRow {
    /// Run id (also the model id of `POST /v1/models/{id}/predict`).
    pub id: i64,
    /// Campaign.
    pub campaign_id: i64,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub status: String,
    /// The start request.
    pub request: serde_json::Value,
    /// Epochs finished (of the main training).
    pub epoch: i64,
    /// What the run is doing now (`training`, `testing`, `cross-validation fold 2/5,
    /// epoch 13: train 0.412, selection 0.530 %²`, …).
    pub phase: String,
    /// Loss per epoch so far.
    pub history: serde_json::Value,
    /// Scores when done; while a cross-validation runs, the main fit's with the folds
    /// finished so far (`cross_validation`: `folds`, `folds_planned`, no `mean` yet).
    pub metrics: Option<serde_json::Value>,
    /// Why it failed or was restarted.
    pub error: Option<String>,
    /// Times it was restarted after a coordinator restart.
    pub restarts: i64,
    /// Run folder relative to the data dir.
    pub dir: String,
    /// Created [Unix ms].
    pub created_ms: i64,
    /// Started [Unix ms].
    pub started_ms: Option<i64>,
    /// Finished [Unix ms].
    pub finished_ms: Option<i64>,
}

/// A done case with its trace file, for assembling a dataset.
#[derive(Debug, Clone)]
pub struct DoneCase {
    /// Case id.
    pub id: i64,
    /// Kind.
    pub kind: CaseKind,
    /// Index.
    pub index: u32,
    /// Reductions (fractions).
    pub reductions: [f64; 3],
    /// Trace file.
    pub path: PathBuf,
}

impl Store {
    /// Creates a queued training run unless one is queued or running for the campaign.
    ///
    /// # Errors
    /// SQL failure; `Ok(None)` when another run is active.
    pub async fn create_training_run(
        &self,
        campaign_id: i64,
        request: &serde_json::Value,
    ) -> Result<Option<i64>, StoreError> {
        let mut tx = self.write.begin().await?;
        let active: i64 = sqlx::query_scalar(
            "SELECT COUNT(*) FROM training_runs WHERE campaign_id = ? AND status IN ('queued', 'running')",
        )
        .bind(campaign_id)
        .fetch_one(&mut *tx)
        .await?;
        if active > 0 {
            return Ok(None);
        }
        let id: i64 = sqlx::query_scalar(
            "INSERT INTO training_runs (campaign_id, request_json, dir, created_ms) VALUES (?, ?, '', ?) RETURNING id",
        )
        .bind(campaign_id)
        .bind(request.to_string())
        .bind(now_ms())
        .fetch_one(&mut *tx)
        .await?;
        sqlx::query("UPDATE training_runs SET dir = ? WHERE id = ?")
            .bind(format!("runs/{id}"))
            .bind(id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Some(id))
    }

    /// One training run.
    ///
    /// # Errors
    /// SQL failure or corrupt JSON.
    pub async fn training_run(&self, id: i64) -> Result<Option<TrainingRunRow>, StoreError> {
        let row = sqlx::query(
            "SELECT id, campaign_id, status, request_json, epoch, history_json, metrics_json, error, restarts, dir, created_ms, started_ms, finished_ms, phase FROM training_runs WHERE id = ?",
        )
        .bind(id)
        .fetch_optional(&self.read)
        .await?;
        let parse =
            |s: &str| serde_json::from_str(s).map_err(|e| StoreError::Corrupt(e.to_string()));
        row.map(|r| {
            Ok(TrainingRunRow {
                id: r.get(0),
                campaign_id: r.get(1),
                status: r.get(2),
                request: parse(r.get::<&str, _>(3))?,
                epoch: r.get(4),
                history: parse(r.get::<&str, _>(5))?,
                metrics: r.get::<Option<&str>, _>(6).map(parse).transpose()?,
                error: r.get(7),
                restarts: r.get(8),
                dir: r.get(9),
                created_ms: r.get(10),
                started_ms: r.get(11),
                finished_ms: r.get(12),
                phase: r.get(13),
            })
        })
        .transpose()
    }

    /// Runs left `running` by a previous process: queued again with a visible note
    /// (they resume from their last epoch checkpoint).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn requeue_interrupted_runs(&self) -> Result<Vec<i64>, StoreError> {
        sqlx::query(
            "UPDATE training_runs SET status = 'queued', restarts = restarts + 1, \
             error = 'coordinator restarted during training: resumed from the last epoch checkpoint' WHERE status = 'running'",
        )
        .execute(&self.write)
        .await?;
        Ok(
            sqlx::query_scalar("SELECT id FROM training_runs WHERE status = 'queued' ORDER BY id")
                .fetch_all(&self.read)
                .await?,
        )
    }

    /// Updates a run's status (and start/finish times).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn set_training_status(
        &self,
        id: i64,
        status: &str,
        error: Option<&str>,
        metrics: Option<&serde_json::Value>,
    ) -> Result<(), StoreError> {
        let now = now_ms();
        sqlx::query(
            "UPDATE training_runs SET status = ?1, \
             error = COALESCE(?2, error), metrics_json = COALESCE(?3, metrics_json), \
             started_ms = CASE WHEN ?1 = 'running' THEN ?4 ELSE started_ms END, \
             finished_ms = CASE WHEN ?1 IN ('done', 'failed', 'cancelled') THEN ?4 ELSE finished_ms END \
             WHERE id = ?5",
        )
        .bind(status)
        .bind(error)
        .bind(metrics.map(serde_json::Value::to_string))
        .bind(now)
        .bind(id)
        .execute(&self.write)
        .await?;
        Ok(())
    }

    /// Records the metrics known so far of a running run (the main fit's while its
    /// cross-validation goes on, with the folds finished).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_metrics(
        &self,
        id: i64,
        metrics: &serde_json::Value,
    ) -> Result<(), StoreError> {
        sqlx::query("UPDATE training_runs SET metrics_json = ? WHERE id = ?")
            .bind(metrics.to_string())
            .bind(id)
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// Records what a run is doing now.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_phase(&self, id: i64, phase: &str) -> Result<(), StoreError> {
        sqlx::query("UPDATE training_runs SET phase = ? WHERE id = ?")
            .bind(phase)
            .bind(id)
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// The training runs of a campaign, newest first.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_runs_of(&self, campaign_id: i64) -> Result<Vec<i64>, StoreError> {
        Ok(sqlx::query_scalar(
            "SELECT id FROM training_runs WHERE campaign_id = ? ORDER BY id DESC",
        )
        .bind(campaign_id)
        .fetch_all(&self.read)
        .await?)
    }

    /// Records the history after an epoch.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_progress(
        &self,
        id: i64,
        epoch: usize,
        history: &serde_json::Value,
    ) -> Result<(), StoreError> {
        sqlx::query("UPDATE training_runs SET epoch = ?, history_json = ? WHERE id = ?")
            .bind(epoch as i64)
            .bind(history.to_string())
            .bind(id)
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// Every case of a campaign (all pages), optionally of one status, by id.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn all_cases(
        &self,
        campaign: i64,
        status: Option<CaseStatus>,
    ) -> Result<Vec<CaseInfo>, StoreError> {
        let mut out = Vec::new();
        let mut after = None;
        loop {
            let page = self
                .cases(&CaseFilter {
                    campaign: Some(campaign),
                    status,
                    kind: None,
                    limit: 1000,
                    after,
                })
                .await?;
            out.extend(page.cases);
            match page.next_after {
                Some(a) => after = Some(a),
                None => return Ok(out),
            }
        }
    }

    /// Every done case of a campaign with its trace file.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn done_cases(&self, campaign_id: i64) -> Result<Vec<DoneCase>, StoreError> {
        let rows = sqlx::query(
            "SELECT c.id, c.kind, c.idx, c.r1, c.r2, c.r3, t.path FROM cases c JOIN traces t ON t.case_id = c.id \
             WHERE c.campaign_id = ? AND c.status = 'done' ORDER BY c.id",
        )
        .bind(campaign_id)
        .fetch_all(&self.read)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(DoneCase {
                    id: r.get(0),
                    kind: kind_of(r.get::<&str, _>(1))?,
                    index: u32::try_from(r.get::<i64, _>(2)).unwrap_or(0),
                    reductions: [r.get(3), r.get(4), r.get(5)],
                    path: self.data_dir.join(r.get::<String, _>(6)),
                })
            })
            .collect()
    }
}
