//! Key–value settings of the server (the token hashes of this database).

use super::{Store, StoreError};

impl Store {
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
}
