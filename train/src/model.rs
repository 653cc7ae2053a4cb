//! The network of the paper's Table 2: two convolution blocks and a linear read-out.
//!
//! ```text
//! [B, 9, N] → Conv1d(9→64, k 3) → ReLU → MaxPool1d(2)
//!           → Conv1d(64→128, k 3) → ReLU → MaxPool1d(2)
//!           → flatten [B, 128·L] → Linear(128·L → 3)   (linear output, percent)
//! L = ⌊(⌊(N − 2)/2⌋ − 2)/2⌋; N = 18,001 gives L = 4,498 and 1,753,731 parameters.
//! ```
//! Valid (unpadded) convolutions and non-overlapping pools, as Keras' defaults the
//! paper's code used; the read-out length follows the input, so shorter records train
//! the same architecture.

use burn::module::Module;
use burn::nn::conv::{Conv1d, Conv1dConfig};
use burn::nn::pool::{MaxPool1d, MaxPool1dConfig};
use burn::nn::{Linear, LinearConfig, Relu};
use burn::tensor::{Device, Tensor};

/// Input channels: surge, sway, heave, roll, pitch, yaw, T1, T2, T3.
pub const CHANNELS: usize = proto::trace::CHANNELS;
/// Outputs: the stiffness reductions of lines 1–3 [%].
pub const OUTPUTS: usize = proto::LINE_COUNT;
/// Filters of the first convolution.
pub const FILTERS_1: usize = 64;
/// Filters of the second convolution.
pub const FILTERS_2: usize = 128;
/// Convolution kernel size.
pub const KERNEL: usize = 3;
/// Pool size (and stride).
pub const POOL: usize = 2;

/// Length after one valid convolution and one pool.
fn block_len(n: usize) -> usize {
    n.saturating_sub(KERNEL - 1) / POOL
}

/// Time steps left after both blocks for an input of `samples` steps.
pub fn feature_len(samples: usize) -> usize {
    block_len(block_len(samples))
}

/// Smallest input the network accepts.
pub const MIN_SAMPLES: usize = 10;

/// The CNN.
#[derive(Module, Debug)]
pub struct Cnn {
    conv1: Conv1d,
    conv2: Conv1d,
    pool: MaxPool1d,
    relu: Relu,
    head: Linear,
}

impl Cnn {
    /// A freshly initialised network for inputs of `samples` steps (burn's default
    /// initialisers: Kaiming-uniform, as PyTorch).
    pub fn new(samples: usize, device: &Device) -> Self {
        Self {
            conv1: Conv1dConfig::new(CHANNELS, FILTERS_1, KERNEL).init(device),
            conv2: Conv1dConfig::new(FILTERS_1, FILTERS_2, KERNEL).init(device),
            pool: MaxPool1dConfig::new(POOL).init(),
            relu: Relu::new(),
            head: LinearConfig::new(FILTERS_2 * feature_len(samples), OUTPUTS).init(device),
        }
    }

    /// A freshly initialised network whose weights depend on `seed` alone: every
    /// parameter uniform in ±1/√fan_in (PyTorch's default for Conv1d and Linear weights
    /// — Kaiming-uniform with a = √5 — and biases), drawn from ChaCha8 in the order of
    /// [`Self::tensors`]. Unlike [`Self::new`], which draws from burn's random
    /// generator (one per device, shared by every thread of the process), two
    /// trainings running at once with the same seed start from the same weights.
    pub fn seeded(samples: usize, seed: u64, device: &Device) -> Self {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let fan_in = |name: &str| match name.split('.').next() {
            Some("conv1") => CHANNELS * KERNEL,
            Some("conv2") => FILTERS_1 * KERNEL,
            _ => FILTERS_2 * feature_len(samples),
        };
        let tensors: Vec<NamedTensor> = Self::new(samples, device)
            .tensors()
            .into_iter()
            .map(|(name, shape, values)| {
                let bound = 1.0 / (fan_in(&name) as f32).sqrt();
                let drawn = (0..values.len())
                    .map(|_| rng.random_range(-bound..bound))
                    .collect();
                (name, shape, drawn)
            })
            .collect();
        match Self::from_tensors(samples, &tensors, device) {
            Ok(model) => model,
            // The tensors have the network's own names and shapes.
            Err(e) => unreachable!("seeded initialisation: {e}"),
        }
    }

