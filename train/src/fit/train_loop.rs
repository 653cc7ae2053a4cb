//! The training loop: Adam on the mean squared error of the reductions [%], seeded
//! shuffles per epoch, validation after every epoch, the best-on-validation model
//! kept, a checkpoint per epoch (and the resume from one).

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};

use super::{
    Checkpoints, EpochRecord, FitError, Schedule, TrainConfig, Trained, checkpoint, predict_cases,
};
use crate::artifacts::save_weights;
use crate::data::{Dataset, Normalisation, shuffled};
use crate::model::{CHANNELS, Cnn, OUTPUTS};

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
    let mut model = Cnn::seeded(data.samples, config.seed, &device);
    let mut optim = AdamConfig::new().with_epsilon(config.adam_epsilon).init();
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
        model = crate::artifacts::load_weights(&last, data.samples, &device)?;
        let record = burn::optim::OptimizerRecord::load(last.join(checkpoint::OPTIMIZER_FILE))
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
            checkpoint::save_checkpoint(
                dir,
                &eval,
                &optim,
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
