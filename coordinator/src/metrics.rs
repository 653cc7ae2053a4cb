//! Counters and request-latency histograms, rendered in the Prometheus text format.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Upper bounds of the latency buckets [s].
pub const LATENCY_BUCKETS_S: [f64; 12] = [
    0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 5.0,
];

/// One histogram.
#[derive(Debug, Clone, Default)]
struct Histogram {
    counts: [u64; LATENCY_BUCKETS_S.len()],
    count: u64,
    sum: f64,
}

/// The coordinator's metrics.
#[derive(Debug, Default)]
pub struct Metrics {
    /// Leases granted.
    pub leases_granted: AtomicU64,
    /// Leases returned to the queue by expiry.
    pub leases_expired: AtomicU64,
    /// Traces accepted.
    pub uploads_accepted: AtomicU64,
    /// Identical re-uploads acknowledged.
    pub uploads_duplicate: AtomicU64,
    /// Uploads refused (stale lease, invalid trace).
    pub uploads_rejected: AtomicU64,
    /// Failures reported by workers.
    pub failures_reported: AtomicU64,
    latency: Mutex<BTreeMap<(String, String, u16), Histogram>>,
}

impl Metrics {
    /// Adds one to a counter.
    pub fn inc(counter: &AtomicU64) {
        counter.fetch_add(1, Ordering::Relaxed);
    }

    /// Records one request.
    pub fn observe(&self, method: &str, route: &str, status: u16, seconds: f64) {
        let Ok(mut map) = self.latency.lock() else {
            return;
        };
        let h = map
            .entry((method.to_owned(), route.to_owned(), status))
            .or_default();
        for (bucket, bound) in h.counts.iter_mut().zip(LATENCY_BUCKETS_S) {
            if seconds <= bound {
                *bucket += 1;
            }
        }
        h.count += 1;
        h.sum += seconds;
    }

    /// The Prometheus text exposition, with the case counts by status and live leases.
    pub fn render(&self, counts: &proto::api::StatusCounts, live_leases: u64) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# HELP moorfarm_cases Cases by status.");
        let _ = writeln!(out, "# TYPE moorfarm_cases gauge");
        for (status, n) in [
            ("queued", counts.queued),
            ("leased", counts.leased),
            ("done", counts.done),
            ("failed", counts.failed),
        ] {
            let _ = writeln!(out, "moorfarm_cases{{status=\"{status}\"}} {n}");
        }
        let _ = writeln!(out, "# HELP moorfarm_leases_live Leases currently held.");
        let _ = writeln!(out, "# TYPE moorfarm_leases_live gauge");
        let _ = writeln!(out, "moorfarm_leases_live {live_leases}");
        for (name, help, c) in [
            (
                "moorfarm_leases_granted_total",
                "Leases granted.",
                &self.leases_granted,
            ),
            (
                "moorfarm_leases_expired_total",
                "Leases expired and requeued.",
                &self.leases_expired,
            ),
            (
                "moorfarm_uploads_accepted_total",
                "Traces accepted.",
                &self.uploads_accepted,
            ),
            (
                "moorfarm_uploads_duplicate_total",
                "Identical re-uploads acknowledged.",
                &self.uploads_duplicate,
            ),
            (
                "moorfarm_uploads_rejected_total",
                "Uploads refused.",
                &self.uploads_rejected,
            ),
            (
                "moorfarm_failures_reported_total",
                "Simulation failures reported.",
                &self.failures_reported,
            ),
        ] {
            let _ = writeln!(out, "# HELP {name} {help}");
            let _ = writeln!(out, "# TYPE {name} counter");
            let _ = writeln!(out, "{name} {}", c.load(Ordering::Relaxed));
        }
        let name = "moorfarm_http_request_duration_seconds";
        let _ = writeln!(out, "# HELP {name} HTTP request latency by route.");
        let _ = writeln!(out, "# TYPE {name} histogram");
        if let Ok(map) = self.latency.lock() {
            for ((method, route, status), h) in map.iter() {
                let labels = format!("method=\"{method}\",route=\"{route}\",status=\"{status}\"");
                for (bound, n) in LATENCY_BUCKETS_S.iter().zip(h.counts) {
                    let _ = writeln!(out, "{name}_bucket{{{labels},le=\"{bound}\"}} {n}");
                }
                let _ = writeln!(out, "{name}_bucket{{{labels},le=\"+Inf\"}} {}", h.count);
                let _ = writeln!(out, "{name}_sum{{{labels}}} {}", h.sum);
                let _ = writeln!(out, "{name}_count{{{labels}}} {}", h.count);
            }
        }
        out
    }
}
