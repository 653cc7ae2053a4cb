//! Solved hydrodynamic databases (one row per hash, shared by campaigns) and each
//! campaign's database status.

use super::{Store, StoreError};
use crate::now_ms;

/// The hydro columns of a campaign row.
#[derive(sqlx::FromRow)]
struct CampaignHydroRow {
    hydro_hash: Option<String>,
    hydro_status: String,
}

impl Store {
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
        let row: Option<CampaignHydroRow> =
            sqlx::query_as("SELECT hydro_hash, hydro_status FROM campaigns WHERE id = ?")
                .bind(id)
                .fetch_optional(&self.read)
                .await?;
        Ok(row.map(|r| (r.hydro_hash.unwrap_or_default(), r.hydro_status)))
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
}
