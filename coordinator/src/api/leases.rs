//! The worker protocol: register, lease (long-poll), heartbeat, upload, failure,
//! release.

use std::time::{Duration, Instant};

use axum::body::Bytes;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use proto::api::{
    CaseStatus, FailureRecorded, FailureReport, LeaseExtended, LeaseGrant, LeaseRequest,
    RegisterWorker, SIM_WALL_HEADER, UploadAccepted, WorkerRegistered,
};

use super::openapi::{BadRequest, CredentialErrors, JsonBodyErrors, TraceBodyErrors};
use super::{ApiError, ApiJson, ApiPath, AppState, WorkerToken, body};
use crate::config::{MAX_LEASE_WAIT, TRACE_BODY_LIMIT_BYTES};
use crate::metrics::Metrics;
use crate::now_ms;
use crate::store::{TraceRecord, random_hex};

/// Random bytes naming one upload attempt's file.
const ATTEMPT_ID_BYTES: usize = 8;
/// Longest failure reason stored [bytes].
const MAX_REASON_BYTES: usize = 4096;
/// Why a lease operation was refused: `stale_lease` (409).
const STALE_LEASE: &str = "lease is not held (expired, released or superseded)";
/// Why an upload was refused after acceptance: `trace_conflict` (409).
const TRACE_CONFLICT: &str = "case already has a different accepted trace";
/// A long-polling lease re-checks the queue at least this often (a wake-up can be
/// missed between a failed claim and the wait).
const POLL_RECHECK: Duration = Duration::from_millis(500);

fn stale() -> ApiError {
    ApiError::new(StatusCode::CONFLICT, "stale_lease", STALE_LEASE)
}

/// Register a worker: the id it leases with and the lease time-to-live.
#[utoipa::path(post, path = "/v1/workers", tag = "workers", security(("bearer" = [])),
    request_body = RegisterWorker,
    responses(
        (status = 201, description = "Registered", body = WorkerRegistered),
        CredentialErrors,
        JsonBodyErrors,
    ))]
pub async fn register(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiJson(req): ApiJson<RegisterWorker>,
) -> Result<(StatusCode, axum::Json<WorkerRegistered>), ApiError> {
    if req.name.is_empty() || req.name.chars().count() > 200 {
        return Err(ApiError::invalid_field("name", "must be 1–200 characters"));
    }
    if !(1..=1024).contains(&req.jobs) {
        return Err(ApiError::invalid_field("jobs", "must be in [1, 1024]"));
    }
    let worker_id = state.store.register_worker(&req.name, req.jobs).await?;
    tracing::info!(worker = %worker_id, name = %req.name, jobs = req.jobs, "worker registered");
    Ok((
        StatusCode::CREATED,
        axum::Json(WorkerRegistered {
            worker_id,
            lease_ttl_s: state.config.lease_ttl.as_secs(),
        }),
    ))
}

/// Lease the next queued case, waiting up to `wait_s` for one (long poll); 204 when
/// none came, with the cases still unfinished in a header.
#[utoipa::path(post, path = "/v1/leases", tag = "workers", security(("bearer" = [])),
    request_body = LeaseRequest,
    responses(
        (status = 200, description = "A case to simulate, under a lease", body = LeaseGrant),
        (status = 204, description = "No case within the wait",
            headers(("x-moorfarm-unfinished" = u64, description = "Queued and leased cases left on the coordinator"))),
        CredentialErrors,
        JsonBodyErrors,
    ))]
