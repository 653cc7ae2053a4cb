//! The training loop: Adam on the mean squared error of the reductions [%], seeded
//! shuffles per epoch, validation after every epoch, the best-on-validation model
//! kept, a checkpoint per epoch (and the resume from one).
//!
//! The step itself is [`Stepper`]: on the CPU this crate's own back-propagation and
//! Adam ([`crate::native`], ≈ 4× faster than burn's autodiff on flex), on a GPU
//! backend burn's autodiff and Adam. Both start from the same seeded weights and take
//! the same steps up to f32 rounding (the native tests hold them to it).

use std::time::Instant;

use std::path::Path;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};

use super::{
    Checkpoints, EpochRecord, FitError, Schedule, TrainConfig, Trained, checkpoint, predict_cases,
};
use crate::artifacts::save_weights;
use crate::data::{Dataset, Normalisation, shuffled};
use crate::model::{CHANNELS, Cnn, OUTPUTS};
use crate::native::{Adam, Backprop, Params};

/// Which implementation takes the steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Engine {
    /// [`crate::native`]: the CPU's.
    Native,
    /// burn's autodiff and Adam: the GPU backends' (and, in tests, flex's).
    Burn,
}

impl Engine {
    /// The engine of the process's backend.
    pub(super) fn of_backend() -> Result<Self, FitError> {
        Ok(
            if crate::device::backend()? == crate::device::Backend::Flex {
                Self::Native
            } else {
                Self::Burn
            },
        )
    }
}

/// One training step's machinery and state.
enum Stepper {
    /// burn's autodiff and Adam (the GPU backends). The model is taken out for the
    /// optimizer's step, which consumes it (so burn can update the parameters in
    /// place), and put back; it is `None` only within [`Stepper::step`].
    Burn {
        model: Option<Cnn>,
        optim: ModuleOptimizer,
    },
    /// This crate's back-propagation and Adam (the CPU).
    Native {
        params: Params,
        adam: Adam,
        backprop: Backprop,
        gradient: Params,
    },
}

impl Stepper {
    /// A fresh one from `model` (the seeded initial weights).
    fn new(model: Cnn, samples: usize, epsilon: f32, native: bool) -> Result<Self, FitError> {
        if native {
            let params = Params::from_model(&model, samples).map_err(FitError::Invalid)?;
            Ok(Self::Native {
                adam: Adam::new(epsilon, &params),
                backprop: Backprop::new(samples),
                gradient: Params::zeros(samples),
                params,
            })
        } else {
            Ok(Self::Burn {
                model: Some(model),
                optim: AdamConfig::new().with_epsilon(epsilon).init(),
            })
        }
    }

    /// The state of the checkpoint in `last` (weights and the optimizer's moments).
    fn resume(
        last: &Path,
        samples: usize,
        epsilon: f32,
        native: bool,
        device: &Device,
    ) -> Result<Self, FitError> {
        let model = crate::artifacts::load_weights(last, samples, device)?;
        if !native && Adam::saved_in(last) {
            return Err(FitError::Invalid(format!(
                "the checkpoint in {} was written by a training on the CPU (this crate's \
                 engine); its optimizer state resumes only there (set {}=flex)",
                last.display(),
                crate::device::DEVICE_ENV
            )));
        }
        let mut stepper = Self::new(model, samples, epsilon, native)?;
        match &mut stepper {
            Self::Native { params, adam, .. } => *adam = Adam::load(last, epsilon, params)?,
            Self::Burn { optim, .. } => {
                let record =
                    burn::optim::OptimizerRecord::load(last.join(checkpoint::OPTIMIZER_FILE))
                        .map_err(|e| FitError::Invalid(format!("optimizer state: {e:?}")))?;
                *optim = std::mem::replace(optim, AdamConfig::new().init()).load_record(record);
            }
        }
        Ok(stepper)
    }

    /// One step on the batch `ids`; the batch's mean squared error.
    fn step(
        &mut self,
        inputs: &[Vec<f32>],
        data: &Dataset,
        ids: &[usize],
        learning_rate: f64,
        device: &Device,
    ) -> f64 {
        match self {
            Self::Burn { model, optim } => {
                let Some(net) = model.take() else {
                    return f64::NAN;
                };
                let (x, y) = batch(inputs, data, ids, device);
                let diff = net.forward(x) - y;
                let loss = (diff.clone() * diff).mean();
                let value = f64::from(loss.clone().into_scalar::<f32>());
                *model = Some(if value.is_finite() {
                    let grads = GradientsParams::from_grads(loss.backward(), &net);
                    optim.step(learning_rate, net, grads)
                } else {
                    net
                });
                value
            }
            Self::Native {
                params,
                adam,
                backprop,
                gradient,
            } => {
                let records: Vec<&[f32]> = ids.iter().map(|&i| inputs[i].as_slice()).collect();
                let labels: Vec<[f32; OUTPUTS]> =
                    ids.iter().map(|&i| data.examples[i].label).collect();
                let value =
                    f64::from(backprop.loss_and_gradient(params, &records, &labels, gradient));
                if value.is_finite() {
                    adam.step(learning_rate, params, gradient);
                }
                value
            }
        }
    }

