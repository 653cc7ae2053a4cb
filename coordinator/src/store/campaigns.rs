//! Campaigns: creation with all their cases, the in-memory cache of their immutable
//! facts, and their progress (counts, throughput, ETA).

use std::sync::Arc;

use proto::api::{CampaignInfo, CampaignSpec, CaseStatus, HydroStatus, StatusCounts};

use sim::model::{ModelFile, ModelSpec};

use super::{Store, StoreError, status_of};
use crate::now_ms;

/// Window of the throughput estimate [ms].
const THROUGHPUT_WINDOW_MS: i64 = 300_000;
/// Cases inserted per statement when a campaign is created.
const INSERT_CHUNK: usize = 200;

/// A campaign's immutable facts, cached in memory for lease grants.
#[derive(Debug, Clone)]
pub struct CampaignMeta {
    /// The spec (model filled in).
    pub spec: CampaignSpec,
    /// The model (the built-in OC4 system where the spec has none).
    pub model: ModelSpec,
    /// Hash of its hydrodynamic database.
    pub hydro_hash: String,
}

/// The immutable columns of a campaign.
#[derive(sqlx::FromRow)]
struct MetaRow {
    spec_json: String,
    hydro_hash: Option<String>,
}

/// The listing columns of a campaign.
#[derive(sqlx::FromRow)]
struct CampaignRow {
    id: i64,
    name: String,
    created_ms: i64,
    hydro_status: String,
    hydro_error: Option<String>,
    cancelled_ms: Option<i64>,
}

/// Cases finished inside the throughput window, and the first finish time.
#[derive(sqlx::FromRow)]
struct RecentRow {
    n: i64,
    first_ms: Option<i64>,
}

/// A count per case status.
#[derive(sqlx::FromRow)]
struct CountRow {
    status: String,
    n: i64,
}

impl Store {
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
        for chunk in cases.chunks(INSERT_CHUNK) {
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
        let Some(row): Option<MetaRow> =
            sqlx::query_as("SELECT spec_json, hydro_hash FROM campaigns WHERE id = ?")
                .bind(id)
                .fetch_optional(&self.read)
                .await?
        else {
            return Ok(None);
        };
        let spec: CampaignSpec =
            serde_json::from_str(&row.spec_json).map_err(|e| StoreError::Corrupt(e.to_string()))?;
        let model = spec.model.clone().unwrap_or_else(ModelSpec::oc4);
        let meta = Arc::new(CampaignMeta {
            spec,
            model,
            hydro_hash: row.hydro_hash.unwrap_or_default(),
        });
        if let Ok(mut c) = self.campaigns.write() {
            c.insert(id, meta.clone());
        }
        Ok(Some(meta))
    }

