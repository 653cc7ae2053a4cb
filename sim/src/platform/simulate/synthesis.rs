//! Sums of wave components on a record's time grid, for every channel at once:
//! `y_r(k·dt) = Re Σ_c C_rc e^{−i(ω_c k·dt + ε_c)}` for the excitation, the drift's
//! two sums and the water velocity at every Morison point.
//!
//! The frequencies are drawn inside their bins (crate::waves), not on a Fourier grid,
//! so an inverse FFT does not apply; the sum is a real matrix product instead,
//! `Y = A·P` with `A_{r,2c} = Re C_rc`, `A_{r,2c+1} = −Im C_rc` and `P` the phasors'
//! real and imaginary parts over a block of [`TIME_BLOCK`] samples. Each block starts
//! from phasors evaluated exactly (no drift of the recurrence over a long record) and
//! rotates them by `e^{−iω dt}` inside it. The product runs in register tiles of
//! [`ROW_TILE`] channels × [`TIME_TILE`] samples, accumulated over the components in a
//! fixed order, vectorised by the compiler at the widest vector width the CPU has
//! (`pulp`'s run-time dispatch). Every output is the same sequential sum whatever the
//! width or build profile (no fused multiply-add: Rust never contracts), so a farm of
//! mixed machines and builds records identical bits.

use num_complex::Complex64;

/// Samples per block of phasors (the block, ~2·components·64 doubles, stays in cache).
const TIME_BLOCK: usize = 64;
/// Channels per register tile.
const ROW_TILE: usize = 4;
/// Samples per register tile (4 × 8 accumulators: 8 AVX2 or 4 AVX-512 registers).
const TIME_TILE: usize = 8;

/// One block's product `Y = A·P` in register tiles.
struct Tiles<'a> {
    /// A packed per row tile (see [`component_sums`]).
    a: &'a [[f64; ROW_TILE]],
    /// P packed per time tile.
    p: &'a [[f64; TIME_TILE]],
    /// Terms per row (2 × components).
    depth: usize,
    /// Channels.
    rows: usize,
    /// Samples in the block.
    len: usize,
}

impl Tiles<'_> {
    /// Writes the block's samples into `out[r][k0..k0 + len]`. Each output is one
    /// sequential sum over the terms (products rounded, then added, never fused):
    /// the bits do not depend on the vector width the caller dispatches to.
    #[inline(always)]
    fn multiply(&self, out: &mut [Vec<f64>], k0: usize) {
        let (depth, rows, len) = (self.depth, self.rows, self.len);
        for (rt, a_tile) in self.a.chunks_exact(depth).enumerate() {
            let time_tiles = self
                .p
                .chunks_exact(depth)
                .enumerate()
                .take(len.div_ceil(TIME_TILE));
            for (bt, p_tile) in time_tiles {
                let mut acc = [[0.0; TIME_TILE]; ROW_TILE];
                for (av, pv) in a_tile.iter().zip(p_tile) {
                    for (acc_row, a_r) in acc.iter_mut().zip(av) {
                        for (acc_t, p_t) in acc_row.iter_mut().zip(pv) {
                            *acc_t += a_r * p_t;
                        }
                    }
                }
                let (r0, b0) = (rt * ROW_TILE, bt * TIME_TILE);
                for (r, acc_row) in acc.iter().enumerate().take(rows - r0) {
                    let dest = &mut out[r0 + r][k0 + b0..];
                    for (t, v) in acc_row.iter().enumerate().take(len - b0) {
                        dest[t] = *v;
                    }
                }
            }
        }
    }
}

/// `y[r][k] = Re Σ_c coeffs[r][c] e^{−i(omega[c]·k·dt + phase[c])}` for `k = 0..samples`.
pub(super) fn component_sums(
    omega: &[f64],
    phase: &[f64],
    coeffs: &[Vec<Complex64>],
    dt: f64,
    samples: usize,
) -> Vec<Vec<f64>> {
    sums_at(Width::Widest, omega, phase, coeffs, dt, samples)
}

/// Which instruction set the tile product is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Width {
    /// The widest the CPU has, chosen at run time.
    Widest,
    /// The crate's compile-time baseline (SSE2 on x86-64).
    #[cfg_attr(not(test), allow(dead_code))]
    Baseline,
}

