//! What a training run leaves on disk, and how a model is loaded back.
//!
//! ```text
//! DIR/config.json          TrainConfig + samples + seed of the split (written first)
//! DIR/normalisation.json   per-channel mean and std of the training split
//! DIR/history.json         train/validation loss per epoch
//! DIR/metrics.json         scores (validation, CV, LHS test) when known
//! DIR/best/weights.bin     f32 little-endian, tensors in manifest order
//! DIR/best/manifest.json   names, shapes, CRC-32 of weights.bin
//! DIR/last/…               the same for the latest epoch
//! ```

use std::path::{Path, PathBuf};

use burn::tensor::Device;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::data::Normalisation;
use proto::training::{EpochRecord, TrainConfig};

use crate::model::Cnn;
use crate::trained::Trained;

/// Artifact errors.
#[derive(Debug, Error)]
pub enum ArtifactError {
    /// File system.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The requested backend is unavailable.
    #[error(transparent)]
    Device(#[from] crate::device::DeviceError),
    /// Unreadable content.
    #[error("{path}: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ArtifactError + '_ {
    move |source| ArtifactError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Names and shapes of the stored tensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    tensors: Vec<(String, Vec<usize>)>,
    crc32: u32,
    /// Parameter ids (the optimizer state's keys), for resuming.
    #[serde(default)]
    param_ids: Vec<u64>,
}

/// Writes JSON atomically (temporary file, then rename).
///
/// # Errors
/// The file cannot be written.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ArtifactError> {
    let text = serde_json::to_vec_pretty(value).map_err(|e| ArtifactError::Corrupt {
        path: path.to_owned(),
        reason: e.to_string(),
    })?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// Reads JSON.
///
/// # Errors
/// Missing or malformed file.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ArtifactError> {
    let text = std::fs::read(path).map_err(io(path))?;
    serde_json::from_slice(&text).map_err(|e| ArtifactError::Corrupt {
        path: path.to_owned(),
        reason: e.to_string(),
    })
}

/// Stores the network's weights in `dir`.
///
/// # Errors
/// The files cannot be written.
pub fn save_weights(model: &Cnn, dir: &Path) -> Result<(), ArtifactError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let tensors = model.tensors();
    let mut bytes = Vec::new();
    for (_, _, values) in &tensors {
        for v in values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let manifest = Manifest {
        tensors: tensors.iter().map(|t| (t.0.clone(), t.1.clone())).collect(),
        crc32: crc32fast::hash(&bytes),
        param_ids: model.param_ids(),
    };
    // Both files are written in full before either replaces its predecessor, and the
    // two renames follow each other: a process killed while saving leaves the previous
    // pair, or — killed between the renames — new weights beside the old manifest with
    // the new one complete in `manifest.json.tmp`, which [`load_weights`] recognises by
    // its checksum and takes (finishing the save). Writing the manifest only after the
    // weights' rename left that mismatch open for the manifest's whole write, and a
    // coordinator stopped mid-epoch hit it; a slow machine still hit the instant
    // between the renames until the loader learned to finish the save.
    let path = dir.join("weights.bin");
    let tmp = dir.join("weights.bin.tmp");
    std::fs::write(&tmp, &bytes).map_err(io(&tmp))?;
    let manifest_path = dir.join("manifest.json");
    let manifest_tmp = dir.join("manifest.json.tmp");
    let json = serde_json::to_vec_pretty(&manifest).map_err(|e| ArtifactError::Corrupt {
        path: manifest_path.clone(),
        reason: e.to_string(),
    })?;
    std::fs::write(&manifest_tmp, json).map_err(io(&manifest_tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))?;
    std::fs::rename(&manifest_tmp, &manifest_path).map_err(io(&manifest_path))
}

/// Loads weights stored by [`save_weights`] into a network for `samples` steps.
///
/// # Errors
/// Missing files, checksum mismatch, wrong shapes.
pub fn load_weights(dir: &Path, samples: usize, device: &Device) -> Result<Cnn, ArtifactError> {
    let manifest_path = dir.join("manifest.json");
    let mut manifest: Manifest = read_json(&manifest_path)?;
    let path = dir.join("weights.bin");
    let bytes = std::fs::read(&path).map_err(io(&path))?;
    let corrupt = |reason: String| ArtifactError::Corrupt {
        path: path.clone(),
        reason,
    };
    let crc = crc32fast::hash(&bytes);
    if crc != manifest.crc32 {
        // A save killed between its two renames: the weights are new, their manifest
        // is complete beside the old one (see `save_weights`). Take it, and finish the
        // save where the directory is writable.
        let pending_path = dir.join("manifest.json.tmp");
        match read_json::<Manifest>(&pending_path) {
            Ok(pending) if pending.crc32 == crc => {
                let _ = std::fs::rename(&pending_path, &manifest_path);
                manifest = pending;
            }
            _ => return Err(corrupt("checksum mismatch".into())),
        }
    }
    let mut offset = 0;
    let mut tensors = Vec::new();
    for (name, shape) in manifest.tensors {
        let n: usize = shape.iter().product();
        let end = offset + 4 * n;
        let chunk = bytes
            .get(offset..end)
            .ok_or_else(|| corrupt(format!("{name} runs past the end")))?;
        let values = chunk
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        tensors.push((name, shape, values));
        offset = end;
    }
    let model = Cnn::from_tensors(samples, &tensors, device).map_err(corrupt)?;
    if manifest.param_ids.is_empty() {
        Ok(model)
    } else {
        model.with_param_ids(&manifest.param_ids).map_err(corrupt)
    }
}

/// The run's description, written before training starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Hyper-parameters.
    pub train: TrainConfig,
    /// Samples per channel of the records.
    pub samples: usize,
    /// Cases in the training split.
    pub train_cases: usize,
    /// Cases in the validation split.
    pub validation_cases: usize,
}

/// Writes the config (call before training).
///
/// # Errors
/// The file cannot be written.
pub fn save_config(dir: &Path, config: &RunConfig) -> Result<(), ArtifactError> {
    write_json(&dir.join("config.json"), config)
}

/// Writes normalisation and history of a finished run (the best weights were written
/// by the checkpoints).
///
/// # Errors
/// The files cannot be written.
pub fn save_trained(dir: &Path, trained: &Trained) -> Result<(), ArtifactError> {
    write_json(&dir.join("normalisation.json"), &trained.normalisation)?;
    write_json(&dir.join("history.json"), &trained.history)?;
    save_weights(&trained.model, &dir.join("best"))
}

/// Loads a trained model from a run folder.
///
/// # Errors
/// Missing or corrupt artifacts.
pub fn load_trained(dir: &Path) -> Result<Trained, ArtifactError> {
    let config: RunConfig = read_json(&dir.join("config.json"))?;
    let normalisation: Normalisation = read_json(&dir.join("normalisation.json"))?;
    let history: Vec<EpochRecord> = read_json(&dir.join("history.json")).unwrap_or_default();
    let model = load_weights(
        &dir.join("best"),
        config.samples,
        &crate::device::inference()?,
    )?;
    let best_epoch = history
        .iter()
        .min_by(|a, b| a.validation_loss.total_cmp(&b.validation_loss))
        .map_or(0, |r| r.epoch);
    Ok(Trained {
        model,
        normalisation,
        samples: config.samples,
        best_epoch,
        history,
        cpu: std::sync::OnceLock::new(),
    })
}
