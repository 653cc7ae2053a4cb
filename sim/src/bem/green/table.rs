//! Interpolation table of the infinite-depth wave term, built once per process.
//!
//! Tabulated on a graded grid in `(r, z)` — geometric near the singular corner
//! `r = z = 0`, uniform where the Bessel oscillations need resolution — are the four
//! real functions
//! ```text
//! v₀ = Re 𝒢⁺ − S,        S   = −2 e^{z} ln((d − z)/2)          (d = √(r² + z²))
//! v₁ = Re ∂𝒢⁺/∂r − S_r,  S_r = −2 e^{z} r / (d (d − z))
//! v₂ = Im 𝒢⁺ = 2π e^{z} J₀(r),   v₃ = Im ∂𝒢⁺/∂r = −2π e^{z} J₁(r)
//! ```
//! `S` is the logarithmic free-surface singularity of `𝒢⁺` (the `P` term of Wu et al.
//! 2017, docs/bem.md §2.3c), so `v₀`, `v₁` are bounded and continuous; they are
//! interpolated by tensor-product cubic Lagrange polynomials on the 4×4 surrounding
//! nodes, and `S`, `S_r` are added back exactly. Outside the table the slow reference
//! evaluator is used ([`super::exact`]). Measured error against the reference: see the
//! tests (below 1e-5 absolute on the docs/bem.md points).

use std::sync::OnceLock;

use num_complex::Complex64;

use super::exact::{RadialPart, WaveTerm, wave_term_exact};
use crate::bem::quadrature::adaptive;

/// Largest tabulated `r = k R_h` (OC4 at ω = 3 rad/s, 70 m apart: kR ≈ 64).
pub const TABLE_R_MAX: f64 = 100.0;
/// Deepest tabulated `|z| = k |x₃ + ξ₃|`.
pub const TABLE_Z_MAX: f64 = 60.0;
/// First non-zero node of both graded axes.
const FIRST_NODE: f64 = 1e-4;
/// Growth ratio of the geometric part of the r axis.
const R_RATIO: f64 = 1.06;
/// Spacing of the uniform part of the r axis (≈ 63 nodes per Bessel period 2π).
const R_UNIFORM_STEP: f64 = 0.1;
/// Growth ratio of the geometric part of the z axis near z = 0.
const Z_RATIO: f64 = 1.1;
/// Uniform z spacing once reached, kept until |z| = Z_UNIFORM_END.
const Z_UNIFORM_STEP: f64 = 0.1;
/// End of the uniform z part; beyond it the spacing grows by Z_FAR_RATIO
/// (e^{z} < 2e-2 there, the functions are smooth and decaying).
const Z_UNIFORM_END: f64 = 4.0;
/// Growth ratio of the far z part.
const Z_FAR_RATIO: f64 = 1.05;

/// Relative tolerance of each accumulated z-segment integral.
const COLUMN_TOL_REL: f64 = 1e-14;
/// Euler–Mascheroni constant.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// Graded axis: 0, then geometric from FIRST_NODE with `ratio` until the spacing
/// reaches `step`, then uniform `step` until `uniform_end`, then geometric with
/// `far_ratio` until `end`.
fn axis(ratio: f64, step: f64, uniform_end: f64, far_ratio: f64, end: f64) -> Vec<f64> {
    let mut nodes = vec![0.0, FIRST_NODE];
    let mut x = FIRST_NODE;
    while x * (ratio - 1.0) < step {
        x *= ratio;
        nodes.push(x);
    }
    while x < uniform_end {
        x += step;
        nodes.push(x);
    }
    let mut h = step;
    while x < end {
        h *= far_ratio;
        x += h;
        nodes.push(x);
    }
    nodes
}

