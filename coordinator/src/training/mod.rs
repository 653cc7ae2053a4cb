//! Training runs of the CNN, off the request path: each in a training process of its
//! own (`process`; `coordinator serve` and `run`) or on a blocking thread (a server
//! embedded without the binary), one run at a time on the machine and per campaign, progress written to the database
//! after every epoch, cancellable, and resumed from the last epoch checkpoint (weights,
//! Adam state, schedule: visibly, `restarts` counts it) when the coordinator restarts
//! mid-run; an interrupted cross-validation keeps its finished folds and resumes the
//! one in progress the same way (its folds live in the run folder's `cv/`).

pub mod job;
pub mod process;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

pub use proto::training::{
    DEFAULT_VALIDATION_FRACTION, MAX_CV_FOLDS, TrainingRequest, TrainingStatus, valid_folds,
};
use proto::training::{EpochRecord, TrainingMetrics};
use tokio::sync::Semaphore;
use train::fit::Trained;

use self::job::{Control, Event, Job, Outcome};
use crate::store::Store;

/// The monitored records of a physics run (`Vec<MonitoredRecord>`) in a run folder.
pub const MONITORING_FILE: &str = "monitoring.json";
/// The cross-validation result in a run folder.
pub const CV_FILE: &str = "cv.json";
/// The folder of the cross-validation's folds (checkpoints, models, results) in a run
/// folder.
pub const CV_DIR: &str = "cv";

/// A finished run's model, ready to predict.
pub enum Model {
    /// The paper's CNN.
    Cnn(Box<Trained>),
    /// The physics-guided identifier.
    Physics(Box<train::physics::Identifier>),
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Cnn(_) => "Model::Cnn",
            Self::Physics(_) => "Model::Physics",
        })
    }
}

/// Why a model could not read a record: the request field at fault and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PredictError {
    /// `trace` or `tension_offset_kn`.
    pub field: &'static str,
    /// Why.
    pub reason: String,
}

impl Model {
    /// What the model reads in `trace`: the CNN's point prediction, or the physics
    /// identifier's with intervals, verdict and out-of-distribution flag (`baseline`:
    /// the platform's, which an identifier referenced to commissioning needs and every
    /// other model refuses).
    ///
    /// # Errors
    /// A trace the model cannot read (wrong length for the CNN, too short for the
    /// identifier's spectra, too few channels), a baseline missing, unwanted or of
    /// other lines.
    pub fn predict(
        &self,
        trace: &proto::Trace,
        baseline: Option<&proto::identification::Baseline>,
    ) -> Result<proto::training::Prediction, PredictError> {
        use train::physics::features::FeatureError;
        let at = |field: &'static str, reason: String| PredictError { field, reason };
        let alone = |what: &str| {
            at(
                "tension_offset_kn",
                format!("{what} reads records alone: it takes no baseline"),
            )
        };
        match self {
            Self::Cnn(_) if baseline.is_some() => Err(alone("the CNN")),
            Self::Physics(identifier)
                if baseline.is_some() && !identifier.needs_commissioning() =>
            {
                Err(alone("this identifier"))
            }
            Self::Cnn(trained) => train::fit::predict(trained, trace)
                .map(proto::training::Prediction::point)
                .map_err(|e| at("trace", e.to_string())),
            Self::Physics(identifier) => {
                let channels: Vec<&[f32]> = trace.channels.iter().map(Vec::as_slice).collect();
                identifier
                    .identify(&channels, baseline, trace.dt_s)
                    .map(|id| proto::training::Prediction::identified(&id))
                    .map_err(|e| match e {
                        FeatureError::NoCommissioning => at(
                            "tension_offset_kn",
                            format!(
                                "{e}: `POST /v1/models/{{id}}/baseline` with each commissioning record, then their mean offsets here"
                            ),
                        ),
                        FeatureError::Baseline { .. } => at("tension_offset_kn", e.to_string()),
                        other => at("trace", other.to_string()),
                    })
            }
        }
    }
}

