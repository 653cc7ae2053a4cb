//! The mean-squared-error loss of a batch and its gradient with respect to every
//! parameter, by back-propagation through the Table-2 network.
//!
//! ```text
//! forward, per record (kept for the backward pass):
//!   z1 = W1 ⋆ x            [64, 2·m1]   conv outputs the pool uses, m1 = ⌊(n−2)/2⌋
//!   p1 = ReLU(pool(z1) + b1) [64, m1]     with the route of each pooled value:
//!                                        0 ReLU off, 1 first of the pair, 2 second
//!   z2 = W2 ⋆ p1           [128, 2·m2]  m2 = ⌊(m1−2)/2⌋
//!   p2 = ReLU(pool(z2) + b2) [128, m2]    (flattened: the features f = c·m2 + t)
//!   y  = H·p2 + h                        [3]
//! loss L = mean over the batch's B·3 outputs of (y − label)²,  dL/dy = 2 (y − label)/(3B)
//! backward:
//!   dH[f, o] = Σ_records p2[f]·dy[o],   dh = Σ dy
//!   dz2: (H·dy)[f] at the pooled route's position, 0 elsewhere;  db2 = Σ_t dz2
//!   dW2 = Σ dz2 · X2ᵀ   (X2 = the three shifted windows of p1 stacked, [192, len])
//!   dp1[c, u + j] += (W2ᵀ · dz2)[j·64 + c, u]
//!   dz1 from dp1 and p1's routes; db1 = Σ dz1;  dW1 = Σ dz1 · X1ᵀ
//! ```
//! Every product runs on chunks of time steps whose operands fit a core's L2 cache
//! (`faer`, sequential); records run in parallel on rayon's pool, one record per
//! task. Each record's gradient is summed in a fixed order (record order, and the
//! read-out's over records per feature), so the result does not depend on the
//! number of threads.

use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

use super::{CONV1_BIAS, CONV1_WEIGHT, CONV2_BIAS, CONV2_WEIGHT, HEAD_BIAS, HEAD_WEIGHT, Params};
use crate::infer::{stack, stacked_weights};
use crate::model::{CHANNELS, FILTERS_1, FILTERS_2, KERNEL, OUTPUTS, POOL, feature_len};

/// Conv-1 outputs per chunk: the stacked input `27 × 1024` and the output `64 × 1024`
/// floats (110 KB and 256 KB) stay in L2 between the forward product and the pool.
const CHUNK_1: usize = 1_024;
/// Conv-2 outputs per chunk: the stacked input `192 × 256` and the output `128 × 256`
/// floats (192 KB and 128 KB).
const CHUNK_2: usize = 256;
/// Read-out features per parallel task of the head's gradient (× 3 outputs).
const HEAD_TASK: usize = 8_192;

/// Route of a pooled value whose ReLU is off (no gradient).
const ROUTE_OFF: u8 = 0;

/// What one record keeps from its forward pass for its backward pass.
#[derive(Debug, Clone, Default)]
struct Record {
    /// Block 1's output `[64, m1]`.
    p1: Vec<f32>,
    route1: Vec<u8>,
    /// Block 2's output `[128, m2]`, the read-out's features.
    p2: Vec<f32>,
    route2: Vec<u8>,
    /// The network's output.
    y: [f32; OUTPUTS],
    /// This record's convolution gradients, stacked layouts (`[c_out, k·c_in]`).
    dw1: Vec<f32>,
    db1: Vec<f32>,
    dw2: Vec<f32>,
    db2: Vec<f32>,
}

/// One task's chunk buffers.
struct Scratch {
    x1: Vec<f32>,
    z1: Vec<f32>,
    x2: Vec<f32>,
    z2: Vec<f32>,
    dp1: Vec<f32>,
}

impl Scratch {
    fn new() -> Self {
        Self {
            x1: vec![0.0; KERNEL * CHANNELS * CHUNK_1],
            z1: vec![0.0; FILTERS_1 * CHUNK_1],
            x2: vec![0.0; KERNEL * FILTERS_1 * CHUNK_2],
            z2: vec![0.0; FILTERS_2 * CHUNK_2],
            dp1: Vec::new(),
        }
    }
}

/// The weights of one step in the layouts the products take.
struct Stacked<'a> {
    w1: Vec<f32>,
    b1: &'a [f32],
    w2: Vec<f32>,
    b2: &'a [f32],
    head: &'a [f32],
    head_bias: &'a [f32],
}

/// The network's loss gradient for batches of records of one length, with the
/// per-record buffers kept between steps (≈ 5.7 MB per record of 18,001 steps).
#[derive(Debug)]
pub struct Backprop {
    samples: usize,
    /// Block 1's pooled length.
    m1: usize,
    /// Block 2's pooled length (the read-out's time steps).
    m2: usize,
    records: Vec<Record>,
}

