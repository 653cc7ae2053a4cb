//! Load test of the worker protocol on loopback: `CLIENTS` concurrent clients each
//! repeating lease → heartbeat → upload of a full-size trace (9 × 18,001 f32,
//! 648 KB, packed as workers send it) against a real coordinator (in this process, on its own runtime threads,
//! HTTP over 127.0.0.1). Prints round trips per second and the lease latency
//! percentiles: over the run, in steady state (without each client's first lease,
//! which all 64 clients ask for at once) and by thousand round trips (a long run's
//! trend).
//!
//! `cargo bench -p moorfarm-coordinator --bench farm_load [-- ROUND_TRIPS [CLIENTS]]`
//! (`PLAIN=1` uploads the plain binary layout instead).

use std::sync::Arc;
use std::time::{Duration, Instant};

use proto::api::{CampaignSpec, DesignSpec, LeaseGrant, WorkerRegistered};
use proto::{SimSettings, Trace};

const WORKER: &str = "bench-worker";
const ADMIN: &str = "bench-admin";
/// Round trips per line of the throughput-over-time figures.
const WINDOW: usize = 1000;

/// A full-size trace shaped like the farm's: per channel a mean and an irregular sea
/// response (30 components of 0.3–1.5 rad/s with fixed pseudo-random phases) at the
/// OC4 motions' and line tensions' scales, so it packs about as well as simulated
/// traces do (1.79× for the paper-scale campaign's; printed below).
fn full_trace() -> Vec<u8> {
    const COMPONENTS: usize = 30;
    // Mean and amplitude per channel: surge, sway, heave [m], roll, pitch, yaw [rad],
    // T1–T3 [N].
    const MEAN: [f64; 9] = [8.0, 0.0, -0.2, 0.0, 0.03, 0.0, 1.1e6, 1.9e6, 1.1e6];
    const AMPLITUDE: [f64; 9] = [2.0, 0.1, 1.0, 0.005, 0.04, 0.003, 2.0e5, 6.0e5, 2.0e5];
    let settings = SimSettings::default();
    let n = settings.sample_count();
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let waves: Vec<Vec<(f64, f64)>> = (0..9)
        .map(|_| {
            (0..COMPONENTS)
                .map(|_| (0.3 + 1.2 * uniform(), std::f64::consts::TAU * uniform()))
                .collect()
        })
        .collect();
    let mut t = Trace::with_capacity(settings.dt_s, n);
    for k in 0..n {
        let time = k as f64 * settings.dt_s;
        t.push(std::array::from_fn(|c| {
            let sea: f64 = waves[c].iter().map(|(w, p)| (w * time + p).sin()).sum();
            MEAN[c] + AMPLITUDE[c] * sea / (COMPONENTS as f64).sqrt()
        }));
    }
    t.to_bytes()
}

