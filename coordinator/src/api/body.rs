//! Reading a large request body (trace uploads, prediction inputs): within a size
//! limit, within a total deadline, and a bounded number at once.
//!
//! The read holds a slot of `AppState::body_reads`, not one of the core-bound
//! validation permits, so a client that announces a body and stalls delays nobody's
//! validation; and the deadline frees its slot (and its connection) after
//! `Config::body_timeout`, whatever it trickles.

use axum::body::{Body, Bytes};
use axum::http::StatusCode;

use super::{ApiError, AppState};

/// Large bodies read at once: with the 16 MiB limit, at most 1 GiB held in reads.
pub const BODY_READ_SLOTS: usize = 64;

/// The whole of `body`, at most `limit` bytes: 413 beyond it, 408 when it takes longer
/// than the configured body timeout, 400 when the client breaks off.
///
/// # Errors
/// As above.
pub async fn read_limited(state: &AppState, body: Body, limit: usize) -> Result<Bytes, ApiError> {
    let _slot = state
        .body_reads
        .acquire()
        .await
        .map_err(|e| ApiError::internal(&e))?;
    let timeout = state.config.body_timeout;
    let too_slow = || {
        ApiError::new(
            StatusCode::REQUEST_TIMEOUT,
            "body_timeout",
            format!(
                "the request body was not received within {} s",
                timeout.as_secs()
            ),
        )
    };
    match tokio::time::timeout(timeout, axum::body::to_bytes(body, limit)).await {
        Err(_) => Err(too_slow()),
        Ok(Ok(bytes)) => Ok(bytes),
        Ok(Err(e)) => {
            // The connection's inactivity timeout (`listener`) may fire first.
            if caused_by::<tower_http::timeout::TimeoutError>(&e) {
                Err(too_slow())
            } else if caused_by::<http_body_util::LengthLimitError>(&e) {
                Err(ApiError::new(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    "body_too_large",
                    format!("this body is limited to {limit} bytes"),
                ))
            } else {
                Err(ApiError::new(
                    StatusCode::BAD_REQUEST,
                    "bad_body",
                    e.to_string(),
                ))
            }
        }
    }
}

/// Whether `E` is somewhere in the source chain of `e`.
fn caused_by<E: std::error::Error + 'static>(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut at = Some(e);
    while let Some(err) = at {
        if err.is::<E>() {
            return true;
        }
        at = err.source();
    }
    false
}
