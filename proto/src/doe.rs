//! Design of experiments: the full-factorial grid and Latin-hypercube sampling.
//!
//! The paper (section 3.1.2) samples 10 stiffness-reduction levels per line in 10 %
//! steps (0 %, 10 %, …, 90 %) for all three lines — 1,000 training cases — and draws
//! 100 more with Latin-hypercube sampling (LHS) for testing. Both are deterministic:
//! the grid has a fixed order, the LHS depends only on its seed.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Case, CaseKind, LINE_COUNT, Reductions, StiffnessReduction};

/// Levels per line of the paper's grid.
pub const GRID_LEVELS_PER_LINE: u32 = 10;
/// Number of LHS test cases in the paper.
pub const LHS_CASES: u32 = 100;
/// Default LHS seed.
pub const DEFAULT_LHS_SEED: u64 = 2024;

/// Reduction of grid level `i` of `levels`: evenly spaced on `[0, MAX]`
/// (10 levels → 0, 0.1, …, 0.9). Computed as `(i·9/(levels−1))/10` so that the paper's
/// levels are the nearest doubles to 0.1·i.
fn grid_level(i: u32, levels: u32) -> f64 {
    if levels <= 1 {
        return 0.0;
    }
    let tenths = f64::from(i) * (StiffnessReduction::MAX * 10.0) / f64::from(levels - 1);
    tenths / 10.0
}

/// The full-factorial grid with `levels` per line, `levels³` cases.
///
/// Order: line 1 varies slowest, line 3 fastest, so case `index = i1·L² + i2·L + i3`.
pub fn full_factorial_grid(levels: u32) -> Vec<Case> {
    let mut cases = Vec::with_capacity((levels as usize).pow(3));
    for i1 in 0..levels {
        for i2 in 0..levels {
            for i3 in 0..levels {
                let index = (i1 * levels + i2) * levels + i3;
                let fractions = [i1, i2, i3].map(|i| grid_level(i, levels));
                // Grid levels lie in [0, MAX] by construction.
                let reductions = Reductions(
                    fractions
                        .map(|f| StiffnessReduction::new(f).unwrap_or(StiffnessReduction::INTACT)),
                );
                cases.push(Case {
                    kind: CaseKind::Grid,
                    index,
                    reductions,
                });
            }
        }
    }
    cases
}

/// `n` Latin-hypercube cases in `[0, MAX]³` from `seed`.
///
/// Each dimension's range is cut into `n` equal strata; every stratum holds exactly
/// one sample per dimension, placed uniformly inside it, and the strata are paired
/// across dimensions by independent random permutations (McKay, Beckman & Conover
/// 1979). ChaCha8 makes the samples identical on every platform.
pub fn latin_hypercube(n: u32, seed: u64) -> Vec<Case> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n_us = n as usize;
    let mut columns = [(); LINE_COUNT].map(|()| Vec::with_capacity(n_us));
    for column in &mut columns {
        let mut strata: Vec<u32> = (0..n).collect();
        strata.shuffle(&mut rng);
        for stratum in strata {
            let u: f64 = rng.random();
            column.push((f64::from(stratum) + u) / f64::from(n) * StiffnessReduction::MAX);
        }
    }
    (0..n_us)
        .map(|k| {
            let fractions = [columns[0][k], columns[1][k], columns[2][k]];
            // (stratum + u)/n with u in [0, 1) stays inside [0, MAX).
            let reductions = Reductions(
                fractions.map(|f| StiffnessReduction::new(f).unwrap_or(StiffnessReduction::INTACT)),
            );
            Case {
                kind: CaseKind::Lhs,
                index: k as u32,
                reductions,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn paper_grid_has_1000_cases_in_10_percent_steps_in_stable_order() {
        let grid = full_factorial_grid(GRID_LEVELS_PER_LINE);
        assert_eq!(grid.len(), 1000);
        assert_eq!(grid[0].reductions.as_fractions(), [0.0, 0.0, 0.0]);
        assert_eq!(grid[1].reductions.as_fractions(), [0.0, 0.0, 0.1]);
        assert_eq!(grid[10].reductions.as_fractions(), [0.0, 0.1, 0.0]);
        assert_eq!(grid[999].reductions.as_fractions(), [0.9, 0.9, 0.9]);
        assert_eq!(grid[123].reductions.as_fractions(), [0.1, 0.2, 0.3]);
        for (k, c) in grid.iter().enumerate() {
            assert_eq!(c.index as usize, k);
            assert_eq!(c.kind, CaseKind::Grid);
        }
        // All distinct.
        let mut keys: Vec<[u64; 3]> = grid
            .iter()
            .map(|c| c.reductions.as_fractions().map(f64::to_bits))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), 1000);
    }

    #[test]
    fn small_grid_spans_the_range() {
        let levels: Vec<f64> = (0..4).map(|i| grid_level(i, 4)).collect();
        assert_eq!(levels, vec![0.0, 0.3, 0.6, 0.9]);
    }

    #[test]
    fn lhs_is_reproducible_and_seed_dependent() {
        assert_eq!(latin_hypercube(100, 7), latin_hypercube(100, 7));
        assert_ne!(latin_hypercube(100, 7), latin_hypercube(100, 8));
    }

    proptest! {
        #[test]
        fn lhs_has_one_sample_per_stratum_per_dimension(n in 1u32..200, seed in any::<u64>()) {
            let cases = latin_hypercube(n, seed);
            prop_assert_eq!(cases.len(), n as usize);
            for dim in 0..LINE_COUNT {
                let mut hit = vec![false; n as usize];
                for c in &cases {
                    let f = c.reductions.as_fractions()[dim];
                    prop_assert!((0.0..StiffnessReduction::MAX).contains(&f));
                    let stratum = (f / StiffnessReduction::MAX * f64::from(n)).floor() as usize;
                    prop_assert!(!hit[stratum], "stratum {} hit twice", stratum);
                    hit[stratum] = true;
                }
                prop_assert!(hit.iter().all(|&h| h));
            }
        }
    }
}