    /// Case counts by status, for one campaign or all.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn counts(&self, campaign: Option<i64>) -> Result<StatusCounts, StoreError> {
        let rows: Vec<CountRow> = sqlx::query_as(
            "SELECT status, COUNT(*) AS n FROM cases WHERE (?1 IS NULL OR campaign_id = ?1) GROUP BY status",
        )
        .bind(campaign)
        .fetch_all(&self.read)
        .await?;
        let mut c = StatusCounts::default();
        for r in rows {
            let n = u64::try_from(r.n).unwrap_or(0);
            match status_of(&r.status)? {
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
        let Some(row): Option<CampaignRow> = sqlx::query_as(
            "SELECT id, name, created_ms, hydro_status, hydro_error, cancelled_ms FROM campaigns WHERE id = ?",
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
        let recent: RecentRow = sqlx::query_as(
            "SELECT COUNT(*) AS n, MIN(finished_ms) AS first_ms FROM cases WHERE campaign_id = ? AND status IN ('done', 'failed') AND finished_ms > ?",
        )
        .bind(id)
        .bind(now - THROUGHPUT_WINDOW_MS)
        .fetch_one(&self.read)
        .await?;
        let throughput = match recent.first_ms {
            Some(f) if recent.n > 1 && now > f => {
                (recent.n - 1) as f64 / ((now - f) as f64 / 1000.0)
            }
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
        Ok(Some(CampaignInfo {
            id: row.id,
            name: row.name,
            created_ms: row.created_ms,
            spec: meta.spec.clone(),
            hydro: HydroStatus::parse(&row.hydro_status)
                .ok_or_else(|| StoreError::Corrupt(format!("hydro status {}", row.hydro_status)))?,
            hydro_error: row
                .hydro_error
                .filter(|_| row.hydro_status == HydroStatus::Failed.as_str()),
            database_headings_deg: meta.spec.database_headings_deg(),
            counts,
            throughput_cases_per_s: throughput,
            eta_s,
            cancelled_ms: row.cancelled_ms,
        }))
    }

    /// Cancels campaign `id`: its queued and leased cases fail with the reason (a
    /// worker's lease on one is stale from now on: its upload gets 409), a pending
    /// hydrodynamic database is marked failed, and the campaign is marked cancelled
    /// (its `train_when_complete` run is never started). Done cases and their traces
    /// stay. Cancelling again changes nothing.
    ///
    /// # Errors
    /// SQL failure; `Ok(None)` when there is no such campaign, else the cases it
    /// ended.
    pub async fn cancel_campaign(&self, id: i64) -> Result<Option<u64>, StoreError> {
        let mut tx = self.write.begin().await?;
        let exists: Option<i64> = sqlx::query_scalar("SELECT id FROM campaigns WHERE id = ?")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        if exists.is_none() {
            return Ok(None);
        }
        let now = now_ms();
        sqlx::query("UPDATE campaigns SET cancelled_ms = ? WHERE id = ? AND cancelled_ms IS NULL")
            .bind(now)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        sqlx::query(
            "INSERT INTO case_failures (case_id, attempt, worker_id, reason, at_ms) \
             SELECT id, attempts, worker_id, 'campaign cancelled', ? FROM cases \
             WHERE campaign_id = ? AND status IN ('queued', 'leased')",
        )
        .bind(now)
        .bind(id)
        .execute(&mut *tx)
        .await?;
        let ended = sqlx::query(
            "UPDATE cases SET status = 'failed', lease_token = NULL, lease_expires_ms = NULL, finished_ms = ? \
             WHERE campaign_id = ? AND status IN ('queued', 'leased')",
        )
        .bind(now)
        .bind(id)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        sqlx::query(
            "UPDATE campaigns SET hydro_status = 'failed', hydro_error = 'campaign cancelled' \
             WHERE id = ? AND hydro_status = 'pending'",
        )
        .bind(id)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Some(ended))
    }

    /// Deletes campaign `id` with its cases, their failures and traces (rows here,
    /// files by the caller: the returned paths, relative to the data dir), and its
    /// training runs with their epochs (their folders among the paths). Refuses
    /// while a training run of it is queued or running, or while another campaign's
    /// run names it as a test, monitoring or commissioning set and is active.
    ///
    /// # Errors
    /// SQL failure; `Ok(Err(reason))` when it may not be deleted now; `Ok(Ok(None))`
    /// when there is no such campaign.
    pub async fn delete_campaign(
        &self,
        id: i64,
    ) -> Result<Result<Option<Vec<std::path::PathBuf>>, String>, StoreError> {
        let mut tx = self.write.begin().await?;
        let exists: Option<i64> = sqlx::query_scalar("SELECT id FROM campaigns WHERE id = ?")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        if exists.is_none() {
            return Ok(Ok(None));
        }
        let active: Vec<(i64, i64, String)> = sqlx::query_as(
            "SELECT id, campaign_id, request_json FROM training_runs WHERE status IN ('queued', 'running')",
        )
        .fetch_all(&mut *tx)
        .await?;
        for (run, campaign, request) in active {
            let request: proto::training::TrainingRequest = serde_json::from_str(&request)
                .map_err(|e| StoreError::Corrupt(format!("request_json: {e}")))?;
            let names = request
                .test_campaigns
                .iter()
                .chain(&request.monitoring)
                .any(|t| t.campaign_id == id)
                || request.commissioning.is_some_and(|c| c.campaign_id == id);
            if campaign == id || names {
                return Ok(Err(format!(
                    "training run {run} is active and reads this campaign: cancel it first"
                )));
            }
        }
        let mut paths: Vec<std::path::PathBuf> =
            sqlx::query_scalar::<_, String>("SELECT dir FROM training_runs WHERE campaign_id = ?")
                .bind(id)
                .fetch_all(&mut *tx)
                .await?
                .into_iter()
                .map(std::path::PathBuf::from)
                .collect::<Vec<_>>();
        let traces: Vec<String> = sqlx::query_scalar(
            "SELECT t.path FROM traces t JOIN cases c ON c.id = t.case_id WHERE c.campaign_id = ?",
        )
        .bind(id)
        .fetch_all(&mut *tx)
        .await?;
        paths.extend(traces.into_iter().map(std::path::PathBuf::from));
        for sql in [
            "DELETE FROM training_epochs WHERE run_id IN (SELECT id FROM training_runs WHERE campaign_id = ?1)",
            "DELETE FROM training_runs WHERE campaign_id = ?1",
            "DELETE FROM case_failures WHERE case_id IN (SELECT id FROM cases WHERE campaign_id = ?1)",
            "DELETE FROM traces WHERE case_id IN (SELECT id FROM cases WHERE campaign_id = ?1)",
            "DELETE FROM cases WHERE campaign_id = ?1",
            "DELETE FROM campaigns WHERE id = ?1",
        ] {
            sqlx::query(sql).bind(id).execute(&mut *tx).await?;
        }
        tx.commit().await?;
        if let Ok(mut c) = self.campaigns.write() {
            c.remove(&id);
        }
        Ok(Ok(Some(paths)))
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
}
