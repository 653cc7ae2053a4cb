//! The learning-rate schedule and early stopping, driven by each epoch's validation
//! loss.

use serde::{Deserialize, Serialize};

use super::TrainConfig;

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
