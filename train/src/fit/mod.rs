//! The training loop: Adam on the mean squared error of the reductions [%], seeded
//! shuffling, validation after every epoch, best-on-validation model kept, a
//! checkpoint per epoch.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::artifacts::{ArtifactError, save_weights};
use crate::data::{Dataset, Normalisation, shuffled};
use crate::infer::CpuCnn;
use crate::model::{CHANNELS, Cnn, OUTPUTS};

/// Paper: Adam learning rate.
pub const PAPER_LEARNING_RATE: f64 = 0.01;
/// Paper: batch size.
pub const PAPER_BATCH_SIZE: usize = 32;
/// Paper: epochs.
pub const PAPER_EPOCHS: usize = 600;
/// PyTorch's Adam ε (burn's default is 1e-5).
pub const PYTORCH_ADAM_EPSILON: f32 = 1e-8;

/// Most epochs a run may ask for (the paper trains 600).
pub const MAX_EPOCHS: usize = 100_000;
/// Largest batch a run may ask for (the paper's is 32; a batch of the paper's traces
/// takes about 2.3 MB per case in the forward pass alone).
pub const MAX_BATCH_SIZE: usize = 4_096;

/// Hyper-parameters of a training run (saved beside the weights).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Adam learning rate.
    #[schema(exclusive_minimum = 0.0)]
    pub learning_rate: f64,
    /// Cases per batch.
    #[schema(minimum = 1, maximum = 4096)]
    pub batch_size: usize,
    /// Passes over the training cases.
    #[schema(minimum = 1, maximum = 100_000)]
    pub epochs: usize,
    /// Adam ε.
    #[schema(exclusive_minimum = 0.0)]
    pub adam_epsilon: f32,
    /// Seed of initialisation and shuffling.
    pub seed: u64,
    /// Stop when the validation loss has not improved for this many epochs
    /// (0: never; the paper trains all its epochs).
    pub early_stopping_patience: usize,
    /// Multiply the learning rate by [`TrainConfig::plateau_factor`] when the
    /// validation loss has not improved for this many epochs (0: constant rate, as the
    /// paper).
    pub plateau_patience: usize,
    /// Learning-rate factor on a plateau, in (0, 1).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub plateau_factor: f64,
}

/// Starting learning rate of the CPU-practical schedule.
pub const CPU_LEARNING_RATE: f64 = 1e-3;
/// Default learning-rate factor on a validation plateau.
pub const DEFAULT_PLATEAU_FACTOR: f64 = 0.5;

impl TrainConfig {
    /// The CPU-practical schedule: the paper's network, Adam and batch, starting at
    /// learning rate 1e-3, halved after 10 epochs without improvement, training
    /// stopped after 30 (`epochs` stays the upper bound).
    ///
    /// Why not the paper's 0.01: on the full-size network (575,744 inputs to the read-out)
    /// this implementation's first epoch at 0.01 overshoots (training loss 22,692 %²) and
    /// the ReLUs die — the loss then sits at ≈ 2,830 %² ≈ E[y²], i.e. the outputs are ≈ 0
    /// (measured on the paper-scale dataset, 2026-12-13). PyTorch 2.15 does the same on
    /// the same data with the same recipe (`train/reference/pytorch_table2.py`: epoch 1
    /// training loss 34,547 %², then validation 2,828 → 2,803 %² over four epochs), so
    /// it is the recipe at this learning rate, not this implementation. 1e-3 trains the
    /// paper-scale data, the quick preset and the physics test well.
    pub fn cpu_practical() -> Self {
        Self {
            learning_rate: CPU_LEARNING_RATE,
            early_stopping_patience: 30,
            plateau_patience: 10,
            ..Self::default()
        }
    }

    /// Checks the values a request may get wrong.
    ///
    /// # Errors
    /// The first field at fault, named.
    pub fn validate(&self) -> Result<(), FitError> {
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(FitError::Invalid("learning_rate must be > 0".into()));
        }
        if !(1..=MAX_BATCH_SIZE).contains(&self.batch_size) {
            return Err(FitError::Invalid(format!(
                "batch_size must be in [1, {MAX_BATCH_SIZE}]"
            )));
        }
        if !(1..=MAX_EPOCHS).contains(&self.epochs) {
            return Err(FitError::Invalid(format!(
                "epochs must be in [1, {MAX_EPOCHS}]"
            )));
        }
        if !(self.plateau_factor > 0.0 && self.plateau_factor < 1.0) {
            return Err(FitError::Invalid("plateau_factor must be in (0, 1)".into()));
        }
        if !(self.adam_epsilon.is_finite() && self.adam_epsilon > 0.0) {
            return Err(FitError::Invalid("adam_epsilon must be > 0".into()));
        }
        Ok(())
    }
}

