//! Campaigns: create, cancel and delete (admin), list, show, and the hydrodynamic
//! database workers fetch.

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use proto::api::{CampaignCancelled, CampaignCreated, CampaignInfo, CampaignSpec, HydroPayload};

use super::openapi::{ByIdErrors, CredentialErrors, Forbidden, JsonBodyErrors, Unauthorized};
use super::{AdminToken, AnyToken, ApiError, ApiJson, ApiPath, AppState};
use crate::hydro;

/// Create a campaign: validates the spec (422 naming the field at fault), stores the
/// campaign and all its cases in one transaction and starts its hydrodynamic solve.
#[utoipa::path(post, path = "/v1/campaigns", tag = "campaigns", security(("bearer" = [])),
    request_body = CampaignSpec,
    responses(
        (status = 201, description = "Created, with its number of cases", body = CampaignCreated),
        CredentialErrors,
        JsonBodyErrors,
    ))]
pub async fn create(
    State(state): State<AppState>,
    _admin: AdminToken,
    ApiJson(mut spec): ApiJson<CampaignSpec>,
) -> Result<(StatusCode, axum::Json<CampaignCreated>), ApiError> {
    spec.validate()
        .map_err(|e| ApiError::invalid_field(e.field, e.reason))?;
    if let Some(request) = &spec.train_when_complete {
        super::training::validate_request(request, "train_when_complete.")?;
        super::training::check_campaigns(
            &state,
            None,
            &spec.settings,
            request,
            "train_when_complete.",
        )
        .await?;
    }
    let model = hydro::model_of(&spec).map_err(|e| ApiError::invalid_field(e.field, e.reason))?;
    // The files it names are checked now and read at the solve; the spec keeps them
    // as given, relative to the model folder.
    let resolved = hydro::confine_files(model.clone(), state.config.model_dir.as_deref())
        .map_err(|e| ApiError::invalid_field(e.field, e.reason))?;
    let headings = spec.database_headings_deg().len();
    let model_dir = state.config.model_dir.clone();
    let digest = tokio::task::spawn_blocking(move || {
        hydro::check_solve(&resolved, headings).map_err(|e| {
            ApiError::invalid_field(e.field, hydro::scrub_paths(&e.reason, model_dir.as_deref()))
        })?;
        hydro::files_digest(&resolved)
            .map_err(|_| ApiError::invalid_field("model.hull", "a file it names cannot be read"))
    })
    .await
    .map_err(|e| ApiError::internal(&e))??;
    let hash = hydro::hydro_hash(&model, &spec.database_headings_deg(), digest);
    spec.model = Some(model);
    let (id, cases) = state.store.create_campaign(&spec, &hash).await?;
    tracing::info!(campaign = id, cases, name = %spec.name, "campaign created");
    tokio::spawn(hydro::ensure(
        state.store.clone(),
        id,
        state.hydro_permits.clone(),
        state.work_available.clone(),
        state.config.model_dir.clone(),
        state.hydro_solves.clone(),
    ));
    Ok((
        StatusCode::CREATED,
        axum::Json(CampaignCreated { id, cases }),
    ))
}

/// Every campaign with its progress, newest first.
#[utoipa::path(get, path = "/v1/campaigns", tag = "campaigns", security(("bearer" = [])),
    responses(
        (status = 200, description = "The campaigns", body = Vec<CampaignInfo>),
        (status = 401, response = Unauthorized),
    ))]
pub async fn list(
    State(state): State<AppState>,
    _auth: AnyToken,
) -> Result<axum::Json<Vec<CampaignInfo>>, ApiError> {
    Ok(axum::Json(state.store.campaigns().await?))
}

/// One campaign: counts by status, throughput and ETA.
#[utoipa::path(get, path = "/v1/campaigns/{id}", tag = "campaigns", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    responses(
        (status = 200, description = "The campaign", body = CampaignInfo),
        ByIdErrors,
    ))]
pub async fn show(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<axum::Json<CampaignInfo>, ApiError> {
    state
        .store
        .campaign(id)
        .await?
        .map(axum::Json)
        .ok_or_else(|| ApiError::not_found("campaign"))
}

/// The campaign's solved hydrodynamic database (what workers simulate with); 409
/// while it is being solved or when the solve failed.
#[utoipa::path(get, path = "/v1/campaigns/{id}/hydro", tag = "campaigns", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    responses(
        (status = 200, description = "The database; its hash is the ETag", body = HydroPayload),
        ByIdErrors,
        (status = 409, description = "Not solved (yet)", body = proto::api::ErrorBody),
    ))]
