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
fn cosine_transform(nodes: &[(f64, f64)], t: f64) -> f64 {
    let mut sum = 0.0;
    for pair in nodes.windows(2) {
        let ((w0, b0), (w1, b1)) = (pair[0], pair[1]);
        if w1 <= w0 {
            continue;
        }
        if t == 0.0 {
            sum += 0.5 * (b0 + b1) * (w1 - w0);
            continue;
        }
        let slope = (b1 - b0) / (w1 - w0);
        let antiderivative =
            |w: f64, b: f64| b * (w * t).sin() / t + slope * (w * t).cos() / (t * t);
        sum += antiderivative(w1, b1) - antiderivative(w0, b0);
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
        for i in 0..6 {
            for j in 0..6 {
                let nodes = tapered_nodes(omegas, damping, i, j);
                for (m, s) in samples.iter_mut().enumerate() {
                    let v = cosine_transform(&nodes, m as f64 * dt_s);
                    s[(i, j)] = v;
                    peaks[(i, j)] = f64::max(peaks[(i, j)], v.abs());
                }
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
#[derive(Debug, Clone)]
pub struct RadiationMemory {
    kernel: RadiationKernel,
    /// Ring buffer of velocities, newest at `head`.
    history: Vec<Vec6>,
    head: usize,
}

impl RadiationMemory {
    /// Memory at rest (no past motion).
    pub fn new(kernel: RadiationKernel) -> Self {
        let n = kernel.samples.len();
        Self {
            kernel,
            history: vec![Vec6::zeros(); n],
            head: 0,
        }
    }

    /// Appends the velocity of the newest step (one call per `dt_s`).
    pub fn push(&mut self, velocity: &Vec6) {
        self.head = (self.head + 1) % self.history.len();
        self.history[self.head] = *velocity;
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
        let n = self.history.len();
        let dt = self.kernel.dt_s;
        // history[head] is the velocity at the current time (the τ = 0 term, which the
        // caller supplies at its stage velocity); lag m ≥ 1 sits at (head − m) mod n.
        let mut mu = Vec6::zeros();
        for &(i, j) in &self.kernel.pairs {
            let k = &self.kernel.samples;
            let mut sum = 0.0;
            for (m, km) in k.iter().enumerate().skip(1) {
                let idx = if m <= self.head {
                    self.head - m
                } else {
                    self.head + n - m
                };
                sum += km[(i, j)] * self.history[idx][j];
            }
            // Trapezoid end weight on the oldest sample.
            let last = if n - 1 <= self.head {
                self.head - (n - 1)
            } else {
                self.head + 1
            };
            sum -= 0.5 * k[n - 1][(i, j)] * self.history[last][j];
            mu[i] += sum * dt;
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
