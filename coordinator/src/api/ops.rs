//! Operations: health, Prometheus metrics, the OpenAPI description.

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::{ApiError, AppState};

/// `GET /healthz`: 200 when the database answers.
pub async fn healthz(
    State(state): State<AppState>,
) -> Result<axum::Json<serde_json::Value>, ApiError> {
    let counts = state.store.counts(None).await?;
    Ok(axum::Json(serde_json::json!({
        "status": "ok",
        "cases": counts.total(),
    })))
}

/// `GET /metrics`: Prometheus text format.
pub async fn metrics(State(state): State<AppState>) -> Result<Response, ApiError> {
    let counts = state.store.counts(None).await?;
    let live = state.store.live_leases().await?;
    Ok((
        StatusCode::OK,
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        state.metrics.render(&counts, live),
    )
        .into_response())
}

/// `GET /openapi.json`.
pub async fn openapi() -> axum::Json<serde_json::Value> {
    axum::Json(crate::api::openapi::document())
}
