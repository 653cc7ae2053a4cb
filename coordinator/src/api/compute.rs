//! What keeps the requests that compute (predict, baseline, monitor) from taking the
//! server: one permit per core, so that at most as many run at once as there are
//! cores and the rest wait (a client that gives up waiting leaves the queue), and a
//! stop flag that a request's future raises when it is dropped — the client went
//! away — so that the blocking work it started stops at its next check instead of
//! running on for nobody.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tokio::sync::OwnedSemaphorePermit;

use super::{ApiError, AppState};

/// One of the compute permits (released when dropped).
///
/// # Errors
/// 500 if the semaphore was closed (it never is while the server runs).
pub async fn permit(state: &AppState) -> Result<OwnedSemaphorePermit, ApiError> {
    state
        .compute_permits
        .clone()
        .acquire_owned()
        .await
        .map_err(|e| ApiError::internal(&e))
}

/// Raises its flag when dropped: held by a request's future, handed (as
/// [`Self::flag`]) to the blocking work the request started.
#[derive(Debug, Default)]
pub struct StopOnDrop(Arc<AtomicBool>);

impl StopOnDrop {
    /// The flag the work polls.
    #[must_use]
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.0.clone()
    }
}

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_rises_when_the_guard_is_dropped() {
        let guard = StopOnDrop::default();
        let flag = guard.flag();
        assert!(!flag.load(Ordering::Relaxed));
        drop(guard);
        assert!(flag.load(Ordering::Relaxed));
    }
}