impl Default for TrainConfig {
    /// The paper's settings.
    fn default() -> Self {
        Self {
            learning_rate: PAPER_LEARNING_RATE,
            batch_size: PAPER_BATCH_SIZE,
            epochs: PAPER_EPOCHS,
            adam_epsilon: PYTORCH_ADAM_EPSILON,
            seed: 2024,
            early_stopping_patience: 0,
            plateau_patience: 0,
            plateau_factor: DEFAULT_PLATEAU_FACTOR,
        }
    }
}

/// One epoch of the history (the paper's Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EpochRecord {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss (MSE, %²) over the epoch's batches.
    pub train_loss: f64,
    /// Validation MSE [%²] after the epoch.
    pub validation_loss: f64,
    /// Wall time of the epoch [s].
    pub seconds: f64,
    /// Learning rate used in the epoch.
    #[serde(default)]
    pub learning_rate: f64,
}

/// A trained network with what it needs to predict.
#[derive(Debug, Clone)]
pub struct Trained {
    /// The best-on-validation network (inference mode).
    pub model: Cnn,
    /// Input standardisation (training split only).
    pub normalisation: Normalisation,
    /// Samples per channel it was trained on.
    pub samples: usize,
    /// Epoch of the kept model.
    pub best_epoch: usize,
    /// Loss per epoch.
    pub history: Vec<EpochRecord>,
    /// `model` laid out for [`crate::infer`], made at the first CPU prediction (a
    /// served model predicts many traces).
    pub(crate) cpu: std::sync::OnceLock<Option<CpuCnn>>,
}

/// Training errors.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// Bad configuration or data.
    #[error("{0}")]
    Invalid(String),
    /// A checkpoint could not be written.
    #[error(transparent)]
    Artifact(#[from] ArtifactError),
    /// Stopped by the caller after this epoch.
    #[error("cancelled after epoch {0}")]
    Cancelled(usize),
    /// The requested backend is unavailable.
    #[error(transparent)]
    Device(#[from] crate::device::DeviceError),
    /// The loss became NaN or infinite.
    #[error("training diverged at epoch {0} (non-finite loss)")]
    Diverged(usize),
}

/// What [`Schedule::after_epoch`] decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScheduleStep {
    /// The validation loss is the best so far (keep this epoch's model).
    pub improved: bool,
    /// Early stopping: no improvement for the patience.
    pub stop: bool,
}

/// Learning rate on a validation plateau and early stopping, from the validation loss
/// of each epoch (PyTorch's `ReduceLROnPlateau` with threshold 0, and patience-based
/// early stopping).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Schedule {
    /// Rate for the next epoch.
    pub learning_rate: f64,
    best: f64,
    since_best: usize,
    since_decay: usize,
    early_stopping_patience: usize,
    plateau_patience: usize,
    plateau_factor: f64,
}

impl Schedule {
    /// The schedule of `config`, starting at its learning rate.
    pub fn new(config: &TrainConfig) -> Self {
        Self {
            learning_rate: config.learning_rate,
            best: f64::INFINITY,
            since_best: 0,
            since_decay: 0,
            early_stopping_patience: config.early_stopping_patience,
            plateau_patience: config.plateau_patience,
            plateau_factor: config.plateau_factor,
        }
    }

    /// Records an epoch's validation loss; lowers the rate after a plateau.
    pub fn after_epoch(&mut self, validation_loss: f64) -> ScheduleStep {
        let improved = validation_loss < self.best;
        if improved {
            self.best = validation_loss;
            self.since_best = 0;
            self.since_decay = 0;
        } else {
            self.since_best += 1;
            self.since_decay += 1;
        }
        if self.plateau_patience > 0 && self.since_decay >= self.plateau_patience {
            self.learning_rate *= self.plateau_factor;
            self.since_decay = 0;
        }
        ScheduleStep {
            improved,
            stop: self.early_stopping_patience > 0
                && self.since_best >= self.early_stopping_patience,
        }
    }
}

