//! Training runs and predictions.

use std::sync::atomic::Ordering;

use axum::body::Bytes;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::openapi::{
    BadRequest, ByIdErrors, CredentialErrors, Forbidden, JsonBodyErrors, NotFound, TraceBodyErrors,
    Unauthorized,
};
use super::{AdminToken, AnyToken, ApiError, ApiPath, AppState};
use proto::training::{
    CasePrediction, EpochRecord, Prediction, TrainingRequest, TrainingRun, TrainingRunCreated,
    TrainingStatus,
};

use crate::training::execute;

/// Checks a training request on its own ([`TrainingRequest::validate`]); `at`
/// prefixes the field names (`train_when_complete.`).
///
/// # Errors
/// 422 naming the first field at fault.
pub fn validate_request(request: &TrainingRequest, at: &str) -> Result<(), ApiError> {
    request.validate().map_err(|e| match e {
        proto::ProtoError::Invalid { field, reason } => {
            ApiError::invalid_field(format!("{at}{field}"), reason)
        }
        other => ApiError::invalid_field(format!("{at}body"), other.to_string()),
    })
}

/// Most cases the test sets of one training run may hold together: as many as one
/// campaign may have.
pub const MAX_TEST_CASES: u64 = proto::api::MAX_CAMPAIGN_CASES;

/// Checks the campaigns a training request names against the store and against
/// the campaign it trains on (`own`: its id, absent while that campaign is being
/// created; `settings`: its records' settings): every test, monitoring and
/// commissioning campaign exists and is another campaign, a CNN's test sets have
/// its records' length, and the commissioning campaign holds the intact platform
/// alone. `at` prefixes the field names (`train_when_complete.`).
///
/// # Errors
/// 422 naming the first field at fault; 409 for a commissioning campaign with no
/// done case yet (only once the run is asked for: a campaign created with
/// `train_when_complete` waits for its own cases anyway).
pub async fn check_campaigns(
    state: &AppState,
    own: Option<i64>,
    settings: &proto::SimSettings,
    request: &TrainingRequest,
    at: &str,
) -> Result<(), ApiError> {
    let ours = settings.sample_count();
    let resolves = |settings: &proto::SimSettings, field: &str| -> Result<(), ApiError> {
        let Some(physics) = &request.physics else {
            return Ok(());
        };
        let nyquist_hz = 0.5 / settings.dt_s;
        match physics
            .features
            .bands_hz
            .iter()
            .find(|[_, hi]| *hi > nyquist_hz)
        {
            Some([lo, hi]) => Err(ApiError::invalid_field(
                field,
                format!(
                    "its records' step of {} s resolves up to {nyquist_hz:.4} Hz, below the feature band {lo}–{hi} Hz (physics.features.bands_hz)",
                    settings.dt_s
                ),
            )),
            None => Ok(()),
        }
    };
    resolves(settings, &format!("{at}physics.features.bands_hz"))?;
    let mut test_cases = 0;
    for (i, test) in request.test_campaigns.iter().enumerate() {
        let field = format!("{at}test_campaigns[{i}].campaign_id");
        if Some(test.campaign_id) == own {
            return Err(ApiError::invalid_field(
                field,
                "is the campaign the model trains on",
            ));
        }
        let other = state
            .store
            .campaign(test.campaign_id)
            .await?
            .ok_or_else(|| ApiError::invalid_field(&field, "no such campaign"))?;
        resolves(&other.spec.settings, &field)?;
        test_cases += other.counts.total();
        if test_cases > MAX_TEST_CASES {
            return Err(ApiError::invalid_field(
                format!("{at}test_campaigns"),
                format!(
                    "the test sets hold {test_cases} cases together; at most {MAX_TEST_CASES} per run (each is read and scored)"
                ),
            ));
        }
        let theirs = other.spec.settings.sample_count();
        // The CNN reads a fixed number of samples; the physics identifier's features
        // come from spectra of any record longer than its segments.
        if theirs != ours && request.physics.is_none() {
            return Err(ApiError::invalid_field(
                field,
                format!("its records have {theirs} samples, the training campaign's {ours}"),
            ));
        }
    }
    for (i, m) in request.monitoring.iter().enumerate() {
        let field = format!("{at}monitoring[{i}].campaign_id");
        if Some(m.campaign_id) == own {
            return Err(ApiError::invalid_field(
                field,
                "is the campaign the model trains on",
            ));
        }
        let other = state
            .store
            .campaign(m.campaign_id)
            .await?
            .ok_or_else(|| ApiError::invalid_field(&field, "no such campaign"))?;
        resolves(&other.spec.settings, &field)?;
    }
    if let Some(c) = request.commissioning {
        let field = format!("{at}commissioning.campaign_id");
        let other = state
            .store
            .campaign(c.campaign_id)
            .await?
            .ok_or_else(|| ApiError::invalid_field(&field, "no such campaign"))?;
        resolves(&other.spec.settings, &field)?;
        let d = other.spec.design;
        let damaged = other.spec.settings.damage_step.is_some();
        if Some(c.campaign_id) == own || d.grid_levels != 1 || d.lhs_cases != 0 || damaged {
            return Err(ApiError::invalid_field(
                field,
                "must be another campaign, of the intact platform alone (design.grid_levels 1, lhs_cases 0, no settings.damage_step)",
            ));
        }
        if own.is_some() && other.counts.done == 0 {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                "dataset_incomplete",
                "the commissioning campaign has no done case yet",
            ));
        }
    }
    Ok(())
}