/// `dst (m × n) {=, +=} lhs (m × k) · rhs (k × n)`, sequential.
fn product(dst: MatMut<'_, f32>, accum: Accum, lhs: MatRef<'_, f32>, rhs: MatRef<'_, f32>) {
    faer::linalg::matmul::matmul(dst, accum, lhs, rhs, 1.0, Par::Seq);
}

/// Pools each pair of the `channels` rows of `z` (`len` wide, even), adds the bias and
/// applies the ReLU into `p` (row stride `row`, starting at column `at`), recording
/// each value's route.
#[allow(clippy::too_many_arguments)]
fn pool_forward(
    p: &mut [f32],
    route: &mut [u8],
    row: usize,
    at: usize,
    z: &[f32],
    bias: &[f32],
    len: usize,
) {
    let half = len / POOL;
    for (c, b) in bias.iter().enumerate() {
        let zs = &z[c * len..(c + 1) * len];
        let ps = &mut p[c * row + at..c * row + at + half];
        let rs = &mut route[c * row + at..c * row + at + half];
        for ((pair, out), r) in zs.chunks_exact(POOL).zip(ps).zip(rs) {
            let second = pair[1] > pair[0];
            let v = if second { pair[1] } else { pair[0] } + b;
            if v > 0.0 {
                *out = v;
                *r = 1 + u8::from(second);
            } else {
                *out = 0.0;
                *r = ROUTE_OFF;
            }
        }
    }
}

/// The gradient at the conv outputs of one chunk from the gradient `g(c, i)` of the
/// pooled values `[at, at + len/2)` of each channel: `g` where the route points, zero
/// elsewhere, into `dz` (`channels × len`); the bias gradient accumulates into `db`.
fn pool_backward(
    dz: &mut [f32],
    db: &mut [f32],
    route: &[u8],
    row: usize,
    at: usize,
    len: usize,
    g: impl Fn(usize, usize) -> f32,
) {
    let half = len / POOL;
    for (c, db) in db.iter_mut().enumerate() {
        let d = &mut dz[c * len..(c + 1) * len];
        d.fill(0.0);
        let rs = &route[c * row + at..c * row + at + half];
        let mut sum = 0.0f32;
        for (i, &r) in rs.iter().enumerate() {
            if r != ROUTE_OFF {
                let v = g(c, at + i);
                d[POOL * i + usize::from(r - 1)] = v;
                sum += v;
            }
        }
        *db += sum;
    }
}

/// A convolution's weights from the stacked layout `[c_out, k·c_in]` (column
/// `j·c_in + c`) back to burn's `[c_out, c_in, k]`: the inverse of `stacked_weights`.
fn unstack(stacked: &[f32], c_out: usize, c_in: usize, out: &mut [f32]) {
    for o in 0..c_out {
        for c in 0..c_in {
            for j in 0..KERNEL {
                out[(o * c_in + c) * KERNEL + j] = stacked[o * KERNEL * c_in + j * c_in + c];
            }
        }
    }
}

impl Backprop {
    /// For records of `samples` steps per channel.
    pub fn new(samples: usize) -> Self {
        let m1 = samples.saturating_sub(KERNEL - 1) / POOL;
        Self {
            samples,
            m1,
            m2: feature_len(samples),
            records: Vec::new(),
        }
    }

