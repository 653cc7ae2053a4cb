//! The hydrodynamic database of a campaign: solved once per model (not per case) by
//! the coordinator, off the async runtime, and served to every worker.
//!
//! Its key is a hash of the model JSON, the wave heading and the BEM solver version;
//! campaigns with the same model share one stored database, and the solver's own disk
//! cache under the data directory makes a restart mid-solve cheap.

use std::sync::Arc;

use proto::api::{CampaignSpec, FieldError, HydroPayload};
use sim::model::ModelSpec;
use tokio::sync::{Notify, Semaphore};

use crate::store::{Store, StoreError};

/// The model of `spec` (the built-in OC4 system when absent), validated.
///
/// # Errors
/// A [`FieldError`] naming the model field at fault.
pub fn model_of(spec: &CampaignSpec) -> Result<ModelSpec, FieldError> {
    let model = match &spec.model {
        None => ModelSpec::oc4(),
        Some(v) => serde_json::from_value::<ModelSpec>(v.clone()).map_err(|e| FieldError {
            field: "model".into(),
            reason: e.to_string(),
        })?,
    };
    model.validate().map_err(|e| match e {
        sim::model::ModelError::Invalid { field, reason } => FieldError {
            field: format!("model.{field}"),
            reason,
        },
        other => FieldError {
            field: "model".into(),
            reason: other.to_string(),
        },
    })?;
    Ok(model)
}

/// The database key of a model in a sea heading.
pub fn hydro_hash(model: &ModelSpec, heading_deg: f64) -> String {
    let json = serde_json::to_vec(model).unwrap_or_default();
    let mut bytes = json;
    bytes.extend_from_slice(&heading_deg.to_radians().to_le_bytes());
    bytes.extend_from_slice(&sim::bem::database::SOLVER_VERSION.to_le_bytes());
    format!("{:016x}", sim::bem::database::fnv1a(&bytes))
}

/// Solves (or finds) the database of campaign `id` and marks it ready or failed.
/// One solve at a time (`permits`), each on the blocking pool, which the BEM
/// parallelises over frequencies itself.
pub async fn ensure(store: Store, id: i64, permits: Arc<Semaphore>, notify: Arc<Notify>) {
    if let Err(e) = ensure_inner(&store, id, &permits).await {
        tracing::error!(campaign = id, error = %e, "hydrodynamic database failed");
        if let Err(e2) = store.hydro_failed(id, &e.to_string()).await {
            tracing::error!(campaign = id, error = %e2, "could not record the failure");
        }
    }
    notify.notify_waiters();
}

/// Why a database could not be made.
#[derive(Debug, thiserror::Error)]
enum HydroError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("{0}")]
    Model(String),
}

async fn ensure_inner(store: &Store, id: i64, permits: &Semaphore) -> Result<(), HydroError> {
    let Some(meta) = store.campaign_meta(id).await? else {
        return Ok(());
    };
    let hash = meta.hydro_hash.clone();
    let _permit = permits.acquire().await;
    if let Some(existing) = store.hydro_payload(&hash).await? {
        store.hydro_ready(&hash, &existing).await?;
        return Ok(());
    }
    let model = model_of(&meta.spec).map_err(|e| HydroError::Model(e.to_string()))?;
    let heading = meta.spec.sea_state.heading_deg.to_radians();
    let cache = store.data_dir().join("hydro-cache");
    let started = std::time::Instant::now();
    tracing::info!(campaign = id, hash = %hash, "solving the hydrodynamic database");
    let hash_for_payload = hash.clone();
    let payload = tokio::task::spawn_blocking(move || -> Result<String, String> {
        let (db, volume) = model
            .database(heading, Some(&cache))
            .map_err(|e| e.to_string())?;
        let payload = HydroPayload {
            hash: hash_for_payload,
            hull_volume_m3: volume,
            database: serde_json::to_value(&db).map_err(|e| e.to_string())?,
        };
        serde_json::to_string(&payload).map_err(|e| e.to_string())
    })
    .await
    .map_err(|e| HydroError::Model(format!("solver task: {e}")))?
    .map_err(HydroError::Model)?;
    store.hydro_ready(&hash, &payload).await?;
    tracing::info!(
        campaign = id,
        seconds = started.elapsed().as_secs_f64(),
        "hydrodynamic database ready"
    );
    Ok(())
}
