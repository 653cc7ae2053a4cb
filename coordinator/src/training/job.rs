//! What a training run does once its inputs are gathered: read the traces, fit the
//! main model, then cross-validate — reporting each step as an [`Event`] and asking a
//! [`Control`] after every epoch whether to go on.
//!
//! It touches neither the database nor the HTTP side, so the same code runs on a
//! thread of the coordinator or in a training process of its own (`process`): the
//! caller turns events into database writes.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use proto::training::{CrossValidationState, EpochRecord, TrainingMetrics};
use serde::{Deserialize, Serialize};

use super::{ActiveFolds, CV_DIR, CV_FILE, TrainingRequest};

/// Everything a training run needs: the request, the done cases (labels and trace
/// files) and the run folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    /// The training run's id (for log lines).
    pub id: i64,
    /// The request the run was created with.
    pub request: TrainingRequest,
    /// The campaign's done cases, each with its trace file.
    pub cases: Vec<proto::CaseRecord>,
    /// The named test sets: each test campaign's done cases.
    #[serde(default)]
    pub test_sets: Vec<JobTestSet>,
    /// The run folder (config, checkpoints, model, `cv/`).
    pub out: std::path::PathBuf,
    /// The campaign's floating system (absent: the built-in OC4 model): the physics
    /// identifier reads each line's motion along the line from its geometry.
    #[serde(default)]
    pub model: Option<proto::model::ModelSpec>,
    /// The monitoring sets: each monitoring campaign's done cases and damage event.
    #[serde(default)]
    pub monitoring: Vec<JobMonitoringSet>,
    /// The commissioning campaign's done cases (`request.commissioning`).
    #[serde(default)]
    pub commissioning: Vec<proto::CaseRecord>,
}

impl Job {
    /// Whether its records are platforms commissioned from `commissioning`: read as
    /// simulated, each then through its platform's instruments.
    fn platforms(&self) -> bool {
        self.request.physics.is_some() && self.request.commissioning.is_some()
    }

    /// The traces of `cases` as the run reads them: through the request's
    /// instruments, or as simulated where the run's platforms read them later.
    fn dataset(&self, cases: &[proto::CaseRecord]) -> Result<train::data::Dataset, String> {
        let sensor = if self.platforms() {
            None
        } else {
            self.request.sensor.as_ref()
        };
        dataset(sensor, self.request.sensor_seed, cases)
    }
}

/// One monitoring set of a job.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobMonitoringSet {
    /// Its name and campaign.
    pub set: proto::training::TestCampaign,
    /// The campaign's done cases, each with its trace file.
    pub cases: Vec<proto::CaseRecord>,
    /// The campaign's damage event.
    pub damage_step: Option<proto::settings::DamageStep>,
}

/// One named test set of a job.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobTestSet {
    /// Its name and campaign.
    pub test: proto::training::TestCampaign,
    /// The campaign's done cases, each with its trace file.
    pub cases: Vec<proto::CaseRecord>,
}

/// Reads the traces of `cases` through `sensor` (never stored): the same errors for
/// a record in every run with the sensor seed.
fn dataset(
    sensor: Option<&proto::sensor::SensorModel>,
    sensor_seed: u64,
    cases: &[proto::CaseRecord],
) -> Result<train::data::Dataset, String> {
    let mut traces = Vec::with_capacity(cases.len());
    for c in cases {
        let trace = proto::trace_file::read(std::path::Path::new(&c.trace))
            .map_err(|e| format!("{}: {e}", c.trace))?;
        traces.push(proto::sensor::measured(
            sensor,
            sensor_seed,
            trace,
            c.kind,
            c.index,
        ));
    }
    let labels: Vec<[f64; 3]> = cases.iter().map(|c| c.reductions).collect();
    train::data::Dataset::from_traces(&traces, &labels).map_err(|e| e.to_string())
}

/// The scores of a model on cases `ids` of a dataset, and its predictions of them.
type Scored = (
    proto::training::Metrics,
    Vec<proto::training::CasePrediction>,
);

/// Scores a trained model on cases `ids` of a dataset (the cases described in order).
type Evaluate<'a> =
    dyn Fn(&train::data::Dataset, &[proto::CaseRecord], &[usize]) -> Result<Scored, String> + 'a;

/// The run folder's file of a named test set's predictions, per case (truth,
/// prediction and, for a physics identifier, interval and verdict).
pub fn test_set_predictions_file(campaign_id: i64) -> String {
    format!("predictions-campaign-{campaign_id}.json")
}