/// The logarithmic singular parts `(S, S_r)` removed before tabulating.
#[inline]
fn singular(r: f64, z: f64) -> (f64, f64) {
    // r, |z| ≤ a few hundred here: no overflow for `hypot` to guard against, and the
    // square root is a third of its cost in the assembly's inner loop.
    let d = (r * r + z * z).sqrt();
    let dz = d - z; // ≥ 0, zero only at the origin
    if dz <= 0.0 {
        return (0.0, 0.0);
    }
    let ez = z.exp();
    let s = -2.0 * ez * (0.5 * dz).ln();
    let s_r = if r == 0.0 {
        0.0
    } else {
        -2.0 * ez * r / (d * dz)
    };
    (s, s_r)
}

/// One r-column of the table: the remainder integrals of the F-form accumulate from
/// node to node along z, so each node costs one short adaptive integral.
fn column(r: f64, z_abs: &[f64]) -> Vec<[f64; 4]> {
    let radial = RadialPart::new(r);
    let (mut rem0, mut rem1, mut y_prev) = (0.0, 0.0, 0.0);
    z_abs
        .iter()
        .map(|&y| {
            // Tolerance relative to the size of the accumulated integrals (~e^y).
            let tol = COLUMN_TOL_REL * y.exp().max(1.0);
            rem0 += adaptive(&|t: f64| radial.integrand0(t), y_prev, y, tol);
            rem1 += adaptive(&|t: f64| radial.integrand1(t), y_prev, y, tol);
            y_prev = y;
            if r == 0.0 && y == 0.0 {
                // Limits at the corner: v₀ → −2γ, v₁ → 0 (docs/bem.md §2.1 expansion).
                return [-2.0 * EULER_GAMMA, 0.0, 2.0 * std::f64::consts::PI, 0.0];
            }
            let w = radial.combine(y, rem0, rem1);
            let (s, s_r) = singular(r, -y);
            [w.g.re - s, w.dg_dr.re - s_r, w.g.im, w.dg_dr.im]
        })
        .collect()
}

/// Columns (r nodes) built together, on first use: a run only pays for the `k R_h`
/// its frequencies and hull reach (the OC4 up to ω = 2 rad/s: about a quarter of
/// the table).
const BLOCK_COLUMNS: usize = 32;

/// The table: axes and, per block of r-columns, the four regularised functions at
/// every node (row-major in r).
pub struct WaveTable {
    r: Axis,
    /// |z| nodes (positive, increasing).
    z: Axis,
    blocks: Vec<OnceLock<Vec<[f64; 4]>>>,
}

impl WaveTable {
    fn build() -> Self {
        let r = Axis::new(axis(R_RATIO, R_UNIFORM_STEP, TABLE_R_MAX, 1.0, TABLE_R_MAX));
        let z = Axis::new(axis(
            Z_RATIO,
            Z_UNIFORM_STEP,
            Z_UNIFORM_END,
            Z_FAR_RATIO,
            TABLE_Z_MAX,
        ));
        let blocks = (0..r.len().div_ceil(BLOCK_COLUMNS))
            .map(|_| OnceLock::new())
            .collect();
        Self { r, z, blocks }
    }

