//! The training step on the CPU in this crate's own kernels: the loss gradient of the
//! Table-2 network by hand-written back-propagation ([`backprop`]) and Adam as one
//! fused pass over the parameters ([`adam`]).
//!
//! burn's autodiff on the flex backend materialises every activation of the batch,
//! computes the convolutions' gradients as transposed convolutions and runs Adam as a
//! dozen tensor operations per parameter, each a pass through memory. The network is
//! fixed and small (two valid convolutions, ReLU, pair pooling, a linear read-out), so
//! its gradient is written out here in matrix products on cache-sized chunks, as
//! [`crate::infer`] does the forward pass. The training loop uses this path whenever
//! it trains on the CPU; burn's autodiff remains the path of the GPU backends, and the
//! tests hold the two to the same gradient and the same Adam update.
//!
//! The parameters live as [`Params`]: the six tensors of [`Cnn::tensors`] in burn's
//! layouts, so a checkpoint's weights are interchangeable between the two paths.

pub mod adam;
pub mod backprop;

pub use adam::Adam;
pub use backprop::Backprop;

use burn::tensor::Device;

use crate::model::{
    CHANNELS, Cnn, FILTERS_1, FILTERS_2, KERNEL, NamedTensor, OUTPUTS, feature_len,
};

/// The parameter tensors' names, in the order of [`Cnn::tensors`].
pub const NAMES: [&str; 6] = [
    "conv1.weight",
    "conv1.bias",
    "conv2.weight",
    "conv2.bias",
    "head.weight",
    "head.bias",
];

/// Index of each tensor in [`Params::values`].
pub(crate) const CONV1_WEIGHT: usize = 0;
pub(crate) const CONV1_BIAS: usize = 1;
pub(crate) const CONV2_WEIGHT: usize = 2;
pub(crate) const CONV2_BIAS: usize = 3;
pub(crate) const HEAD_WEIGHT: usize = 4;
pub(crate) const HEAD_BIAS: usize = 5;

/// The shapes of the six tensors for records of `samples` steps (burn's layouts:
/// convolutions `[c_out, c_in, k]`, the read-out `[features, outputs]`).
pub fn shapes(samples: usize) -> [Vec<usize>; 6] {
    [
        vec![FILTERS_1, CHANNELS, KERNEL],
        vec![FILTERS_1],
        vec![FILTERS_2, FILTERS_1, KERNEL],
        vec![FILTERS_2],
        vec![FILTERS_2 * feature_len(samples), OUTPUTS],
        vec![OUTPUTS],
    ]
}

/// The network's parameters (or a gradient of the same shape), flat, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    samples: usize,
    /// The six tensors in the order of [`NAMES`].
    pub values: [Vec<f32>; 6],
}

impl Params {
    /// All zeros, for records of `samples` steps.
    pub fn zeros(samples: usize) -> Self {
        let values = shapes(samples).map(|s| vec![0.0; s.iter().product()]);
        Self { samples, values }
    }

    /// From named tensors (as [`Cnn::tensors`] gives them).
    ///
    /// # Errors
    /// A tensor missing or of the wrong shape.
    pub fn from_tensors(samples: usize, tensors: &[NamedTensor]) -> Result<Self, String> {
        let mut out = Self::zeros(samples);
        for ((name, shape), slot) in NAMES.iter().zip(shapes(samples)).zip(&mut out.values) {
            let t = tensors
                .iter()
                .find(|t| t.0 == *name)
                .ok_or_else(|| format!("missing tensor {name}"))?;
            if t.1 != shape || t.2.len() != slot.len() {
                return Err(format!("{name}: shape {:?}, expected {shape:?}", t.1));
            }
            slot.clone_from(&t.2);
        }
        Ok(out)
    }

    /// The parameters of `model`, for records of `samples` steps.
    ///
    /// # Errors
    /// A model for another record length.
    pub fn from_model(model: &Cnn, samples: usize) -> Result<Self, String> {
        Self::from_tensors(samples, &model.tensors())
    }

    /// Samples per channel of the records these parameters take.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Named tensors, in the order of [`Cnn::tensors`].
    pub fn tensors(&self) -> Vec<NamedTensor> {
        NAMES
            .iter()
            .zip(shapes(self.samples))
            .zip(&self.values)
            .map(|((name, shape), values)| ((*name).to_owned(), shape, values.clone()))
            .collect()
    }

    /// The burn network with these parameters, on `device`.
    ///
    /// # Errors
    /// Never for parameters built by this type (the shapes are its own).
    pub fn to_model(&self, device: &Device) -> Result<Cnn, String> {
        Cnn::from_tensors(self.samples, &self.tensors(), device)
    }

    /// Number of scalars.
    pub fn len(&self) -> usize {
        self.values.iter().map(Vec::len).sum()
    }

    /// Whether there are none (never, for a real network).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests;