/// Scores a model (`evaluate`) on every case of one named test set, and writes its
/// predictions into the run folder ([`test_set_predictions_file`]).
fn score_test_set(
    evaluate: &Evaluate<'_>,
    job: &Job,
    set: &JobTestSet,
) -> Result<proto::training::TestSetScores, String> {
    let data = job
        .dataset(&set.cases)
        .map_err(|e| format!("test set {}: {e}", set.test.name))?;
    let ids: Vec<usize> = (0..set.cases.len()).collect();
    let (metrics, predictions) = evaluate(&data, &set.cases, &ids)
        .map_err(|e| format!("test set {}: {e}", set.test.name))?;
    train::artifacts::write_json(
        &job.out
            .join(test_set_predictions_file(set.test.campaign_id)),
        &predictions,
    )
    .map_err(|e| format!("test set {}: {e}", set.test.name))?;
    let seas: Option<Vec<_>> = set
        .cases
        .iter()
        .zip(&predictions)
        .map(|(c, p)| {
            c.sea_state
                .map(|s| (s.hs_m, s.tp_s, p.actual_percent, p.predicted_percent))
        })
        .collect();
    Ok(proto::training::TestSetScores {
        name: set.test.name.clone(),
        campaign_id: set.test.campaign_id,
        cases: set.cases.len(),
        metrics,
        by_sea: seas.map_or_else(Vec::new, |s| train::metrics::by_sea_state(&s)),
    })
}

/// Scores the main fit on the request's named test sets, and writes them into the
/// run folder's metrics too.
fn score_test_sets(
    job: &Job,
    metrics: &mut proto::training::RunMetrics,
    evaluate: &Evaluate<'_>,
    emit: &(dyn Fn(Event) + Sync),
) -> Result<(), Outcome> {
    for set in &job.test_sets {
        emit(Event::Phase(format!("testing on {}", set.test.name)));
        metrics
            .test_sets
            .push(score_test_set(evaluate, job, set).map_err(Outcome::Failed)?);
    }
    if !job.test_sets.is_empty() {
        train::artifacts::write_json(&job.out.join("metrics.json"), metrics)
            .map_err(|e| Outcome::Failed(e.to_string()))?;
    }
    Ok(())
}

/// The grid cases held out of the fit: `validation_fraction` of them, at least one,
/// and at least one left to train on.
fn held_out(job: &Job) -> usize {
    let grid = job
        .cases
        .iter()
        .filter(|c| c.kind == proto::CaseKind::Grid)
        .count();
    ((grid as f64 * job.request.validation_fraction).round() as usize)
        .clamp(1, grid.saturating_sub(1).max(1))
}

/// A physics-identifier run: features, Gaussian processes, calibration on held-out
/// damage states, the LHS test, the named test sets and the monitoring sets. It has
/// no epochs: a cancel or a stopping coordinator ends it between those stages (the fit
/// itself takes a minute at field scale), and a restarted run fits again, to the same
/// result — every step is seeded.
fn run_physics(
    job: &Job,
    config: &proto::identification::PhysicsConfig,
    data: &train::data::Dataset,
    control: &Control,
    emit: &(dyn Fn(Event) + Sync),
) -> Result<TrainingMetrics, Outcome> {
    let go_on = || {
        if control.go_on() {
            Ok(())
        } else {
            Err(control.ended(0))
        }
    };
    use sim::model::ModelFile as _;
    let failed = |e: &dyn std::fmt::Display| Outcome::Failed(e.to_string());
    let spec = job
        .model
        .clone()
        .unwrap_or_else(proto::model::ModelSpec::oc4);
    let lines = train::physics::LineGeometry::of_model(&spec)
        .ok_or_else(|| failed(&"a line's anchor lies vertically below its fairlead"))?;
    go_on()?;
    emit(Event::Phase(
        "physics identifier: features, Gaussian processes, calibration".into(),
    ));
    let calibration = match config.calibrate_on {
        // Half the LHS cases calibrate, half test (whole damage states).
        proto::identification::CalibrationSet::Lhs => {
            let lhs = job
                .cases
                .iter()
                .filter(|c| c.kind == proto::CaseKind::Lhs)
                .count();
            if lhs < 2 {
                return Err(failed(&format!(
                    "physics.calibrate_on = lhs needs at least 2 LHS cases (the campaign has {lhs}); use grid"
                )));
            }
            lhs / 2
        }
        proto::identification::CalibrationSet::Grid => held_out(job),
    };
    let commissioning = match &job.request.commissioning {
        Some(_) => Some(train::physics::commissioning::Commissioning {
            traces: job
                .commissioning
                .iter()
                .map(|c| {
                    proto::trace_file::read(std::path::Path::new(&c.trace))
                        .map_err(|e| failed(&format!("commissioning {}: {e}", c.trace)))
                })
                .collect::<Result<_, _>>()?,
        }),
        None => None,
    };
    let platforms = commissioning
        .as_ref()
        .zip(job.request.commissioning)
        .map(|(c, r)| train::physics::run::Platforms {
            commissioning: c,
            sensor: job.request.sensor.as_ref(),
            sensor_seed: job.request.sensor_seed,
            records_per_platform: r.records_per_platform,
        });
    let inputs = train::physics::run::RunInputs {
        data,
        cases: &job.cases,
        config,
        lines: &lines,
        calibration,
        seed: job.request.config.seed,
        platforms,
    };
    let (identifier, mut metrics, _) =
        train::physics::run::run(&inputs, &job.out).map_err(|e| failed(&e))?;
    go_on()?;
    let tested = platforms
        .as_ref()
        .map(|p| (p, train::physics::commissioning::Pool::Test));
    let evaluate = |d: &train::data::Dataset, c: &[proto::CaseRecord], ids: &[usize]| {
        train::physics::run::evaluate(&identifier, d, c, ids, tested).map_err(|e| e.to_string())
    };
    score_test_sets(job, &mut metrics, &evaluate, emit)?;
    go_on()?;
    if !job.monitoring.is_empty() {
        let records =
            monitor_sets(job, &identifier, platforms.as_ref(), emit).map_err(Outcome::Failed)?;
        train::artifacts::write_json(&job.out.join(super::MONITORING_FILE), &records)
            .map_err(|e| failed(&e))?;
    }
    emit(Event::Phase("done".into()));
    Ok(TrainingMetrics {
        run: metrics,
        cross_validation: None,
    })
}

