//! Training runs: creation (one active per campaign), status, phase, progress and
//! metrics as the runner reports them, and the requeue of runs a restart interrupted.

use proto::training::{EpochRecord, TrainingMetrics, TrainingRequest, TrainingRun, TrainingStatus};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{Store, StoreError};
use crate::now_ms;

/// A training run's columns.
#[derive(sqlx::FromRow)]
struct RunRow {
    id: i64,
    campaign_id: i64,
    status: String,
    request_json: String,
    epoch: i64,
    metrics_json: Option<String>,
    error: Option<String>,
    restarts: i64,
    dir: String,
    created_ms: i64,
    started_ms: Option<i64>,
    finished_ms: Option<i64>,
    phase: String,
}

/// A row of `training_epochs`: epoch, training and validation loss (NULL for NaN),
/// seconds, learning rate.
type EpochRow = (i64, Option<f64>, Option<f64>, f64, f64);

/// A JSON column read into its type.
fn parse_json<T: DeserializeOwned>(column: &str, s: &str) -> Result<T, StoreError> {
    serde_json::from_str(s).map_err(|e| StoreError::Corrupt(format!("{column}: {e}")))
}

/// A value written into a JSON column.
fn to_json(value: &impl Serialize) -> Result<String, StoreError> {
    serde_json::to_string(value).map_err(|e| StoreError::Corrupt(e.to_string()))
}

/// Coordinator restarts a training run may be interrupted by: the one that would
/// make it this many fails it instead of resuming it.
pub const MAX_TRAINING_RESTARTS: i64 = 3;