/// A batch tensor `[b, 9, n]` of standardised inputs and `[b, 3]` labels.
fn batch(
    inputs: &[Vec<f32>],
    data: &Dataset,
    ids: &[usize],
    device: &Device,
) -> (Tensor<3>, Tensor<2>) {
    let n = data.samples;
    let mut x = Vec::with_capacity(ids.len() * CHANNELS * n);
    let mut y = Vec::with_capacity(ids.len() * OUTPUTS);
    for &i in ids {
        x.extend_from_slice(&inputs[i]);
        y.extend_from_slice(&data.examples[i].label);
    }
    (
        Tensor::from_data(TensorData::new(x, [ids.len(), CHANNELS, n]), device),
        Tensor::from_data(TensorData::new(y, [ids.len(), OUTPUTS]), device),
    )
}

/// Predictions [%] of `model` for cases `ids`, whose standardised records `inputs`
/// holds (indexed like `data`; inference, batched).
pub fn predict_cases(
    model: &Cnn,
    inputs: &[Vec<f32>],
    data: &Dataset,
    ids: &[usize],
    batch_size: usize,
    device: &Device,
) -> Vec<[f32; OUTPUTS]> {
    let records: Vec<&[f32]> = ids.iter().map(|&i| inputs[i].as_slice()).collect();
    predict_records(model, &records, data.samples, batch_size, device)
}

/// Scores `model` on cases `ids` of `data`, standardising just those records with
/// `normalisation`: the metrics of eqs. 11a–c and the predictions [%], in `ids` order.
pub fn score(
    model: &Cnn,
    normalisation: &Normalisation,
    data: &Dataset,
    ids: &[usize],
    device: &Device,
) -> (crate::metrics::Metrics, Vec<[f32; OUTPUTS]>) {
    let standardised: Vec<Vec<f32>> = ids
        .iter()
        .map(|&i| normalisation.apply(&data.examples[i].input, data.samples))
        .collect();
    let records: Vec<&[f32]> = standardised.iter().map(Vec::as_slice).collect();
    let predicted = predict_records(model, &records, data.samples, SCORING_BATCH, device);
    (
        crate::metrics::metrics(&data.labels(ids), &predicted),
        predicted,
    )
}

/// Records per batch where [`score`] uses burn's forward pass (a GPU); the CPU path
/// streams one record at a time.
const SCORING_BATCH: usize = 32;

/// Predictions [%] of `model` for standardised `9 × samples` records (inference,
/// batched). On the flex backend the records go through [`crate::infer`]'s kernels
/// (the same function, ≈ 5× faster than burn's forward pass on this network); on a
/// GPU through burn.
fn predict_records(
    model: &Cnn,
    records: &[&[f32]],
    samples: usize,
    batch_size: usize,
    device: &Device,
) -> Vec<[f32; OUTPUTS]> {
    if let Some(cpu) = cpu_network(model, samples, device) {
        return cpu.forward(records);
    }
    let mut out = Vec::with_capacity(records.len());
    for chunk in records.chunks(batch_size.max(1)) {
        let x: Vec<f32> = chunk.concat();
        let x = Tensor::from_data(TensorData::new(x, [chunk.len(), CHANNELS, samples]), device);
        let y = model.forward(x).into_data();
        let values: Vec<f32> = y.try_to_vec::<f32>().unwrap_or_default();
        out.extend(values.chunks_exact(OUTPUTS).map(|r| [r[0], r[1], r[2]]));
    }
    out
}

/// Trains on `train`, validating on `validation`, from a fresh network. With
/// `checkpoint_dir`, the weights of every epoch and of the best epoch are written
/// there. `on_epoch` sees each epoch as it ends and returns whether to go on (false:
/// stop with [`FitError::Cancelled`]).
///
/// # Errors
/// Empty splits, a zero batch size, divergence, or a checkpoint that cannot be written.
pub fn fit(
    data: &Dataset,
    train: &[usize],
    validation: &[usize],
    config: &TrainConfig,
    checkpoint_dir: Option<&Path>,
    on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<Trained, FitError> {
    fit_from(
        data,
        train,
        validation,
        config,
        checkpoint_dir,
        false,
        on_epoch,
    )
}

/// What is saved after every epoch in `DIR/last/` besides the weights and the Adam
/// state, to resume an interrupted run exactly where it stopped.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ResumeState {
    /// Epochs finished.
    epoch: usize,
    /// The hyper-parameters (a resume with others is refused).
    config: TrainConfig,
    /// Learning-rate schedule and early stopping.
    schedule: Schedule,
    /// Epoch of the best model (in `DIR/best/`).
    best_epoch: usize,
    /// Its validation loss.
    best_loss: f64,
    /// The history so far.
    history: Vec<EpochRecord>,
}

