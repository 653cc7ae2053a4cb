//! The network's inference forward pass on the CPU in this crate's own kernels: the
//! same function as [`Cnn::forward`] (equal up to rounding), for validation,
//! testing and served predictions on the flex backend.
//!
//! burn materialises every activation of a batch (`[32, 64, 17,998]` is 147 MB) and
//! passes it through memory between the layers. Here one record at a time streams
//! through the whole network in chunks of [`CHUNK`] final time steps, so a chunk's
//! activations (≈ 0.5 MB) stay in the core's cache from the input to the read-out:
//!
//! ```text
//! chunk of final steps [t0, t0+T)  needs
//!   block 2 conv outputs [2t0, 2t0+2T)   ← block 1 pooled [2t0, 2t0+2T+2)
//!   block 1 conv outputs [4t0, 4t0+4T+4) ← input steps [4t0, 4t0+4T+6)
//! conv  = one matrix product (faer): weights [c_out, k·c_in] × the k shifted rows
//!         of the input stacked [k·c_in, len] (as `model::convolve`)
//! pool  = max of each pair, then + bias (max(a+b, c+b) = max(a, c)+b), then ReLU
//! head  = Σ over the chunk's 128 × T features of weight × feature, per output
//! ```
//! Records run in parallel on rayon's pool, each on one thread (sequential matrix
//! products).

use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

use crate::model::{
    CHANNELS, Cnn, FILTERS_1, FILTERS_2, KERNEL, NamedTensor, OUTPUTS, POOL, feature_len,
};

/// Final time steps per chunk: block 2's stacked input is `192 × 2·CHUNK` floats
/// (192 KB) and block 1's output `64 × 4·CHUNK` (128 KB), within a core's L2.
pub const CHUNK: usize = 128;

/// The network's parameters laid out for [`CpuCnn::forward`].
#[derive(Debug, Clone)]
pub struct CpuCnn {
    samples: usize,
    /// Final time steps (`feature_len(samples)`).
    steps: usize,
    /// `[64, 3·9]` row-major; column `j·9 + c` is tap `j` of input channel `c`.
    w1: Vec<f32>,
    b1: Vec<f32>,
    /// `[128, 3·64]` row-major, columns as `w1`'s.
    w2: Vec<f32>,
    b2: Vec<f32>,
    /// burn's `[128·steps, 3]` row-major: feature `c·steps + t`, output `o`.
    head: Vec<f32>,
    head_bias: [f32; OUTPUTS],
}

/// A convolution's weights `[c_out, c_in, k]` as the matrix `[c_out, k·c_in]`.
pub(crate) fn stacked_weights(w: &[f32], c_out: usize, c_in: usize) -> Vec<f32> {
    let mut out = vec![0.0; c_out * KERNEL * c_in];
    for o in 0..c_out {
        for c in 0..c_in {
            for j in 0..KERNEL {
                out[o * KERNEL * c_in + j * c_in + c] = w[(o * c_in + c) * KERNEL + j];
            }
        }
    }
    out
}

/// Per-thread buffers of one chunk.
struct Scratch {
    x1: Vec<f32>,
    y1: Vec<f32>,
    p1: Vec<f32>,
    x2: Vec<f32>,
    y2: Vec<f32>,
    p2: Vec<f32>,
}

impl Scratch {
    fn new() -> Self {
        let len1 = 4 * CHUNK + 4;
        let len2 = 2 * CHUNK;
        Self {
            x1: vec![0.0; KERNEL * CHANNELS * len1],
            y1: vec![0.0; FILTERS_1 * len1],
            p1: vec![0.0; FILTERS_1 * (len2 + 2)],
            x2: vec![0.0; KERNEL * FILTERS_1 * len2],
            y2: vec![0.0; FILTERS_2 * len2],
            p2: vec![0.0; FILTERS_2 * CHUNK],
        }
    }
}

