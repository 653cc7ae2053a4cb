//! Start-up (database, tokens, pending hydrodynamic solves), the background lease
//! reaper, and serving until the caller's shutdown future completes, gracefully.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::{Notify, Semaphore};

use axum::Router;
use axum::middleware;

use crate::api::{AppState, token_hash};
use crate::config::Config;
use crate::metrics::Metrics;
use crate::store::{Store, random_hex};

/// How often expired leases are looked for.
const REAP_EVERY: Duration = Duration::from_millis(500);
/// A passive WAL checkpoint every this many reaper ticks (1 s).
const CHECKPOINT_EVERY_TICKS: u64 = 2;
/// Finished campaigns with `train_when_complete` are looked for every this many ticks
/// (2 s).
const AUTO_TRAIN_EVERY_TICKS: u64 = 4;

/// The 32-byte hash in a stored hex setting.
fn hash_of_hex(key: &str, hex: &str) -> anyhow::Result<[u8; 32]> {
    let bytes: Vec<u8> = (0..hex.len() / 2)
        .filter_map(|i| u8::from_str_radix(hex.get(2 * i..2 * i + 2)?, 16).ok())
        .collect();
    bytes
        .try_into()
        .map_err(|_| anyhow::anyhow!("stored {key} is corrupt"))
}

/// Where a started coordinator listens, for the caller of [`serve`] to announce.
#[derive(Debug, Clone)]
pub struct Listening {
    /// The bound address (the port may have been 0).
    pub addr: std::net::SocketAddr,
    /// The worker token when this process knows it (configured, or generated at this
    /// start): the dashboard's sign-in link `/?token=…` can then be printed. `None`
    /// when the database's stored token holds (only its hash is kept).
    pub worker_token: Option<String>,
}

/// The token hash for `role`, and the token itself when this process knows it. A
/// database has one set of tokens, those of whichever
/// command opened it first: a configured token becomes the database's when it has
/// none yet, must match the stored one otherwise (unless `replace`), and without a
/// configured token the stored one holds — or a new one is made, printed once and
/// stored only as its hash.
///
/// # Errors
/// The configured token is not the database's, or the store fails.
async fn token_for(
    store: &Store,
    role: &str,
    configured: Option<&str>,
    replace: bool,
) -> anyhow::Result<([u8; 32], Option<String>)> {
    let key = format!("{role}_token_sha256");
    let stored = match store.setting(&key).await? {
        Some(hex) => Some(hash_of_hex(&key, &hex)?),
        None => None,
    };
    let (hash, known) = match (configured, stored) {
        (Some(t), Some(s)) if token_hash(t) == s => return Ok((s, Some(t.to_owned()))),
        (None, Some(s)) => return Ok((s, None)),
        (Some(_), Some(_)) if !replace => anyhow::bail!(
            "the {role} token given is not this database's: a database keeps the tokens it was \
             first opened with (for a `coordinator run` database they are in DB.tokens.json); \
             give that token, or add --replace-tokens to make the given one the database's"
        ),
        (Some(t), _) => (token_hash(t), t.to_owned()),
        (None, None) => {
            let token = random_hex(24);
            println!("{role} token (shown once, store it): {token}");
            (token_hash(&token), token)
        }
    };
    let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
    store.set_setting(&key, &hex).await?;
    Ok((hash, Some(known)))
}