    /// The process-wide table (axes at once, values block by block on first use).
    pub fn global() -> &'static WaveTable {
        static TABLE: OnceLock<WaveTable> = OnceLock::new();
        TABLE.get_or_init(WaveTable::build)
    }

    /// The values of r-column `i` at every z node. A block is built sequentially by
    /// the first thread that needs it (a parallel build inside rayon tasks could steal
    /// a task that waits on the same block: a deadlock); each column is a function of
    /// its own r alone, so the values do not depend on which thread built them.
    fn column_values(&self, i: usize) -> &[[f64; 4]] {
        let nz = self.z.len();
        let b = i / BLOCK_COLUMNS;
        let block = self.blocks[b].get_or_init(|| {
            let start = b * BLOCK_COLUMNS;
            let end = (start + BLOCK_COLUMNS).min(self.r.len());
            self.r.nodes[start..end]
                .iter()
                .flat_map(|&ri| column(ri, &self.z.nodes))
                .collect()
        });
        let offset = (i % BLOCK_COLUMNS) * nz;
        &block[offset..offset + nz]
    }

    /// Number of nodes (r, z).
    pub fn shape(&self) -> (usize, usize) {
        (self.r.len(), self.z.len())
    }

    /// `𝒢⁺(r, z)` and `∂𝒢⁺/∂r`; `r ≥ 0`, `z ≤ 0`, not both zero.
    pub fn eval(&self, r: f64, z: f64) -> WaveTerm {
        let zabs = -z;
        if r > TABLE_R_MAX || zabs > TABLE_Z_MAX {
            return wave_term_exact(r, z);
        }
        let (ir, wr) = self.r.stencil(r);
        let (iz, wz) = self.z.stencil(zabs);
        let mut acc = [0.0; 4];
        for (a, wa) in wr.iter().enumerate() {
            let column = &self.column_values(ir + a)[iz..iz + 4];
            for (v, wb) in column.iter().zip(&wz) {
                let w = wa * wb;
                acc[0] += w * v[0];
                acc[1] += w * v[1];
                acc[2] += w * v[2];
                acc[3] += w * v[3];
            }
        }
        let (s, s_r) = singular(r, z);
        WaveTerm {
            g: Complex64::new(acc[0] + s, acc[2]),
            dg_dr: Complex64::new(acc[1] + s_r, acc[3]),
        }
    }
}

/// Bits of an `f64` dropped to form a guide key: what is left is the exponent and the
/// top 8 bits of the mantissa, so a key's bucket spans 2⁻⁸ (0.4 %) of its value — less
/// than one step of the geometric parts (5–10 %), a few nodes of the uniform part.
const GUIDE_SHIFT: u32 = 44;

/// A graded axis with what the interpolation needs precomputed: a guide from the
/// float's leading bits to the cell at its bucket's lower edge (a cell is then one
/// load and a step or two forward, at any grading), and, for every 4-node stencil,
/// the reciprocals of the Lagrange denominators.
struct Axis {
    nodes: Vec<f64>,
    /// `1/Π_{m≠j}(p_j − p_m)` for the stencil starting at each node.
    inverse_denominators: Vec<[f64; 4]>,
    /// `guide[key − first_key]`: the cell of the smallest value with that key.
    guide: Vec<u32>,
    first_key: u64,
}

impl Axis {
    /// An axis of increasing nodes from 0 (at least five).
    fn new(nodes: Vec<f64>) -> Self {
        let inverse_denominators = (0..nodes.len() - 3)
            .map(|first| {
                let p = &nodes[first..first + 4];
                std::array::from_fn(|j| {
                    1.0 / (0..4)
                        .filter(|&m| m != j)
                        .map(|m| p[j] - p[m])
                        .product::<f64>()
                })
            })
            .collect();
        let bisect = |x: f64| nodes.partition_point(|&v| v <= x).saturating_sub(1);
        let first_key = nodes[1].to_bits() >> GUIDE_SHIFT;
        let last_key = nodes[nodes.len() - 1].to_bits() >> GUIDE_SHIFT;
        let guide = (first_key..=last_key)
            .map(|key| bisect(f64::from_bits(key << GUIDE_SHIFT)) as u32)
            .collect();
        Self {
            nodes,
            inverse_denominators,
            guide,
            first_key,
        }
    }

    fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The last node at or below `x` (0 below the first, the last above the end).
    fn cell(&self, x: f64) -> usize {
        let n = &self.nodes;
        if x.is_nan() || x < n[1] {
            return 0;
        }
        if x >= n[n.len() - 1] {
            return n.len() - 1;
        }
        let mut i = self.guide[((x.to_bits() >> GUIDE_SHIFT) - self.first_key) as usize] as usize;
        while n[i + 1] <= x {
            i += 1;
        }
        i
    }