/// Start a training run on the campaign's dataset (body optional: paper defaults);
/// 409 while the dataset is incomplete (unless `allow_incomplete`) or another run of
/// the campaign is active.
#[utoipa::path(post, path = "/v1/campaigns/{id}/training-runs", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    request_body(content = Option<TrainingRequest>, content_type = "application/json"),
    responses(
        (status = 201, description = "Started", body = TrainingRunCreated),
        CredentialErrors,
        JsonBodyErrors,
        (status = 404, response = NotFound),
        (status = 409, description = "The dataset is incomplete, or a run of the campaign is active", body = proto::api::ErrorBody),
    ))]
pub async fn start(
    State(state): State<AppState>,
    _admin: AdminToken,
    ApiPath(campaign): ApiPath<i64>,
    body: Bytes,
) -> Result<(StatusCode, axum::Json<TrainingRunCreated>), ApiError> {
    let request: TrainingRequest = if body.is_empty() {
        TrainingRequest::default()
    } else {
        super::json_object(&body)?;
        serde_json::from_slice(&body).map_err(|e| ApiError::invalid_field("body", e.to_string()))?
    };
    validate_request(&request, "")?;
    let info = state
        .store
        .campaign(campaign)
        .await?
        .ok_or_else(|| ApiError::not_found("campaign"))?;
    check_campaigns(&state, Some(campaign), &info.spec.settings, &request, "").await?;
    let unfinished = info.counts.queued + info.counts.leased + info.counts.failed;
    if unfinished > 0 && !request.allow_incomplete {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "dataset_incomplete",
            format!(
                "{unfinished} of {} cases are not done (set allow_incomplete to train on the {} done)",
                info.counts.total(),
                info.counts.done
            ),
        ));
    }
    if info.counts.done < 3 {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "dataset_incomplete",
            "fewer than 3 done cases",
        ));
    }
    let id = state
        .store
        .create_training_run(campaign, &request)
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::CONFLICT,
                "training_active",
                "a training run of this campaign is already queued or running",
            )
        })?;
    tokio::spawn(execute(state.store.clone(), state.training.clone(), id));
    Ok((StatusCode::CREATED, axum::Json(TrainingRunCreated { id })))
}

/// Run `id` as clients see it: its error without server paths (runs recorded
/// before errors were redacted as they are stored included).
async fn run_of(state: &AppState, id: i64) -> Result<TrainingRun, ApiError> {
    let mut run = state
        .store
        .training_run(id)
        .await?
        .ok_or_else(|| ApiError::not_found("training run"))?;
    run.error = run
        .error
        .map(|e| crate::redact::server_paths(&e, &[state.store.data_dir()]));
    Ok(run)
}

/// The campaign's training runs, newest first.
#[utoipa::path(get, path = "/v1/campaigns/{id}/training-runs", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    responses(
        (status = 200, description = "The runs", body = Vec<TrainingRun>),
        (status = 400, response = BadRequest),
        (status = 401, response = Unauthorized),
    ))]