    /// The batch's mean squared error and, into `gradient`, its gradient with respect
    /// to every parameter of `params`. `records` are standardised, channel-major
    /// (`9 × samples` each, as [`crate::infer::CpuCnn::forward_one`] takes them).
    ///
    /// # Panics
    /// Records of another length, labels not one per record, or parameters or gradient
    /// for another record length.
    pub fn loss_and_gradient(
        &mut self,
        params: &Params,
        records: &[&[f32]],
        labels: &[[f32; OUTPUTS]],
        gradient: &mut Params,
    ) -> f32 {
        assert_eq!(records.len(), labels.len(), "one label per record");
        assert_eq!(
            params.samples(),
            self.samples,
            "parameters for these records"
        );
        assert_eq!(
            gradient.samples(),
            self.samples,
            "a gradient for these records"
        );
        let b = records.len();
        if self.records.len() < b {
            self.records.resize_with(b, Record::default);
        }
        let v = &params.values;
        let weights = Stacked {
            w1: stacked_weights(&v[CONV1_WEIGHT], FILTERS_1, CHANNELS),
            b1: &v[CONV1_BIAS],
            w2: stacked_weights(&v[CONV2_WEIGHT], FILTERS_2, FILTERS_1),
            b2: &v[CONV2_BIAS],
            head: &v[HEAD_WEIGHT],
            head_bias: &v[HEAD_BIAS],
        };
        let (samples, m1, m2) = (self.samples, self.m1, self.m2);
        let used = &mut self.records[..b];
        used.par_iter_mut()
            .zip(records.par_iter())
            .for_each_init(Scratch::new, |s, (r, x)| {
                assert_eq!(x.len(), CHANNELS * samples, "a record of {samples} samples");
                forward(r, x, &weights, samples, m1, m2, s);
            });
        // dL/dy for the mean over b·3 squared errors.
        let scale = 2.0 / (b * OUTPUTS) as f64;
        let mut loss = 0.0f64;
        let dys: Vec<[f32; OUTPUTS]> = used
            .iter()
            .zip(labels)
            .map(|(r, l)| {
                std::array::from_fn(|o| {
                    let e = f64::from(r.y[o]) - f64::from(l[o]);
                    loss += e * e;
                    (scale * e) as f32
                })
            })
            .collect();
        used.par_iter_mut()
            .zip(records.par_iter())
            .zip(dys.par_iter())
            .for_each_init(Scratch::new, |s, ((r, x), dy)| {
                backward(r, x, dy, &weights, samples, m1, m2, s);
            });
        // The convolutions' gradients, summed in record order.
        let mut dw1 = vec![0.0f32; FILTERS_1 * KERNEL * CHANNELS];
        let mut dw2 = vec![0.0f32; FILTERS_2 * KERNEL * FILTERS_1];
        let g = &mut gradient.values;
        g[CONV1_BIAS].fill(0.0);
        g[CONV2_BIAS].fill(0.0);
        for r in used.iter() {
            add(&mut dw1, &r.dw1);
            add(&mut dw2, &r.dw2);
            add(&mut g[CONV1_BIAS], &r.db1);
            add(&mut g[CONV2_BIAS], &r.db2);
        }
        unstack(&dw1, FILTERS_1, CHANNELS, &mut g[CONV1_WEIGHT]);
        unstack(&dw2, FILTERS_2, FILTERS_1, &mut g[CONV2_WEIGHT]);
        // The read-out: dH[f, o] = Σ_r p2_r[f] dy_r[o], per feature over the records.
        let used = &*used;
        g[HEAD_WEIGHT]
            .par_chunks_mut(HEAD_TASK * OUTPUTS)
            .enumerate()
            .for_each(|(k, out)| {
                let f0 = k * HEAD_TASK;
                out.fill(0.0);
                for (r, dy) in used.iter().zip(&dys) {
                    let p = &r.p2[f0..f0 + out.len() / OUTPUTS];
                    for (d, &pf) in out.chunks_exact_mut(OUTPUTS).zip(p) {
                        for o in 0..OUTPUTS {
                            d[o] += pf * dy[o];
                        }
                    }
                }
            });
        for o in 0..OUTPUTS {
            g[HEAD_BIAS][o] = dys.iter().map(|dy| dy[o]).sum();
        }
        (loss / (b * OUTPUTS) as f64) as f32
    }
}

fn add(dst: &mut [f32], src: &[f32]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d += s;
    }
}

/// One record's forward pass, keeping what [`backward`] needs in `r`.
#[allow(clippy::too_many_arguments)]
fn forward(
    r: &mut Record,
    x: &[f32],
    w: &Stacked<'_>,
    n: usize,
    m1: usize,
    m2: usize,
    s: &mut Scratch,
) {
    r.p1.resize(FILTERS_1 * m1, 0.0);
    r.route1.resize(FILTERS_1 * m1, 0);
    r.p2.resize(FILTERS_2 * m2, 0.0);
    r.route2.resize(FILTERS_2 * m2, 0);
    let k1 = KERNEL * CHANNELS;
    let k2 = KERNEL * FILTERS_1;
    let mut u0 = 0;
    while u0 < POOL * m1 {
        let len = CHUNK_1.min(POOL * m1 - u0);
        stack(&mut s.x1, x, n, CHANNELS, u0, len);
        product(
            MatMut::from_row_major_slice_mut(&mut s.z1[..FILTERS_1 * len], FILTERS_1, len),
            Accum::Replace,
            MatRef::from_row_major_slice(&w.w1, FILTERS_1, k1),
            MatRef::from_row_major_slice(&s.x1[..k1 * len], k1, len),
        );
        pool_forward(&mut r.p1, &mut r.route1, m1, u0 / POOL, &s.z1, w.b1, len);
        u0 += len;
    }
    let mut u0 = 0;
    while u0 < POOL * m2 {
        let len = CHUNK_2.min(POOL * m2 - u0);
        stack(&mut s.x2, &r.p1, m1, FILTERS_1, u0, len);
        product(
            MatMut::from_row_major_slice_mut(&mut s.z2[..FILTERS_2 * len], FILTERS_2, len),
            Accum::Replace,
            MatRef::from_row_major_slice(&w.w2, FILTERS_2, k2),
            MatRef::from_row_major_slice(&s.x2[..k2 * len], k2, len),
        );
        pool_forward(&mut r.p2, &mut r.route2, m2, u0 / POOL, &s.z2, w.b2, len);
        u0 += len;
    }
    // The read-out, in f32 blocks summed in f64 (575,744 terms at the paper's size).
    let mut y = [0.0f64; OUTPUTS];
    for (p, h) in r.p2.chunks(CHUNK_2).zip(w.head.chunks(CHUNK_2 * OUTPUTS)) {
        let mut acc = [0.0f32; OUTPUTS];
        for (&pf, hf) in p.iter().zip(h.chunks_exact(OUTPUTS)) {
            for o in 0..OUTPUTS {
                acc[o] += pf * hf[o];
            }
        }
        for o in 0..OUTPUTS {
            y[o] += f64::from(acc[o]);
        }
    }
    r.y = std::array::from_fn(|o| (y[o] + f64::from(w.head_bias[o])) as f32);
}