pub async fn lease(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiJson(req): ApiJson<LeaseRequest>,
) -> Result<Response, ApiError> {
    if !state.store.worker_exists(&req.worker_id).await? {
        return Err(ApiError::invalid_field(
            "worker_id",
            "unknown worker: register first",
        ));
    }
    if req.wait_s > MAX_LEASE_WAIT.as_secs() {
        return Err(ApiError::invalid_field(
            "wait_s",
            format!("must be at most {} s", MAX_LEASE_WAIT.as_secs()),
        ));
    }
    let deadline = Instant::now() + Duration::from_secs(req.wait_s);
    loop {
        // Register interest before claiming, so a wake-up between the claim and the
        // wait is not lost.
        let notified = state.work_available.notified();
        let claimed = {
            let _urgent = state.writer_priority.urgent();
            state
                .store
                .lease(&req.worker_id, state.config.lease_ttl)
                .await?
        };
        if let Some(grant) = claimed {
            Metrics::inc(&state.metrics.leases_granted);
            return Ok(axum::Json(grant).into_response());
        }
        let now = Instant::now();
        if now >= deadline {
            let counts = state.store.counts(None).await?;
            let unfinished = counts.queued + counts.leased;
            return Ok((
                StatusCode::NO_CONTENT,
                [(proto::api::UNFINISHED_HEADER, unfinished.to_string())],
            )
                .into_response());
        }
        let _ = tokio::time::timeout((deadline - now).min(POLL_RECHECK), notified).await;
    }
}

/// Extend a live lease; 409 when it is no longer held.
#[utoipa::path(post, path = "/v1/leases/{token}/heartbeat", tag = "workers", security(("bearer" = [])),
    params(("token" = String, Path, description = "Lease token")),
    responses(
        (status = 200, description = "Extended", body = LeaseExtended),
        (status = 400, response = BadRequest),
        CredentialErrors,
        (status = 409, description = "The lease is not held (expired, released or superseded)", body = proto::api::ErrorBody),
    ))]
pub async fn heartbeat(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiPath(token): ApiPath<String>,
) -> Result<axum::Json<LeaseExtended>, ApiError> {
    let extended = {
        let _urgent = state.writer_priority.urgent();
        state
            .store
            .heartbeat(&token, state.config.lease_ttl)
            .await?
    };
    extended
        .map(|expires_ms| axum::Json(LeaseExtended { expires_ms }))
        .ok_or_else(stale)
}

/// Upload the trace of a held lease (binary layout or its packed form, at most
/// 16 MiB). 201 when accepted; 200 with `duplicate: true` for the same trace again;
/// 409 for a stale lease or a different trace after acceptance; 422 for an invalid
/// trace or one of another shape than the campaign's.
#[utoipa::path(put, path = "/v1/leases/{token}/trace", tag = "workers", security(("bearer" = [])),
    params(("token" = String, Path, description = "Lease token")),
    request_body(description = "The trace", content(
        (super::openapi::Binary = "application/x-moorfarm-trace"),
        (super::openapi::Binary = "application/x-moorfarm-trace-lz4"),
        (super::openapi::Binary = "application/octet-stream"),
    )),
    responses(
        (status = 201, description = "Accepted: the case is done", body = UploadAccepted),
        (status = 200, description = "The same trace was accepted before", body = UploadAccepted),
        (status = 400, response = BadRequest),
        CredentialErrors,
        (status = 409, description = "Stale lease, or another trace already accepted", body = proto::api::ErrorBody),
        TraceBodyErrors,
    ))]
pub async fn upload(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiPath(token): ApiPath<String>,
    headers: HeaderMap,
    body: axum::body::Body,
) -> Result<Response, ApiError> {
    let result = upload_inner(&state, &token, &headers, body).await;
    match &result {
        Ok(_) => {}
        Err(e) if e.status.is_client_error() => Metrics::inc(&state.metrics.uploads_rejected),
        Err(_) => {}
    }
    result
}

