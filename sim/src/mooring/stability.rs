//! The stability limit of the lumped-mass line's integrator: leapfrog (kick–drift)
//! for the stiffness with the damping integrated by the trapezoidal rule in the
//! velocity, applied to the model problem `ẍ = −Ω²x − γẋ` of a line's stiffest mode:
//!
//! ```text
//! v_{n+½} = v_{n−½} + h (−Ω² x_n − γ (v_{n−½} + v_{n+½})/2),   x_{n+1} = x_n + h v_{n+½}
//! ```
//!
//! With `α = (1 − γh/2)/(1 + γh/2)` and `β = hΩ²/(1 + γh/2)` one step maps
//! `(x, v)` by `[[1 − hβ, hα], [−β, α]]`: determinant `α ∈ (−1, 1]`, trace
//! `1 + α − hβ`. Both eigenvalues lie in the unit disc iff `|trace| ≤ 1 + det`, i.e.
//! `h²Ω² ≤ 4`: the limit is `hΩ = 2` whatever the damping — the damping that limited
//! an explicit step (the lines' critical internal damping, the seabed's) costs nothing.

/// Largest stable step `h` [s] for a mode of angular frequency² `omega2` [1/s²], for any
/// damping: `2/Ω` (module docs).
pub(crate) fn limit(omega2: f64) -> f64 {
    if omega2 > 0.0 {
        2.0 / omega2.sqrt()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Mat3;

    /// Spectral radius of one step of the scheme on `ẍ = −Ω²x − γẋ`, from the
    /// amplification matrix's eigenvalues (nalgebra), independent of the closed form.
    fn spectral_radius(omega2: f64, gamma: f64, h: f64) -> f64 {
        let alpha = (1.0 - 0.5 * gamma * h) / (1.0 + 0.5 * gamma * h);
        let beta = h * omega2 / (1.0 + 0.5 * gamma * h);
        // A 3×3 with a decoupled zero row keeps to the Mat3 type the crate has.
        let step = Mat3::new(
            1.0 - h * beta,
            h * alpha,
            0.0,
            -beta,
            alpha,
            0.0,
            0.0,
            0.0,
            0.0,
        );
        step.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_limit_is_two_over_omega_for_any_damping() {
        let omega = 10.0_f64;
        let h = limit(omega * omega);
        assert!((omega * h - 2.0).abs() < 1e-12);
        // Undamped, critically damped and the OC4 chain's ratio of internal damping to
        // frequency (γ ≈ 2Ω): stable just inside the limit, unstable just outside.
        for gamma in [0.0, 2.0 * omega, 20.0 * omega] {
            assert!(
                spectral_radius(omega * omega, gamma, 0.999 * h) <= 1.0 + 1e-9,
                "γ = {gamma}"
            );
            assert!(
                spectral_radius(omega * omega, gamma, 1.01 * h) > 1.0,
                "γ = {gamma}"
            );
        }
        // Damping shrinks the radius below 1 inside the limit.
        assert!(spectral_radius(omega * omega, 2.0 * omega, 0.5 * h) < 0.99);
        assert!(limit(0.0).is_infinite());
    }
}