pub async fn list(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(campaign): ApiPath<i64>,
) -> Result<axum::Json<Vec<TrainingRun>>, ApiError> {
    let mut runs = Vec::new();
    for id in state.store.training_runs_of(campaign).await? {
        runs.push(run_of(&state, id).await?);
    }
    Ok(axum::Json(runs))
}

/// A training run: status, phase, epoch, losses so far, and its metrics (validation,
/// LHS test, cross-validation) when done.
#[utoipa::path(get, path = "/v1/training-runs/{id}", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Training run id", example = 1)),
    responses(
        (status = 200, description = "The run", body = TrainingRun),
        ByIdErrors,
    ))]
pub async fn show(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<axum::Json<TrainingRun>, ApiError> {
    Ok(axum::Json(run_of(&state, id).await?))
}

/// Most epochs one page of a run's history holds (and its default).
pub const MAX_HISTORY_PAGE: i64 = 10_000;

/// Query of `GET /v1/training-runs/{id}/history`.
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct HistoryQuery {
    /// Epochs after this one (default 0: from the first); a poller passes the last
    /// epoch it has.
    #[param(minimum = 0)]
    after_epoch: Option<i64>,
    /// Most epochs in the answer (default and maximum 10,000).
    #[param(minimum = 1, maximum = 10_000)]
    limit: Option<i64>,
}

/// Training and validation loss per epoch, in order, a page at a time: the epochs
/// after `after_epoch`, at most `limit` of them.
#[utoipa::path(get, path = "/v1/training-runs/{id}/history", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Training run id", example = 1), HistoryQuery),
    responses(
        (status = 200, description = "One record per epoch", body = Vec<EpochRecord>),
        ByIdErrors,
        (status = 422, description = "A query value out of its range", body = proto::api::ErrorBody),
    ))]
pub async fn history(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
    query: Result<axum::extract::Query<HistoryQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<axum::Json<Vec<EpochRecord>>, ApiError> {
    let axum::extract::Query(q) = query.map_err(|e| super::query_rejection(&e))?;
    let after = q.after_epoch.unwrap_or(0);
    if after < 0 {
        return Err(ApiError::invalid_field("after_epoch", "must be ≥ 0"));
    }
    let limit = q.limit.unwrap_or(MAX_HISTORY_PAGE);
    if !(1..=MAX_HISTORY_PAGE).contains(&limit) {
        return Err(ApiError::invalid_field(
            "limit",
            format!("must be in [1, {MAX_HISTORY_PAGE}]"),
        ));
    }
    run_of(&state, id).await?;
    Ok(axum::Json(
        state.store.training_history(id, after, limit).await?,
    ))
}

/// Predicted against actual reductions on the LHS test cases; 409 until the run is
/// done.
#[utoipa::path(get, path = "/v1/training-runs/{id}/predictions", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Training run id", example = 1)),
    responses(
        (status = 200, description = "Predictions of the test cases", body = Vec<CasePrediction>),
        ByIdErrors,
        (status = 409, description = "The run is not done", body = proto::api::ErrorBody),
    ))]
pub async fn predictions(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<Response, ApiError> {
    let run = run_of(&state, id).await?;
    if run.status != TrainingStatus::Done {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_done",
            format!("the run is {}", run.status),
        ));
    }
    let path = state
        .store
        .data_dir()
        .join(&run.dir)
        .join("predictions.json");
    let bytes = tokio::fs::read(&path)
        .await
        .map_err(|e| ApiError::internal(&format!("{}: {e}", path.display())))?;
    Ok(([(header::CONTENT_TYPE, "application/json")], bytes).into_response())
}

/// Stop a running training run after its epoch in progress.
#[utoipa::path(post, path = "/v1/training-runs/{id}/cancel", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Training run id", example = 1)),
    responses(
        (status = 202, description = "The run stops after its epoch"),
        ByIdErrors,
        (status = 403, response = Forbidden),
        (status = 409, description = "The run is not running", body = proto::api::ErrorBody),
    ))]
pub async fn cancel(
    State(state): State<AppState>,
    _admin: AdminToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<StatusCode, ApiError> {
    let run = run_of(&state, id).await?;
    if state.training.cancel(id) {
        Ok(StatusCode::ACCEPTED)
    } else {
        Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_running",
            format!("the run is {}", run.status),
        ))
    }
}

