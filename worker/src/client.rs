//! The coordinator's API, typed: the worker protocol (register, lease, heartbeat,
//! upload, failure, release, hydrodynamic database) and the calls that set a study up
//! and follow it (campaigns, training runs), which `coordinator run` makes with the
//! admin token. Every call retries transport errors and 5xx answers with exponential
//! backoff until the shutdown signal; any other refusal is returned with the
//! coordinator's reason.

use std::time::Duration;

use proto::api::{
    CampaignCreated, CampaignInfo, CampaignSpec, FailureReport, HydroPayload, LeaseGrant,
    LeaseRequest, RegisterWorker, SIM_WALL_HEADER, UploadAccepted, WorkerRegistered,
};
use proto::training::{TrainingRequest, TrainingRun, TrainingRunCreated};
use reqwest::StatusCode;
use serde::de::DeserializeOwned;
use thiserror::Error;

/// First retry delay.
const BACKOFF_START: Duration = Duration::from_millis(200);
/// Longest retry delay.
const BACKOFF_MAX: Duration = Duration::from_secs(10);
/// Per-request timeout (long-polls add their wait).
const REQUEST_TIMEOUT: Duration = Duration::from_secs(60);
/// How long an idle connection is kept for reuse: well under the coordinator's idle
/// timeout (20 s by default), so that a request is never sent on a connection the
/// server is closing at that moment.
pub const IDLE_CONNECTION_KEPT: Duration = Duration::from_secs(5);
/// Long-poll wait of a lease request [s].
pub const LEASE_WAIT_S: u64 = 10;

/// Outcomes the worker must tell apart.
#[derive(Debug, Error)]
pub enum ClientError {
    /// The lease is gone (expired, superseded): drop the case.
    #[error("lease lost")]
    Stale,
    /// The coordinator refused the request for good (4xx): the reason.
    #[error("refused ({status}): {reason}")]
    Refused {
        /// HTTP status.
        status: u16,
        /// The coordinator's reason.
        reason: String,
    },
    /// Shutting down.
    #[error("cancelled")]
    Cancelled,
}

/// A client of one coordinator.
#[derive(Debug, Clone)]
pub struct Client {
    http: reqwest::Client,
    base: String,
    token: String,
    shutdown: tokio::sync::watch::Receiver<bool>,
}

/// Answer of a lease request.
#[derive(Debug)]
pub enum Lease {
    /// A case to run.
    Granted(Box<LeaseGrant>),
    /// Nothing to do now; `unfinished` cases remain on the coordinator.
    Empty {
        /// Queued + leased cases (including those waiting for a hydrodynamic database).
        unfinished: u64,
    },
}