/// Shared state of the training runner.
#[derive(Debug)]
pub struct Runner {
    cancel: Mutex<HashMap<i64, Arc<AtomicBool>>>,
    /// Set when the coordinator stops: runs end after their current epoch (its
    /// checkpoint written) and stay `running` in the database, to resume at the next
    /// start; they record nothing more (the database is closing).
    stopping: Arc<AtomicBool>,
    models: Mutex<HashMap<i64, Arc<Model>>>,
    permits: Arc<Semaphore>,
    /// The `coordinator` binary that trains each run in a process of its own
    /// ([`process`]); on a blocking thread when `None`.
    process: Option<PathBuf>,
}

impl Runner {
    /// A runner that trains one run at a time: each in a `coordinator train-run`
    /// process of `process` (the `coordinator` binary), or on a blocking thread when
    /// `None`.
    pub fn new(process: Option<PathBuf>) -> Self {
        Self {
            cancel: Mutex::default(),
            stopping: Arc::default(),
            models: Mutex::default(),
            permits: Arc::new(Semaphore::new(1)),
            process,
        }
    }

    /// Asks run `id` to stop after its current epoch; false if it is not running here.
    pub fn cancel(&self, id: i64) -> bool {
        self.cancel
            .lock()
            .ok()
            .and_then(|m| m.get(&id).map(|f| f.store(true, Ordering::SeqCst)))
            .is_some()
    }

    /// Called when the coordinator stops: every run ends after its current epoch and
    /// stays `running` (resumed at the next start from that epoch's checkpoint); no run
    /// writes to the database after this.
    pub fn shutdown(&self) {
        self.stopping.store(true, Ordering::SeqCst);
    }

    /// The trained model of a finished run (loaded once from its folder): a physics
    /// identifier where the folder holds one, else the CNN.
    pub fn model(&self, id: i64, dir: &std::path::Path) -> Result<Arc<Model>, String> {
        if let Some(m) = self.models.lock().ok().and_then(|m| m.get(&id).cloned()) {
            return Ok(m);
        }
        let identifier = dir.join(train::physics::run::IDENTIFIER_FILE);
        let trained = Arc::new(if identifier.exists() {
            let file: train::physics::IdentifierFile =
                train::artifacts::read_json(&identifier).map_err(|e| e.to_string())?;
            Model::Physics(Box::new(
                train::physics::Identifier::from_file(file).map_err(|e| e.to_string())?,
            ))
        } else {
            Model::Cnn(Box::new(
                train::artifacts::load_trained(dir).map_err(|e| e.to_string())?,
            ))
        });
        if let Ok(mut m) = self.models.lock() {
            m.insert(id, trained.clone());
        }
        Ok(trained)
    }
}

/// Starts the `train_when_complete` run of every campaign whose cases have all
/// finished and that has no training run yet (called periodically by the server).
/// Failed cases do not hold it back: it trains on the done ones.
///
/// # Errors
/// SQL failure.
pub async fn auto_start(
    store: &Store,
    runner: &Arc<Runner>,
) -> Result<(), crate::store::StoreError> {
    for c in store.campaigns().await? {
        let Some(wanted) = &c.spec.train_when_complete else {
            continue;
        };
        if c.cancelled_ms.is_some() {
            continue;
        }
        if c.counts.queued + c.counts.leased > 0 || c.counts.done < 3 {
            continue;
        }
        if !store.training_runs_of(c.id).await?.is_empty() {
            continue;
        }
        let request = TrainingRequest {
            allow_incomplete: true,
            ..wanted.clone()
        };
        if let Some(id) = store.create_training_run(c.id, &request).await? {
            tracing::info!(
                campaign = c.id,
                run = id,
                "campaign complete: training started"
            );
            tokio::spawn(execute(store.clone(), runner.clone(), id));
        }
    }
    Ok(())
}