    /// The intermediate activations' shapes for a batch `[b, 9, n]` (for tests and
    /// reports): after each block and after flattening.
    pub fn forward_shapes(&self, x: Tensor<3>) -> Vec<Vec<usize>> {
        let a = self.block(&self.conv1, x);
        let b = self.block(&self.conv2, a.clone());
        let f: Tensor<2> = b.clone().flatten(1, 2);
        vec![a.dims().to_vec(), b.dims().to_vec(), f.dims().to_vec()]
    }

    /// `[b, 9, n]` standardised inputs → `[b, 3]` reductions [%].
    pub fn forward(&self, x: Tensor<3>) -> Tensor<2> {
        let x = self.block(&self.conv1, x);
        let x = self.block(&self.conv2, x);
        self.head.forward(x.flatten(1, 2))
    }

    /// Conv → ReLU → MaxPool, computed as conv → pool → ReLU: the same values and
    /// gradients (ReLU is monotone, so it commutes with the maximum), with the ReLU on
    /// half as many elements.
    fn block(&self, conv: &Conv1d, x: Tensor<3>) -> Tensor<3> {
        // Only the steps the pool uses: an even-length, contiguous convolution output,
        // so the inference pool's reshape needs no copy.
        let [_, _, n] = x.dims();
        let pooled = POOL * (block_len(n));
        self.relu.forward(self.max_pool(convolve(conv, x, pooled)))
    }

    /// MaxPool1d(2, stride 2), dropping an odd last step. While training (a tracked
    /// tensor) it is burn's `MaxPool1d`, whose backward is the fastest on flex; for
    /// inference the pairs' maximum by a reshape to `[b, c, m, 2]` gives the same
    /// values about 4× faster (flex's pool is a generic 3-D loop that also writes i64
    /// indices; 0.19 s against 0.05 s for a `[32, 64, 8999]` activation, measured).
    fn max_pool(&self, x: Tensor<3>) -> Tensor<3> {
        if x.is_tracked() {
            return self.pool.forward(x);
        }
        pairwise_max(x)
    }
}

/// The valid convolution of `conv` (its weights and bias; stride 1, no padding or
/// dilation, as this network's), computed as one matrix product: the `k` shifted
/// views of the input stacked along the channels, `[b, k·c_in, L]`, times the weights
/// laid out as `[c_out, k·c_in]`. Same values as burn's `Conv1d::forward` up to
/// rounding (a different summation order), and on flex half the time forward +
/// backward: 1.0 s against 2.05 s for the second convolution of a batch of 32
/// (its backward is two plain matrix products instead of a transposed convolution).
///
/// Only the first `len` output steps are computed (at most the valid `n + 1 − k`).
fn convolve(conv: &Conv1d, x: Tensor<3>, len: usize) -> Tensor<3> {
    let [_, c_in, n] = x.dims();
    let weight = conv.weight.val();
    let [c_out, _, k] = weight.dims();
    let l = len.min(n + 1 - k);
    let stacked = Tensor::cat((0..k).map(|j| x.clone().narrow(2, j, l)).collect(), 1);
    // [c_out, c_in, k] → [c_out, k, c_in] → [1, c_out, k·c_in]: row index j·c_in + c,
    // matching the stacking above.
    let w = weight.swap_dims(1, 2).reshape([1, c_out, k * c_in]);
    let y = w.matmul(stacked);
    match &conv.bias {
        Some(bias) => y + bias.val().reshape([1, c_out, 1]),
        None => y,
    }
}

/// The maximum of each non-overlapping pair of steps, `[b, c, n]` → `[b, c, ⌊n/2⌋]`.
fn pairwise_max(x: Tensor<3>) -> Tensor<3> {
    let [b, c, n] = x.dims();
    let m = n / POOL;
    x.narrow(2, 0, POOL * m)
        .reshape([b, c, m, POOL])
        .max_dim(3)
        .reshape([b, c, m])
}

/// A named parameter tensor: shape and values (row-major).
pub type NamedTensor = (String, Vec<usize>, Vec<f32>);

