//! End-to-end tests of the farm: a real `coordinator` process and real `worker`
//! processes on loopback, with faults injected (SIGKILL, restart, late uploads, bad
//! requests).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod bounded;
mod campaign;
mod chaos;
mod compat;
mod dashboard;
mod durability;
mod faults;
mod hostile;
mod pipeline;
mod protocol;
mod training;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use proto::api::{CampaignInfo, CampaignSpec, CasePage, DesignSpec};
use proto::{SeaState, SimSettings};

/// Tokens every test coordinator runs with.
pub const WORKER_TOKEN: &str = "test-worker-token";
/// Admin token.
pub const ADMIN_TOKEN: &str = "test-admin-token";

/// A scratch folder removed on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// A fresh folder for test `name`.
    pub fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "moorfarm-e2e-{name}-{}-{}",
            std::process::id(),
            Instant::now().elapsed().as_nanos()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A running coordinator process.
pub struct Coordinator {
    /// The process.
    pub child: Child,
    /// Its base URL.
    pub url: String,
    /// Its port.
    pub port: u16,
    /// What it printed on stdout up to its listening line.
    pub printed: String,
}

/// How a test coordinator is started.
#[derive(Debug, Clone)]
pub struct Launch {
    /// Extra `serve` flags.
    pub args: Vec<String>,
    /// Worker and admin tokens in the environment (`None`: none given).
    pub tokens: Option<(&'static str, &'static str)>,
    /// Limit on open files (run under `prlimit`).
    pub open_files: Option<u32>,
}

impl Default for Launch {
    fn default() -> Self {
        Self {
            args: Vec::new(),
            tokens: Some((WORKER_TOKEN, ADMIN_TOKEN)),
            open_files: None,
        }
    }
}

impl Coordinator {
    /// Starts `coordinator serve` on `port` (0: any) with the database in `dir`.
    pub fn start(dir: &Path, port: u16, lease_ttl_s: u64) -> Self {
        Self::start_db(&dir.join("farm.db"), port, lease_ttl_s)
    }

    /// Starts `coordinator serve` on `port` with database `db`.
    pub fn start_db(db: &Path, port: u16, lease_ttl_s: u64) -> Self {
        Self::launch(db, port, lease_ttl_s, &Launch::default()).expect("coordinator started")
    }

    /// Starts `coordinator serve` as `how` says; `Err` with what it printed when it
    /// exits before listening. (The child is waited for on that path, and by `Drop`
    /// or `stop` on the other.)
    #[allow(clippy::zombie_processes)]
    pub fn launch(db: &Path, port: u16, lease_ttl_s: u64, how: &Launch) -> Result<Self, String> {
        let mut cmd = match how.open_files {
            Some(n) => {
                let mut c = Command::new("prlimit");
                c.arg(format!("--nofile={n}:{n}"))
                    .arg(env!("CARGO_BIN_EXE_coordinator"));
                c
            }
            None => Command::new(env!("CARGO_BIN_EXE_coordinator")),
        };
        cmd.args(["serve", "--listen", &format!("127.0.0.1:{port}")])
            .arg("--db")
            .arg(db)
            .args([
                "--lease-ttl-s",
                &lease_ttl_s.to_string(),
                "--max-attempts",
                "3",
            ])
            .args(&how.args)
            .env_remove("MOORFARM_WORKER_TOKEN")
            .env_remove("MOORFARM_ADMIN_TOKEN")
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        if let Some((worker, admin)) = how.tokens {
            cmd.env("MOORFARM_WORKER_TOKEN", worker)
                .env("MOORFARM_ADMIN_TOKEN", admin);
        }
        let mut child = cmd.spawn().unwrap();
        // Stderr is passed on as it comes, and kept for the error of a failed start.
        let stderr = child.stderr.take().unwrap();
        let said = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let said_in = said.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                eprintln!("{line}");
                said_in.lock().unwrap().push_str(&(line + "\n"));
            }
        });
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut printed = String::new();
        loop {
            let mut line = String::new();
            if stdout.read_line(&mut line).unwrap() == 0 {
                let _ = child.wait();
                std::thread::sleep(Duration::from_millis(200));
                return Err(format!("{printed}{}", said.lock().unwrap()));
            }
            printed.push_str(&line);
            if let Some(url) = line
                .trim()
                .strip_prefix("moorfarm coordinator listening on ")
            {
                let url = url.to_owned();
                let port = url.rsplit(':').next().unwrap().parse().unwrap();
                // Later stdout lines are not read; keep the pipe drained.
                std::thread::spawn(move || {
                    let _ = std::io::copy(&mut stdout, &mut std::io::sink());
                });
                return Ok(Self {
                    child,
                    url,
                    port,
                    printed,
                });
            }
        }
    }

    /// SIGTERM, then wait for the exit.
    pub fn stop(mut self) {
        signal(&self.child, "TERM");
        let _ = self.child.wait();
    }
}

impl Drop for Coordinator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Sends a signal by name to a child.
pub fn signal(child: &Child, name: &str) {
    signal_pid(child.id(), name);
}

/// Sends a signal by name to process `pid`.
pub fn signal_pid(pid: u32, name: &str) {
    let _ = Command::new("kill")
        .arg(format!("-{name}"))
        .arg(pid.to_string())
        .status();
}

/// Starts a worker process.
pub fn start_worker(url: &str, dir: &Path, jobs: usize, exit_when_idle: bool) -> Child {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_worker"));
    cmd.args(["--join", url, "--jobs", &jobs.to_string()])
        .arg("--cache-dir")
        .arg(dir)
        .env("MOORFARM_WORKER_TOKEN", WORKER_TOKEN)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(Stdio::inherit());
    if exit_when_idle {
        cmd.arg("--exit-when-idle");
    }
    cmd.spawn().unwrap()
}