/// Runs training run `id` to its end (call in a spawned task).
pub async fn execute(store: Store, runner: Arc<Runner>, id: i64) {
    let flag = Arc::new(AtomicBool::new(false));
    if let Ok(mut m) = runner.cancel.lock() {
        m.insert(id, flag.clone());
    }
    let _permit = runner.permits.clone().acquire_owned().await;
    let stopping = runner.stopping.clone();
    let outcome = if stopping.load(Ordering::SeqCst) {
        // The coordinator stopped while this run waited for its turn.
        Err(Failure::Stopped)
    } else {
        let control = Control {
            cancel: flag,
            stopping,
        };
        execute_inner(&store, &runner, id, control).await
    };
    if let Ok(mut m) = runner.cancel.lock() {
        m.remove(&id);
    }
    let result = match outcome {
        Err(Failure::Stopped) => {
            tracing::info!(
                run = id,
                "training paused: the coordinator stopped (resumes at the next start)"
            );
            return;
        }
        Ok(metrics) => {
            store
                .set_training_status(id, TrainingStatus::Done, None, Some(&metrics))
                .await
        }
        Err(Failure::Cancelled(epoch)) => {
            store
                .set_training_status(
                    id,
                    TrainingStatus::Cancelled,
                    Some(&format!("cancelled after epoch {epoch}")),
                    None,
                )
                .await
        }
        Err(Failure::Other(e)) => {
            tracing::error!(run = id, error = %e, "training run failed");
            let mut roots = vec![store.data_dir()];
            roots.extend(runner.process.as_deref().and_then(std::path::Path::parent));
            let shown = crate::redact::server_paths(&e, &roots);
            store
                .set_training_status(id, TrainingStatus::Failed, Some(&shown), None)
                .await
        }
    };
    if let Err(e) = result {
        tracing::error!(run = id, error = %e, "could not record the training outcome");
    }
}

/// The folds training now and their last epochs, for the run's phase.
struct ActiveFolds {
    k: usize,
    last: Mutex<std::collections::BTreeMap<usize, EpochRecord>>,
}

impl ActiveFolds {
    fn new(k: usize) -> Self {
        Self {
            k,
            last: Mutex::default(),
        }
    }