    /// The network as it stands, for validation and saving, on `device`.
    fn model(&self, device: &Device) -> Result<Cnn, FitError> {
        match self {
            Self::Burn { model, .. } => model
                .as_ref()
                .map(Module::valid)
                .ok_or_else(|| FitError::Invalid("the network was lost in a step".into())),
            Self::Native { params, .. } => params.to_model(device).map_err(FitError::Invalid),
        }
    }

    /// Writes the optimizer's state into the checkpoint folder `dir`.
    fn save_optimizer(&self, dir: &Path) -> Result<(), FitError> {
        match self {
            Self::Burn { optim, .. } => optim
                .to_record()
                .save(dir.join(checkpoint::OPTIMIZER_FILE))
                .map_err(|e| FitError::Invalid(format!("optimizer state: {e:?}"))),
            Self::Native { adam, .. } => Ok(adam.save(dir)?),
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

#[allow(clippy::too_many_lines)]
pub(super) fn fit_from(
    data: &Dataset,
    train: &[usize],
    validation: &[usize],
    config: &TrainConfig,
    checkpoints: Checkpoints<'_>,
    engine: Engine,
    mut on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<Trained, FitError> {
    let (checkpoint_dir, resume) = match checkpoints {
        Checkpoints::None => (None, false),
        Checkpoints::Fresh(d) => (Some(d), false),
        Checkpoints::Resume(d) => (Some(d), true),
    };
    if train.is_empty() || validation.is_empty() {
        return Err(FitError::Invalid(
            "training needs cases in both splits".into(),
        ));
    }
    config
        .validate()
        .map_err(|e| FitError::Invalid(e.to_string()))?;
    let _heap = crate::alloc::TrainingHeap::enter();
    let device = crate::device::training()?;
    device.seed(config.seed);
    let inference = crate::device::inference()?;
    let normalisation = Normalisation::fit(data, train);
    let inputs: Vec<Vec<f32>> = normalisation.apply_all(data);
    // A checkpoint holding burn's Adam state (written by a GPU training, or on the CPU
    // before it had its own engine) resumes with burn's engine, which runs on the CPU
    // too: an interrupted run is never lost to the engine change.
    let burn_checkpoint = checkpoint_dir.filter(|_| resume).is_some_and(|dir| {
        let last = checkpoint::last_dir(dir);
        checkpoint::saved_state(dir).is_some()
            && !Adam::saved_in(&last)
            && last.join(checkpoint::OPTIMIZER_FILE).exists()
    });
    let engine = if burn_checkpoint {
        Engine::Burn
    } else {
        engine
    };
    let native = engine == Engine::Native;
    let epsilon = config.adam_epsilon;
    let mut stepper = Stepper::new(
        Cnn::seeded(data.samples, config.seed, &device),
        data.samples,
        epsilon,
        native,
    )?;
    let mut history = Vec::with_capacity(config.epochs);
    let mut best: Option<(f64, usize, Cnn)> = None;
    let actual = data.labels(validation);
    let mut schedule = Schedule::new(config);
    let mut first_epoch = 1;
    let saved = checkpoint_dir
        .filter(|_| resume)
        .and_then(checkpoint::saved_state);
    if let (Some(dir), Some(state)) = (checkpoint_dir, saved) {
        if state.config != *config {
            return Err(FitError::Invalid(
                "the checkpoint was written with other hyper-parameters".into(),
            ));
        }
        let last = checkpoint::last_dir(dir);
        stepper = Stepper::resume(&last, data.samples, epsilon, native, &device)?;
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
            let value = stepper.step(&inputs, data, ids, schedule.learning_rate, &device);
            if !value.is_finite() {
                return Err(FitError::Diverged(epoch));
            }
            loss_sum += value * ids.len() as f64;
            count += ids.len();
        }
        let eval = stepper.model(&inference)?;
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
            checkpoint::save_checkpoint(
                dir,
                &eval,
                |next| stepper.save_optimizer(next),
                &checkpoint::ResumeState {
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