/// [`component_sums`] with the tile product at `width`.
fn sums_at(
    width: Width,
    omega: &[f64],
    phase: &[f64],
    coeffs: &[Vec<Complex64>],
    dt: f64,
    samples: usize,
) -> Vec<Vec<f64>> {
    let components = omega.len();
    let depth = 2 * components;
    let rows = coeffs.len();
    let row_tiles = rows.div_ceil(ROW_TILE);
    // A packed per row tile: for each of the 2·components terms, the tile's
    // ROW_TILE coefficients side by side (zero for padding rows).
    let mut a = vec![[0.0; ROW_TILE]; row_tiles * depth];
    for (r, row) in coeffs.iter().enumerate() {
        let tile = &mut a[(r / ROW_TILE) * depth..(r / ROW_TILE + 1) * depth];
        for (c, z) in row.iter().enumerate() {
            tile[2 * c][r % ROW_TILE] = z.re;
            tile[2 * c + 1][r % ROW_TILE] = -z.im;
        }
    }
    let rotation: Vec<(f64, f64)> = omega
        .iter()
        .map(|w| {
            let (s, c) = (w * dt).sin_cos();
            (c, -s)
        })
        .collect();
    let mut out = vec![vec![0.0; samples]; rows];
    let arch = pulp::Arch::new();
    let time_tiles = TIME_BLOCK / TIME_TILE;
    // P packed per time tile: for each term, the tile's TIME_TILE phasor parts.
    let mut p = vec![[0.0; TIME_TILE]; time_tiles * depth];
    for k0 in (0..samples).step_by(TIME_BLOCK) {
        let len = TIME_BLOCK.min(samples - k0);
        let t0 = k0 as f64 * dt;
        for c in 0..components {
            let (s, co) = (omega[c] * t0 + phase[c]).sin_cos();
            let (mut re, mut im) = (co, -s);
            let (rr, ri) = rotation[c];
            for b in 0..len.div_ceil(TIME_TILE) * TIME_TILE {
                let tile = (b / TIME_TILE) * depth;
                p[tile + 2 * c][b % TIME_TILE] = re;
                p[tile + 2 * c + 1][b % TIME_TILE] = im;
                (re, im) = (re * rr - im * ri, re * ri + im * rr);
            }
        }
        let tiles = Tiles {
            a: &a,
            p: &p,
            depth,
            rows,
            len,
        };
        let block = &mut out;
        match width {
            Width::Widest => arch.dispatch(|| tiles.multiply(block, k0)),
            Width::Baseline => tiles.multiply(block, k0),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test's components — frequencies `ω₀ + Δω·c`, phases `Δε·c` — and its rows of
    /// coefficients `coeff(r, c)`.
    fn inputs(
        components: usize,
        (omega0, domega, dphase): (f64, f64, f64),
        rows: usize,
        coeff: impl Fn(usize, usize) -> Complex64,
    ) -> (Vec<f64>, Vec<f64>, Vec<Vec<Complex64>>) {
        let omega = (0..components)
            .map(|c| omega0 + domega * c as f64)
            .collect();
        let phase = (0..components).map(|c| dphase * c as f64).collect();
        let coeffs = (0..rows)
            .map(|r| (0..components).map(|c| coeff(r, c)).collect())
            .collect();
        (omega, phase, coeffs)
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let (omega, phase, coeffs) = inputs(13, (0.2, 0.13, 0.9), 6, |r, c| {
            Complex64::new((r + 1) as f64 / (c + 1) as f64, 0.1 * c as f64)
        });
        let dispatched = component_sums(&omega, &phase, &coeffs, 0.025, 2 * TIME_BLOCK + 3);
        // The same product compiled for the crate's baseline instruction set.
        let plain = sums_at(
            Width::Baseline,
            &omega,
            &phase,
            &coeffs,
            0.025,
            2 * TIME_BLOCK + 3,
        );
        let bits = |y: &Vec<Vec<f64>>| y.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dispatched), bits(&plain));
    }

    #[test]
    fn sums_match_the_direct_sum_of_cosines() {
        // Three channels over 7 components and a record that is not a whole number of
        // blocks or tiles, against Σ |C| cos(ωt + ε − arg C) term by term.
        let (omega, phase, coeffs) = inputs(7, (0.3, 0.41, 1.7), 3, |r, c| {
            Complex64::new((r + c) as f64 * 0.5 - 1.0, (r * c) as f64 * 0.2)
        });
        let (dt, samples) = (0.05, 3 * TIME_BLOCK + 7);
        let y = component_sums(&omega, &phase, &coeffs, dt, samples);
        for (r, row) in coeffs.iter().enumerate() {
            for k in [0, 1, TIME_BLOCK - 1, TIME_BLOCK, samples - 1] {
                let t = k as f64 * dt;
                let direct: f64 = row
                    .iter()
                    .zip(omega.iter().zip(&phase))
                    .map(|(z, (w, e))| z.norm() * (w * t + e - z.arg()).cos())
                    .sum();
                assert!(
                    (y[r][k] - direct).abs() < 1e-12,
                    "row {r}, sample {k}: {} vs {direct}",
                    y[r][k]
                );
            }
        }
    }
}
