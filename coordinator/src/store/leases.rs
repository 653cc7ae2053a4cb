//! Leases: the atomic claim of the oldest queued case, heartbeats, failures reported
//! by the holder, releases and the reaper of expired leases.
//!
//! A lease is live while its case is `leased` under its token and not expired. The
//! methods that need a live lease answer `None`/`false` when it is not (expired,
//! released or superseded) and change nothing then.

use std::time::Duration;

use proto::api::{CaseStatus, LeaseGrant};
use proto::{Case, Reductions};

use super::{
    CaseKeyRow, Store, StoreError, expiry_after, index_of, kind_of, random_hex, status_of,
};
use crate::now_ms;

/// Ends the attempt of a lease without a trace (`?1` = the most attempts, `?2` = now
/// [Unix ms]): the case is queued again, or failed once it has had its attempts; the
/// lease is gone. The caller adds which leases (`WHERE …`).
const END_ATTEMPT: &str = "UPDATE cases SET status = CASE WHEN attempts >= ?1 THEN 'failed' ELSE 'queued' END, \
     finished_ms = CASE WHEN attempts >= ?1 THEN ?2 ELSE NULL END, \
     lease_token = NULL, lease_expires_ms = NULL";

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

/// The lease columns of a case.
#[derive(sqlx::FromRow)]
struct HolderRow {
    id: i64,
    campaign_id: i64,
    status: String,
    lease_expires_ms: Option<i64>,
}

/// A lease that ended without a trace: which attempt, by whom.
#[derive(sqlx::FromRow)]
struct EndedRow {
    id: i64,
    attempts: i64,
    worker_id: Option<String>,
}

/// An ended lease with the status its case was left in.
#[derive(sqlx::FromRow)]
struct ReportedRow {
    #[sqlx(flatten)]
    ended: EndedRow,
    status: String,
}

impl Store {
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
        let expires = expiry_after(now, ttl);
        let row: Option<CaseKeyRow> = sqlx::query_as(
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
        let kind = kind_of(&row.kind)?;
        let index = index_of(row.idx)?;
        let reductions = Reductions::from_fractions([row.r1, row.r2, row.r3])
            .map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let meta = self
            .campaign_meta(row.campaign_id)
            .await?
            .ok_or_else(|| StoreError::Corrupt(format!("campaign {} missing", row.campaign_id)))?;
        Ok(Some(LeaseGrant {
            token,
            expires_ms: expires,
            case_id: row.id,
            campaign_id: row.campaign_id,
            case: Case {
                kind,
                index,
                reductions,
            },
            model: meta.model.clone(),
            sea_state: meta.spec.sea_for(kind, index),
            settings: meta.spec.settings,
            hydro_hash: meta.hydro_hash.clone(),
        }))
    }

    /// Extends a live lease: its new expiry [Unix ms], or `None` when it is not live.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn heartbeat(&self, token: &str, ttl: Duration) -> Result<Option<i64>, StoreError> {
        let now = now_ms();
        let expires = expiry_after(now, ttl);
        let done = sqlx::query(
            "UPDATE cases SET lease_expires_ms = ? WHERE lease_token = ? AND status = 'leased' AND lease_expires_ms > ?",
        )
        .bind(expires)
        .bind(token)
        .bind(now)
        .execute(&self.write)
        .await?;
        Ok((done.rows_affected() == 1).then_some(expires))
    }

    /// The case a token refers to (current lease or accepted trace).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn lease_holder(&self, token: &str) -> Result<Option<LeaseHolder>, StoreError> {
        let row: Option<HolderRow> = sqlx::query_as(
            "SELECT id, campaign_id, status, lease_expires_ms FROM cases WHERE lease_token = ?",
        )
        .bind(token)
        .fetch_optional(&self.write)
        .await?;
        row.map(|r| {
            Ok(LeaseHolder {
                case_id: r.id,
                campaign_id: r.campaign_id,
                status: status_of(&r.status)?,
                expires_ms: r.lease_expires_ms,
            })
        })
        .transpose()
    }

    /// Records a failed attempt reported by the lease holder; the case is queued again
    /// or, after `max_attempts`, failed. The case's new status, or `None` when the
    /// lease is not live.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn report_failure(
        &self,
        token: &str,
        reason: &str,
        max_attempts: u32,
    ) -> Result<Option<CaseStatus>, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let row: Option<ReportedRow> = sqlx::query_as(&format!(
            "{END_ATTEMPT} WHERE lease_token = ?3 AND status = 'leased' AND lease_expires_ms > ?2 \
             RETURNING id, attempts, worker_id, status"
        ))
        .bind(i64::from(max_attempts))
        .bind(now)
        .bind(token)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else {
            return Ok(None);
        };
        record_failure(&mut tx, &row.ended, reason, now).await?;
        tx.commit().await?;
        Ok(Some(status_of(&row.status)?))
    }

    /// Gives a live lease back without counting the attempt (worker shutting down);
    /// `false` when the lease is not live.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn release(&self, token: &str) -> Result<bool, StoreError> {
        let done = sqlx::query(
            "UPDATE cases SET status = 'queued', attempts = MAX(attempts - 1, 0), lease_token = NULL, \
             lease_expires_ms = NULL WHERE lease_token = ? AND status = 'leased'",
        )
        .bind(token)
        .execute(&self.write)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Returns every expired lease's case to the queue (or fails it after
    /// `max_attempts`), recording the expiry as a failure reason. Returns how many.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn reap_expired(&self, max_attempts: u32) -> Result<u64, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let rows: Vec<EndedRow> = sqlx::query_as(&format!(
            "{END_ATTEMPT} WHERE status = 'leased' AND lease_expires_ms <= ?2 \
             RETURNING id, attempts, worker_id"
        ))
        .bind(i64::from(max_attempts))
        .bind(now)
        .fetch_all(&mut *tx)
        .await?;
        for r in &rows {
            let reason = format!(
                "lease expired (worker {} stopped heartbeating)",
                r.worker_id.as_deref().unwrap_or("?")
            );
            record_failure(&mut tx, r, &reason, now).await?;
        }
        tx.commit().await?;
        Ok(rows.len() as u64)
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

/// Records why the attempt of an ended lease failed.
async fn record_failure(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    ended: &EndedRow,
    reason: &str,
    now: i64,
) -> Result<(), StoreError> {
    sqlx::query("INSERT INTO case_failures (case_id, attempt, worker_id, reason, at_ms) VALUES (?, ?, ?, ?, ?)")
        .bind(ended.id)
        .bind(ended.attempts)
        .bind(&ended.worker_id)
        .bind(reason)
        .bind(now)
        .execute(&mut **tx)
        .await?;
    Ok(())
}
