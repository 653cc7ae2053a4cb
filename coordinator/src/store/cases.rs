//! Case listings: pages by campaign, status and kind, one case, every case of a
//! campaign — each with its attempts' failure reasons and its wave seed.

use proto::CaseKind;
use proto::api::{CaseInfo, CasePage, CaseStatus};

use super::{CaseKeyRow, Store, StoreError, index_of, kind_of, status_of};

/// Largest page of the case listing.
const MAX_PAGE: u32 = 1000;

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

/// The listing columns of a case.
#[derive(sqlx::FromRow)]
struct CaseRow {
    #[sqlx(flatten)]
    key: CaseKeyRow,
    status: String,
    attempts: i64,
    worker_id: Option<String>,
    leased_ms: Option<i64>,
    finished_ms: Option<i64>,
    sim_wall_s: Option<f64>,
}

/// The columns of [`CaseRow`], in order.
const CASE_COLUMNS: &str = "id, campaign_id, kind, idx, r1, r2, r3, status, attempts, worker_id, leased_ms, finished_ms, sim_wall_s";

impl Store {
    /// A page of cases.
    ///
    /// # Errors
    /// SQL failure.
    pub async fn cases(&self, f: &CaseFilter) -> Result<CasePage, StoreError> {
        let limit = i64::from(f.limit.clamp(1, MAX_PAGE));
        let rows: Vec<CaseRow> = sqlx::query_as(&format!(
            "SELECT {CASE_COLUMNS} FROM cases WHERE (?1 IS NULL OR campaign_id = ?1) \
             AND (?2 IS NULL OR status = ?2) AND (?3 IS NULL OR kind = ?3) AND id > ?4 \
             ORDER BY id LIMIT ?5",
        ))
        .bind(f.campaign)
        .bind(f.status.map(CaseStatus::as_str))
        .bind(f.kind.map(CaseKind::as_str))
        .bind(f.after.unwrap_or(0))
        .bind(limit + 1)
        .fetch_all(&self.read)
        .await?;
        let more = rows.len() as i64 > limit;
        let mut cases = Vec::with_capacity(rows.len());
        for r in rows.into_iter().take(limit as usize) {
            cases.push(self.case_info(r).await?);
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
        let row: Option<CaseRow> =
            sqlx::query_as(&format!("SELECT {CASE_COLUMNS} FROM cases WHERE id = ?"))
                .bind(id)
                .fetch_optional(&self.read)
                .await?;
        match row {
            Some(r) => Ok(Some(self.case_info(r).await?)),
            None => Ok(None),
        }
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
                    limit: MAX_PAGE,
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

    /// The case of a row, with its failure reasons and the seed of its wave train.
    async fn case_info(&self, r: CaseRow) -> Result<CaseInfo, StoreError> {
        let failures: Vec<String> = if r.attempts > 0 {
            sqlx::query_scalar("SELECT reason FROM case_failures WHERE case_id = ? ORDER BY id")
                .bind(r.key.id)
                .fetch_all(&self.read)
                .await?
        } else {
            Vec::new()
        };
        let kind = kind_of(&r.key.kind)?;
        let index = index_of(r.key.idx)?;
        let meta = self
            .campaign_meta(r.key.campaign_id)
            .await?
            .ok_or_else(|| {
                StoreError::Corrupt(format!(
                    "case {}: no campaign {}",
                    r.key.id, r.key.campaign_id
                ))
            })?;
        let sea_state = meta.spec.sea_for(kind, index);
        Ok(CaseInfo {
            id: r.key.id,
            campaign_id: r.key.campaign_id,
            kind,
            index,
            reductions: [r.key.r1, r.key.r2, r.key.r3],
            wave_seed: sea_state.seed,
            sea_state,
            status: status_of(&r.status)?,
            attempts: u32::try_from(r.attempts).unwrap_or(0),
            worker: r.worker_id,
            leased_ms: r.leased_ms,
            finished_ms: r.finished_ms,
            sim_wall_s: r.sim_wall_s,
            failures,
        })
    }
}
