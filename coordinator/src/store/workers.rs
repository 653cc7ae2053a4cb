//! Registered workers.

use super::{Store, StoreError, random_hex};
use crate::now_ms;

impl Store {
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
}
