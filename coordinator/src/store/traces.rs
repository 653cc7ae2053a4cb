//! Accepted traces: where each one's file is, its acceptance with the case's
//! completion in one transaction, and the done cases a dataset is built from.

use std::path::PathBuf;

use proto::CaseRecord;

use super::{Store, StoreError, index_of, kind_of};
use crate::now_ms;

/// A stored trace's location and checksum.
#[derive(Debug, Clone)]
pub struct StoredTrace {
    /// File.
    pub path: PathBuf,
    /// CRC-32.
    pub crc32: u32,
}

/// What the row of an accepted trace records.
#[derive(Debug, Clone)]
pub struct TraceRecord<'a> {
    /// File, relative to the data directory (already written and synced).
    pub relative_path: &'a str,
    /// Samples per channel.
    pub samples: usize,
    /// Output step [s].
    pub dt_s: f64,
    /// CRC-32 of the unpacked binary trace.
    pub crc32: u32,
    /// Size of the file [bytes].
    pub bytes: usize,
    /// The worker's wall time of the simulation [s].
    pub sim_wall_s: Option<f64>,
}

/// The trace columns of a trace row.
#[derive(sqlx::FromRow)]
struct TraceRow {
    path: String,
    crc32: i64,
}

/// A done case joined with its trace.
#[derive(sqlx::FromRow)]
struct DoneRow {
    id: i64,
    kind: String,
    idx: i64,
    r1: f64,
    r2: f64,
    r3: f64,
    path: String,
}

impl Store {
    /// The accepted trace of a case.
    ///
    /// # Errors
    /// SQL failure, or a CRC that is not 32 bits.
    pub async fn trace_of(&self, case_id: i64) -> Result<Option<StoredTrace>, StoreError> {
        let row: Option<TraceRow> =
            sqlx::query_as("SELECT path, crc32 FROM traces WHERE case_id = ?")
                .bind(case_id)
                .fetch_optional(&self.read)
                .await?;
        row.map(|r| {
            Ok(StoredTrace {
                path: self.data_dir.join(r.path),
                crc32: u32::try_from(r.crc32)
                    .map_err(|_| StoreError::Corrupt(format!("crc32 {}", r.crc32)))?,
            })
        })
        .transpose()
    }

    /// Accepts the trace `record` for the lease `token`, if the lease is still live:
    /// the case becomes done and the trace row is stored, atomically. `false` (and
    /// nothing changed) when the lease is no longer live.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn accept_trace(
        &self,
        token: &str,
        case_id: i64,
        record: &TraceRecord<'_>,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        let done = sqlx::query(
            "UPDATE cases SET status = 'done', finished_ms = ?, sim_wall_s = ?, lease_expires_ms = NULL \
             WHERE id = ? AND lease_token = ? AND status = 'leased' AND lease_expires_ms > ?",
        )
        .bind(now)
        .bind(record.sim_wall_s)
        .bind(case_id)
        .bind(token)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() != 1 {
            return Ok(false);
        }
        sqlx::query("INSERT INTO traces (case_id, channels, samples, dt_s, crc32, bytes, path, uploaded_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
            .bind(case_id)
            .bind(proto::trace::CHANNELS as i64)
            .bind(record.samples as i64)
            .bind(record.dt_s)
            .bind(i64::from(record.crc32))
            .bind(record.bytes as i64)
            .bind(record.relative_path)
            .bind(now)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Every done case of a campaign with its trace file (a path under the data
    /// directory).
    ///
    /// # Errors
    /// SQL failure.
    pub async fn done_cases(&self, campaign_id: i64) -> Result<Vec<CaseRecord>, StoreError> {
        let rows: Vec<DoneRow> = sqlx::query_as(
            "SELECT c.id, c.kind, c.idx, c.r1, c.r2, c.r3, t.path FROM cases c JOIN traces t ON t.case_id = c.id \
             WHERE c.campaign_id = ? AND c.status = 'done' ORDER BY c.id",
        )
        .bind(campaign_id)
        .fetch_all(&self.read)
        .await?;
        let meta = self.campaign_meta(campaign_id).await?;
        rows.into_iter()
            .map(|r| {
                let (kind, index) = (kind_of(&r.kind)?, index_of(r.idx)?);
                let sea = meta.as_ref().map(|m| m.spec.sea_for(kind, index));
                Ok(CaseRecord {
                    id: r.id,
                    kind,
                    index,
                    reductions: [r.r1, r.r2, r.r3],
                    wave_seed: sea.map(|s| s.seed),
                    sea_state: sea,
                    trace: self.data_dir.join(r.path).display().to_string(),
                })
            })
            .collect()
    }
}