/// `dst[m, n] = lhs[m, k] × rhs[k, n]`, all row-major and dense.
fn product(dst: &mut [f32], lhs: &[f32], rhs: &[f32], m: usize, k: usize, n: usize) {
    faer::linalg::matmul::matmul(
        MatMut::from_row_major_slice_mut(&mut dst[..m * n], m, n),
        Accum::Replace,
        MatRef::from_row_major_slice(&lhs[..m * k], m, k),
        MatRef::from_row_major_slice(&rhs[..k * n], k, n),
        1.0,
        Par::Seq,
    );
}

/// The `KERNEL` shifted windows `[start + j, start + j + len)` of the `channels` rows
/// of `src` (row length `row`) stacked as rows `j·channels + c` of `dst` (`len` wide).
pub(crate) fn stack(
    dst: &mut [f32],
    src: &[f32],
    row: usize,
    channels: usize,
    start: usize,
    len: usize,
) {
    for j in 0..KERNEL {
        for c in 0..channels {
            let from = c * row + start + j;
            let to = (j * channels + c) * len;
            dst[to..to + len].copy_from_slice(&src[from..from + len]);
        }
    }
}

/// Row `c` of `dst` (`len / 2` wide) = ReLU(max of each pair of row `c` of `src`
/// (`len` wide) + `bias[c]`).
fn pool_relu(dst: &mut [f32], src: &[f32], bias: &[f32], len: usize) {
    let half = len / POOL;
    for (c, b) in bias.iter().enumerate() {
        let s = &src[c * len..(c + 1) * len];
        let d = &mut dst[c * half..(c + 1) * half];
        for (out, pair) in d.iter_mut().zip(s.chunks_exact(POOL)) {
            *out = (pair[0].max(pair[1]) + b).max(0.0);
        }
    }
}

impl CpuCnn {
    /// The parameters of `model` (for records of `model`'s length).
    ///
    /// # Errors
    /// Tensors missing or of the wrong size.
    pub fn new(model: &Cnn, samples: usize) -> Result<Self, String> {
        Self::from_tensors(samples, &model.tensors())
    }

    /// From the named tensors of [`Cnn::tensors`].
    ///
    /// # Errors
    /// Tensors missing or of the wrong size.
    pub fn from_tensors(samples: usize, tensors: &[NamedTensor]) -> Result<Self, String> {
        let steps = feature_len(samples);
        let get = |name: &str, len: usize| {
            let t = tensors
                .iter()
                .find(|t| t.0 == name)
                .ok_or_else(|| format!("missing tensor {name}"))?;
            if t.2.len() == len {
                Ok(t.2.as_slice())
            } else {
                Err(format!("{name}: {} values, expected {len}", t.2.len()))
            }
        };
        let head_bias = get("head.bias", OUTPUTS)?;
        Ok(Self {
            samples,
            steps,
            w1: stacked_weights(
                get("conv1.weight", FILTERS_1 * CHANNELS * KERNEL)?,
                FILTERS_1,
                CHANNELS,
            ),
            b1: get("conv1.bias", FILTERS_1)?.to_vec(),
            w2: stacked_weights(
                get("conv2.weight", FILTERS_2 * FILTERS_1 * KERNEL)?,
                FILTERS_2,
                FILTERS_1,
            ),
            b2: get("conv2.bias", FILTERS_2)?.to_vec(),
            head: get("head.weight", FILTERS_2 * steps * OUTPUTS)?.to_vec(),
            head_bias: [head_bias[0], head_bias[1], head_bias[2]],
        })
    }

    /// Samples per channel of the records it takes.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// One standardised record, channel-major (`9 × samples` values) → the three
    /// reductions [%].
    ///
    /// # Panics
    /// A record of another length.
    pub fn forward_one(&self, x: &[f32]) -> [f32; OUTPUTS] {
        self.forward_with(x, &mut Scratch::new())
    }

    /// Records (each as [`Self::forward_one`] takes it) → their reductions [%], in
    /// parallel.
    ///
    /// # Panics
    /// A record of another length.
    pub fn forward(&self, xs: &[&[f32]]) -> Vec<[f32; OUTPUTS]> {
        xs.par_iter()
            .map_init(Scratch::new, |s, x| self.forward_with(x, s))
            .collect()
    }