async fn upload_inner(
    state: &AppState,
    token: &str,
    headers: &HeaderMap,
    body: axum::body::Body,
) -> Result<Response, ApiError> {
    // Reading takes no core: it holds only a read slot, within the body deadline.
    let received = body::read_limited(state, body, TRACE_BODY_LIMIT_BYTES).await?;
    // Bounded concurrency for the core-bound part: bodies are validated a few at a
    // time, so that a burst of uploads cannot crowd out leases and heartbeats.
    let permit = state
        .upload_permits
        .acquire()
        .await
        .map_err(|e| ApiError::internal(&e))?;
    // A packed upload (what workers send) is validated without being unpacked whole
    // and stored as it came; a plain one is validated in place.
    let packed = proto::packed::is_packed(&received);
    let checked = if packed {
        proto::packed::check(&received, TRACE_BODY_LIMIT_BYTES).map_err(|e| e.to_string())
    } else {
        proto::trace_check::TraceCheck::whole(&received).map_err(|e| e.to_string())
    }
    .map_err(|e| ApiError::invalid_field("trace", e))?;
    // Stored sizes are the unpacked trace's.
    let (samples, dt_s, crc, size) = (checked.samples, checked.dt_s, checked.crc32, checked.bytes);
    // The core-bound part is over; the statements below go after leases and
    // heartbeats (see `priority`).
    drop(permit);
    let holder = {
        let _turn = state.writer_priority.yield_to_urgent().await;
        state.store.lease_holder(token).await?.ok_or_else(stale)?
    };
    if holder.status == CaseStatus::Done {
        return duplicate_or_conflict(state, holder.case_id, crc).await;
    }
    if holder.status != CaseStatus::Leased || holder.expires_ms.is_none_or(|e| e <= now_ms()) {
        return Err(stale());
    }
    let meta = state
        .store
        .campaign_meta(holder.campaign_id)
        .await?
        .ok_or_else(|| ApiError::internal(&"campaign of a leased case is missing"))?;
    let settings = meta.spec.settings;
    let expected = settings.sample_count();
    if samples != expected {
        return Err(ApiError::invalid_field(
            "trace",
            format!("shape 9 × {samples} does not match the campaign's 9 × {expected}"),
        ));
    }
    if (dt_s - settings.dt_s).abs() > 1e-9 * settings.dt_s {
        return Err(ApiError::invalid_field(
            "trace",
            format!("step {dt_s} s is not the campaign's {} s", settings.dt_s),
        ));
    }
    let sim_wall_s = headers
        .get(SIM_WALL_HEADER)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0);
    // A file of this attempt's own (concurrent or retried uploads on one lease each
    // write theirs), on disk before the commit that makes it the case's trace; an
    // attempt that does not commit deletes its own file and no other.
    let extension = if packed {
        proto::packed::PACKED_EXTENSION
    } else {
        "mftr"
    };
    let relative = format!(
        "traces/{}/{}-{}.{extension}",
        holder.campaign_id,
        holder.case_id,
        random_hex(ATTEMPT_ID_BYTES)
    );
    let path = state.store.data_dir().join(&relative);
    write_durably(path.clone(), received)
        .await
        .map_err(|e| ApiError::internal(&format!("{}: {e}", path.display())))?;
    let turn = state.writer_priority.yield_to_urgent().await;
    let accepted = state
        .store
        .accept_trace(
            token,
            holder.case_id,
            &TraceRecord {
                relative_path: &relative,
                samples,
                dt_s,
                crc32: crc,
                bytes: size,
                sim_wall_s,
            },
        )
        .await;
    drop(turn);
    let accepted = match accepted {
        Ok(a) => a,
        Err(e) => {
            let _ = tokio::fs::remove_file(&path).await;
            return Err(e.into());
        }
    };
    if accepted {
        Metrics::inc(&state.metrics.uploads_accepted);
        return Ok((
            StatusCode::CREATED,
            axum::Json(UploadAccepted {
                case_id: holder.case_id,
                crc32: crc,
                duplicate: false,
            }),
        )
            .into_response());
    }
    let _ = tokio::fs::remove_file(&path).await;
    // A concurrent identical upload may have won: acknowledge it.
    match state.store.lease_holder(token).await? {
        Some(h) if h.status == CaseStatus::Done => {
            duplicate_or_conflict(state, h.case_id, crc).await
        }
        _ => Err(stale()),
    }
}