/// Serves `config` until `shutdown` completes (the binary passes SIGTERM/SIGINT).
/// `on_listen` receives the bound address (the port may have been 0) and the worker
/// token when known, once the server accepts connections.
///
/// # Errors
/// The database cannot be opened, or the address cannot be bound.
pub async fn serve(
    config: Config,
    on_listen: impl FnOnce(&Listening),
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> anyhow::Result<()> {
    let store = Store::open(&config.db, &config.data_dir).await?;
    let (worker, worker_token) = token_for(
        &store,
        "worker",
        config.worker_token.as_deref(),
        config.replace_tokens,
    )
    .await?;
    let (admin, _) = token_for(
        &store,
        "admin",
        config.admin_token.as_deref(),
        config.replace_tokens,
    )
    .await?;
    anyhow::ensure!(
        worker != admin,
        "the worker and admin tokens must differ (the admin token opens everything)"
    );
    let audit = store.audit_traces().await?;
    for (case, why) in &audit.requeued {
        tracing::warn!(case, reason = %why, "case queued again");
    }
    if !audit.orphans_deleted.is_empty() {
        tracing::warn!(
            files = audit.orphans_deleted.len(),
            "trace files no case refers to were deleted"
        );
    }
    tracing::info!(traces = audit.checked, "stored traces checked");
    let state = AppState {
        store: store.clone(),
        config: Arc::new(config.clone()),
        metrics: Arc::new(Metrics::default()),
        work_available: Arc::new(Notify::new()),
        hydro_permits: Arc::new(Semaphore::new(1)),
        hydro_solves: Arc::default(),
        upload_permits: Arc::new(Semaphore::new(
            std::thread::available_parallelism().map_or(1, usize::from),
        )),
        compute_permits: Arc::new(Semaphore::new(
            std::thread::available_parallelism().map_or(1, usize::from),
        )),
        body_reads: Arc::new(Semaphore::new(crate::api::body::BODY_READ_SLOTS)),
        writer_priority: Arc::default(),
        training: Arc::new(crate::training::Runner::new(
            config.training_process.clone(),
        )),
        worker_token_sha256: worker,
        admin_token_sha256: admin,
    };
    for id in store.pending_hydro().await? {
        tokio::spawn(crate::hydro::ensure(
            store.clone(),
            id,
            state.hydro_permits.clone(),
            state.work_available.clone(),
            config.model_dir.clone(),
            state.hydro_solves.clone(),
        ));
    }
    for id in store.requeue_interrupted_runs().await? {
        tracing::warn!(
            run = id,
            "training run resumed after a restart (from its last epoch checkpoint)"
        );
        tokio::spawn(crate::training::execute(
            store.clone(),
            state.training.clone(),
            id,
        ));
    }
    let reaper = {
        let state = state.clone();
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(REAP_EVERY);
            let mut n: u64 = 0;
            loop {
                tick.tick().await;
                n += 1;
                if n % CHECKPOINT_EVERY_TICKS == 0 {
                    if let Err(e) = state.store.checkpoint().await {
                        tracing::warn!(error = %e, "WAL checkpoint");
                    }
                }
                if n % AUTO_TRAIN_EVERY_TICKS == 0 {
                    if let Err(e) = crate::training::auto_start(&state.store, &state.training).await
                    {
                        tracing::warn!(error = %e, "automatic training start");
                    }
                }
                match state.store.reap_expired(state.config.max_attempts).await {
                    Ok(0) => {}
                    Ok(n) => {
                        tracing::warn!(cases = n, "expired leases returned to the queue");
                        state
                            .metrics
                            .leases_expired
                            .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
                        state.work_available.notify_waiters();
                    }
                    Err(e) => tracing::error!(error = %e, "lease reaper"),
                }
            }
        })
    };
    let listener = tokio::net::TcpListener::bind(config.listen).await?;
    let addr = listener.local_addr()?;
    tracing::info!(%addr, db = %config.db.display(), "coordinator listening");
    on_listen(&Listening { addr, worker_token });
    let training = state.training.clone();
    crate::listener::serve(
        listener,
        router(state),
        config.header_timeout,
        config.body_timeout,
        config.max_connections,
        shutdown,
    )
    .await;
    reaper.abort();
    // A training run ends after its epoch in progress and stays `running` (resumed
    // from that epoch's checkpoint at the next start) without writing to the closed
    // database.
    training.shutdown();
    store.close().await;
    tracing::info!("coordinator stopped");
    Ok(())
}

/// The full router: the API, the dashboard, a JSON 404 for anything else, and the
/// latency metrics of every matched route.
fn router(state: AppState) -> Router {
    let (api, _) = crate::api::routes().split_for_parts();
    api.merge(crate::dashboard::routes())
        .fallback(crate::api::fallback)
        .route_layer(middleware::from_fn_with_state(
            state.clone(),
            crate::api::observe,
        ))
        .with_state(state)
}
