//! The radiation memory of the Cummins equation: the impulse-response kernel `K(t)`
//! from the radiation damping `B(ω)` and its convolution with the platform velocity.
//!
//! `K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω` (Ogilvie 1964; docs/bem.md §5.1). `B` is taken as
//! piecewise linear through the BEM frequencies with `B(0) = 0`, and tapered by a
//! cosine window over the last [`TAPER_FRACTION`] of the band so that it reaches zero
//! at the last frequency (truncating a non-zero `B` would ring in `K`). The integral of
//! the linear pieces is exact: per segment
//! `∫ (b₀ + b₁ω) cos(ωt) dω = [(b₀ + b₁ω) sin(ωt)/t + b₁ cos(ωt)/t²]`, so the only
//! approximation is the interpolation of `B` itself. The memory force
//! `μ(t) = ∫₀^{T_K} K(τ) ẋ(t − τ) dτ` is a trapezoid sum over a velocity history
//! sampled at the coupling step; only the DOF pairs with a non-negligible kernel are
//! convolved.

use std::f64::consts::PI;

use crate::math::{Mat6, Vec6};

/// Fraction of the frequency band over which `B(ω)` is tapered to zero.
pub const TAPER_FRACTION: f64 = 0.2;
/// Kernel entries whose peak is below this fraction of the geometric mean of the two
/// diagonal peaks are dropped from the convolution (mesh-noise couplings such as
/// surge–heave of a symmetric hull).
const NEGLIGIBLE_KERNEL_REL: f64 = 1e-3;

/// `K(t)` sampled every `dt` on `[0, T_K]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RadiationKernel {
    /// Sampling step [s].
    pub dt_s: f64,
    /// `K(n·dt)`, n = 0..=N [N/m, N, N·m/rad per velocity unit].
    pub samples: Vec<Mat6>,
    /// DOF pairs (i, j) with a non-negligible kernel.
    pub pairs: Vec<(usize, usize)>,
}

/// The tapered, piecewise-linear damping `B(ω)` for DOF pair (i, j): nodes `(ω, B)`.
fn tapered_nodes(omegas: &[f64], damping: &[Mat6], i: usize, j: usize) -> Vec<(f64, f64)> {
    let w_max = omegas.last().copied().unwrap_or(0.0);
    let w_min = omegas.first().copied().unwrap_or(0.0);
    let w_taper = w_max - TAPER_FRACTION * (w_max - w_min);
    let mut nodes = vec![(0.0, 0.0)];
    for (w, b) in omegas.iter().zip(damping) {
        let taper = if *w <= w_taper {
            1.0
        } else {
            0.5 * (1.0 + (PI * (w - w_taper) / (w_max - w_taper)).cos())
        };
        nodes.push((*w, b[(i, j)] * taper));
    }
    nodes
}

/// `(2/π) ∫ B(ω) cos(ωt) dω` of a piecewise-linear `B` given by its nodes, exactly.
#[cfg(test)]
fn cosine_transform(nodes: &[(f64, f64)], t: f64) -> f64 {
    let trig: Vec<(f64, f64)> = nodes.iter().map(|(w, _)| (w * t).sin_cos()).collect();
    cosine_transform_with(nodes, &trig, t)
}

/// [`cosine_transform`] with `(sin ωₖt, cos ωₖt)` of every node given: the kernel's 36
/// DOF pairs share their frequency nodes, so the trigonometry is done once per sample.
fn cosine_transform_with(nodes: &[(f64, f64)], trig: &[(f64, f64)], t: f64) -> f64 {
    let mut sum = 0.0;
    for (pair, sc) in nodes.windows(2).zip(trig.windows(2)) {
        let ((w0, b0), (w1, b1)) = (pair[0], pair[1]);
        if w1 <= w0 {
            continue;
        }
        if t == 0.0 {
            sum += 0.5 * (b0 + b1) * (w1 - w0);
            continue;
        }
        let slope = (b1 - b0) / (w1 - w0);
        let antiderivative = |b: f64, (sin, cos): (f64, f64)| b * sin / t + slope * cos / (t * t);
        sum += antiderivative(b1, sc[1]) - antiderivative(b0, sc[0]);
    }
    2.0 / PI * sum
}

/// `(1/ω)·∫₀^{T} K(t) sin(ωt) dt` by the trapezoid rule on the samples.
fn sine_transform(samples: &[f64], dt: f64, omega: f64) -> f64 {
    let n = samples.len();
    let mut sum = 0.0;
    for (m, k) in samples.iter().enumerate() {
        let w = if m == 0 || m + 1 == n { 0.5 } else { 1.0 };
        sum += w * k * (omega * m as f64 * dt).sin();
    }
    sum * dt / omega
}