/// One record's backward pass from `dy = dL/dy`: its convolution gradients into `r`.
#[allow(clippy::too_many_arguments)]
fn backward(
    r: &mut Record,
    x: &[f32],
    dy: &[f32; OUTPUTS],
    w: &Stacked<'_>,
    n: usize,
    m1: usize,
    m2: usize,
    s: &mut Scratch,
) {
    let k1 = KERNEL * CHANNELS;
    let k2 = KERNEL * FILTERS_1;
    r.dw1.clear();
    r.dw1.resize(FILTERS_1 * k1, 0.0);
    r.db1.clear();
    r.db1.resize(FILTERS_1, 0.0);
    r.dw2.clear();
    r.dw2.resize(FILTERS_2 * k2, 0.0);
    r.db2.clear();
    r.db2.resize(FILTERS_2, 0.0);
    s.dp1.clear();
    s.dp1.resize(FILTERS_1 * m1, 0.0);
    let head = w.head;
    let feature_grad = |c: usize, t: usize| {
        let h = &head[(c * m2 + t) * OUTPUTS..][..OUTPUTS];
        h[0] * dy[0] + h[1] * dy[1] + h[2] * dy[2]
    };
    // Block 2.
    let mut u0 = 0;
    while u0 < POOL * m2 {
        let len = CHUNK_2.min(POOL * m2 - u0);
        pool_backward(
            &mut s.z2,
            &mut r.db2,
            &r.route2,
            m2,
            u0 / POOL,
            len,
            feature_grad,
        );
        stack(&mut s.x2, &r.p1, m1, FILTERS_1, u0, len);
        let dz = MatRef::from_row_major_slice(&s.z2[..FILTERS_2 * len], FILTERS_2, len);
        product(
            MatMut::from_row_major_slice_mut(&mut r.dw2, FILTERS_2, k2),
            Accum::Add,
            dz,
            MatRef::from_row_major_slice(&s.x2[..k2 * len], k2, len).transpose(),
        );
        // The input gradient of the chunk, in x2's place: [192, len].
        product(
            MatMut::from_row_major_slice_mut(&mut s.x2[..k2 * len], k2, len),
            Accum::Replace,
            MatRef::from_row_major_slice(&w.w2, FILTERS_2, k2).transpose(),
            dz,
        );
        for j in 0..KERNEL {
            for c in 0..FILTERS_1 {
                let from = &s.x2[(j * FILTERS_1 + c) * len..][..len];
                let to = &mut s.dp1[c * m1 + u0 + j..][..len];
                add(to, from);
            }
        }
        u0 += len;
    }
    // Block 1 (no input gradient: the input is data).
    let dp1 = &s.dp1;
    let mut u0 = 0;
    while u0 < POOL * m1 {
        let len = CHUNK_1.min(POOL * m1 - u0);
        pool_backward(
            &mut s.z1,
            &mut r.db1,
            &r.route1,
            m1,
            u0 / POOL,
            len,
            |c, t| dp1[c * m1 + t],
        );
        stack(&mut s.x1, x, n, CHANNELS, u0, len);
        product(
            MatMut::from_row_major_slice_mut(&mut r.dw1, FILTERS_1, k1),
            Accum::Add,
            MatRef::from_row_major_slice(&s.z1[..FILTERS_1 * len], FILTERS_1, len),
            MatRef::from_row_major_slice(&s.x1[..k1 * len], k1, len).transpose(),
        );
        u0 += len;
    }
}
