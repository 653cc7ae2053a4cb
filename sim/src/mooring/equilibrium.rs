//! Static equilibrium of a discretised (lumped-mass) line.
//!
//! The quasi-static catenary is the exact shape of the continuous line; the lumped-mass
//! chain of `N` segments has a slightly different equilibrium (it converges to the
//! catenary as `O(1/N²)`). Starting the dynamic line from the catenary would leave a
//! small start-up transient, so the starting state is the chain's own equilibrium,
//! found by Newton's method on the interior node positions:
//! `F_i(r) = T_i u_i − T_{i−1} u_{i−1} − w l₀ ẑ + seabed = 0`.
//! Each segment couples only its two nodes, so the Jacobian is block tridiagonal
//! (3×3 blocks) and each Newton step is an `O(N)` block-Thomas solve. Segment
//! stiffness: `∂(T u)/∂r_{j+1} = (EA/l₀) uuᵀ + (T/ℓ)(I − uuᵀ)`.

use crate::math::{Mat3, Vec3};
use crate::mooring::MooringError;

/// Converged when every node's force residual is below this fraction of a node's
/// submerged weight [-] (for the OC4 lines ≈ 4 mN, a position error far below 1 nm).
const FORCE_TOL_REL: f64 = 1e-7;
/// Newton iteration limit (from the catenary start, 3–6 iterations are typical).
const MAX_ITERATIONS: usize = 60;
/// Line-search halvings per Newton step.
const MAX_HALVINGS: usize = 30;
/// Stiffness added to every diagonal block, relative to `EA/l₀`, so that a slack
/// segment (zero tension, zero stiffness) keeps the Jacobian invertible.
const REGULARISATION_REL: f64 = 1e-9;

/// Node loads that do not depend on the segment forces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StaticConstants {
    /// Submerged weight of an interior node [N].
    pub node_weight_n: f64,
    /// Seabed stiffness of one node `k_b d l₀` [N/m].
    pub seabed_k: f64,
    /// Seabed height [m].
    pub seabed_z: f64,
}

/// Net static force on each interior node (index 0 ↔ node 1).
fn residual(pos: &[Vec3], l0: f64, ea: f64, c: &StaticConstants, out: &mut [Vec3]) -> f64 {
    let n = pos.len() - 1;
    let seg = |j: usize| {
        let d = pos[j + 1] - pos[j];
        let len = d.norm();
        let t = if len > l0 { ea * (len - l0) / l0 } else { 0.0 };
        d * (t / len)
    };
    let mut worst: f64 = 0.0;
    let mut below = seg(0);
    for i in 1..n {
        let above = seg(i);
        let mut f = above - below;
        f.z -= c.node_weight_n;
        let depth = c.seabed_z - pos[i].z;
        if depth > 0.0 {
            f.z += c.seabed_k * depth;
        }
        out[i - 1] = f;
        worst = worst.max(f.amax());
        below = above;
    }
    worst
}

/// Largest nodal force residual [N] of the chain in `pos` (scratch: one per interior node).
pub(crate) fn residual_norm(
    pos: &[Vec3],
    l0: f64,
    ea: f64,
    c: &StaticConstants,
    scratch: &mut [Vec3],
) -> f64 {
    if pos.len() < 3 {
        return 0.0;
    }
    residual(pos, l0, ea, c, scratch)
}

/// Segment stiffness `∂(T u)/∂r_{j+1}`.
fn segment_stiffness(pos: &[Vec3], j: usize, l0: f64, ea: f64) -> Mat3 {
    let d = pos[j + 1] - pos[j];
    let len = d.norm();
    if len <= l0 {
        return Mat3::zeros();
    }
    let u = d / len;
    let uu = u * u.transpose();
    let t = ea * (len - l0) / l0;
    uu * (ea / l0) + (Mat3::identity() - uu) * (t / len)
}

/// Moves the interior nodes of `pos` (anchor and fairlead fixed) to the static
/// equilibrium of the chain.
///
/// # Errors
/// [`MooringError::NotConverged`] if Newton's method stalls.
pub(crate) fn settle_static(
    pos: &mut [Vec3],
    l0: f64,
    ea: f64,
    c: &StaticConstants,
) -> Result<(), MooringError> {
    let n = pos.len() - 1;
    if n < 2 {
        return Ok(());
    }
    let m = n - 1; // interior nodes
    let tol = FORCE_TOL_REL * c.node_weight_n;
    let reg = Mat3::identity() * (REGULARISATION_REL * ea / l0);
    let mut f = vec![Vec3::zeros(); m];
    let mut trial = pos.to_vec();
    let mut f_trial = vec![Vec3::zeros(); m];
    let mut diag = vec![Mat3::zeros(); m];
    let mut upper = vec![Mat3::zeros(); m];
    let mut rhs = vec![Vec3::zeros(); m];
    let mut worst = residual(pos, l0, ea, c, &mut f);
    for _ in 0..MAX_ITERATIONS {
        if worst < tol {
            return Ok(());
        }
        // Jacobian blocks of interior node k = i − 1: lower (k, k−1) = K_{i−1},
        // diagonal −K_i − K_{i−1} − seabed, upper (k, k+1) = K_i.
        let mut k_below = segment_stiffness(pos, 0, l0, ea);
        for k in 0..m {
            let i = k + 1;
            let k_above = segment_stiffness(pos, i, l0, ea);
            let mut b = -k_above - k_below - reg;
            if pos[i].z < c.seabed_z {
                b[(2, 2)] -= c.seabed_k;
            }
            diag[k] = b;
            upper[k] = k_above;
            rhs[k] = -f[k];
            k_below = k_above;
        }
        // Block Thomas: lower block of row k is upper block of row k−1 (symmetric).
        for k in 0..m {
            if k > 0 {
                let lower = upper[k - 1];
                let prev_inv_upper = diag[k - 1]; // holds D'_{k−1}⁻¹·C_{k−1}
                let prev_rhs = rhs[k - 1];
                diag[k] -= lower * prev_inv_upper;
                rhs[k] -= lower * prev_rhs;
            }
            let inv = diag[k].try_inverse().ok_or(MooringError::NotConverged {
                what: "lumped-line static equilibrium (singular Jacobian)",
                iterations: 0,
                residual: worst,
            })?;
            diag[k] = inv * upper[k];
            rhs[k] = inv * rhs[k];
        }
        for k in (0..m.saturating_sub(1)).rev() {
            let next = rhs[k + 1];
            rhs[k] -= diag[k] * next;
        }
        // Backtracking on the largest nodal residual.
        let mut step = 1.0;
        let mut accepted = false;
        for _ in 0..MAX_HALVINGS {
            for k in 0..m {
                trial[k + 1] = pos[k + 1] + rhs[k] * step;
            }
            let w = residual(&trial, l0, ea, c, &mut f_trial);
            if w.is_finite() && w < worst {
                pos.copy_from_slice(&trial);
                f.copy_from_slice(&f_trial);
                worst = w;
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    if worst < tol {
        Ok(())
    } else {
        Err(MooringError::NotConverged {
            what: "lumped-line static equilibrium",
            iterations: MAX_ITERATIONS,
            residual: worst,
        })
    }
}