fn param_data<const D: usize>(name: &str, p: &burn::module::Param<Tensor<D>>) -> NamedTensor {
    let t = p.val();
    let shape = t.dims().to_vec();
    let values: Vec<f32> = t.into_data().try_to_vec::<f32>().unwrap_or_default();
    (name.to_owned(), shape, values)
}

fn param_from<const D: usize>(
    t: &NamedTensor,
    expected: [usize; D],
    device: &Device,
) -> Result<burn::module::Param<Tensor<D>>, String> {
    if t.1 != expected || t.2.len() != expected.iter().product::<usize>() {
        return Err(format!("{}: shape {:?}, expected {expected:?}", t.0, t.1));
    }
    Ok(burn::module::Param::from_data(
        burn::tensor::TensorData::new(t.2.clone(), expected),
        device,
    ))
}

impl Cnn {
    /// Every parameter, in a fixed order: conv1 weight/bias, conv2 weight/bias, head
    /// weight/bias.
    pub fn tensors(&self) -> Vec<NamedTensor> {
        let mut out = vec![param_data("conv1.weight", &self.conv1.weight)];
        if let Some(b) = &self.conv1.bias {
            out.push(param_data("conv1.bias", b));
        }
        out.push(param_data("conv2.weight", &self.conv2.weight));
        if let Some(b) = &self.conv2.bias {
            out.push(param_data("conv2.bias", b));
        }
        out.push(param_data("head.weight", &self.head.weight));
        if let Some(b) = &self.head.bias {
            out.push(param_data("head.bias", b));
        }
        out
    }

    /// The optimizer's keys of the parameters, in the order of [`Self::tensors`].
    pub fn param_ids(&self) -> Vec<u64> {
        let mut ids = vec![self.conv1.weight.id.val()];
        ids.extend(self.conv1.bias.iter().map(|b| b.id.val()));
        ids.push(self.conv2.weight.id.val());
        ids.extend(self.conv2.bias.iter().map(|b| b.id.val()));
        ids.push(self.head.weight.id.val());
        ids.extend(self.head.bias.iter().map(|b| b.id.val()));
        ids
    }

    /// The same network with the parameter ids `ids` (order of [`Self::tensors`]), so
    /// that a saved optimizer state finds its parameters again.
    ///
    /// # Errors
    /// A wrong number of ids.
    pub fn with_param_ids(mut self, ids: &[u64]) -> Result<Self, String> {
        use burn::module::ParamId;
        if ids.len() != 6 {
            return Err(format!("{} parameter ids, expected 6", ids.len()));
        }
        self.conv1.weight.id = ParamId::from(ids[0]);
        if let Some(b) = self.conv1.bias.as_mut() {
            b.id = ParamId::from(ids[1]);
        }
        self.conv2.weight.id = ParamId::from(ids[2]);
        if let Some(b) = self.conv2.bias.as_mut() {
            b.id = ParamId::from(ids[3]);
        }
        self.head.weight.id = ParamId::from(ids[4]);
        if let Some(b) = self.head.bias.as_mut() {
            b.id = ParamId::from(ids[5]);
        }
        Ok(self)
    }