/// File of the resume state in a checkpoint folder.
const RESUME_FILE: &str = "resume.json";
/// File of the Adam state (burnpack) in a checkpoint folder.
const OPTIMIZER_FILE: &str = "optimizer.bpk";

/// Like [`fit`] with a checkpoint folder, but continues from its last completed epoch
/// (weights, Adam moments, learning-rate schedule, best model and history restored;
/// the per-epoch shuffles are seeded by epoch) when one is there — so an interrupted
/// run ends exactly as an uninterrupted one. Starts afresh when the folder has none.
///
/// # Errors
/// As [`fit`]; a checkpoint written with other hyper-parameters is refused.
pub fn resume(
    data: &Dataset,
    train: &[usize],
    validation: &[usize],
    config: &TrainConfig,
    checkpoint_dir: &Path,
    on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<Trained, FitError> {
    fit_from(
        data,
        train,
        validation,
        config,
        Some(checkpoint_dir),
        true,
        on_epoch,
    )
}

/// The history of the epochs a checkpoint folder can resume from (empty: none).
pub fn checkpoint_history(checkpoint_dir: &Path) -> Vec<EpochRecord> {
    crate::artifacts::read_json::<ResumeState>(&last_dir(checkpoint_dir).join(RESUME_FILE))
        .map_or_else(|_| Vec::new(), |s| s.history)
}

/// Removes the resume state of a finished run from `checkpoint_dir` (its best model
/// stays): for a caller that keeps the run's result elsewhere, to save the disk.
pub fn remove_checkpoint(checkpoint_dir: &Path) {
    for d in ["last", "last.old", "last.next"] {
        let _ = std::fs::remove_dir_all(checkpoint_dir.join(d));
    }
}

/// The folder of the last complete checkpoint: `last/`, or `last.old/` when a crash
/// came between the two renames of [`save_checkpoint`].
fn last_dir(dir: &Path) -> std::path::PathBuf {
    let last = dir.join("last");
    let old = dir.join("last.old");
    if !last.join(RESUME_FILE).exists() && old.join(RESUME_FILE).exists() {
        old
    } else {
        last
    }
}

/// Writes the epoch's checkpoint (weights with parameter ids, Adam state, resume
/// state) into `last.next/`, then swaps it in for `last/`: a crash leaves either the
/// previous checkpoint or this one whole, never a mix.
fn save_checkpoint(
    dir: &Path,
    model: &Cnn,
    optim: &burn::optim::ModuleOptimizer,
    state: &ResumeState,
) -> Result<(), FitError> {
    let io = |path: std::path::PathBuf| {
        move |source| FitError::Artifact(ArtifactError::Io { path, source })
    };
    let next = dir.join("last.next");
    let last = dir.join("last");
    let old = dir.join("last.old");
    let _ = std::fs::remove_dir_all(&next);
    save_weights(model, &next)?;
    optim
        .to_record()
        .save(next.join(OPTIMIZER_FILE))
        .map_err(|e| FitError::Invalid(format!("optimizer state: {e:?}")))?;
    crate::artifacts::write_json(&next.join(RESUME_FILE), state)?;
    let _ = std::fs::remove_dir_all(&old);
    if last.exists() {
        std::fs::rename(&last, &old).map_err(io(last.clone()))?;
    }
    std::fs::rename(&next, &last).map_err(io(next.clone()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

#[allow(clippy::too_many_lines)]
fn fit_from(
    data: &Dataset,
    train: &[usize],
    validation: &[usize],
    config: &TrainConfig,
    checkpoint_dir: Option<&Path>,
    resume: bool,
    mut on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<Trained, FitError> {
    if train.is_empty() || validation.is_empty() {
        return Err(FitError::Invalid(
            "training needs cases in both splits".into(),
        ));
    }
    config.validate()?;
    let _heap = crate::alloc::TrainingHeap::enter();
    let device = crate::device::training()?;
    device.seed(config.seed);
    let inference = crate::device::inference()?;
    let normalisation = Normalisation::fit(data, train);
    let inputs: Vec<Vec<f32>> = normalisation.apply_all(data);
    let mut model = Cnn::seeded(data.samples, config.seed, &device);
    let mut optim = AdamConfig::new().with_epsilon(config.adam_epsilon).init();
    let mut history = Vec::with_capacity(config.epochs);
    let mut best: Option<(f64, usize, Cnn)> = None;
    let actual = data.labels(validation);
    let mut schedule = Schedule::new(config);
    let mut first_epoch = 1;
    let saved = checkpoint_dir.filter(|_| resume).and_then(|d| {
        crate::artifacts::read_json::<ResumeState>(&last_dir(d).join(RESUME_FILE)).ok()
    });
    if let (Some(dir), Some(state)) = (checkpoint_dir, saved) {
        if state.config != *config {
            return Err(FitError::Invalid(
                "the checkpoint was written with other hyper-parameters".into(),
            ));
        }
        let last = last_dir(dir);
        model = crate::artifacts::load_weights(&last, data.samples, &device)?;
        let record = burn::optim::OptimizerRecord::load(last.join(OPTIMIZER_FILE))
            .map_err(|e| FitError::Invalid(format!("optimizer state: {e:?}")))?;
        optim = optim.load_record(record);
        let best_model =
            crate::artifacts::load_weights(&dir.join("best"), data.samples, &inference)?;
        best = Some((state.best_loss, state.best_epoch, best_model));
        schedule = state.schedule;
        history = state.history;
        first_epoch = state.epoch + 1;
        let stopped = config.early_stopping_patience > 0
            && state.epoch >= state.best_epoch + config.early_stopping_patience;
        if stopped {
            first_epoch = config.epochs + 1;
        }
    }
    for epoch in first_epoch..=config.epochs {
        let start = Instant::now();
        let order: Vec<usize> = shuffled(train.len(), config.seed.wrapping_add(epoch as u64))
            .into_iter()
            .map(|k| train[k])
            .collect();
        let (mut loss_sum, mut count) = (0.0, 0usize);
        for ids in order.chunks(config.batch_size) {
            let (x, y) = batch(&inputs, data, ids, &device);
            let diff = model.forward(x) - y;
            let loss = (diff.clone() * diff).mean();
            let value = f64::from(loss.clone().into_scalar::<f32>());
            if !value.is_finite() {
                return Err(FitError::Diverged(epoch));
            }
            loss_sum += value * ids.len() as f64;
            count += ids.len();
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(schedule.learning_rate, model, grads);
        }
        let eval = model.valid();
        let predicted = predict_cases(
            &eval,
            &inputs,
            data,
            validation,
            config.batch_size,
            &inference,
        );
        let validation_loss = crate::metrics::metrics(&actual, &predicted).overall.mse;
        let record = EpochRecord {
            epoch,
            train_loss: loss_sum / count.max(1) as f64,
            validation_loss,
            seconds: start.elapsed().as_secs_f64(),
            learning_rate: schedule.learning_rate,
        };
        if !validation_loss.is_finite() {
            return Err(FitError::Diverged(epoch));
        }
        let step = schedule.after_epoch(validation_loss);
        if step.improved {
            if let Some(dir) = checkpoint_dir {
                save_weights(&eval, &dir.join("best"))?;
            }
            best = Some((validation_loss, epoch, eval.clone()));
        }
        history.push(record);
        if let Some(dir) = checkpoint_dir {
            let (best_loss, best_epoch) = best.as_ref().map_or((f64::NAN, 0), |b| (b.0, b.1));
            save_checkpoint(
                dir,
                &eval,
                &optim,
                &ResumeState {
                    epoch,
                    config: config.clone(),
                    schedule: schedule.clone(),
                    best_epoch,
                    best_loss,
                    history: history.clone(),
                },
            )?;
        }
        if !on_epoch(&record) {
            return Err(FitError::Cancelled(epoch));
        }
        if step.stop {
            break;
        }
    }
    let (_, best_epoch, model) = best.ok_or_else(|| FitError::Invalid("no epochs".into()))?;
    Ok(Trained {
        model,
        normalisation,
        samples: data.samples,
        best_epoch,
        history,
        cpu: std::sync::OnceLock::new(),
    })
}

/// `model` for [`crate::infer`] when `device` is flex's (none on a GPU).
fn cpu_network(model: &Cnn, samples: usize, device: &Device) -> Option<CpuCnn> {
    (*device == Device::flex())
        .then(|| CpuCnn::new(model, samples).ok())
        .flatten()
}

/// The reductions [%] a trained network predicts for one trace.
///
/// # Errors
/// A trace whose length differs from the training records.
pub fn predict(trained: &Trained, trace: &proto::Trace) -> Result<[f32; OUTPUTS], FitError> {
    if trace.len() != trained.samples || trace.channels.len() != CHANNELS {
        return Err(FitError::Invalid(format!(
            "trace is {} × {}, the model expects 9 × {}",
            trace.channels.len(),
            trace.len(),
            trained.samples
        )));
    }
    let device = crate::device::inference()?;
    let x = trained
        .normalisation
        .apply(&trace.channels.concat(), trained.samples);
    let cpu = (device == Device::flex())
        .then(|| {
            trained
                .cpu
                .get_or_init(|| CpuCnn::new(&trained.model, trained.samples).ok())
                .as_ref()
        })
        .flatten();
    if let Some(cpu) = cpu {
        return Ok(cpu.forward_one(&x));
    }
    let x = Tensor::<3>::from_data(TensorData::new(x, [1, CHANNELS, trained.samples]), &device);
    let y: Vec<f32> = trained
        .model
        .forward(x)
        .into_data()
        .try_to_vec::<f32>()
        .unwrap_or_default();
    Ok([y[0], y[1], y[2]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four random traces of 40 samples with labels far from zero.
    fn tiny() -> Dataset {
        crate::data::random_dataset(4, 40)
    }

    #[test]
    fn the_schedule_halves_the_rate_on_a_plateau_and_stops_after_its_patience() {
        let config = TrainConfig {
            learning_rate: 0.01,
            plateau_patience: 2,
            early_stopping_patience: 5,
            ..TrainConfig::default()
        };
        let mut s = Schedule::new(&config);
        let losses = [5.0, 4.0, 4.5, 4.2, 3.9, 4.0, 4.0, 4.0, 4.0, 4.0];
        let steps: Vec<ScheduleStep> = losses.iter().map(|&l| s.after_epoch(l)).collect();
        let improved: Vec<bool> = steps.iter().map(|x| x.improved).collect();
        assert_eq!(
            improved,
            [
                true, true, false, false, true, false, false, false, false, false
            ]
        );
        // Plateaus of 2 epochs after epochs 4 (→ 0.005), 7 and 9 (→ 0.00125).
        assert!(
            (s.learning_rate - 0.00125).abs() < 1e-12,
            "{}",
            s.learning_rate
        );
        // Five epochs without improvement after epoch 5: stop at epoch 10, not before.
        assert!(steps[..9].iter().all(|x| !x.stop));
        assert!(steps[9].stop);
        // The paper's constant schedule never changes the rate nor stops.
        let mut paper = Schedule::new(&TrainConfig::default());
        for _ in 0..100 {
            assert!(!paper.after_epoch(1.0).stop);
        }
        assert_eq!(paper.learning_rate, PAPER_LEARNING_RATE);
    }

    #[test]
    fn an_interrupted_run_resumed_from_its_checkpoint_ends_as_an_uninterrupted_one() {
        let data = tiny();
        let config = TrainConfig {
            learning_rate: 3e-3,
            batch_size: 2,
            epochs: 6,
            plateau_patience: 2,
            ..TrainConfig::default()
        };
        let dir = std::env::temp_dir().join(format!(
            "moorfarm-resume-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let straight = fit(
            &data,
            &[0, 1, 2],
            &[3],
            &config,
            Some(&dir.join("a")),
            |_| true,
        )
        .unwrap();
        // Stopped after epoch 3 (as a cancel or a crash would leave it), then resumed.
        let b = dir.join("b");
        let stopped = fit(&data, &[0, 1, 2], &[3], &config, Some(&b), |r| r.epoch < 3);
        assert!(matches!(stopped, Err(FitError::Cancelled(3))));
        // As if killed between the two renames of the checkpoint swap.
        std::fs::rename(b.join("last"), b.join("last.old")).unwrap();
        assert_eq!(checkpoint_history(&b).len(), 3);
        let mut seen = Vec::new();
        let resumed = resume(&data, &[0, 1, 2], &[3], &config, &b, |r| {
            seen.push(r.epoch);
            true
        })
        .unwrap();
        assert_eq!(seen, [4, 5, 6], "only the missing epochs run");
        let losses = |t: &Trained| {
            t.history
                .iter()
                .map(|r| (r.epoch, r.train_loss, r.validation_loss, r.learning_rate))
                .collect::<Vec<_>>()
        };
        // Adam's moments and the schedule were restored: the same numbers, not just close.
        assert_eq!(losses(&resumed), losses(&straight));
        assert_eq!(resumed.best_epoch, straight.best_epoch);
        let w = |t: &Trained| {
            t.model
                .tensors()
                .into_iter()
                .flat_map(|t| t.2)
                .collect::<Vec<f32>>()
        };
        assert_eq!(w(&resumed), w(&straight));
        // Other hyper-parameters cannot resume it.
        let other = TrainConfig {
            learning_rate: 1e-2,
            ..config.clone()
        };
        assert!(resume(&data, &[0, 1, 2], &[3], &other, &b, |_| true).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn early_stopping_ends_training_before_the_epoch_budget() {
        let data = tiny();
        let config = TrainConfig {
            learning_rate: 1e-12,
            batch_size: 4,
            epochs: 50,
            early_stopping_patience: 3,
            ..TrainConfig::default()
        };
        // A vanishing rate cannot improve the validation loss for long.
        let trained = fit(&data, &[0, 1, 2], &[3], &config, None, |_| true).unwrap();
        assert!(trained.history.len() < 50, "{}", trained.history.len());
        assert_eq!(trained.history.len(), trained.best_epoch + 3);
    }

    #[test]
    fn a_tiny_network_overfits_a_tiny_batch() {
        let data = tiny();
        let all = [0, 1, 2, 3];
        let config = TrainConfig {
            learning_rate: 3e-3,
            batch_size: 4,
            epochs: 300,
            ..TrainConfig::default()
        };
        let trained = fit(&data, &all, &all, &config, None, |_| true).unwrap();
        let first = trained.history[0].train_loss;
        let best = trained.history[trained.best_epoch - 1].validation_loss;
        assert!(first > 500.0, "initial loss {first}");
        assert!(best < 1e-2 * first, "loss {first} → {best}");
        // The kept model is the best epoch's, and predicts its training cases.
        let p = predict(
            &trained,
            &proto::Trace {
                dt_s: 0.05,
                channels: data.examples[2]
                    .input
                    .chunks(40)
                    .map(<[f32]>::to_vec)
                    .collect(),
            },
        )
        .unwrap();
        assert!(
            (p[0] - 20.0).abs() < 3.0 && (p[1] - 50.0).abs() < 3.0,
            "{p:?}"
        );
    }

    #[test]
    fn saved_weights_predict_the_same() {
        let data = tiny();
        let config = TrainConfig {
            epochs: 2,
            batch_size: 2,
            ..TrainConfig::default()
        };
        let dir = std::env::temp_dir().join(format!("moorfarm-train-{}", std::process::id()));
        let trained = fit(&data, &[0, 1, 2], &[3], &config, Some(&dir), |_| true).unwrap();
        crate::artifacts::save_config(
            &dir,
            &crate::artifacts::RunConfig {
                train: config,
                samples: 40,
                train_cases: 3,
                validation_cases: 1,
            },
        )
        .unwrap();
        crate::artifacts::save_trained(&dir, &trained).unwrap();
        let back = crate::artifacts::load_trained(&dir).unwrap();
        let trace = proto::Trace {
            dt_s: 0.05,
            channels: data.examples[3]
                .input
                .chunks(40)
                .map(<[f32]>::to_vec)
                .collect(),
        };
        assert_eq!(
            predict(&trained, &trace).unwrap(),
            predict(&back, &trace).unwrap()
        );
        assert!(dir.join("last/weights.bin").exists());
        // Wrong length: a clear error.
        let short = proto::Trace {
            dt_s: 0.05,
            channels: vec![vec![0.0; 30]; 9],
        };
        assert!(predict(&back, &short).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
