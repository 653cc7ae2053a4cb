//! A trained network with what it needs to predict: the weights, the input
//! standardisation of its training split, its record length and its history. Made by
//! [`crate::fit`], saved and loaded by [`crate::artifacts`].

use proto::training::EpochRecord;

use crate::data::Normalisation;
use crate::infer::CpuCnn;
use crate::model::Cnn;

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
