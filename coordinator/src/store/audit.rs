//! The start-up audit of the trace files against the database.
//!
//! An accepted trace is written and synced before the commit that records it (see
//! `api::leases`), so after a crash every `traces` row should have its whole file.
//! The audit checks that promise instead of trusting it — a disk that lied about a
//! sync, a file removed by hand, a restored backup — before the server takes requests:
//!
//! - every `done` case's file must exist and pass the same check an upload passes
//!   (shape, finite samples, CRC-32), with the CRC and sample count the row recorded;
//!   a case whose file is missing or corrupt is queued again, the reason recorded as
//!   one of its failures, and the bad file deleted;
//! - every file under `traces/` that no row names (a losing upload attempt, or one
//!   cut off by a crash before its commit) is deleted.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use super::{Store, StoreError};
use crate::now_ms;

/// Unpacked size accepted while auditing [bytes]: any accepted trace fits the upload
/// limit, so a header announcing more is corrupt.
const AUDIT_LIMIT_BYTES: usize = proto::settings::MAX_TRACE_BYTES;

/// What the audit found and did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TraceAudit {
    /// Stored traces checked.
    pub checked: usize,
    /// Cases queued again (file missing or corrupt), with the reason.
    pub requeued: Vec<(i64, String)>,
    /// Unreferenced files deleted (paths relative to the data directory).
    pub orphans_deleted: Vec<String>,
}

/// A trace row to check.
#[derive(sqlx::FromRow)]
struct AuditRow {
    case_id: i64,
    path: String,
    crc32: i64,
    samples: i64,
}

/// The attempt a requeued case had reached.
#[derive(sqlx::FromRow)]
struct AttemptRow {
    attempts: i64,
    worker_id: Option<String>,
}

/// Why the file of a trace row is not that trace, or `None` when it is.
fn verdict(path: &Path, crc32: u32, samples: usize) -> Option<String> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Some("stored trace file is missing".into());
        }
        Err(e) => return Some(format!("stored trace file cannot be read: {e}")),
    };
    let checked = if proto::packed::is_packed(&bytes) {
        proto::packed::check(&bytes, AUDIT_LIMIT_BYTES).map_err(|e| e.to_string())
    } else {
        proto::trace_check::TraceCheck::whole(&bytes).map_err(|e| e.to_string())
    };
    match checked {
        Err(e) => Some(format!("stored trace file is corrupt: {e}")),
        Ok(c) if c.crc32 != crc32 || c.samples != samples => Some(format!(
            "stored trace file is another trace (CRC {:08x}, {} samples; recorded {crc32:08x}, {samples})",
            c.crc32, c.samples
        )),
        Ok(_) => None,
    }
}

/// Every regular file under `dir`, relative to `base`, with `/` separators.
fn files_under(dir: &Path, base: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        let kind = entry.file_type()?;
        let path = entry.path();
        if kind.is_dir() {
            files_under(&path, base, out)?;
        } else if let Ok(rel) = path.strip_prefix(base) {
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
    Ok(())
}

impl Store {
    /// Checks every stored trace file and deletes unreferenced ones (see the module
    /// documentation). Run before serving: it assumes no upload is in flight.
    ///
    /// # Errors
    /// SQL or file-system failure (a bad trace file is not an error: its case is
    /// queued again).
    pub async fn audit_traces(&self) -> Result<TraceAudit, StoreError> {
        let rows: Vec<AuditRow> = sqlx::query_as(
            "SELECT t.case_id, t.path, t.crc32, t.samples FROM traces t JOIN cases c ON c.id = t.case_id \
             WHERE c.status = 'done' ORDER BY t.case_id",
        )
        .fetch_all(&self.write)
        .await?;
        let all_paths: Vec<String> = sqlx::query_scalar("SELECT path FROM traces")
            .fetch_all(&self.write)
            .await?;
        let checked = rows.len();
        // A CRC or sample count out of range cannot match a file: the file is judged bad.
        let entries: Vec<(i64, String, u32, usize)> = rows
            .into_iter()
            .map(|r| {
                (
                    r.case_id,
                    r.path,
                    u32::try_from(r.crc32).unwrap_or(0),
                    usize::try_from(r.samples).unwrap_or(0),
                )
            })
            .collect();
        let data_dir = self.data_dir.clone();
        let (bad, on_disk) = tokio::task::spawn_blocking(move || {
            let bad: Vec<(i64, String, String)> = entries
                .iter()
                .filter_map(|(id, rel, crc, samples)| {
                    verdict(&data_dir.join(rel), *crc, *samples).map(|why| (*id, rel.clone(), why))
                })
                .collect();
            let mut on_disk = Vec::new();
            files_under(&data_dir.join("traces"), &data_dir, &mut on_disk)
                .map(|()| (bad, on_disk))
                .map_err(|source| StoreError::Io {
                    path: data_dir.join("traces"),
                    source,
                })
        })
        .await
        .map_err(|e| StoreError::Corrupt(format!("audit task: {e}")))??;
        let mut audit = TraceAudit {
            checked,
            ..TraceAudit::default()
        };
        for (case_id, rel, why) in bad {
            self.requeue_lost_trace(case_id, &why).await?;
            let _ = std::fs::remove_file(self.data_dir.join(&rel));
            audit.requeued.push((case_id, why));
        }
        let referenced: HashSet<String> = all_paths.into_iter().collect();
        for rel in on_disk {
            if !referenced.contains(&rel) {
                let path: PathBuf = self.data_dir.join(&rel);
                std::fs::remove_file(&path).map_err(|source| StoreError::Io { path, source })?;
                audit.orphans_deleted.push(rel);
            }
        }
        Ok(audit)
    }

    /// Drops the trace row of a done case and queues the case again, recording `why`.
    async fn requeue_lost_trace(&self, case_id: i64, why: &str) -> Result<(), StoreError> {
        let now = now_ms();
        let mut tx = self.write.begin().await?;
        sqlx::query("DELETE FROM traces WHERE case_id = ?")
            .bind(case_id)
            .execute(&mut *tx)
            .await?;
        let row: AttemptRow = sqlx::query_as(
            "UPDATE cases SET status = 'queued', lease_token = NULL, lease_expires_ms = NULL, \
             finished_ms = NULL, sim_wall_s = NULL WHERE id = ? RETURNING attempts, worker_id",
        )
        .bind(case_id)
        .fetch_one(&mut *tx)
        .await?;
        sqlx::query("INSERT INTO case_failures (case_id, attempt, worker_id, reason, at_ms) VALUES (?, ?, ?, ?, ?)")
            .bind(case_id)
            .bind(row.attempts)
            .bind(row.worker_id)
            .bind(format!("{why}; queued again at start-up"))
            .bind(now)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(())
    }
}
