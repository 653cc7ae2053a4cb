//! The hyper-parameters of a training run and the record of one epoch: the paper's
//! recipe as the default, the CPU-practical schedule, and the bounds a request is
//! checked against.

use serde::{Deserialize, Serialize};

use super::FitError;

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