impl RadiationKernel {
    /// The kernel from `B(ω)` at increasing `omegas`, sampled every `dt_s` up to
    /// `duration_s`.
    pub fn from_damping(omegas: &[f64], damping: &[Mat6], dt_s: f64, duration_s: f64) -> Self {
        let n = (duration_s / dt_s).round() as usize;
        let mut samples = vec![Mat6::zeros(); n + 1];
        let mut peaks = Mat6::zeros();
        let nodes: Vec<Vec<(f64, f64)>> = (0..36)
            .map(|ij| tapered_nodes(omegas, damping, ij / 6, ij % 6))
            .collect();
        let mut trig = vec![(0.0, 0.0); nodes[0].len()];
        for (m, s) in samples.iter_mut().enumerate() {
            let t = m as f64 * dt_s;
            for (sc, (w, _)) in trig.iter_mut().zip(&nodes[0]) {
                *sc = (w * t).sin_cos();
            }
            for (ij, pair_nodes) in nodes.iter().enumerate() {
                let (i, j) = (ij / 6, ij % 6);
                let v = cosine_transform_with(pair_nodes, &trig, t);
                s[(i, j)] = v;
                peaks[(i, j)] = f64::max(peaks[(i, j)], v.abs());
            }
        }
        let mut pairs = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                // Compare with the diagonal peaks of the same row and column (units).
                let scale = (peaks[(i, i)] * peaks[(j, j)]).sqrt();
                if peaks[(i, j)] > NEGLIGIBLE_KERNEL_REL * scale {
                    pairs.push((i, j));
                }
            }
        }
        Self {
            dt_s,
            samples,
            pairs,
        }
    }

    /// Memory length [s].
    pub fn duration_s(&self) -> f64 {
        self.dt_s * (self.samples.len() - 1) as f64
    }

    /// Infinite-frequency added mass recovered from `A(ω)` and the kernel (Ogilvie:
    /// `A∞ = A(ω) + (1/ω) ∫₀^∞ K(t) sin(ωt) dt`), a consistency check of the kernel.
    pub fn ogilvie_added_mass_inf(&self, omega: f64, added_mass: &Mat6) -> Mat6 {
        Mat6::from_fn(|i, j| {
            let k: Vec<f64> = self.samples.iter().map(|s| s[(i, j)]).collect();
            added_mass[(i, j)] + sine_transform(&k, self.dt_s, omega)
        })
    }

    /// The frequency-domain damping the sampled kernel reproduces:
    /// `B(ω) = ∫₀^∞ K(t) cos(ωt) dt` (trapezoid).
    pub fn damping_at(&self, omega: f64) -> Mat6 {
        let n = self.samples.len();
        Mat6::from_fn(|i, j| {
            self.samples
                .iter()
                .enumerate()
                .map(|(m, s)| {
                    let w = if m == 0 || m + 1 == n { 0.5 } else { 1.0 };
                    w * s[(i, j)] * (omega * m as f64 * self.dt_s).cos()
                })
                .sum::<f64>()
                * self.dt_s
        })
    }
}

/// The velocity history and the convolution `μ(t) = ∫ K(τ) ẋ(t − τ) dτ`.
///
/// Laid out for a contiguous dot product per DOF pair: each pair's weights
/// `K(m·dt)·dt` (trapezoid end weight on the oldest lag) for lags `m = 1..L`, and each
/// DOF's velocities newest first in a doubled ring buffer, so the window of lags
/// `1..L` is always one slice. The sum runs in [`DOT_LANES`] interleaved partial sums
/// combined in a fixed order: vectorised, and the same bits in every build profile.
#[derive(Debug, Clone)]
pub struct RadiationMemory {
    kernel: RadiationKernel,
    /// Per entry of `kernel.pairs`: the weights of lags 1..L.
    weights: Vec<Vec<f64>>,
    /// Per DOF: the last `L + 1` velocities, newest first from `start`, stored twice.
    history: [Vec<f64>; 6],
    /// Position of the newest velocity in each DOF's buffer.
    start: usize,
}

/// Partial sums of the history dot product.
const DOT_LANES: usize = 4;

/// `Σ a_k b_k` in [`DOT_LANES`] interleaved partial sums, combined pairwise.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0; DOT_LANES];
    let (a_chunks, b_chunks) = (a.chunks_exact(DOT_LANES), b.chunks_exact(DOT_LANES));
    let tail: f64 = a_chunks
        .remainder()
        .iter()
        .zip(b_chunks.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a_chunks.zip(b_chunks) {
        for k in 0..DOT_LANES {
            lanes[k] += x[k] * y[k];
        }
    }
    (lanes[0] + lanes[2]) + (lanes[1] + lanes[3]) + tail
}

impl RadiationMemory {
    /// Memory at rest (no past motion).
    pub fn new(kernel: RadiationKernel) -> Self {
        let n = kernel.samples.len();
        let dt = kernel.dt_s;
        let weights = kernel
            .pairs
            .iter()
            .map(|&(i, j)| {
                (1..n)
                    .map(|m| {
                        let end = if m + 1 == n { 0.5 } else { 1.0 };
                        end * kernel.samples[m][(i, j)] * dt
                    })
                    .collect()
            })
            .collect();
        // The window holds the newest velocity and its n − 1 lags.
        Self {
            kernel,
            weights,
            history: std::array::from_fn(|_| vec![0.0; 2 * n]),
            start: 0,
        }
    }