pub async fn hydro(
    State(state): State<AppState>,
    _auth: AnyToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<Response, ApiError> {
    let (hash, status) = state
        .store
        .campaign_hydro(id)
        .await?
        .ok_or_else(|| ApiError::not_found("campaign"))?;
    if status != "ready" {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "hydro_not_ready",
            format!("the hydrodynamic database is {status}"),
        ));
    }
    let payload = state
        .store
        .hydro_payload(&hash)
        .await?
        .ok_or_else(|| ApiError::internal(&format!("hydro {hash} marked ready but missing")))?;
    Ok((
        [
            (header::CONTENT_TYPE, "application/json".to_owned()),
            (header::ETAG, format!("\"{hash}\"")),
        ],
        payload,
    )
        .into_response())
}

/// Cancel a campaign: its queued and leased cases fail with the reason "campaign
/// cancelled" (a worker's lease on one is refused from then on), its hydrodynamic
/// solve stops before its next frequency and gives the solve permit back, its
/// training runs are cancelled and its `train_when_complete` run never starts. Done
/// cases and their traces stay (delete the campaign to remove them). Cancelling
/// again changes nothing.
#[utoipa::path(post, path = "/v1/campaigns/{id}/cancel", tag = "campaigns", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    responses(
        (status = 200, description = "Cancelled, with the number of cases it ended", body = CampaignCancelled),
        ByIdErrors,
        (status = 403, response = Forbidden),
    ))]
pub async fn cancel(
    State(state): State<AppState>,
    _admin: AdminToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<axum::Json<CampaignCancelled>, ApiError> {
    let cases_ended = state
        .store
        .cancel_campaign(id)
        .await?
        .ok_or_else(|| ApiError::not_found("campaign"))?;
    state.hydro_solves.cancel(id);
    for run in state.store.training_runs_of(id).await? {
        state.training.cancel(run);
    }
    state.work_available.notify_waiters();
    tracing::info!(campaign = id, cases_ended, "campaign cancelled");
    Ok(axum::Json(CampaignCancelled { id, cases_ended }))
}

/// Delete a campaign with its cases, traces and training runs (their folders and
/// models too). It is cancelled first; 409 while a training run that reads it — its
/// own, or another campaign's that tests, monitors or commissions on it — is queued
/// or running (cancel that run first).
#[utoipa::path(delete, path = "/v1/campaigns/{id}", tag = "campaigns", security(("bearer" = [])),
    params(("id" = i64, Path, description = "Campaign id", example = 1)),
    responses(
        (status = 204, description = "Deleted"),
        ByIdErrors,
        (status = 403, response = Forbidden),
        (status = 409, description = "A training run that reads it is active", body = proto::api::ErrorBody),
    ))]
pub async fn delete(
    State(state): State<AppState>,
    _admin: AdminToken,
    ApiPath(id): ApiPath<i64>,
) -> Result<StatusCode, ApiError> {
    let paths = match state.store.delete_campaign(id).await? {
        Ok(Some(paths)) => paths,
        Ok(None) => return Err(ApiError::not_found("campaign")),
        Err(reason) => return Err(ApiError::new(StatusCode::CONFLICT, "in_use", reason)),
    };
    state.hydro_solves.cancel(id);
    let root = state.store.data_dir().to_path_buf();
    let removed = tokio::task::spawn_blocking(move || {
        let mut removed = 0;
        for p in paths {
            let path = root.join(&p);
            let gone = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            match gone {
                Ok(()) => removed += 1,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => tracing::warn!(path = %p.display(), error = %e, "not removed"),
            }
        }
        // The campaign's trace folder, empty once its files are gone.
        let _ = std::fs::remove_dir(root.join("traces").join(id.to_string()));
        removed
    })
    .await
    .map_err(|e| ApiError::internal(&e))?;
    tracing::info!(campaign = id, files = removed, "campaign deleted");
    Ok(StatusCode::NO_CONTENT)
}