    /// Cubic Lagrange stencil around `x`: first node index and the four weights.
    #[inline]
    fn stencil(&self, x: f64) -> (usize, [f64; 4]) {
        let first = self.cell(x).saturating_sub(1).min(self.len() - 4);
        let p = &self.nodes[first..first + 4];
        let d = [x - p[0], x - p[1], x - p[2], x - p[3]];
        let inv = &self.inverse_denominators[first];
        (
            first,
            [
                inv[0] * d[1] * d[2] * d[3],
                inv[1] * d[0] * d[2] * d[3],
                inv[2] * d[0] * d[1] * d[3],
                inv[3] * d[0] * d[1] * d[2],
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_cells_and_weights_match_bisection_and_the_lagrange_formula() {
        // The guide must find the same cell as bisection everywhere
        // (nodes themselves, just below them, between them), and the precomputed
        // weights must be the Lagrange weights (they sum to 1 and reproduce cubics).
        let table = WaveTable::global();
        for axis in [&table.r, &table.z] {
            let n = &axis.nodes;
            let mut xs = vec![0.0, -1.0, n[n.len() - 1] + 1.0];
            for w in n.windows(2) {
                xs.extend([
                    w[0],
                    w[0] + 0.37 * (w[1] - w[0]),
                    w[1] - 1e-13 * w[1].max(1.0),
                ]);
            }
            for x in xs {
                let bisection = n.partition_point(|&v| v <= x).saturating_sub(1);
                assert_eq!(axis.cell(x), bisection, "x = {x}");
                if x < 0.0 || x > n[n.len() - 1] {
                    continue; // extrapolation: the cell is all the table uses there
                }
                let (first, w) = axis.stencil(x);
                let p = &n[first..first + 4];
                let cubic = |t: f64| 0.3 - t + 0.2 * t * t - 0.01 * t * t * t;
                let interpolated: f64 = (0..4).map(|j| w[j] * cubic(p[j])).sum();
                let scale = 1.0 + cubic(x).abs() + x.abs().powi(3);
                assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-9, "x = {x}");
                assert!((interpolated - cubic(x)).abs() < 1e-9 * scale, "x = {x}");
            }
        }
    }

    /// Interpolation tolerance against the reference evaluator: the relative
    /// cubic-interpolation error is ~(h/L)⁴ with h/L ≤ 0.06 near the corner.
    const TABLE_TOL: f64 = 1e-5;

    #[test]
    fn table_matches_the_reference_evaluator_between_nodes() {
        let table = WaveTable::global();
        // Points between nodes across the domain, including near the corner.
        let mut worst: f64 = 0.0;
        for &r in &[3.3e-4, 0.0123, 0.071, 0.49, 1.37, 4.44, 9.87, 33.3, 77.7] {
            for &z in &[-2.7e-4, -0.013, -0.21, -1.11, -3.33, -7.7, -25.0] {
                let a = table.eval(r, z);
                let b = wave_term_exact(r, z);
                let scale = 1.0 + b.g.norm().max(b.dg_dr.norm());
                let err = ((a.g - b.g).norm().max((a.dg_dr - b.dg_dr).norm())) / scale;
                worst = worst.max(err);
                assert!(err < TABLE_TOL, "({r}, {z}): {a:?} vs {b:?}");
            }
        }
        assert!(worst > 0.0);
    }

    #[test]
    fn table_reproduces_the_bem_reference_values() {
        let table = WaveTable::global();
        for [r, z, re, im, dre, dim] in super::super::exact::tests::REFERENCE {
            let w = table.eval(r, z);
            assert!(
                (w.g.re - re).abs() < 1e-5,
                "Re G({r},{z}) {} vs {re}",
                w.g.re
            );
            assert!((w.g.im - im).abs() < 1e-5);
            assert!((w.dg_dr.re - dre).abs() < 1e-5 * (1.0 + dre.abs()));
            assert!((w.dg_dr.im - dim).abs() < 1e-5);
        }
    }
}