async fn duplicate_or_conflict(
    state: &AppState,
    case_id: i64,
    crc: u32,
) -> Result<Response, ApiError> {
    let stored = state.store.trace_of(case_id).await?;
    match stored {
        Some(s) if s.crc32 == crc => {
            Metrics::inc(&state.metrics.uploads_duplicate);
            Ok((
                StatusCode::OK,
                axum::Json(UploadAccepted {
                    case_id,
                    crc32: crc,
                    duplicate: true,
                }),
            )
                .into_response())
        }
        _ => Err(ApiError::new(
            StatusCode::CONFLICT,
            "trace_conflict",
            TRACE_CONFLICT,
        )),
    }
}

/// Writes `bytes` to a new file `path` on the blocking pool (no copy of the body) and
/// syncs it and its folder, so that the row committed next never points at a file a
/// power loss could empty or unlink. `create_new`: an attempt never overwrites.
async fn write_durably(path: std::path::PathBuf, bytes: Bytes) -> std::io::Result<()> {
    tokio::task::spawn_blocking(move || {
        use std::io::Write as _;
        let dir = path
            .parent()
            .ok_or_else(|| std::io::Error::other("trace path without a folder"))?;
        // A campaign's first trace makes its folder: the folder's own entry is synced
        // too, or a power loss could drop the folder with the file in it.
        if !dir.exists() {
            std::fs::create_dir_all(dir)?;
            if let Some(parent) = dir.parent() {
                std::fs::File::open(parent)?.sync_all()?;
            }
        }
        let written = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .and_then(|mut f| {
                f.write_all(&bytes)?;
                f.sync_all()
            })
            .and_then(|()| std::fs::File::open(dir)?.sync_all());
        if written.is_err() {
            let _ = std::fs::remove_file(&path);
        }
        written
    })
    .await
    .map_err(std::io::Error::other)?
}

/// Report a failed simulation with its reason: the case is queued again, or failed
/// after its attempts.
#[utoipa::path(post, path = "/v1/leases/{token}/failure", tag = "workers", security(("bearer" = [])),
    params(("token" = String, Path, description = "Lease token")),
    request_body = FailureReport,
    responses(
        (status = 200, description = "Recorded; what became of the case", body = FailureRecorded),
        CredentialErrors,
        JsonBodyErrors,
        (status = 409, description = "The lease is not held", body = proto::api::ErrorBody),
    ))]
pub async fn failure(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiPath(token): ApiPath<String>,
    ApiJson(report): ApiJson<FailureReport>,
) -> Result<axum::Json<FailureRecorded>, ApiError> {
    if report.reason.trim().is_empty() {
        return Err(ApiError::invalid_field("reason", "must not be empty"));
    }
    let mut reason = report.reason;
    if reason.len() > MAX_REASON_BYTES {
        let mut cut = MAX_REASON_BYTES;
        while !reason.is_char_boundary(cut) {
            cut -= 1;
        }
        reason.truncate(cut);
    }
    match state
        .store
        .report_failure(&token, &reason, state.config.max_attempts)
        .await?
    {
        Some(status) => {
            Metrics::inc(&state.metrics.failures_reported);
            if status == CaseStatus::Queued {
                state.work_available.notify_waiters();
            }
            Ok(axum::Json(FailureRecorded { status }))
        }
        None => Err(stale()),
    }
}

/// Give a held case back without counting the attempt (a worker shutting down).
#[utoipa::path(post, path = "/v1/leases/{token}/release", tag = "workers", security(("bearer" = [])),
    params(("token" = String, Path, description = "Lease token")),
    responses(
        (status = 204, description = "Released: the case is queued again"),
        (status = 400, response = BadRequest),
        CredentialErrors,
        (status = 409, description = "The lease is not held", body = proto::api::ErrorBody),
    ))]
pub async fn release(
    State(state): State<AppState>,
    _auth: WorkerToken,
    ApiPath(token): ApiPath<String>,
) -> Result<StatusCode, ApiError> {
    if state.store.release(&token).await? {
        state.work_available.notify_waiters();
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(stale())
    }
}