    fn forward_with(&self, x: &[f32], s: &mut Scratch) -> [f32; OUTPUTS] {
        let n = self.samples;
        assert_eq!(x.len(), CHANNELS * n, "a record of {n} samples per channel");
        let mut out = [0.0f64; OUTPUTS];
        let mut t0 = 0;
        while t0 < self.steps {
            let t = CHUNK.min(self.steps - t0);
            let (len2, lenp1, len1) = (2 * t, 2 * t + 2, 4 * t + 4);
            // Block 1: conv outputs [4t0, 4t0 + len1) → pooled [2t0, 2t0 + lenp1).
            stack(&mut s.x1, x, n, CHANNELS, 4 * t0, len1);
            product(
                &mut s.y1,
                &self.w1,
                &s.x1,
                FILTERS_1,
                KERNEL * CHANNELS,
                len1,
            );
            pool_relu(&mut s.p1, &s.y1, &self.b1, len1);
            // Block 2: conv outputs [2t0, 2t0 + len2) → final steps [t0, t0 + t).
            stack(&mut s.x2, &s.p1, lenp1, FILTERS_1, 0, len2);
            product(
                &mut s.y2,
                &self.w2,
                &s.x2,
                FILTERS_2,
                KERNEL * FILTERS_1,
                len2,
            );
            pool_relu(&mut s.p2, &s.y2, &self.b2, len2);
            // Read-out: feature c·steps + t0 + i.
            for c in 0..FILTERS_2 {
                let f = &s.p2[c * t..(c + 1) * t];
                let w = &self.head[(c * self.steps + t0) * OUTPUTS..][..t * OUTPUTS];
                let mut acc = [0.0f32; OUTPUTS];
                for (v, w) in f.iter().zip(w.chunks_exact(OUTPUTS)) {
                    for o in 0..OUTPUTS {
                        acc[o] += v * w[o];
                    }
                }
                for o in 0..OUTPUTS {
                    out[o] += f64::from(acc[o]);
                }
            }
            t0 += t;
        }
        std::array::from_fn(|o| (out[o] + f64::from(self.head_bias[o])) as f32)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    use super::*;

    #[test]
    fn equals_the_burn_network_for_any_record_length() {
        let device = Device::flex();
        // Lengths with every remainder of the two pools and a partial last chunk.
        for samples in [10, 11, 12, 13, 700, 1_203, 2_061] {
            let model = Cnn::seeded(samples, 5, &device);
            let cpu = CpuCnn::new(&model, samples).unwrap();
            let records: Vec<Vec<f32>> = (0..3)
                .map(|r| {
                    (0..CHANNELS * samples)
                        .map(|i| ((i * 7 + r * 13) % 29) as f32 / 7.0 - 2.0)
                        .collect()
                })
                .collect();
            let x = Tensor::<3>::from_data(
                TensorData::new(records.concat(), [3, CHANNELS, samples]),
                &device,
            );
            let want: Vec<f32> = model.forward(x).into_data().try_to_vec().unwrap();
            let views: Vec<&[f32]> = records.iter().map(Vec::as_slice).collect();
            let got = cpu.forward(&views);
            // f32 sums of up to 575,744 terms in another order: 1e-4 of the largest
            // output (as the GPU test), far below any difference of weights or layout.
            let scale = want.iter().fold(1e-3f32, |m, v| m.max(v.abs()));
            for (r, g) in got.iter().enumerate() {
                for o in 0..OUTPUTS {
                    let w = want[r * OUTPUTS + o];
                    assert!(
                        (g[o] - w).abs() <= 1e-4 * scale,
                        "samples {samples}, record {r}, output {o}: {} vs burn {w}",
                        g[o]
                    );
                }
            }
            assert_eq!(cpu.forward_one(&records[1]), got[1]);
        }
    }
}
