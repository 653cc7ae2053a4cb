//! Leases and heartbeats go before uploads on the single writer connection.
//!
//! Every state change is a statement on one SQLite writer connection, served in
//! arrival order. Uploads bring two statements each (lookup, commit); when many
//! arrive at once, a lease queued behind them waits for all of them: uploads queued
//! freely raise the throughput a little but multiply the lease latency (the farm
//! bench, `coordinator/benches/farm_load.rs`, shows both). With this gate upload
//! statements go [`TURNS`] at a time, each first waiting
//! (at most [`MAX_YIELD`]) until no lease or heartbeat statement is waiting or running,
//! so a lease waits for at most the one upload statement already on the connection.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use tokio::sync::{Notify, Semaphore, SemaphorePermit};

/// Deferred (upload) statements queued on the connection at once.
pub const TURNS: usize = 2;

/// Longest an upload statement defers to leases and heartbeats (no starvation).
pub const MAX_YIELD: Duration = Duration::from_millis(50);

/// Counts the urgent (lease, heartbeat) statements in flight.
#[derive(Debug)]
pub struct WriterPriority {
    urgent: AtomicUsize,
    idle: Notify,
    /// One deferred statement on the connection at a time.
    turn: Semaphore,
}

impl Default for WriterPriority {
    fn default() -> Self {
        Self {
            urgent: AtomicUsize::new(0),
            idle: Notify::new(),
            turn: Semaphore::new(TURNS),
        }
    }
}

/// Held around one urgent statement.
#[derive(Debug)]
pub struct Urgent<'a>(&'a WriterPriority);

impl WriterPriority {
    /// Marks an urgent statement as waiting or running until the guard is dropped.
    pub fn urgent(&self) -> Urgent<'_> {
        self.urgent.fetch_add(1, Ordering::SeqCst);
        Urgent(self)
    }

    /// Waits for the deferred statements' turn (one at a time), then until no urgent
    /// statement is in flight or [`MAX_YIELD`]; hold the guard over the statement.
    pub async fn yield_to_urgent(&self) -> Option<SemaphorePermit<'_>> {
        let turn = self.turn.acquire().await.ok();
        let wait = async {
            loop {
                // Created before the check: a wake-up in between is not lost.
                let idle = self.idle.notified();
                if self.urgent.load(Ordering::SeqCst) == 0 {
                    return;
                }
                idle.await;
            }
        };
        let _ = tokio::time::timeout(MAX_YIELD, wait).await;
        turn
    }
}

impl Drop for Urgent<'_> {
    fn drop(&mut self) {
        if self.0.urgent.fetch_sub(1, Ordering::SeqCst) == 1 {
            self.0.idle.notify_waiters();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::time::Instant;

    #[tokio::test]
    async fn deferred_statements_wait_for_urgent_ones_but_not_forever() {
        let gate = Arc::new(WriterPriority::default());
        // Nothing urgent: no wait for the deadline.
        let t = Instant::now();
        drop(gate.yield_to_urgent().await);
        assert!(t.elapsed() < MAX_YIELD);
        // An urgent statement in flight for 20 ms: the deferred one starts after it.
        let urgent = gate.urgent();
        let g = gate.clone();
        let waiter = tokio::spawn(async move {
            let t = Instant::now();
            let turn = g.yield_to_urgent().await;
            (t.elapsed(), turn.is_some())
        });
        tokio::time::sleep(Duration::from_millis(20)).await;
        drop(urgent);
        let (waited, turn) = waiter.await.unwrap();
        assert!(turn);
        assert!(waited >= Duration::from_millis(15), "{waited:?}");
        // An urgent statement that never ends: the deferred one goes after MAX_YIELD.
        let _stuck = gate.urgent();
        let t = Instant::now();
        drop(gate.yield_to_urgent().await);
        assert!(t.elapsed() >= MAX_YIELD);
        // At most TURNS deferred statements at once.
        let turns: Vec<_> = futures_turns(&gate).await;
        assert_eq!(turns.len(), TURNS);
        assert!(gate.turn.try_acquire().is_err());
    }

    async fn futures_turns(gate: &WriterPriority) -> Vec<SemaphorePermit<'_>> {
        let mut held = Vec::new();
        for _ in 0..TURNS {
            if let Some(p) = gate.yield_to_urgent().await {
                held.push(p);
            }
        }
        held
    }
}
