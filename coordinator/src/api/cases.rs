//! Cases: paginated listing, one case, its stored trace.

use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use proto::api::{CaseInfo, CasePage, CaseStatus};
use proto::{CaseKind, Trace};
use serde::Deserialize;

use super::openapi::{BadRequest, ByIdErrors, Unauthorized, Unprocessable};
use super::{AnyToken, ApiError, ApiPath, AppState, query_rejection};
use crate::store::CaseFilter;

/// Default page size.
const DEFAULT_LIMIT: u32 = 100;

/// Query of `GET /v1/cases`.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only this campaign's cases.
    campaign: Option<i64>,
    /// Only cases of this status.
    #[param(value_type = Option<CaseStatus>)]
    status: Option<String>,
    /// Only grid or only LHS cases.
    #[param(value_type = Option<CaseKind>)]
    kind: Option<String>,
    /// Page size (default 100).
    #[param(minimum = 1, maximum = 1000)]
    limit: Option<u32>,
    /// Cases with a larger id than this (the previous page's `next_after`).
    after: Option<i64>,
}

/// Cases, a page at a time, by increasing id.
#[utoipa::path(get, path = "/v1/cases", tag = "cases", security(("bearer" = [])),
    params(ListQuery),
    responses(
        (status = 200, description = "A page of cases", body = CasePage),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
        (status = 422, response = Unprocessable),
    ))]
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

/// One case: status, attempts, worker, timings and the reason of every failed attempt.
#[utoipa::path(get, path = "/v1/cases/{id}", tag = "cases", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Case id", example = 1)),
    responses(
        (status = 200, description = "The case", body = CaseInfo),
        ByIdErrors,
    ))]
pub async fn show(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<axum::Json<CaseInfo>, ApiError> {
    state
        .store
        .case(id)
        .await?
        .map(axum::Json)
        .ok_or_else(|| ApiError::not_found("case"))
}

/// How a stored trace is sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum TraceFormat {
    /// The binary layout of `proto::trace` (`application/x-moorfarm-trace`).
    #[default]
    Bin,
    /// Its lossless packed form (`proto::packed`, ≈ 1.8× smaller).
    Packed,
    /// CSV with a header row.
    Csv,
    /// JSON `{"dt_s", "channels"}`.
    Json,
}

/// Query of the trace endpoint.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct TraceQuery {
    /// The encoding (default `bin`).
    format: Option<TraceFormat>,
}

/// The accepted trace of a case: binary by default, or packed, CSV or JSON.
#[utoipa::path(get, path = "/v1/cases/{id}/trace", tag = "cases", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Case id", example = 1), TraceQuery),
    responses(
        (status = 200, description = "The trace",
            content(
                (super::openapi::Binary = "application/x-moorfarm-trace"),
                (super::openapi::Binary = "application/x-moorfarm-trace-lz4"),
                (String = "text/csv"),
                (Trace = "application/json"),
            )),
        ByIdErrors,
    ))]
pub async fn trace(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
    query: Result<Query<TraceQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(q) = query.map_err(|e| query_rejection(&e))?;
    let format = q.format.unwrap_or_default();
    let stored = state
        .store
        .trace_of(id)
        .await?
        .ok_or_else(|| ApiError::not_found("trace"))?;
    let io = |e: std::io::Error| ApiError::internal(&format!("{}: {e}", stored.path.display()));
    if format == TraceFormat::Packed {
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
    if format == TraceFormat::Bin {
        return Ok(([(header::CONTENT_TYPE, proto::trace::BINARY_MIME)], bytes).into_response());
    }
    let trace = Trace::from_bytes(&bytes).map_err(|e| ApiError::internal(&e))?;
    Ok(match format {
        TraceFormat::Csv => ([(header::CONTENT_TYPE, "text/csv")], trace.to_csv()).into_response(),
        _ => (StatusCode::OK, axum::Json(trace)).into_response(),
    })
}