    /// Appends the velocity of the newest step (one call per `dt_s`).
    pub fn push(&mut self, velocity: &Vec6) {
        let window = self.history[0].len() / 2;
        self.start = (self.start + window - 1) % window;
        for (j, buffer) in self.history.iter_mut().enumerate() {
            buffer[self.start] = velocity[j];
            buffer[self.start + window] = velocity[j];
        }
    }

    /// The memory force with `current` as the newest velocity (trapezoid rule,
    /// `current` at τ = 0, the stored history at τ = dt, 2dt, …).
    pub fn force(&self, current: &Vec6) -> Vec6 {
        self.history_force() + self.instantaneous_force(current)
    }

    /// The τ = 0 term `½ K(0) ẋ dt` of the trapezoid sum, for the current velocity.
    pub fn instantaneous_force(&self, current: &Vec6) -> Vec6 {
        let mut mu = Vec6::zeros();
        for &(i, j) in &self.kernel.pairs {
            mu[i] += 0.5 * self.kernel.samples[0][(i, j)] * current[j] * self.kernel.dt_s;
        }
        mu
    }

    /// The part of the memory force from the stored history (τ ≥ dt): constant within
    /// one step, so an integrator computes it once per step.
    pub fn history_force(&self) -> Vec6 {
        // The newest stored velocity is the current time's (the τ = 0 term, which the
        // caller supplies at its stage velocity); lags 1..L follow it.
        let mut mu = Vec6::zeros();
        for (&(i, j), w) in self.kernel.pairs.iter().zip(&self.weights) {
            let lags = &self.history[j][self.start + 1..self.start + 1 + w.len()];
            mu[i] += dot(w, lags);
        }
        mu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_transform_of_a_triangle_is_exact() {
        // B = triangle 0 → 1 → 0 on ω ∈ [0, 2]: the exact piecewise formula against a
        // fine midpoint quadrature at t = 0.7 s.
        let nodes = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)];
        let t = 0.7_f64;
        let n = 200_000;
        let h = 2.0 / n as f64;
        let quad: f64 = (0..n)
            .map(|i| {
                let w = (i as f64 + 0.5) * h;
                let b = if w < 1.0 { w } else { 2.0 - w };
                b * (w * t).cos() * h
            })
            .sum::<f64>()
            * 2.0
            / PI;
        assert!((cosine_transform(&nodes, t) - quad).abs() < 1e-9);
        assert!((cosine_transform(&nodes, 0.0) - 2.0 / PI).abs() < 1e-15);
    }

    #[test]
    fn history_force_is_the_trapezoid_convolution_of_the_pushed_velocities() {
        // Coupled damping (surge–pitch) so off-diagonal pairs are convolved too.
        let omegas: Vec<f64> = (1..=30).map(|i| 0.07 * i as f64).collect();
        let damping: Vec<Mat6> = omegas
            .iter()
            .map(|w| {
                let mut b = Mat6::identity() * (w * (-w).exp());
                b[(0, 4)] = 0.3 * w * (-w).exp();
                b[(4, 0)] = b[(0, 4)];
                b
            })
            .collect();
        let kernel = RadiationKernel::from_damping(&omegas, &damping, 0.1, 7.0);
        let n = kernel.samples.len();
        let mut memory = RadiationMemory::new(kernel.clone());
        // More pushes than the window, so the ring buffer wraps.
        let velocity = |k: usize| Vec6::from_fn(|j, _| ((k * 7 + j * 3) as f64 * 0.37).sin());
        let pushes = 3 * n + 5;
        for k in 0..pushes {
            memory.push(&velocity(k));
        }
        let newest = pushes - 1;
        let mut expected = Vec6::zeros();
        for &(i, j) in &kernel.pairs {
            for m in 1..n {
                let end = if m + 1 == n { 0.5 } else { 1.0 };
                expected[i] +=
                    end * kernel.samples[m][(i, j)] * velocity(newest - m)[j] * kernel.dt_s;
            }
        }
        assert!(kernel.pairs.contains(&(0, 4)));
        let got = memory.history_force();
        for d in 0..6 {
            assert!(
                (got[d] - expected[d]).abs() <= 1e-12 * expected.amax(),
                "{d}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn memory_of_a_constant_velocity_is_the_kernel_integral() {
        let omegas: Vec<f64> = (1..=40).map(|i| 0.05 * i as f64).collect();
        let damping: Vec<Mat6> = omegas
            .iter()
            .map(|w| Mat6::identity() * (w * (-w).exp()))
            .collect();
        let kernel = RadiationKernel::from_damping(&omegas, &damping, 0.05, 60.0);
        let mut memory = RadiationMemory::new(kernel.clone());
        let v = Vec6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..kernel.samples.len() {
            memory.push(&v);
        }
        let mu = memory.force(&v);
        // ∫₀^T K dt = B(0⁺)·… → for B(0) = 0 the integral of K over all time is 0;
        // over 60 s it is small compared with K(0)·T.
        let k0 = kernel.samples[0][(0, 0)];
        assert!(mu[0].abs() < 0.05 * k0 * 60.0, "{} vs {}", mu[0], k0 * 60.0);
        assert!(kernel.pairs.iter().all(|(i, j)| i == j));
    }
}
