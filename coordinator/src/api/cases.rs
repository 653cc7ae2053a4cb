//! Cases: paginated listing, one case, its stored trace.

use axum::extract::rejection::QueryRejection;
use axum::extract::{Path, Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use proto::api::{CaseInfo, CasePage, CaseStatus};
use proto::{CaseKind, Trace};
use serde::Deserialize;

use super::{AnyToken, ApiError, AppState, query_rejection};
use crate::store::CaseFilter;

/// Default page size.
const DEFAULT_LIMIT: u32 = 100;

/// Query of `GET /v1/cases`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    campaign: Option<i64>,
    status: Option<String>,
    kind: Option<String>,
    limit: Option<u32>,
    after: Option<i64>,
}

/// `GET /v1/cases?campaign=&status=&kind=grid|lhs&limit=&after=`.
pub async fn list(
    State(state): State<AppState>,
    _auth: AnyToken,
    query: Result<Query<ListQuery>, QueryRejection>,
) -> Result<axum::Json<CasePage>, ApiError> {
    let Query(q) = query.map_err(|e| query_rejection(&e))?;
    let status = q
        .status
        .as_deref()
        .map(|s| {
            CaseStatus::parse(s).ok_or_else(|| {
                ApiError::invalid_field("status", "must be queued, leased, done or failed")
            })
        })
        .transpose()?;
    let kind = match q.kind.as_deref() {
        None => None,
        Some("grid") => Some(CaseKind::Grid),
        Some("lhs") => Some(CaseKind::Lhs),
        Some(_) => return Err(ApiError::invalid_field("kind", "must be grid or lhs")),
    };
    let limit = q.limit.unwrap_or(DEFAULT_LIMIT);
    if !(1..=1000).contains(&limit) {
        return Err(ApiError::invalid_field("limit", "must be in [1, 1000]"));
    }
    let filter = CaseFilter {
        campaign: q.campaign,
        status,
        kind,
        limit,
        after: q.after,
    };
    Ok(axum::Json(state.store.cases(&filter).await?))
}

/// `GET /v1/cases/{id}`.
pub async fn show(
    State(state): State<AppState>,
    _auth: AnyToken,
    Path(id): Path<i64>,
) -> Result<axum::Json<CaseInfo>, ApiError> {
    state
        .store
        .case(id)
        .await?
        .map(axum::Json)
        .ok_or_else(|| ApiError::not_found("case"))
}

/// Query of the trace endpoint.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceQuery {
    format: Option<String>,
}

/// `GET /v1/cases/{id}/trace[?format=bin|packed|csv|json]`: the accepted trace, binary
/// by default; `packed` is the lossless packed form of `proto::packed`.
pub async fn trace(
    State(state): State<AppState>,
    _auth: AnyToken,
    Path(id): Path<i64>,
    query: Result<Query<TraceQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = query.map_err(|e| query_rejection(&e))?;
    let format = q.format.as_deref().unwrap_or("bin");
    if !matches!(format, "bin" | "packed" | "csv" | "json") {
        return Err(ApiError::invalid_field(
            "format",
            "must be bin, packed, csv or json",
        ));
    }
    let stored = state
        .store
        .trace_of(id)
        .await?
        .ok_or_else(|| ApiError::not_found("trace"))?;
    let io = |e: std::io::Error| ApiError::internal(&format!("{}: {e}", stored.path.display()));
    if format == "packed" {
        let raw = tokio::fs::read(&stored.path).await.map_err(io)?;
        let packed = if proto::packed::is_packed(&raw) {
            raw
        } else {
            proto::packed::pack(&raw).map_err(|e| ApiError::internal(&e))?
        };
        return Ok(([(header::CONTENT_TYPE, proto::packed::PACKED_MIME)], packed).into_response());
    }
    let bytes = crate::trace_file::read_async(&stored.path)
        .await
        .map_err(io)?;
    if format == "bin" {
        return Ok(([(header::CONTENT_TYPE, proto::trace::BINARY_MIME)], bytes).into_response());
    }
    let trace = Trace::from_bytes(&bytes).map_err(|e| ApiError::internal(&e))?;
    Ok(match format {
        "csv" => ([(header::CONTENT_TYPE, "text/csv")], trace.to_csv()).into_response(),
        _ => (StatusCode::OK, axum::Json(trace)).into_response(),
    })
}