/// The coarse OC4 model the tests run (8 m panels, 20 frequencies: a 1 s solve).
pub fn coarse_model() -> sim::model::ModelSpec {
    use sim::model::ModelFile;
    sim::model::ModelSpec::oc4_coarse()
}

/// A campaign spec with the coarse model, `levels`³ grid + `lhs` LHS cases of
/// `duration_s`.
pub fn small_spec(levels: u32, lhs: u32, duration_s: f64) -> CampaignSpec {
    CampaignSpec {
        name: "e2e".into(),
        model: Some(coarse_model()),
        sea_state: SeaState {
            seed: 11,
            ..SeaState::default()
        },
        settings: SimSettings {
            duration_s,
            dt_s: 0.05,
            segments: 10,
            damage_step: None,
        },
        design: DesignSpec {
            grid_levels: levels,
            lhs_cases: lhs,
            lhs_seed: 5,
            replicates: 1,
        },
        sea_envelope: None,
        train_when_complete: None,
    }
}

/// An HTTP client of the test.
pub fn http() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

/// The typed client of the API (the one the worker and `coordinator run` use), as
/// `token`; it is never told to shut down.
pub fn client(url: &str, token: &str) -> worker::client::Client {
    static NEVER: std::sync::OnceLock<tokio::sync::watch::Sender<bool>> =
        std::sync::OnceLock::new();
    let running = NEVER
        .get_or_init(|| tokio::sync::watch::channel(false).0)
        .subscribe();
    worker::client::Client::new(url, token, running).unwrap()
}

/// Creates a campaign; returns its id.
pub async fn create_campaign(url: &str, spec: &CampaignSpec) -> i64 {
    client(url, ADMIN_TOKEN)
        .create_campaign(spec)
        .await
        .unwrap_or_else(|e| panic!("campaign not created: {e}"))
        .id
}

/// `GET {url}{path}` with the worker token, its JSON body.
pub async fn get_json<T: serde::de::DeserializeOwned>(url: &str, path: &str) -> T {
    http()
        .get(format!("{url}{path}"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

/// The campaign's progress.
pub async fn campaign(url: &str, id: i64) -> CampaignInfo {
    client(url, WORKER_TOKEN)
        .campaign(id)
        .await
        .unwrap_or_else(|e| panic!("campaign {id}: {e}"))
}

/// Every case of a campaign (all pages).
pub async fn all_cases(url: &str, id: i64) -> Vec<proto::api::CaseInfo> {
    let mut out = Vec::new();
    let mut after = 0;
    loop {
        let page: CasePage = http()
            .get(format!(
                "{url}/v1/cases?campaign={id}&limit=10&after={after}"
            ))
            .bearer_auth(WORKER_TOKEN)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        out.extend(page.cases);
        match page.next_after {
            Some(a) => after = a,
            None => return out,
        }
    }
}

/// Polls until `done(info)` or panics after `timeout`.
pub async fn wait_for(
    url: &str,
    id: i64,
    timeout: Duration,
    done: impl Fn(&CampaignInfo) -> bool,
) -> CampaignInfo {
    let start = Instant::now();
    loop {
        let info = campaign(url, id).await;
        if done(&info) {
            return info;
        }
        assert!(
            start.elapsed() < timeout,
            "timed out waiting; campaign {:?}, hydro {}",
            info.counts,
            info.hydro_summary()
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// Waits for a child to exit, killing it after `timeout`.
pub fn wait_exit(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            panic!("process did not exit within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The stored binary trace of a case.
pub async fn trace_bytes(url: &str, case_id: i64) -> Vec<u8> {
    let r = http()
        .get(format!("{url}/v1/cases/{case_id}/trace"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    r.bytes().await.unwrap().to_vec()
}

/// Registers a worker by hand; its id.
pub async fn register(url: &str) -> String {
    let r: proto::api::WorkerRegistered = http()
        .post(format!("{url}/v1/workers"))
        .bearer_auth(WORKER_TOKEN)
        .json(&serde_json::json!({"name": "manual", "jobs": 1}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    r.worker_id
}

/// Leases the next case by hand (waiting up to 20 s for one).
pub async fn lease(url: &str, worker: &str) -> proto::api::LeaseGrant {
    let r = http()
        .post(format!("{url}/v1/leases"))
        .bearer_auth(WORKER_TOKEN)
        .json(&serde_json::json!({"worker_id": worker, "wait_s": 20}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    r.json().await.unwrap()
}

/// A valid 9-channel trace at 0.05 s: `value` plus a ramp per channel.
pub fn trace_of(samples: usize, value: f64) -> proto::Trace {
    let mut t = proto::Trace::with_capacity(0.05, samples);
    for k in 0..samples {
        t.push(std::array::from_fn(|c| value + (k * (c + 1)) as f64 * 1e-3));
    }
    t
}

/// The JSON error body of `r`, which must have `status` and a reason.
pub async fn error_of(r: reqwest::Response, status: u16) -> proto::api::ErrorBody {
    let got = r.status().as_u16();
    let text = r.text().await.unwrap();
    assert_eq!(got, status, "{text}");
    let body: proto::api::ErrorBody = serde_json::from_str(&text).unwrap();
    assert!(!body.reason.is_empty());
    body
}

/// One case as the API shows it.
pub async fn case_info(url: &str, id: i64) -> proto::api::CaseInfo {
    get_json(url, &format!("/v1/cases/{id}")).await
}