/// A done run's row (a model); 409 while it is not done.
async fn done_model(state: &AppState, id: i64) -> Result<TrainingRun, ApiError> {
    let run = run_of(state, id).await?;
    if run.status != TrainingStatus::Done {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_done",
            format!("model {id} is {}", run.status),
        ));
    }
    Ok(run)
}

/// A trace in a request body: the binary upload layout (packed or not), or JSON
/// `{"dt_s", "channels"}`; 422 naming `trace` when it is not one.
async fn trace_body(
    state: &AppState,
    headers: &HeaderMap,
    body: axum::body::Body,
) -> Result<proto::Trace, ApiError> {
    let body =
        super::body::read_limited(state, body, crate::config::TRACE_BODY_LIMIT_BYTES).await?;
    let json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if json {
        let t: proto::Trace = serde_json::from_slice(&body)
            .map_err(|e| ApiError::invalid_field("trace", e.to_string()))?;
        t.validate()
            .map_err(|e| ApiError::invalid_field("trace", e.to_string()))?;
        Ok(t)
    } else {
        let binary = proto::packed::binary_of(body.to_vec(), crate::config::TRACE_BODY_LIMIT_BYTES)
            .map_err(|e| ApiError::invalid_field("trace", e.to_string()))?;
        proto::Trace::from_bytes(&binary)
            .map_err(|e| ApiError::invalid_field("trace", e.to_string()))
    }
}

/// The three stiffness reductions a trained model reads in a 9 × N trace — with a
/// physics identifier also their 90 % intervals, the probabilities of damage, the
/// verdict and the out-of-distribution flag (the binary
/// upload layout, packed or not, or JSON `{"dt_s", "channels"}`); 422 for a wrong
/// shape or a non-finite value. The model is looked up before the body is read
/// (404/409 cost the client its upload, not the server its memory), and the body has
/// the trace upload's size limit and deadline.
#[utoipa::path(post, path = "/v1/models/{id}/predict", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Model id: the id of a done training run", example = 1), PredictQuery),
    request_body(description = "The trace", content(
        (super::openapi::Binary = "application/x-moorfarm-trace"),
        (super::openapi::Binary = "application/x-moorfarm-trace-lz4"),
        (super::openapi::Binary = "application/octet-stream"),
        (proto::Trace = "application/json"),
    )),
    responses(
        (status = 200, description = "The reductions", body = Prediction),
        ByIdErrors,
        (status = 403, response = Forbidden),
        (status = 409, description = "The run is not done", body = proto::api::ErrorBody),
        TraceBodyErrors,
    ))]
pub async fn predict(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
    query: Result<axum::extract::Query<PredictQuery>, axum::extract::rejection::QueryRejection>,
    headers: HeaderMap,
    body: axum::body::Body,
) -> Result<axum::Json<Prediction>, ApiError> {
    let axum::extract::Query(q) = query.map_err(|e| super::query_rejection(&e))?;
    let baseline = offsets(q.tension_offset_kn.as_deref())?;
    let run = done_model(&state, id).await?;
    let trace = trace_body(&state, &headers, body).await?;
    let dir = state.store.data_dir().join(&run.dir);
    let training = state.training.clone();
    let _permit = super::compute::permit(&state).await?;
    let result = tokio::task::spawn_blocking(move || {
        let model = training.model(id, &dir)?;
        model
            .predict(&trace, baseline.as_ref())
            .map_err(|e| format!("422:{}:{}", e.field, e.reason))
    })
    .await
    .map_err(|e| ApiError::internal(&e))?;
    match result {
        Ok(p) => Ok(axum::Json(p)),
        Err(e) if e.starts_with("422:") => {
            let (field, reason) = e[4..].split_once(':').unwrap_or(("trace", &e[4..]));
            Err(ApiError::invalid_field(field, reason))
        }
        Err(e) => Err(ApiError::internal(&e)),
    }
}

