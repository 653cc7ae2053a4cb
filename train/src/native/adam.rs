//! Adam (Kingma & Ba 2015, arXiv:1412.6980) as one fused, parallel pass over the
//! parameters, with the arithmetic of burn 0.22's `Adam` in the same order, so the two
//! training paths take the same step:
//!
//! ```text
//! m ← β1·m + (1−β1)·g          v ← β2·v + (1−β2)·g²          t ← t + 1
//! c2 = √(1 − β2^t)             p ← p − lr · (m · c2/(1 − β1^t)) / (√v + ε·c2)
//! ```
//! (the bias-corrected m̂/(√v̂ + ε) with the correction folded into the two factors).
//! Its state — the step count and both moments — is saved beside the weights of a
//! checkpoint (`adam.json` + `adam.bin`), so a resumed training continues exactly.

use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{NAMES, Params};
use crate::artifacts::{ArtifactError, read_json, write_json};

/// β1, the first moment's decay (burn's and PyTorch's default).
pub const BETA_1: f32 = 0.9;
/// β2, the second moment's decay (burn's and PyTorch's default).
pub const BETA_2: f32 = 0.999;
/// Parameters per parallel task of a step.
const TASK: usize = 16_384;

/// The state file's description: step count, hyper-parameters, checksum of the
/// moments file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    time: usize,
    beta_1: f32,
    beta_2: f32,
    epsilon: f32,
    /// Lengths of the six tensors (the moments' layout in the file: all of m, then v).
    lengths: Vec<usize>,
    crc32: u32,
}

/// The manifest of the state in a checkpoint folder.
pub const STATE_FILE: &str = "adam.json";
/// The moments, f32 little-endian: m of the six tensors, then v.
pub const MOMENTS_FILE: &str = "adam.bin";

/// Adam's state for one network.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    epsilon: f32,
    time: usize,
    moment_1: Params,
    moment_2: Params,
}

impl Adam {
    /// Fresh state (zero moments) for parameters shaped as `params`, with ε =
    /// `epsilon`.
    pub fn new(epsilon: f32, params: &Params) -> Self {
        Self {
            epsilon,
            time: 0,
            moment_1: Params::zeros(params.samples()),
            moment_2: Params::zeros(params.samples()),
        }
    }

    /// Steps taken.
    pub fn time(&self) -> usize {
        self.time
    }

    /// One step of learning rate `lr` on `params` with `gradient`.
    ///
    /// # Panics
    /// A gradient or parameters of another shape.
    pub fn step(&mut self, lr: f64, params: &mut Params, gradient: &Params) {
        assert_eq!(
            params.samples(),
            self.moment_1.samples(),
            "parameters of this state"
        );
        assert_eq!(
            gradient.samples(),
            params.samples(),
            "a gradient of these parameters"
        );
        self.time += 1;
        let t = i32::try_from(self.time).unwrap_or(i32::MAX);
        let c2 = (1.0 - BETA_2.powi(t)).sqrt();
        let factor = c2 / (1.0 - BETA_1.powi(t));
        let eps = self.epsilon * c2;
        let lr = lr as f32;
        let (f1, f2) = (1.0 - BETA_1, 1.0 - BETA_2);
        let tensors = params.values.iter_mut().zip(&gradient.values).zip(
            self.moment_1
                .values
                .iter_mut()
                .zip(&mut self.moment_2.values),
        );
        for ((p, g), (m, v)) in tensors {
            p.par_chunks_mut(TASK)
                .zip(g.par_chunks(TASK))
                .zip(m.par_chunks_mut(TASK).zip(v.par_chunks_mut(TASK)))
                .for_each(|((p, g), (m, v))| {
                    for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m).zip(v) {
                        *m = *m * BETA_1 + g * f1;
                        *v = *v * BETA_2 + g * g * f2;
                        *p -= (*m * factor) / (v.sqrt() + eps) * lr;
                    }
                });
        }
    }

    /// Writes the state into `dir` (created if needed).
    ///
    /// # Errors
    /// The files cannot be written.
    pub fn save(&self, dir: &Path) -> Result<(), ArtifactError> {
        std::fs::create_dir_all(dir).map_err(|source| ArtifactError::Io {
            path: dir.to_owned(),
            source,
        })?;
        let mut bytes = Vec::with_capacity(8 * self.moment_1.len());
        for moment in [&self.moment_1, &self.moment_2] {
            for v in moment.values.iter().flatten() {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        let path = dir.join(MOMENTS_FILE);
        std::fs::write(&path, &bytes).map_err(|source| ArtifactError::Io { path, source })?;
        let manifest = Manifest {
            time: self.time,
            beta_1: BETA_1,
            beta_2: BETA_2,
            epsilon: self.epsilon,
            lengths: self.moment_1.values.iter().map(Vec::len).collect(),
            crc32: crc32fast::hash(&bytes),
        };
        write_json(&dir.join(STATE_FILE), &manifest)
    }

    /// Whether `dir` holds a state written by [`Self::save`].
    pub fn saved_in(dir: &Path) -> bool {
        dir.join(STATE_FILE).exists()
    }

    /// Reads the state in `dir` for parameters shaped as `params`.
    ///
    /// # Errors
    /// Missing or corrupt files, or a state for another network or other
    /// hyper-parameters than ε = `epsilon` and this module's β.
    pub fn load(dir: &Path, epsilon: f32, params: &Params) -> Result<Self, ArtifactError> {
        let manifest: Manifest = read_json(&dir.join(STATE_FILE))?;
        let path = dir.join(MOMENTS_FILE);
        let corrupt = |reason: String| ArtifactError::Corrupt {
            path: path.clone(),
            reason,
        };
        let mut state = Self::new(epsilon, params);
        let lengths: Vec<usize> = state.moment_1.values.iter().map(Vec::len).collect();
        if manifest.lengths != lengths {
            return Err(corrupt(format!(
                "moments of tensors {:?} long, the network's {NAMES:?} are {lengths:?}",
                manifest.lengths
            )));
        }
        if (manifest.beta_1, manifest.beta_2, manifest.epsilon) != (BETA_1, BETA_2, epsilon) {
            return Err(corrupt(format!(
                "written with β1 {}, β2 {}, ε {}; this training uses {BETA_1}, {BETA_2}, {epsilon}",
                manifest.beta_1, manifest.beta_2, manifest.epsilon
            )));
        }
        let bytes = std::fs::read(&path).map_err(|source| ArtifactError::Io {
            path: path.clone(),
            source,
        })?;
        if crc32fast::hash(&bytes) != manifest.crc32 || bytes.len() != 8 * state.moment_1.len() {
            return Err(corrupt("checksum or length mismatch".into()));
        }
        let mut words = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        for moment in [&mut state.moment_1, &mut state.moment_2] {
            for v in moment.values.iter_mut().flatten() {
                *v = words.next().unwrap_or(f32::NAN);
            }
        }
        state.time = manifest.time;
        Ok(state)
    }
}
