//! The worker loop: `jobs` slots, each leasing, simulating (blocking pool) with a
//! heartbeat alongside, and uploading; graceful shutdown releases what is in flight.

use std::collections::HashMap;
use std::future::Future;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use proto::api::LeaseGrant;
use sim::platform::simulate::{IntegrationParameters, SeaInput, simulate};
use tokio::sync::{Mutex, watch};

use crate::args::Args;
use crate::client::{Client, ClientError, Lease};
use crate::models::Models;

/// Pause after a refused lease request before asking again.
const REFUSED_PAUSE: Duration = Duration::from_secs(2);

/// What every slot shares.
struct Shared {
    client: Client,
    worker_id: String,
    heartbeat_every: Duration,
    models: Models,
    pending_dir: PathBuf,
    /// Leases in flight: token → the case's label (`grid-0008`), for the release log.
    inflight: Mutex<HashMap<String, String>>,
    shutdown: watch::Receiver<bool>,
    exit_when_idle: bool,
}

/// Runs the worker until `shutdown` completes (the binary passes SIGTERM/SIGINT) —
/// then the leases in flight are released — or, with `--exit-when-idle`, until the
/// coordinator has no unfinished case left.
///
/// # Errors
/// Registration is refused, or the cache folder cannot be made.
pub async fn run(
    args: Args,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> anyhow::Result<()> {
    let (tx, rx) = watch::channel(false);
    tokio::spawn(async move {
        shutdown.await;
        tracing::info!("shutdown requested: releasing leases in flight");
        let _ = tx.send(true);
    });
    let pending_dir = args.cache_dir.join("pending");
    std::fs::create_dir_all(&pending_dir)?;
    let client = Client::new(&args.join, &args.token, rx.clone())?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
        .max(1);
    let name = args.name.clone().unwrap_or_else(|| {
        let host = std::env::var("HOSTNAME").unwrap_or_else(|_| "worker".into());
        format!("{host}-{}", std::process::id())
    });
    let registered = match client
        .register(&name, u32::try_from(jobs).unwrap_or(u32::MAX))
        .await
    {
        Ok(r) => r,
        Err(ClientError::Cancelled) => return Ok(()),
        Err(e) => anyhow::bail!("registration failed: {e}"),
    };
    tracing::info!(worker = %registered.worker_id, %name, jobs, "registered");
    retry_pending(&client, &pending_dir).await;
    let shared = Arc::new(Shared {
        client,
        worker_id: registered.worker_id,
        heartbeat_every: Duration::from_secs(registered.lease_ttl_s.max(3) / 3),
        models: Models::new(args.cache_dir.clone()),
        pending_dir,
        inflight: Mutex::default(),
        shutdown: rx.clone(),
        exit_when_idle: args.exit_when_idle,
    });
    let mut slots = tokio::task::JoinSet::new();
    for _ in 0..jobs {
        slots.spawn(slot(shared.clone()));
    }
    let mut shutdown = rx;
    tokio::select! {
        () = async { while slots.join_next().await.is_some() {} } => {
            tracing::info!("no work left: exiting");
        }
        _ = shutdown.changed() => {
            let leases: Vec<(String, String)> = shared.inflight.lock().await.drain().collect();
            for (token, case) in leases {
                match shared.client.release(&token).await {
                    Ok(()) => tracing::info!(%case, %token, "lease released"),
                    Err(e) => tracing::warn!(%case, %token, error = %e, "release failed; the lease will expire"),
                }
            }
        }
    }
    Ok(())
}

/// Uploads the traces an earlier run finished but could not deliver.
async fn retry_pending(client: &Client, dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let Some(token) = path.file_stem().and_then(|s| s.to_str()).map(str::to_owned) else {
            continue;
        };
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        match client.upload(&token, bytes, 0.0).await {
            Err(ClientError::Cancelled) => return,
            outcome => {
                tracing::info!(%token, ok = outcome.is_ok(), "pending trace from an earlier run delivered or dropped");
                let _ = std::fs::remove_file(&path);
            }
        }
    }
}

/// One slot: lease, run, repeat.
async fn slot(shared: Arc<Shared>) {
    loop {
        if *shared.shutdown.borrow() {
            return;
        }
        match shared.client.lease(&shared.worker_id).await {
            Ok(Lease::Granted(grant)) => run_case(&shared, *grant).await,
            Ok(Lease::Empty { unfinished }) => {
                if shared.exit_when_idle && unfinished == 0 {
                    return;
                }
            }
            Err(ClientError::Cancelled) => return,
            Err(e) => {
                tracing::error!(error = %e, "lease refused");
                tokio::time::sleep(REFUSED_PAUSE).await;
            }
        }
    }
}