/// Query of `POST /v1/models/{id}/predict`.
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct PredictQuery {
    /// The platform's load-cell offsets, lines 1–3, comma-separated [kN]: its
    /// baseline's `tension_offset_kn` (`POST /v1/models/{id}/baseline`), which an
    /// identifier referenced to commissioning needs and every other model refuses.
    #[param(example = "1.2,-0.4,3.1")]
    tension_offset_kn: Option<String>,
}

/// Most lines a baseline may name.
const MAX_BASELINE_LINES: usize = 16;

/// The baseline a `tension_offset_kn` query gives: finite numbers, comma-separated;
/// 422 naming the field otherwise.
fn offsets(text: Option<&str>) -> Result<Option<proto::identification::Baseline>, ApiError> {
    let Some(text) = text else {
        return Ok(None);
    };
    let invalid = || {
        ApiError::invalid_field(
            "tension_offset_kn",
            format!("must be 1 to {MAX_BASELINE_LINES} finite numbers [kN], comma-separated"),
        )
    };
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(invalid)?;
    if values.is_empty() || values.len() > MAX_BASELINE_LINES {
        return Err(invalid());
    }
    Ok(Some(proto::identification::Baseline {
        records: 1,
        tension_offset_kn: values,
    }))
}

/// A platform's baseline from one of its commissioning records (intact lines, the
/// instruments it keeps), for an identifier referenced to commissioning: each load
/// cell's constant offset as the record shows it [kN]. Average the offsets of several
/// commissioning records (in several seas) and pass them to `predict` and `monitor`
/// as `tension_offset_kn`. 409 for a model that is not referenced to commissioning or
/// a run not done; 422 for a trace it cannot read.
#[utoipa::path(post, path = "/v1/models/{id}/baseline", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Model id: the id of a done physics training run referenced to commissioning", example = 1)),
    request_body(description = "A commissioning record", content(
        (super::openapi::Binary = "application/x-moorfarm-trace"),
        (super::openapi::Binary = "application/x-moorfarm-trace-lz4"),
        (super::openapi::Binary = "application/octet-stream"),
        (proto::Trace = "application/json"),
    )),
    responses(
        (status = 200, description = "The platform's baseline from this record", body = proto::identification::Baseline),
        ByIdErrors,
        (status = 403, response = Forbidden),
        (status = 409, description = "The run is not done, or its model is not referenced to commissioning", body = proto::api::ErrorBody),
        TraceBodyErrors,
    ))]
pub async fn baseline(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
    headers: HeaderMap,
    body: axum::body::Body,
) -> Result<axum::Json<proto::identification::Baseline>, ApiError> {
    let run = done_model(&state, id).await?;
    if !run
        .request
        .physics
        .as_ref()
        .is_some_and(|p| p.features.commissioning)
    {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_commissioned",
            format!("model {id} reads records alone: it has no baseline"),
        ));
    }
    let trace = trace_body(&state, &headers, body).await?;
    let dir = state.store.data_dir().join(&run.dir);
    let training = state.training.clone();
    let _permit = super::compute::permit(&state).await?;
    let result = tokio::task::spawn_blocking(move || {
        let model = training.model(id, &dir)?;
        let crate::training::Model::Physics(identifier) = model.as_ref() else {
            return Err("the run folder holds no physics identifier".to_owned());
        };
        let channels: Vec<&[f32]> = trace.channels.iter().map(Vec::as_slice).collect();
        identifier
            .baseline(&[channels], trace.dt_s)
            .map_err(|e| format!("422:{e}"))
    })
    .await
    .map_err(|e| ApiError::internal(&e))?;
    match result {
        Ok(b) => Ok(axum::Json(b)),
        Err(e) if e.starts_with("422:") => Err(ApiError::invalid_field("trace", &e[4..])),
        Err(e) => Err(ApiError::internal(&e)),
    }
}

/// Most windows one monitoring request may ask for (each costs a few milliseconds).
pub const MAX_MONITOR_WINDOWS: usize = 5_000;
/// Most samples one monitoring request may identify, summed over its windows
/// (windows × samples per window): the features' cost is in proportion to it.
pub const MAX_MONITOR_WINDOW_SAMPLES: usize = 20_000_000;
/// Default step between monitoring windows [s].
pub const DEFAULT_MONITOR_STEP_S: f64 = 300.0;

