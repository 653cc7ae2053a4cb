//! Checkpoints of a run: after every epoch the weights, the Adam state and the resume
//! state (schedule, best epoch, history) go into `DIR/last/`, swapped in whole, so an
//! interrupted run resumes exactly where it stopped; the best model is in `DIR/best/`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{EpochRecord, FitError, Schedule, TrainConfig};
use crate::artifacts::{ArtifactError, save_weights};
use crate::model::Cnn;

/// What is saved after every epoch in `DIR/last/` besides the weights and the Adam
/// state, to resume an interrupted run exactly where it stopped.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct ResumeState {
    /// Epochs finished.
    pub(super) epoch: usize,
    /// The hyper-parameters (a resume with others is refused).
    pub(super) config: TrainConfig,
    /// Learning-rate schedule and early stopping.
    pub(super) schedule: Schedule,
    /// Epoch of the best model (in `DIR/best/`).
    pub(super) best_epoch: usize,
    /// Its validation loss.
    pub(super) best_loss: f64,
    /// The history so far.
    pub(super) history: Vec<EpochRecord>,
}

/// File of the resume state in a checkpoint folder.
pub(super) const RESUME_FILE: &str = "resume.json";
/// File of burn's Adam state (burnpack) in a checkpoint folder of a GPU training; a
/// CPU training writes `crate::native::adam`'s files instead.
pub(super) const OPTIMIZER_FILE: &str = "optimizer.bpk";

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
pub(super) fn last_dir(dir: &Path) -> std::path::PathBuf {
    let last = dir.join("last");
    let old = dir.join("last.old");
    if !last.join(RESUME_FILE).exists() && old.join(RESUME_FILE).exists() {
        old
    } else {
        last
    }
}

/// Writes the epoch's checkpoint (weights with parameter ids, the Adam state by
/// `save_optimizer`, resume state) into `last.next/`, then swaps it in for `last/`: a crash leaves either the
/// previous checkpoint or this one whole, never a mix.
pub(super) fn save_checkpoint(
    dir: &Path,
    model: &Cnn,
    save_optimizer: impl FnOnce(&Path) -> Result<(), FitError>,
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
    save_optimizer(&next)?;
    crate::artifacts::write_json(&next.join(RESUME_FILE), state)?;
    let _ = std::fs::remove_dir_all(&old);
    if last.exists() {
        std::fs::rename(&last, &old).map_err(io(last.clone()))?;
    }
    std::fs::rename(&next, &last).map_err(io(next.clone()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// The resume state saved in `checkpoint_dir`, if a complete one is there.
pub(super) fn saved_state(checkpoint_dir: &Path) -> Option<ResumeState> {
    crate::artifacts::read_json::<ResumeState>(&last_dir(checkpoint_dir).join(RESUME_FILE)).ok()
}
