//! Campaigns: create (admin), list, show, and the hydrodynamic database workers fetch.

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use proto::api::{CampaignCreated, CampaignInfo, CampaignSpec, HydroPayload};

use super::openapi::{ByIdErrors, CredentialErrors, JsonBodyErrors, Unauthorized};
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
    }
    let model = hydro::model_of(&spec).map_err(|e| ApiError::invalid_field(e.field, e.reason))?;
    // The files it names are checked now and read at the solve; the spec keeps them
    // as given, relative to the model folder.
    let resolved = hydro::confine_files(model.clone(), state.config.model_dir.as_deref())
        .map_err(|e| ApiError::invalid_field(e.field, e.reason))?;
    let digest = tokio::task::spawn_blocking(move || hydro::files_digest(&resolved))
        .await
        .map_err(|e| ApiError::internal(&e))?
        .map_err(|_| ApiError::invalid_field("model.hull", "a file it names cannot be read"))?;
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
