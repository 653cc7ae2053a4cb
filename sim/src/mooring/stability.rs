//! The stability limit of the lumped-mass line's integrator: leapfrog with the
//! damping force evaluated from a second-order velocity estimate, applied to the
//! model problem `ẍ = −Ω²x − γẋ` of a line's stiffest mode. The limit is found by
//! bisection on the spectral radius of one step (a cubic's roots), so the line can
//! take the largest step that stays stable for its axial and seabed modes.

use crate::math::Mat3;

/// Spectral radius of one leapfrog step with the damping-velocity estimate applied to
/// `ẍ = −Ω²x − γẋ`, state `(x_n, v_{n−½}, v_{n−3/2})`: the roots of
/// `z³ + (h²Ω² + 1.5γh − 2) z² + (1 − 2γh) z + 0.5γh`.
fn spectral_radius(omega2: f64, gamma: f64, h: f64) -> f64 {
    let (a, b, c) = (
        h * h * omega2 + 1.5 * gamma * h - 2.0,
        1.0 - 2.0 * gamma * h,
        0.5 * gamma * h,
    );
    let companion = Mat3::new(-a, -b, -c, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    companion
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Bisection steps for the stability limit (relative precision 2⁻⁶⁰).
const STABILITY_BISECTIONS: usize = 60;
/// Spectral radius accepted as stable: 1 plus round-off of the eigenvalue solve.
const STABLE_RADIUS: f64 = 1.0 + 1e-9;

/// Largest stable step `h` [s] of the line integrator for `ẍ = −Ω²x − γẋ`.
pub(crate) fn limit(omega2: f64, gamma: f64) -> f64 {
    if omega2 <= 0.0 && gamma <= 0.0 {
        return f64::INFINITY;
    }
    // The undamped limit is Ωh = 2 and damping only lowers it; γh = 1 bounds the
    // pure-damping case. Start above both and bisect.
    let mut hi = if omega2 > 0.0 {
        2.0 / omega2.sqrt()
    } else {
        0.0
    }
    .max(if gamma > 0.0 { 1.0 / gamma } else { 0.0 })
        * 1.01;
    let mut lo = 0.0;
    for _ in 0..STABILITY_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if spectral_radius(omega2, gamma, mid) <= STABLE_RADIUS {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_limit_matches_the_analytic_bounds() {
        // Undamped leapfrog: Ωh < 2 exactly.
        assert!((limit(4.0, 0.0) - 1.0).abs() < 1e-6);
        // Critically damped (γ = 2Ω) with the velocity estimate: Ωh < 0.4722
        // (independent evaluation of the cubic's roots with numpy).
        let omega = 10.0_f64;
        let h = limit(omega * omega, 2.0 * omega);
        assert!((omega * h - 0.4722).abs() < 2e-3, "{}", omega * h);
        // Just inside the limit the radius is ≤ 1, just outside it is > 1.
        assert!(spectral_radius(omega * omega, 2.0 * omega, 0.99 * h) <= 1.0 + 1e-9);
        assert!(spectral_radius(omega * omega, 2.0 * omega, 1.05 * h) > 1.0);
    }
}