/// The windows a monitoring request cuts from a record of `samples` at `dt_s`, counted
/// as the monitor cuts them (whole samples: a step rounds to the nearest sample, at
/// least one), within [`MAX_MONITOR_WINDOWS`] and [`MAX_MONITOR_WINDOW_SAMPLES`].
///
/// # Errors
/// The query field at fault and why.
fn monitor_plan(
    samples: usize,
    dt_s: f64,
    window_s: f64,
    step_s: f64,
) -> Result<usize, (&'static str, String)> {
    let record_s = samples as f64 * dt_s;
    if step_s < dt_s {
        return Err((
            "step_s",
            format!("the step ({step_s} s) is shorter than the record's sampling step ({dt_s} s)"),
        ));
    }
    let windows = train::physics::monitor::window_count(samples, dt_s, window_s, step_s);
    if windows == 0 {
        return Err((
            "window_s",
            format!("the window ({window_s} s) is longer than the record ({record_s:.1} s)"),
        ));
    }
    if windows > MAX_MONITOR_WINDOWS {
        return Err((
            "step_s",
            format!("{windows} windows; at most {MAX_MONITOR_WINDOWS} (a longer step)"),
        ));
    }
    // Each window's features cost in proportion to its samples.
    let window_samples = (window_s / dt_s).round() as usize;
    let cost = windows.saturating_mul(window_samples);
    if cost > MAX_MONITOR_WINDOW_SAMPLES {
        return Err((
            "step_s",
            format!(
                "{windows} windows of {window_samples} samples are {cost} window samples; one request may identify at most {MAX_MONITOR_WINDOW_SAMPLES} (a longer step or a shorter window)"
            ),
        ));
    }
    Ok(windows)
}

/// Query of `POST /v1/models/{id}/monitor`.
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct MonitorQuery {
    /// Window length [s] (default: the length of the records the identifier trained
    /// on, which its features are calibrated for).
    #[param(exclusive_minimum = 0.0)]
    window_s: Option<f64>,
    /// Step between window starts [s] (default 300).
    #[param(exclusive_minimum = 0.0)]
    step_s: Option<f64>,
    /// The platform's load-cell offsets, lines 1–3, comma-separated [kN], for an
    /// identifier referenced to commissioning (default: the record's first window
    /// commissions it).
    #[param(example = "1.2,-0.4,3.1")]
    tension_offset_kn: Option<String>,
}

/// A long record (hours of a platform's life) identified window by window by a
/// physics identifier: per window the reductions with their 90 % intervals, the
/// verdict and the out-of-distribution flag, and per line the start of the window from
/// which it is judged damaged for good. The body is a trace as for `predict`; 409 for
/// a CNN model (it gives no probabilities to follow) or a run not done; 422 for a
/// window longer than the record, or more than 5,000 windows.
#[utoipa::path(post, path = "/v1/models/{id}/monitor", tag = "training", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Model id: the id of a done physics training run", example = 1), MonitorQuery),
    request_body(description = "The long record", content(
        (super::openapi::Binary = "application/x-moorfarm-trace"),
        (super::openapi::Binary = "application/x-moorfarm-trace-lz4"),
        (super::openapi::Binary = "application/octet-stream"),
        (proto::Trace = "application/json"),
    )),
    responses(
        (status = 200, description = "Every window, and each line's onset", body = proto::identification::Monitoring),
        ByIdErrors,
        (status = 403, response = Forbidden),
        (status = 409, description = "The run is not done, or its model is not a physics identifier", body = proto::api::ErrorBody),
        TraceBodyErrors,
    ))]