/// Windows per record length the monitoring steps by (a window every third of the
/// identifier's record length).
const MONITORING_STEPS_PER_WINDOW: f64 = 3.0;

/// Follows every case of the job's monitoring sets window by window: windows as long
/// as the identifier's training records, a third of one apart, through the request's
/// instruments.
fn monitor_sets(
    job: &Job,
    identifier: &train::physics::Identifier,
    platforms: Option<&train::physics::run::Platforms<'_>>,
    emit: &(dyn Fn(Event) + Sync),
) -> Result<Vec<proto::identification::MonitoredRecord>, String> {
    let window = train::physics::monitor::default_window_s(identifier);
    let step = window / MONITORING_STEPS_PER_WINDOW;
    let mut records = Vec::new();
    for set in &job.monitoring {
        emit(Event::Phase(format!("monitoring {}", set.set.name)));
        for c in &set.cases {
            let trace = proto::trace_file::read(std::path::Path::new(&c.trace))
                .map_err(|e| format!("{}: {e}", c.trace))?;
            let (trace, baseline) = match platforms {
                // The monitored platform is commissioned like a tested one.
                Some(p) => {
                    let file = identifier.file();
                    let (trace, baseline) = p
                        .commission(
                            &trace,
                            (c.kind, c.index),
                            train::physics::commissioning::Pool::Test,
                            (&file.config.features, &file.lines),
                        )
                        .map_err(|e| format!("monitoring {}, case {}: {e}", set.set.name, c.id))?;
                    (trace, Some(baseline))
                }
                None => (
                    proto::sensor::measured(
                        job.request.sensor.as_ref(),
                        job.request.sensor_seed,
                        trace,
                        c.kind,
                        c.index,
                    ),
                    None,
                ),
            };
            let channels: Vec<&[f32]> = trace.channels.iter().map(Vec::as_slice).collect();
            let windows = train::physics::monitor::monitor(
                identifier,
                &channels,
                baseline.as_ref(),
                trace.dt_s,
                window,
                step,
            )
            .map_err(|e| format!("monitoring {}, case {}: {e}", set.set.name, c.id))?;
            records.push(proto::identification::MonitoredRecord {
                name: set.set.name.clone(),
                campaign_id: set.set.campaign_id,
                case_id: c.id,
                reductions: proto::Reductions::from_fractions(c.reductions)
                    .map_err(|e| e.to_string())?,
                damage_step: set.damage_step,
                monitoring: train::physics::monitor::report(windows, window, step),
            });
        }
    }
    Ok(records)
}

/// Progress of a run, in the order it happens.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Event {
    /// What the run is doing now (`training`, `cross-validation fold 2/5, epoch 3: …`).
    Phase(String),
    /// A main-fit epoch ended.
    Epoch {
        /// The epoch that ended (1-based).
        epoch: usize,
        /// The epochs not reported before: this one, and with a resumed run's first
        /// report the epochs of its checkpoint.
        records: Vec<EpochRecord>,
    },
    /// The metrics so far: the main fit's, with the cross-validation's finished folds.
    Metrics(Box<TrainingMetrics>),
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Finished: the metrics to record.
    Done(Box<TrainingMetrics>),
    /// Cancelled after this epoch.
    Cancelled(usize),
    /// The coordinator is stopping: nothing to record, the run resumes at its next
    /// start from the last epoch checkpoint.
    Stopped,
    /// Failed, with the reason.
    Failed(String),
}