impl Client {
    /// A client for `base` (e.g. `http://127.0.0.1:8080`) with bearer `token`.
    ///
    /// # Errors
    /// The HTTP client cannot be built.
    pub fn new(
        base: &str,
        token: &str,
        shutdown: tokio::sync::watch::Receiver<bool>,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            http: reqwest::Client::builder()
                .timeout(REQUEST_TIMEOUT)
                .pool_idle_timeout(IDLE_CONNECTION_KEPT)
                .build()?,
            base: base.trim_end_matches('/').to_owned(),
            token: token.to_owned(),
            shutdown,
        })
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// Sends the request `make()` builds until it gets an answer that is not a
    /// transport error or a 5xx, backing off exponentially in between.
    async fn send(
        &self,
        what: &str,
        make: impl Fn() -> reqwest::RequestBuilder,
    ) -> Result<reqwest::Response, ClientError> {
        let mut delay = BACKOFF_START;
        loop {
            if *self.shutdown.borrow() && what != "release" {
                return Err(ClientError::Cancelled);
            }
            match make().bearer_auth(&self.token).send().await {
                Ok(r) if !r.status().is_server_error() => return Ok(r),
                Ok(r) => tracing::warn!(what, status = %r.status(), "coordinator error; retrying"),
                Err(e) => tracing::warn!(what, error = %e, "coordinator unreachable; retrying"),
            }
            if what == "release" {
                // Shutting down: one try is all a release gets (the lease expires anyway).
                return Err(ClientError::Cancelled);
            }
            let mut shutdown = self.shutdown.clone();
            tokio::select! {
                () = tokio::time::sleep(delay) => {}
                _ = shutdown.changed() => {}
            }
            delay = (delay * 2).min(BACKOFF_MAX);
        }
    }

    async fn refused(r: reqwest::Response) -> ClientError {
        let status = r.status();
        if status == StatusCode::CONFLICT {
            return ClientError::Stale;
        }
        let reason = r.text().await.unwrap_or_default();
        ClientError::Refused {
            status: status.as_u16(),
            reason,
        }
    }

    /// The JSON answer of `r` when it is a success, else the coordinator's refusal
    /// (a 409 included: outside a lease it says something else than a stale lease).
    async fn json_or_refused<T: DeserializeOwned>(r: reqwest::Response) -> Result<T, ClientError> {
        let status = r.status().as_u16();
        if r.status().is_success() {
            return r.json().await.map_err(|e| ClientError::Refused {
                status,
                reason: e.to_string(),
            });
        }
        Err(ClientError::Refused {
            status,
            reason: r.text().await.unwrap_or_default(),
        })
    }

    /// `GET path` as `T`.
    async fn get_json<T: DeserializeOwned>(
        &self,
        what: &str,
        path: &str,
    ) -> Result<T, ClientError> {
        let url = self.url(path);
        Self::json_or_refused(self.send(what, || self.http.get(&url)).await?).await
    }

    /// `POST path` with the JSON `body`, the answer as `T`.
    async fn post_json<T: DeserializeOwned>(
        &self,
        what: &str,
        path: &str,
        body: &impl serde::Serialize,
    ) -> Result<T, ClientError> {
        let url = self.url(path);
        Self::json_or_refused(self.send(what, || self.http.post(&url).json(body)).await?).await
    }

    /// Every campaign, newest first.
    ///
    /// # Errors
    /// Refused (bad token).
    pub async fn campaigns(&self) -> Result<Vec<CampaignInfo>, ClientError> {
        self.get_json("campaigns", "/v1/campaigns").await
    }

    /// One campaign with its progress.
    ///
    /// # Errors
    /// Refused (no such campaign, bad token).
    pub async fn campaign(&self, id: i64) -> Result<CampaignInfo, ClientError> {
        self.get_json("campaign", &format!("/v1/campaigns/{id}"))
            .await
    }

    /// Creates a campaign (admin token).
    ///
    /// # Errors
    /// Refused, with the field at fault.
    pub async fn create_campaign(
        &self,
        spec: &CampaignSpec,
    ) -> Result<CampaignCreated, ClientError> {
        self.post_json("create campaign", "/v1/campaigns", spec)
            .await
    }

    /// The training runs of a campaign, newest first.
    ///
    /// # Errors
    /// Refused (no such campaign, bad token).
    pub async fn training_runs(&self, campaign: i64) -> Result<Vec<TrainingRun>, ClientError> {
        self.get_json(
            "training runs",
            &format!("/v1/campaigns/{campaign}/training-runs"),
        )
        .await
    }

    /// Starts a training run (admin token).
    ///
    /// # Errors
    /// Refused: the field at fault, an incomplete dataset or an active run (409).
    pub async fn start_training(
        &self,
        campaign: i64,
        request: &TrainingRequest,
    ) -> Result<TrainingRunCreated, ClientError> {
        self.post_json(
            "start training",
            &format!("/v1/campaigns/{campaign}/training-runs"),
            request,
        )
        .await
    }

    /// One training run.
    ///
    /// # Errors
    /// Refused (no such run, bad token).
    pub async fn training_run(&self, id: i64) -> Result<TrainingRun, ClientError> {
        self.get_json("training run", &format!("/v1/training-runs/{id}"))
            .await
    }

    /// Registers this worker.
    ///
    /// # Errors
    /// Refused (bad token).
    pub async fn register(&self, name: &str, jobs: u32) -> Result<WorkerRegistered, ClientError> {
        let body = RegisterWorker {
            name: name.to_owned(),
            jobs,
        };
        let r = self
            .send("register", || {
                self.http.post(self.url("/v1/workers")).json(&body)
            })
            .await?;
        if r.status() != StatusCode::CREATED {
            return Err(Self::refused(r).await);
        }
        r.json().await.map_err(|e| ClientError::Refused {
            status: 200,
            reason: e.to_string(),
        })
    }

    /// Asks for a case, long-polling up to [`LEASE_WAIT_S`].
    ///
    /// # Errors
    /// Refused (unknown worker, bad token).
    pub async fn lease(&self, worker_id: &str) -> Result<Lease, ClientError> {
        let body = LeaseRequest {
            worker_id: worker_id.to_owned(),
            wait_s: LEASE_WAIT_S,
        };
        let r = self
            .send("lease", || {
                self.http.post(self.url("/v1/leases")).json(&body)
            })
            .await?;
        match r.status() {
            StatusCode::OK => r
                .json::<LeaseGrant>()
                .await
                .map(|g| Lease::Granted(Box::new(g)))
                .map_err(|e| ClientError::Refused {
                    status: 200,
                    reason: e.to_string(),
                }),
            StatusCode::NO_CONTENT => {
                let unfinished = r
                    .headers()
                    .get(proto::api::UNFINISHED_HEADER)
                    .and_then(|v| v.to_str().ok())
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(u64::MAX);
                Ok(Lease::Empty { unfinished })
            }
            _ => Err(Self::refused(r).await),
        }
    }

    /// Extends a lease.
    ///
    /// # Errors
    /// [`ClientError::Stale`] when the lease is gone.
    pub async fn heartbeat(&self, token: &str) -> Result<(), ClientError> {
        let url = self.url(&format!("/v1/leases/{token}/heartbeat"));
        let r = self.send("heartbeat", || self.http.post(&url)).await?;
        if r.status().is_success() {
            Ok(())
        } else {
            Err(Self::refused(r).await)
        }
    }

    /// Uploads a trace, packed (`proto::packed`) or plain binary.
    ///
    /// # Errors
    /// [`ClientError::Stale`] (the lease is gone: drop it) or a refusal (invalid trace).
    pub async fn upload(
        &self,
        token: &str,
        bytes: Vec<u8>,
        sim_wall_s: f64,
    ) -> Result<UploadAccepted, ClientError> {
        let url = self.url(&format!("/v1/leases/{token}/trace"));
        let mime = if proto::packed::is_packed(&bytes) {
            proto::packed::PACKED_MIME
        } else {
            proto::trace::BINARY_MIME
        };
        let r = self
            .send("upload", || {
                self.http
                    .put(&url)
                    .header(reqwest::header::CONTENT_TYPE, mime)
                    .header(SIM_WALL_HEADER, format!("{sim_wall_s:.3}"))
                    .body(bytes.clone())
            })
            .await?;
        if r.status().is_success() {
            r.json().await.map_err(|e| ClientError::Refused {
                status: 200,
                reason: e.to_string(),
            })
        } else {
            Err(Self::refused(r).await)
        }
    }

    /// Reports a failed simulation.
    ///
    /// # Errors
    /// [`ClientError::Stale`] when the lease is gone.
    pub async fn failure(&self, token: &str, reason: &str) -> Result<(), ClientError> {
        let url = self.url(&format!("/v1/leases/{token}/failure"));
        let body = FailureReport {
            reason: reason.to_owned(),
        };
        let r = self
            .send("failure", || self.http.post(&url).json(&body))
            .await?;
        if r.status().is_success() {
            Ok(())
        } else {
            Err(Self::refused(r).await)
        }
    }

    /// Gives a lease back (one try).
    ///
    /// # Errors
    /// The lease was already gone or the coordinator did not answer.
    pub async fn release(&self, token: &str) -> Result<(), ClientError> {
        let url = self.url(&format!("/v1/leases/{token}/release"));
        let r = self.send("release", || self.http.post(&url)).await?;
        if r.status().is_success() {
            Ok(())
        } else {
            Err(Self::refused(r).await)
        }
    }

    /// The hydrodynamic database of a campaign, waiting while it is being solved.
    ///
    /// # Errors
    /// Refused, or the payload does not parse.
    pub async fn hydro(&self, campaign_id: i64) -> Result<HydroPayload, ClientError> {
        let url = self.url(&format!("/v1/campaigns/{campaign_id}/hydro"));
        let mut delay = BACKOFF_START;
        loop {
            let r = self.send("hydro", || self.http.get(&url)).await?;
            match r.status() {
                StatusCode::OK => {
                    let bytes = r.bytes().await.map_err(|e| ClientError::Refused {
                        status: 200,
                        reason: e.to_string(),
                    })?;
                    return serde_json::from_slice(&bytes).map_err(|e| ClientError::Refused {
                        status: 200,
                        reason: e.to_string(),
                    });
                }
                StatusCode::CONFLICT => {
                    tokio::time::sleep(delay).await;
                    delay = (delay * 2).min(BACKOFF_MAX);
                }
                _ => return Err(Self::refused(r).await),
            }
        }
    }
}