/// Simulates one leased case and delivers its trace or its failure.
async fn run_case(shared: &Shared, grant: LeaseGrant) {
    let token = grant.token.clone();
    let label = grant.case.label();
    shared
        .inflight
        .lock()
        .await
        .insert(token.clone(), label.clone());
    let lost = Arc::new(AtomicBool::new(false));
    let heartbeat = {
        let client = shared.client.clone();
        let token = token.clone();
        let lost = lost.clone();
        let every = shared.heartbeat_every;
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(every);
            tick.tick().await;
            loop {
                tick.tick().await;
                match client.heartbeat(&token).await {
                    Ok(()) => {}
                    Err(ClientError::Cancelled) => return,
                    Err(e) => {
                        tracing::warn!(%token, error = %e, "lease lost");
                        lost.store(true, Ordering::SeqCst);
                        return;
                    }
                }
            }
        })
    };
    let outcome = simulate_case(shared, &grant).await;
    if lost.load(Ordering::SeqCst) {
        heartbeat.abort();
        shared.inflight.lock().await.remove(&token);
        return;
    }
    match outcome {
        Ok((bytes, wall)) => {
            let extension = if proto::packed::is_packed(&bytes) {
                proto::packed::PACKED_EXTENSION
            } else {
                "mftr"
            };
            let pending = shared.pending_dir.join(format!("{token}.{extension}"));
            if let Err(e) = std::fs::write(&pending, &bytes) {
                tracing::warn!(error = %e, "could not keep the trace on disk before upload");
            }
            match shared.client.upload(&token, bytes, wall).await {
                Ok(a) => {
                    tracing::info!(case = %label, id = a.case_id, wall_s = wall, "trace accepted");
                    let _ = std::fs::remove_file(&pending);
                }
                Err(ClientError::Cancelled) => {
                    tracing::info!(case = %label, "shutting down: trace kept for the next start");
                }
                Err(ClientError::Stale) => {
                    tracing::warn!(case = %label, "lease lost before the upload: trace dropped");
                    let _ = std::fs::remove_file(&pending);
                }
                Err(e) => {
                    tracing::error!(case = %label, error = %e, "trace refused");
                    let _ = std::fs::remove_file(&pending);
                    let _ = shared
                        .client
                        .failure(&token, &format!("trace refused: {e}"))
                        .await;
                }
            }
        }
        Err(CaseFailure::Simulation(reason)) => {
            tracing::warn!(case = %label, %reason, "simulation failed");
            if let Err(e) = shared.client.failure(&token, &reason).await {
                tracing::warn!(case = %label, error = %e, "failure report not delivered");
            }
        }
        Err(CaseFailure::Setup(e)) => {
            // Not the case's fault: give it back for another try.
            tracing::error!(case = %label, error = %e, "could not set up the case; releasing it");
            let _ = shared.client.release(&token).await;
        }
    }
    heartbeat.abort();
    shared.inflight.lock().await.remove(&token);
}

/// Why a case produced no trace.
enum CaseFailure {
    /// The physics failed (the coordinator records the reason).
    Simulation(String),
    /// The model could not be obtained.
    Setup(ClientError),
}

/// Runs the simulation on the blocking pool: the packed trace and its wall time [s].
async fn simulate_case(shared: &Shared, grant: &LeaseGrant) -> Result<(Vec<u8>, f64), CaseFailure> {
    let model = shared
        .models
        .model_for(&shared.client, grant)
        .await
        .map_err(CaseFailure::Setup)?;
    let reductions = grant.case.reductions;
    let sea = SeaInput::from_state(&grant.sea_state);
    let settings = grant.settings;
    tokio::task::spawn_blocking(move || {
        let start = Instant::now();
        simulate(
            &model,
            &reductions,
            &sea,
            &IntegrationParameters::from(&settings),
        )
        .map(|trace| {
            // Packed for the wire and the coordinator's disk (≈ 1.8× smaller, see
            // `proto::packed`); `pack` only refuses lengths `to_bytes` never writes.
            let binary = trace.to_bytes();
            let bytes = proto::packed::pack(&binary).unwrap_or(binary);
            (bytes, start.elapsed().as_secs_f64())
        })
        .map_err(|e| CaseFailure::Simulation(e.to_string()))
    })
    .await
    .unwrap_or_else(|e| Err(CaseFailure::Simulation(format!("simulation panicked: {e}"))))
}