fn main() -> anyhow::Result<()> {
    // `coordinator serve` keeps glibc's arena per thread; `MOORFARM_BENCH_ONE_ARENA=1`
    // measures the one arena of `coordinator run` (see `train::alloc`).
    if std::env::var_os("MOORFARM_BENCH_ONE_ARENA").is_some() {
        train::alloc::one_arena();
    }
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let round_trips: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(3000);
    let clients: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(64);
    let base = std::env::var_os("MOORFARM_LOAD_DIR").map_or_else(std::env::temp_dir, Into::into);
    let dir = base.join(format!("moorfarm-load-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)?;
    // The server on its own runtime, as a separate process would have.
    let server_rt = tokio::runtime::Builder::new_multi_thread()
        .thread_name("server")
        .enable_all()
        .build()?;
    let mut config = coordinator::config::Config::new(dir.join("load.db"));
    config.listen = "127.0.0.1:0".parse()?;
    config.worker_token = Some(WORKER.into());
    config.admin_token = Some(ADMIN.into());
    let (tx, rx) = std::sync::mpsc::channel();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    server_rt.spawn(coordinator::server::serve(
        config,
        move |listening| {
            let _ = tx.send(listening.addr);
        },
        async move {
            let _ = stop_rx.await;
        },
    ));
    let addr = rx.recv_timeout(Duration::from_secs(30))?;
    let url = format!("http://{addr}");
    // The load generator on one thread by default: it stands in for remote workers,
    // and one thread keeps its own scheduling overhead off the server's cores
    // (`CLIENT_THREADS=N` gives it N).
    let client_threads: usize = std::env::var("CLIENT_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    let client_rt = if client_threads > 1 {
        tokio::runtime::Builder::new_multi_thread()
            .worker_threads(client_threads)
            .thread_name("client")
            .enable_all()
            .build()?
    } else {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?
    };
    let result = client_rt.block_on(async move {
        let http = reqwest::Client::new();
        use sim::model::ModelFile;
        let spec = CampaignSpec {
            name: "load".into(),
            model: Some(sim::model::ModelSpec::oc4_coarse()),
            design: DesignSpec { grid_levels: 20, lhs_cases: 0, lhs_seed: 1, replicates: 1 },
            ..CampaignSpec::default()
        };
        let r = http.post(format!("{url}/v1/campaigns")).bearer_auth(ADMIN).json(&spec).send().await?;
        anyhow::ensure!(r.status() == 201, "campaign: {}", r.text().await?);
        let id = r.json::<serde_json::Value>().await?["id"].as_i64().unwrap_or(1);
        // Wait for the hydrodynamic database (leases start after it).
        loop {
            let c: serde_json::Value = http.get(format!("{url}/v1/campaigns/{id}")).bearer_auth(WORKER).send().await?.json().await?;
            if c["hydro"] == "ready" {
                break;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        // Uploaded packed, as workers do (`PLAIN=1` in the environment: the plain
        // 648,060-byte binary layout).
        let binary = full_trace();
        let plain = std::env::var_os("PLAIN").is_some();
        let body = if plain { binary.clone() } else { proto::packed::pack(&binary)? };
        let body_bytes = body.len();
        let trace = bytes_of(body);
        let remaining = Arc::new(std::sync::atomic::AtomicUsize::new(round_trips));
        let start = Instant::now();
        let mut tasks = tokio::task::JoinSet::new();
        for k in 0..clients {
            let http = http.clone();
            let url = url.clone();
            let trace = trace.clone();
            let remaining = remaining.clone();
            tasks.spawn(async move {
                let reg: WorkerRegistered = http.post(format!("{url}/v1/workers")).bearer_auth(WORKER)
                    .json(&serde_json::json!({"name": format!("load-{k}"), "jobs": 1}))
                    .send().await?.json().await?;
                let mut lease_latency = Vec::new();
                while remaining.fetch_update(std::sync::atomic::Ordering::SeqCst, std::sync::atomic::Ordering::SeqCst, |n| n.checked_sub(1)).is_ok() {
                    let t0 = Instant::now();
                    let r = http.post(format!("{url}/v1/leases")).bearer_auth(WORKER)
                        .json(&serde_json::json!({"worker_id": reg.worker_id, "wait_s": 0}))
                        .send().await?;
                    anyhow::ensure!(r.status() == 200, "lease: {}", r.status());
                    let grant: LeaseGrant = r.json().await?;
                    let lease_s = t0.elapsed().as_secs_f64();
                    let r = http.post(format!("{url}/v1/leases/{}/heartbeat", grant.token)).bearer_auth(WORKER).send().await?;
                    anyhow::ensure!(r.status() == 200, "heartbeat: {}", r.status());
                    let r = http.put(format!("{url}/v1/leases/{}/trace", grant.token)).bearer_auth(WORKER)
                        .header("content-type", proto::trace::BINARY_MIME)
                        .body(trace.clone()).send().await?;
                    anyhow::ensure!(r.status() == 201, "upload: {} {}", r.status(), r.text().await?);
                    lease_latency.push((start.elapsed().as_secs_f64(), lease_s));
                }
                anyhow::Ok(lease_latency)
            });
        }
        let mut latencies = Vec::new();
        // Each client's first lease: all 64 clients ask in the same millisecond, so
        // the last of them waits for the other 63 (a campaign's start looks like that
        // once; the steady state does not).
        let mut first_leases = Vec::new();
        let mut steady = Vec::new();
        while let Some(r) = tasks.join_next().await {
            let mine = r??;
            first_leases.extend(mine.first().map(|l| l.1));
            steady.extend(mine.iter().skip(1).map(|l| l.1));
            latencies.extend(mine);
        }
        steady.sort_by(f64::total_cmp);
        let wall = start.elapsed().as_secs_f64();
        // By thousand round trips in order of completion: does a long run slow down?
        latencies.sort_by(|a, b| a.0.total_cmp(&b.0));
        let windows: Vec<String> = latencies
            .chunks(WINDOW)
            .scan(0.0, |since, w| {
                let end = w.last().map_or(*since, |l| l.0);
                let rate = w.len() as f64 / (end - *since).max(1e-9);
                let mut lease: Vec<f64> = w.iter().map(|l| l.1).collect();
                lease.sort_by(f64::total_cmp);
                let p99 = lease[((lease.len() as f64 - 1.0) * 0.99).round() as usize] * 1e3;
                *since = end;
                Some(format!("{rate:.0}/s p99 {p99:.1} ms"))
            })
            .collect();
        let mut latencies: Vec<f64> = latencies.into_iter().map(|l| l.1).collect();
        latencies.sort_by(f64::total_cmp);
        let pct = |p: f64| latencies[((latencies.len() as f64 - 1.0) * p).round() as usize] * 1e3;
        let steady_p99 = steady.get(((steady.len() as f64 - 1.0) * 0.99).round() as usize).map_or(f64::NAN, |l| l * 1e3);
        let start_max = first_leases.iter().copied().fold(0.0, f64::max) * 1e3;
        println!(
            "farm load: {} round trips (lease + heartbeat + upload of a {} trace: {body_bytes} bytes, {:.2}× smaller than {}), {clients} clients",
            latencies.len(),
            if plain { "plain" } else { "packed" },
            binary.len() as f64 / body_bytes as f64,
            binary.len()
        );
        println!("  {:.0} round trips/s ({:.1} s, {:.0} MB/s of traces written)", latencies.len() as f64 / wall, wall, latencies.len() as f64 * body_bytes as f64 * 1e-6 / wall);
        println!("  lease latency seen by the clients: p50 {:.2} ms, p90 {:.2} ms, p99 {:.2} ms, max {:.2} ms", pct(0.5), pct(0.9), pct(0.99), pct(1.0));
        println!("  steady state (each client's first lease left out): p99 {steady_p99:.2} ms; the {} first leases, asked at once: max {start_max:.2} ms", first_leases.len());
        println!("  by {WINDOW} round trips: {}", windows.join(", "));
        // The server's own view: its request-latency histogram of POST /v1/leases.
        let metrics = http.get(format!("{url}/metrics")).send().await?.text().await?;
        for route in ["/v1/leases", "/v1/leases/{token}/heartbeat", "/v1/leases/{token}/trace"] {
            let mut buckets: Vec<(f64, f64)> = metrics
                .lines()
                .filter(|l| l.starts_with("moorfarm_http_request_duration_seconds_bucket")
                    && l.contains(&format!("route=\"{route}\""))
                    && (l.contains("status=\"200\"") || l.contains("status=\"201\"")))
                .filter_map(|l| {
                    let le = l.split("le=\"").nth(1)?.split('"').next()?;
                    let n: f64 = l.rsplit(' ').next()?.parse().ok()?;
                    Some((if le == "+Inf" { f64::INFINITY } else { le.parse().ok()? }, n))
                })
                .collect();
            buckets.sort_by(|a, b| a.0.total_cmp(&b.0));
            let total = buckets.last().map_or(0.0, |b| b.1);
            let bound = |p: f64| buckets.iter().find(|b| b.1 >= p * total).map_or(f64::NAN, |b| b.0 * 1e3);
            println!("  server-side {route}: p50 ≤ {} ms, p99 ≤ {} ms (histogram bucket bounds)", bound(0.5), bound(0.99));
        }
        anyhow::Ok(())
    });
    let _ = stop_tx.send(());
    server_rt.shutdown_timeout(Duration::from_secs(5));
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn bytes_of(v: Vec<u8>) -> axum::body::Bytes {
    axum::body::Bytes::from(v)
}
