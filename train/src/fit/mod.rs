//! Training and prediction: the hyper-parameters and epoch records (the training
//! contract's, `proto::training`, re-exported here), the learning-rate schedule
//! ([`schedule`]), checkpoints and resume ([`checkpoint`]), the loop itself
//! ([`train_loop`]) and the predictions of a trained network ([`predict`]).

use std::path::Path;

use crate::artifacts::ArtifactError;
use crate::data::Dataset;

mod checkpoint;
mod predict;
mod schedule;
mod train_loop;

pub use crate::trained::Trained;
pub use checkpoint::{checkpoint_history, remove_checkpoint};
pub use predict::{predict, predict_cases, score, score_reporting};
pub use proto::training::{
    CPU_LEARNING_RATE, DEFAULT_PLATEAU_FACTOR, EpochRecord, MAX_BATCH_SIZE, MAX_EPOCHS,
    PAPER_BATCH_SIZE, PAPER_EPOCHS, PAPER_LEARNING_RATE, PYTORCH_ADAM_EPSILON, TrainConfig,
};
pub use schedule::{Schedule, ScheduleStep};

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

/// Where a training keeps its checkpoints: the weights of every epoch and of the best
/// one, the Adam state and the schedule, so that it can resume.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Checkpoints<'a> {
    /// Nowhere: nothing is written.
    None,
    /// In this folder, from a fresh network.
    Fresh(&'a Path),
    /// In this folder, continuing from its last completed epoch when it has one
    /// (weights, Adam moments, learning-rate schedule, best model and history restored;
    /// the per-epoch shuffles are seeded by epoch), so an interrupted run ends exactly
    /// as an uninterrupted one; afresh when the folder has none.
    Resume(&'a Path),
}

/// Trains on `train`, validating on `validation`, keeping the best-on-validation model
/// and writing `checkpoints`. `on_epoch` sees each epoch as it ends and returns whether
/// to go on (false: stop with [`FitError::Cancelled`]).
///
/// # Errors
/// Empty splits, invalid hyper-parameters, divergence, a checkpoint that cannot be
/// written, or one written with other hyper-parameters.
pub fn fit(
    data: &Dataset,
    train: &[usize],
    validation: &[usize],
    config: &TrainConfig,
    checkpoints: Checkpoints<'_>,
    on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<Trained, FitError> {
    let engine = train_loop::Engine::of_backend()?;
    train_loop::fit_from(
        data,
        train,
        validation,
        config,
        checkpoints,
        engine,
        on_epoch,
    )
}

#[cfg(test)]
mod tests;