    /// A network for `samples` steps with the parameters of [`Self::tensors`].
    ///
    /// # Errors
    /// Missing tensors or wrong shapes.
    pub fn from_tensors(
        samples: usize,
        tensors: &[NamedTensor],
        device: &Device,
    ) -> Result<Self, String> {
        let mut m = Self::new(samples, device);
        let get = |name: &str| {
            tensors
                .iter()
                .find(|t| t.0 == name)
                .ok_or_else(|| format!("missing tensor {name}"))
        };
        let features = FILTERS_2 * feature_len(samples);
        m.conv1.weight = param_from(get("conv1.weight")?, [FILTERS_1, CHANNELS, KERNEL], device)?;
        m.conv1.bias = Some(param_from(get("conv1.bias")?, [FILTERS_1], device)?);
        m.conv2.weight = param_from(get("conv2.weight")?, [FILTERS_2, FILTERS_1, KERNEL], device)?;
        m.conv2.bias = Some(param_from(get("conv2.bias")?, [FILTERS_2], device)?);
        m.head.weight = param_from(get("head.weight")?, [features, OUTPUTS], device)?;
        m.head.bias = Some(param_from(get("head.bias")?, [OUTPUTS], device)?);
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_2_shapes_and_parameter_count() {
        let device = Device::flex();
        let model = Cnn::new(18_001, &device);
        // Conv1: 9·64·3 + 64; conv2: 64·128·3 + 128; head: 128·4498·3 + 3.
        assert_eq!(model.num_params(), 1_753_731);
        assert_eq!(feature_len(18_001), 4_498);
        let x = Tensor::<3>::zeros([1, 9, 18_001], &device);
        let shapes = model.forward_shapes(x.clone());
        assert_eq!(shapes[0], vec![1, 64, 8_999]);
        assert_eq!(shapes[1], vec![1, 128, 4_498]);
        assert_eq!(shapes[2], vec![1, 575_744]);
        assert_eq!(model.forward(x).dims(), [1, 3]);
    }

    #[test]
    fn both_pools_and_the_block_order_agree_with_burns_max_pool() {
        use burn::tensor::Distribution;
        let device = Device::flex();
        device.seed(7);
        let pool = MaxPool1dConfig::new(POOL).init();
        let relu = Relu::new();
        for n in [10, 11, 401] {
            let x = Tensor::<3>::random([3, 5, n], Distribution::Normal(0.0, 1.0), &device);
            let reference: Vec<f32> = pool
                .forward(x.clone())
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            let ours: Vec<f32> = pairwise_max(x.clone())
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            assert_eq!(ours, reference, "n = {n}");
            let relu_then_pool: Vec<f32> = pool
                .forward(relu.forward(x.clone()))
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            let pool_then_relu: Vec<f32> = relu
                .forward(pairwise_max(x))
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            assert_eq!(pool_then_relu, relu_then_pool, "n = {n}");
        }
    }

    #[test]
    fn the_matrix_product_convolution_equals_burns_conv1d() {
        use burn::tensor::Distribution;
        let device = Device::flex();
        device.seed(3);
        for (c_in, c_out, n) in [(CHANNELS, FILTERS_1, 50), (FILTERS_1, FILTERS_2, 33)] {
            let conv = Conv1dConfig::new(c_in, c_out, KERNEL).init(&device);
            let x = Tensor::<3>::random([2, c_in, n], Distribution::Normal(0.0, 1.0), &device);
            let reference: Vec<f32> = conv.forward(x.clone()).into_data().try_to_vec().unwrap();
            let ours: Vec<f32> = convolve(&conv, x, usize::MAX)
                .into_data()
                .try_to_vec()
                .unwrap();
            assert_eq!(ours.len(), 2 * c_out * (n - 2));
            // f32 sums of 3·c_in ≤ 192 products of O(1) terms: 1e-5 absolute.
            let worst = ours
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-5, "c_in {c_in}: worst difference {worst}");
        }
    }

    #[test]
    fn seeded_initialisation_depends_on_the_seed_alone() {
        let device = Device::flex();
        let a = Cnn::seeded(401, 7, &device).tensors();
        device.seed(99); // burn's own generator must not matter
        let b = Cnn::seeded(401, 7, &device).tensors();
        let c = Cnn::seeded(401, 8, &device).tensors();
        assert_eq!(a, b);
        assert_ne!(a, c);
        // PyTorch's bounds: ±1/√27 for the first convolution, ±1/√(128·98) for the head.
        let bound = |name: &str| {
            a.iter()
                .find(|t| t.0 == name)
                .map(|t| t.2.iter().fold(0.0f32, |m, v| m.max(v.abs())))
                .unwrap()
        };
        assert!(bound("conv1.weight") <= 1.0 / 27f32.sqrt());
        assert!(bound("conv1.weight") > 0.9 / 27f32.sqrt());
        assert!(bound("head.weight") <= 1.0 / (128.0f32 * 98.0).sqrt());
        assert!(bound("head.weight") > 0.9 / (128.0f32 * 98.0).sqrt());
    }

    #[test]
    fn the_read_out_follows_the_record_length() {
        let device = Device::flex();
        let model = Cnn::new(401, &device);
        assert_eq!(feature_len(401), 98);
        assert_eq!(model.num_params(), 1_792 + 24_704 + 128 * 98 * 3 + 3);
        let y = model.forward(Tensor::<3>::zeros([4, 9, 401], &device));
        assert_eq!(y.dims(), [4, 3]);
    }
}