    /// Records `r` of `fold` and returns the phase: `cross-validation fold 2/5, epoch
    /// 3: train …, selection … %²`, one such part per fold training at once.
    fn epoch(&self, fold: usize, r: &EpochRecord) -> String {
        let Ok(mut last) = self.last.lock() else {
            return format!("cross-validation ({} folds)", self.k);
        };
        last.insert(fold, *r);
        last.iter()
            .enumerate()
            .map(|(i, (fold, r))| {
                format!(
                    "{}fold {fold}/{}, epoch {}: train {:.3}, selection {:.3} %²",
                    if i == 0 { "cross-validation " } else { "" },
                    self.k,
                    r.epoch,
                    r.train_loss,
                    r.validation_loss
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }

    fn done(&self, fold: usize) {
        if let Ok(mut last) = self.last.lock() {
            last.remove(&fold);
        }
    }
}

enum Failure {
    Cancelled(usize),
    /// The coordinator is stopping ([`Runner::shutdown`]).
    Stopped,
    Other(String),
}

async fn execute_inner(
    store: &Store,
    runner: &Runner,
    id: i64,
    control: Control,
) -> Result<TrainingMetrics, Failure> {
    let other = |e: &dyn std::fmt::Display| Failure::Other(e.to_string());
    let run = store
        .training_run(id)
        .await
        .map_err(|e| other(&e))?
        .ok_or_else(|| Failure::Other("run vanished".into()))?;
    let request = run.request.clone();
    store
        .set_training_status(id, TrainingStatus::Running, None, None)
        .await
        .map_err(|e| other(&e))?;
    let cases = store
        .done_cases(run.campaign_id)
        .await
        .map_err(|e| other(&e))?;
    let mut test_sets = Vec::with_capacity(request.test_campaigns.len());
    for test in &request.test_campaigns {
        test_sets.push(job::JobTestSet {
            test: test.clone(),
            cases: store
                .done_cases(test.campaign_id)
                .await
                .map_err(|e| other(&e))?,
        });
    }
    let mut monitoring = Vec::with_capacity(request.monitoring.len());
    for set in &request.monitoring {
        let damage_step = store
            .campaign(set.campaign_id)
            .await
            .map_err(|e| other(&e))?
            .and_then(|c| c.spec.settings.damage_step);
        monitoring.push(job::JobMonitoringSet {
            set: set.clone(),
            cases: store
                .done_cases(set.campaign_id)
                .await
                .map_err(|e| other(&e))?,
            damage_step,
        });
    }
    let commissioning = match request.commissioning {
        Some(c) => store
            .done_cases(c.campaign_id)
            .await
            .map_err(|e| other(&e))?,
        None => Vec::new(),
    };
    let model = store
        .campaign(run.campaign_id)
        .await
        .map_err(|e| other(&e))?
        .and_then(|c| c.spec.model);
    let job = Job {
        id,
        request,
        cases,
        test_sets,
        out: store.data_dir().join(&run.dir),
        model,
        monitoring,
        commissioning,
    };
    tracing::info!(
        run = id,
        cases = job.cases.len(),
        process = runner.process.is_some(),
        "training run started"
    );
    let outcome = match &runner.process {
        Some(exe) => process::run(exe, &job, &control, store).await,
        None => {
            let handle = tokio::runtime::Handle::current();
            let store = store.clone();
            tokio::task::spawn_blocking(move || {
                job::run(&job, &control, &|event| {
                    handle.block_on(record(&store, id, &control, event));
                })
            })
            .await
            .unwrap_or_else(|e| Outcome::Failed(format!("training thread: {e}")))
        }
    };
    match outcome {
        Outcome::Done(metrics) => Ok(*metrics),
        Outcome::Cancelled(epoch) => Err(Failure::Cancelled(epoch)),
        Outcome::Stopped => Err(Failure::Stopped),
        Outcome::Failed(e) => Err(Failure::Other(e)),
    }
}

/// Writes a run's `event` to the database — nothing once the coordinator is stopping
/// (the database is closing; the run resumes from its checkpoint at the next start).
async fn record(store: &Store, id: i64, control: &Control, event: Event) {
    if control.is_stopping() {
        return;
    }
    let (what, result) = match event {
        Event::Phase(phase) => ("phase", store.training_phase(id, &phase).await),
        Event::Epoch { epoch, records } => (
            "progress",
            store.training_progress(id, epoch, &records).await,
        ),
        Event::Metrics(metrics) => ("metrics", store.training_metrics(id, &metrics).await),
    };
    if let Err(e) = result {
        tracing::warn!(run = id, error = %e, "{what} not recorded");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phase_names_every_fold_training_at_once() {
        let active = ActiveFolds::new(5);
        let r = |epoch, validation_loss| EpochRecord {
            epoch,
            train_loss: 0.5,
            validation_loss,
            seconds: 1.0,
            learning_rate: 1e-3,
        };
        assert_eq!(
            active.epoch(2, &r(3, 0.25)),
            "cross-validation fold 2/5, epoch 3: train 0.500, selection 0.250 %²"
        );
        assert_eq!(
            active.epoch(1, &r(80, 0.125)),
            "cross-validation fold 1/5, epoch 80: train 0.500, selection 0.125 %²; \
             fold 2/5, epoch 3: train 0.500, selection 0.250 %²"
        );
        active.done(1);
        assert!(
            active
                .epoch(3, &r(1, 9.0))
                .starts_with("cross-validation fold 2/5, epoch 3")
        );
    }
}