impl Store {
    /// Creates a queued training run unless one is queued or running for the campaign.
    ///
    /// # Errors
    /// SQL failure; `Ok(None)` when another run is active.
    pub async fn create_training_run(
        &self,
        campaign_id: i64,
        request: &TrainingRequest,
    ) -> Result<Option<i64>, StoreError> {
        let request = to_json(request)?;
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
        .bind(&request)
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
    pub async fn training_run(&self, id: i64) -> Result<Option<TrainingRun>, StoreError> {
        let row: Option<RunRow> = sqlx::query_as(
            "SELECT id, campaign_id, status, request_json, epoch, metrics_json, error, restarts, dir, created_ms, started_ms, finished_ms, phase FROM training_runs WHERE id = ?",
        )
        .bind(id)
        .fetch_optional(&self.read)
        .await?;
        let last_epoch = match &row {
            Some(r) => self.training_history_upto(r.id, r.epoch).await?,
            None => None,
        };
        row.map(|r| {
            Ok(TrainingRun {
                id: r.id,
                campaign_id: r.campaign_id,
                status: TrainingStatus::parse(&r.status)
                    .ok_or_else(|| StoreError::Corrupt(format!("training status {}", r.status)))?,
                request: parse_json("request_json", &r.request_json)?,
                epoch: r.epoch,
                last_epoch,
                metrics: r
                    .metrics_json
                    .as_deref()
                    .map(|m| parse_json("metrics_json", m))
                    .transpose()?,
                error: r.error,
                restarts: r.restarts,
                dir: r.dir,
                created_ms: r.created_ms,
                started_ms: r.started_ms,
                finished_ms: r.finished_ms,
                phase: r.phase,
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
        // A run that every start resumes into the same end (a hang, a crash that takes
        // the coordinator with it) is failed rather than resumed for ever.
        sqlx::query(
            "UPDATE training_runs SET status = 'failed', finished_ms = ?1, \
             error = 'interrupted by ' || (restarts + 1) || ' coordinator restarts without finishing: not resumed again' \
             WHERE status = 'running' AND restarts + 1 >= ?2",
        )
        .bind(now_ms())
        .bind(MAX_TRAINING_RESTARTS)
        .execute(&self.write)
        .await?;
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
        status: TrainingStatus,
        error: Option<&str>,
        metrics: Option<&TrainingMetrics>,
    ) -> Result<(), StoreError> {
        let now = now_ms();
        let metrics = metrics.map(to_json).transpose()?;
        sqlx::query(
            "UPDATE training_runs SET status = ?1, \
             error = COALESCE(?2, error), metrics_json = COALESCE(?3, metrics_json), \
             started_ms = CASE WHEN ?1 = 'running' THEN ?4 ELSE started_ms END, \
             finished_ms = CASE WHEN ?1 IN ('done', 'failed', 'cancelled') THEN ?4 ELSE finished_ms END \
             WHERE id = ?5",
        )
        .bind(status.as_str())
        .bind(error)
        .bind(metrics)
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
        metrics: &TrainingMetrics,
    ) -> Result<(), StoreError> {
        sqlx::query("UPDATE training_runs SET metrics_json = ? WHERE id = ?")
            .bind(to_json(metrics)?)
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

    /// Records the epochs a run reports after an epoch ends: the new ones (with a
    /// resumed run's first report, those of its checkpoint), each a row of its own.
    /// Rows from the first reported epoch on are replaced, so that a run resumed from
    /// an earlier checkpoint than the database had reached keeps one history.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_progress(
        &self,
        id: i64,
        epoch: usize,
        records: &[EpochRecord],
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        if let Some(first) = records.first() {
            sqlx::query("DELETE FROM training_epochs WHERE run_id = ? AND epoch >= ?")
                .bind(id)
                .bind(first.epoch as i64)
                .execute(&mut *tx)
                .await?;
        }
        for r in records {
            // SQLite stores a NaN as NULL; it reads back as NaN.
            let finite = |v: f64| v.is_finite().then_some(v);
            sqlx::query(
                "INSERT OR REPLACE INTO training_epochs \
                 (run_id, epoch, train_loss, validation_loss, seconds, learning_rate) \
                 VALUES (?, ?, ?, ?, ?, ?)",
            )
            .bind(id)
            .bind(r.epoch as i64)
            .bind(finite(r.train_loss))
            .bind(finite(r.validation_loss))
            .bind(if r.seconds.is_finite() {
                r.seconds
            } else {
                0.0
            })
            .bind(if r.learning_rate.is_finite() {
                r.learning_rate
            } else {
                0.0
            })
            .execute(&mut *tx)
            .await?;
        }
        sqlx::query("UPDATE training_runs SET epoch = ? WHERE id = ?")
            .bind(epoch as i64)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(())
    }

    /// The last recorded epoch of run `id` at or before `epoch`.
    ///
    /// # Errors
    /// SQL failure.
    async fn training_history_upto(
        &self,
        id: i64,
        epoch: i64,
    ) -> Result<Option<EpochRecord>, StoreError> {
        let row: Option<(i64,)> = sqlx::query_as(
            "SELECT MAX(epoch) FROM training_epochs WHERE run_id = ? AND epoch <= ? HAVING MAX(epoch) IS NOT NULL",
        )
        .bind(id)
        .bind(epoch)
        .fetch_optional(&self.read)
        .await?;
        match row {
            Some((last,)) => Ok(self.training_history(id, last - 1, 1).await?.pop()),
            None => Ok(None),
        }
    }

    /// Up to `limit` epochs of run `id` after epoch `after` (0: from the first), in
    /// order.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn training_history(
        &self,
        id: i64,
        after: i64,
        limit: i64,
    ) -> Result<Vec<EpochRecord>, StoreError> {
        let rows: Vec<EpochRow> = sqlx::query_as(
            "SELECT epoch, train_loss, validation_loss, seconds, learning_rate \
             FROM training_epochs WHERE run_id = ? AND epoch > ? ORDER BY epoch LIMIT ?",
        )
        .bind(id)
        .bind(after)
        .bind(limit)
        .fetch_all(&self.read)
        .await?;
        Ok(rows
            .into_iter()
            .map(
                |(epoch, train, validation, seconds, learning_rate)| EpochRecord {
                    epoch: usize::try_from(epoch).unwrap_or(0),
                    train_loss: train.unwrap_or(f64::NAN),
                    validation_loss: validation.unwrap_or(f64::NAN),
                    seconds,
                    learning_rate,
                },
            )
            .collect())
    }
}