/// Asked after every epoch: cancel the run, or stop it because the coordinator stops.
#[derive(Debug, Default, Clone)]
pub struct Control {
    /// Set by `POST …/cancel`.
    pub cancel: Arc<AtomicBool>,
    /// Set when the coordinator stops (shared by all its runs).
    pub stopping: Arc<AtomicBool>,
}

impl Control {
    /// Whether the coordinator is stopping.
    pub fn is_stopping(&self) -> bool {
        self.stopping.load(Ordering::SeqCst)
    }

    fn go_on(&self) -> bool {
        !self.cancel.load(Ordering::SeqCst) && !self.is_stopping()
    }

    fn ended(&self, epoch: usize) -> Outcome {
        if self.is_stopping() {
            Outcome::Stopped
        } else {
            Outcome::Cancelled(epoch)
        }
    }
}

/// Runs `job` to its end, calling `emit` for every event (from the fold threads too).
pub fn run(job: &Job, control: &Control, emit: &(dyn Fn(Event) + Sync)) -> Outcome {
    match run_inner(job, control, emit) {
        Ok(metrics) => Outcome::Done(Box::new(metrics)),
        Err(outcome) => outcome,
    }
}

fn run_inner(
    job: &Job,
    control: &Control,
    emit: &(dyn Fn(Event) + Sync),
) -> Result<TrainingMetrics, Outcome> {
    let failed = |e: &dyn std::fmt::Display| Outcome::Failed(e.to_string());
    let (request, cases, out) = (&job.request, &job.cases, &job.out);
    let data = job.dataset(cases).map_err(|e| failed(&e))?;
    if let Some(physics) = &request.physics {
        return run_physics(job, physics, &data, control, emit);
    }
    let validation = held_out(job);
    emit(Event::Phase("training".into()));
    // A resumed run starts from the epochs its checkpoint holds (the database may lag
    // behind: epochs can finish while a stopping coordinator no longer records).
    let mut pending: Vec<EpochRecord> = train::fit::checkpoint_history(out);
    let result = train::run::run(&data, cases, &request.config, validation, out, |r| {
        pending.push(*r);
        emit(Event::Epoch {
            epoch: r.epoch,
            records: std::mem::take(&mut pending),
        });
        control.go_on()
    });
    let metrics = match result {
        Ok((trained, mut metrics, _)) => {
            let evaluate = |d: &train::data::Dataset, c: &[proto::CaseRecord], ids: &[usize]| {
                train::run::evaluate(&trained, d, c, ids).map_err(|e| e.to_string())
            };
            score_test_sets(job, &mut metrics, &evaluate, emit)?;
            metrics
        }
        Err(train::fit::FitError::Cancelled(epoch)) => return Err(control.ended(epoch)),
        Err(e) => return Err(failed(&e)),
    };
    let mut scores = TrainingMetrics {
        run: metrics,
        cross_validation: None,
    };
    let k = request.cross_validation_folds;
    if k >= 2 {
        // The main fit's scores are visible (API, dashboard) while the folds train,
        // and each fold's as it finishes: a paper-scale CV takes hours.
        let mut partial = TrainingMetrics {
            cross_validation: Some(CrossValidationState::planned(k)),
            ..scores.clone()
        };
        emit(Event::Metrics(Box::new(partial.clone())));
        // Until its first epoch ends (a minute at paper scale), a resumed CV would
        // still read "training".
        emit(Event::Phase(format!("cross-validation ({k} folds)")));
        let grid_ids: Vec<usize> = (0..cases.len())
            .filter(|&i| cases[i].kind == proto::CaseKind::Grid)
            .collect();
        let active = ActiveFolds::new(k);
        let cv = train::cv::cross_validate(
            &data,
            &grid_ids,
            k,
            &request.fold_config(),
            Some(&out.join(CV_DIR)),
            train::cv::concurrency(request.concurrent_folds, k),
            |fold, r| {
                emit(Event::Phase(active.epoch(fold, r)));
                control.go_on()
            },
            |f| {
                active.done(f.fold);
                tracing::info!(
                    run = job.id,
                    fold = f.fold,
                    r2 = f.metrics.overall.r2,
                    "fold done"
                );
                if let Some(cv) = partial.cross_validation.as_mut() {
                    cv.add_fold(f.clone());
                }
                emit(Event::Metrics(Box::new(partial.clone())));
            },
        )
        .map_err(|e| match e {
            train::fit::FitError::Cancelled(epoch) => control.ended(epoch),
            e => Outcome::Failed(format!("cross-validation: {e}")),
        })?;
        train::artifacts::write_json(&out.join(CV_FILE), &cv).map_err(|e| failed(&e))?;
        scores.cross_validation = Some(CrossValidationState::finished(cv));
    }
    emit(Event::Phase("done".into()));
    Ok(scores)
}