pub async fn monitor(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
    query: Result<axum::extract::Query<MonitorQuery>, axum::extract::rejection::QueryRejection>,
    headers: HeaderMap,
    body: axum::body::Body,
) -> Result<axum::Json<proto::identification::Monitoring>, ApiError> {
    let axum::extract::Query(q) = query.map_err(|e| super::query_rejection(&e))?;
    for (field, v) in [("window_s", q.window_s), ("step_s", q.step_s)] {
        if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
            return Err(ApiError::invalid_field(field, "must be a number > 0 [s]"));
        }
    }
    let baseline = offsets(q.tension_offset_kn.as_deref())?;
    let run = done_model(&state, id).await?;
    if run.request.physics.is_none() {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_physics",
            format!("model {id} is the CNN: monitoring needs a physics identifier"),
        ));
    }
    let trace = trace_body(&state, &headers, body).await?;
    let dir = state.store.data_dir().join(&run.dir);
    let training = state.training.clone();
    let permit = super::compute::permit(&state).await?;
    // Dropped with this request's future: a client that goes away stops the windows.
    let guard = super::compute::StopOnDrop::default();
    let stop = guard.flag();
    let result = tokio::task::spawn_blocking(move || {
        let model = training.model(id, &dir)?;
        let crate::training::Model::Physics(identifier) = model.as_ref() else {
            return Err("the run folder holds no physics identifier".to_owned());
        };
        let window = q
            .window_s
            .unwrap_or_else(|| train::physics::monitor::default_window_s(identifier));
        let step = q.step_s.unwrap_or(DEFAULT_MONITOR_STEP_S);
        if let Err((field, reason)) = monitor_plan(trace.len(), trace.dt_s, window, step) {
            return Err(format!("422:{field}:{reason}"));
        }
        if baseline.is_some() && !identifier.needs_commissioning() {
            return Err(
                "422:tension_offset_kn:this identifier reads records alone: it takes no baseline"
                    .to_owned(),
            );
        }
        let channels: Vec<&[f32]> = trace.channels.iter().map(Vec::as_slice).collect();
        train::physics::monitor::monitor_until(
            identifier,
            &channels,
            baseline.as_ref(),
            trace.dt_s,
            (window, step),
            &|_| {},
            &|| stop.load(Ordering::Relaxed),
        )
        .map(|w| train::physics::monitor::report(w, window, step))
        .map_err(|e| format!("422:trace:{e}"))
    })
    .await
    .map_err(|e| ApiError::internal(&e))?;
    drop(permit);
    match result {
        Ok(m) => Ok(axum::Json(m)),
        Err(e) if e.starts_with("422:") => {
            let (field, reason) = e[4..].split_once(':').unwrap_or(("trace", &e[4..]));
            Err(ApiError::invalid_field(field, reason))
        }
        Err(e) => Err(ApiError::internal(&e)),
    }
}

#[cfg(test)]
mod tests {
    use super::{monitor_plan, offsets};

    #[test]
    fn monitoring_is_counted_in_whole_samples_and_bounded_by_its_cost() {
        // A 1.49 s step on a 1 s record is one sample: 5,501 windows, not the 3,692
        // that seconds give (the check in seconds let such a request through).
        let (samples, dt) = (900 + 5_500, 1.0);
        let e = monitor_plan(samples, dt, 900.0, 1.49).unwrap_err();
        assert_eq!(e.0, "step_s");
        assert!(e.1.starts_with("5501 windows"), "{}", e.1);
        assert_eq!(monitor_plan(samples, dt, 900.0, 2.0).unwrap(), 2_751);
        // Three hours at 0.05 s in windows of 2.5 h, 10 s apart: 181 windows (under
        // the count) of 180,000 samples each, 32.6 million in all: over the budget.
        let e = monitor_plan(216_001, 0.05, 9_000.0, 10.0).unwrap_err();
        assert_eq!(e.0, "step_s");
        assert!(e.1.contains("window samples"), "{}", e.1);
        // The default plan of such a record is well inside both.
        assert_eq!(monitor_plan(216_001, 0.05, 900.0, 300.0).unwrap(), 34);
        // A window longer than the record.
        assert_eq!(
            monitor_plan(100, 0.05, 10.0, 1.0).unwrap_err().0,
            "window_s"
        );
    }

    #[test]
    fn tension_offsets_are_finite_numbers_separated_by_commas() {
        let b = offsets(Some("1.5, -0.25,3")).unwrap().unwrap();
        assert_eq!(b.tension_offset_kn, vec![1.5, -0.25, 3.0]);
        assert!(offsets(None).unwrap().is_none());
        for bad in [
            "",
            "1,,2",
            "1,x",
            "NaN,1,2",
            "inf",
            &vec!["1"; 17].join(","),
        ] {
            let e = offsets(Some(bad)).unwrap_err();
            assert_eq!(
                e.body.field.as_deref(),
                Some("tension_offset_kn"),
                "{bad:?}"
            );
        }
    }
}
