//! Mean wave drift force from the far-field (Kochin) functions (Maruo 1960;
//! Newman 1967), in deep or finite depth.
//!
//! With the Green function `G = −(1/4π)[1/R + …]`, Green's identity gives the far field
//! of the disturbance potential (everything but the incident wave)
//! `Φ_S ≈ −2πik √(2/(πkR)) e^{i(kR − π/4)} e^{kz} H(θ)` with the Kochin function
//! `H(θ) = (1/4π) ∫_S (∂Φ_S/∂n − Φ_S ∂/∂n_ξ) e^{kζ − ik(ξ₁cosθ + ξ₂sinθ)} dS`
//! (Capytaine's normalisation). The disturbance of a body with motion amplitudes `ξ_j`
//! in a unit-amplitude wave of heading β is `H = H_D + Σ_j (−iω ξ_j) H_j` (unit-velocity
//! radiation potentials). Momentum conservation in the far field then gives
//! ```text
//! F̄_x = −2πρω cos β Re H(β) − 2πρk² ∫₀^{2π} |H(θ)|² cos θ dθ     (and y with sin)
//! ```
//! (Capytaine theory manual, "second order forces", deep-water limit; their Kochin
//! function carries an extra factor `i`, hence `Re` here for their `Im`). Energy
//! conservation is the same balance without the angular weights:
//! `−ω Re H(β) = k² ∫|H|² dθ` for a body that absorbs no energy — the tests check it.
//!
//! **Finite depth.** The Kochin function uses the incident wave's vertical profile
//! `cosh k(ζ+h)/cosh kh` in place of `e^{kζ}`. The far field of the finite-depth Green
//! function is `G ≈ −i (A/2h) e^{−2kh} cosh k(z+h) cosh k(ζ+h) H₀⁽¹⁾(kR)`, and with this
//! normalisation the coefficient `k²` of both balances becomes
//! `C = k² tanh kh / (tanh kh + kh (1 − tanh² kh))` (→ k² in deep water; it equals
//! Capytaine's coefficient divided by tanh kh, their normalisation differing by that
//! factor). The finite-depth energy balance is verified in the tests.

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::bem::solver::{FrequencyResult, kochin_angles};

/// Total Kochin function for heading index `h` and motion amplitudes `motion`
/// (displacements [m], rotations [rad], `e^{−iωt}`; zeros for a fixed body).
pub fn total_kochin(result: &FrequencyResult, h: usize, motion: &[Complex64; 6]) -> Vec<Complex64> {
    let velocity = motion.map(|x| x * Complex64::new(0.0, -result.omega));
    result.kochin_diffraction[h]
        .iter()
        .zip(&result.kochin_radiation)
        .map(|(hd, hr)| {
            hd + hr
                .iter()
                .zip(&velocity)
                .map(|(a, v)| a * v)
                .sum::<Complex64>()
        })
        .collect()
}

/// The coefficient `C` of the scattered-flux terms for wavenumber `k` in depth `h`
/// (`f64::INFINITY` for deep water), see the module docs.
pub fn flux_coefficient(k: f64, depth_m: f64) -> f64 {
    if !depth_m.is_finite() || k * depth_m > crate::bem::green::finite::KH_DEEP {
        return k * k;
    }
    let t = (k * depth_m).tanh();
    k * k * t / (t + k * depth_m * (1.0 - t * t))
}

/// Mean drift force `(F̄_x, F̄_y)` [N per m² of wave amplitude] for heading `beta` [rad]
/// from the Kochin function sampled at [`kochin_angles`]; `k` is the wavenumber and
/// `depth_m` the water depth (`f64::INFINITY` for deep water).
pub fn mean_drift_force(
    omega: f64,
    k: f64,
    depth_m: f64,
    rho: f64,
    beta: f64,
    kochin: &[Complex64],
) -> [f64; 2] {
    let c = flux_coefficient(k, depth_m);
    let angles = kochin_angles();
    let dtheta = 2.0 * PI / angles.len() as f64;
    let at_beta = interpolate_periodic(kochin, beta);
    let (mut ix, mut iy) = (0.0, 0.0);
    for (h, theta) in kochin.iter().zip(&angles) {
        ix += h.norm_sqr() * theta.cos() * dtheta;
        iy += h.norm_sqr() * theta.sin() * dtheta;
    }
    [
        -2.0 * PI * rho * omega * beta.cos() * at_beta.re - 2.0 * PI * rho * c * ix,
        -2.0 * PI * rho * omega * beta.sin() * at_beta.re - 2.0 * PI * rho * c * iy,
    ]
}

/// Energy balance residual `(−ω Re H(β) − C ∫|H|² dθ) / (C ∫|H|² dθ)`: zero for a
/// body that absorbs no energy (a check of the Kochin functions).
pub fn energy_balance_residual(
    omega: f64,
    k: f64,
    depth_m: f64,
    beta: f64,
    kochin: &[Complex64],
) -> f64 {
    let dtheta = 2.0 * PI / kochin.len() as f64;
    let scattered: f64 =
        kochin.iter().map(|h| h.norm_sqr()).sum::<f64>() * dtheta * flux_coefficient(k, depth_m);
    (-omega * interpolate_periodic(kochin, beta).re - scattered) / scattered
}

/// Value at angle `theta` of a function sampled at [`kochin_angles`] (exact at the
/// samples, trigonometric-free linear interpolation between them).
fn interpolate_periodic(samples: &[Complex64], theta: f64) -> Complex64 {
    let n = samples.len();
    let x = theta.rem_euclid(2.0 * PI) / (2.0 * PI) * n as f64;
    let i = (x.floor() as usize) % n;
    let f = x - x.floor();
    samples[i] * (1.0 - f) + samples[(i + 1) % n] * f
}
