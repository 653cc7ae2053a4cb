//! Special functions for the free-surface Green function: Bessel `J₀, J₁, Y₀, Y₁`
//! (the `puruspe` crate) and the Struve-minus-Bessel combinations `H₀ − Y₀`,
//! `H₁ − Y₁` (our own: power series for small arguments, the Laplace integral
//! `H_ν(x) − Y_ν(x) = 2(x/2)^ν/(√π Γ(ν+½)) ∫₀^∞ e^{−xt}(1+t²)^{ν−½} dt`
//! (DLMF 11.5.2) above).

use crate::bem::quadrature::adaptive;

/// Below this argument the Struve power series is used (its terms stay below 2e2,
/// so cancellation costs at most ~1e-13).
const STRUVE_SERIES_MAX_X: f64 = 8.0;
/// Terms of the Struve power series (the 60th term at x = 8 is below 1e-40).
const STRUVE_SERIES_TERMS: usize = 60;
/// Upper limit of the Laplace integral in `u = x t` (e^{−45} ≈ 3e-20).
const LAPLACE_U_MAX: f64 = 45.0;
/// Absolute tolerance of the Laplace integral.
const LAPLACE_TOL: f64 = 1e-14;

/// Bessel function of the first kind `J₀(x)`.
pub fn j0(x: f64) -> f64 {
    puruspe::Jn(0, x)
}

/// Bessel function of the first kind `J₁(x)`.
pub fn j1(x: f64) -> f64 {
    puruspe::Jn(1, x)
}

/// Bessel function of the second kind `Y₀(x)`, `x > 0`.
pub fn y0(x: f64) -> f64 {
    puruspe::Yn(0, x)
}

/// Bessel function of the second kind `Y₁(x)`, `x > 0`.
pub fn y1(x: f64) -> f64 {
    puruspe::Yn(1, x)
}

/// Struve function `H_ν(x)` for ν ∈ {0, 1} by its power series
/// `Σ_k (−1)^k (x/2)^{2k+ν+1} / (Γ(k+3/2) Γ(k+ν+3/2))`.
fn struve_series(nu: u32, x: f64) -> f64 {
    let half = 0.5 * x;
    let sqrt_pi = std::f64::consts::PI.sqrt();
    // Γ(3/2) = √π/2, Γ(5/2) = 3√π/4.
    let mut g1 = 0.5 * sqrt_pi; // Γ(k + 3/2)
    let mut g2 = if nu == 0 {
        0.5 * sqrt_pi
    } else {
        0.75 * sqrt_pi
    }; // Γ(k + ν + 3/2)
    let mut power = half.powi(nu as i32 + 1);
    let mut sum = 0.0;
    for k in 0..STRUVE_SERIES_TERMS {
        let term = power / (g1 * g2);
        sum += if k % 2 == 0 { term } else { -term };
        let kf = k as f64;
        g1 *= kf + 1.5;
        g2 *= kf + f64::from(nu) + 1.5;
        power *= half * half;
    }
    sum
}

/// `H₀(x) − Y₀(x)`, `x > 0` (smooth, positive, ≈ 2/(πx) for large x).
pub fn struve_minus_bessel_0(x: f64) -> f64 {
    if x <= STRUVE_SERIES_MAX_X {
        struve_series(0, x) - y0(x)
    } else {
        let f = |u: f64| (-u).exp() / (1.0 + (u / x).powi(2)).sqrt();
        2.0 / (std::f64::consts::PI * x) * adaptive(&f, 0.0, LAPLACE_U_MAX, LAPLACE_TOL)
    }
}

/// `H₁(x) − Y₁(x)`, `x > 0` (→ 2/π for large x).
pub fn struve_minus_bessel_1(x: f64) -> f64 {
    if x <= STRUVE_SERIES_MAX_X {
        struve_series(1, x) - y1(x)
    } else {
        let f = |u: f64| (-u).exp() * (1.0 + (u / x).powi(2)).sqrt();
        2.0 / std::f64::consts::PI * adaptive(&f, 0.0, LAPLACE_U_MAX, LAPLACE_TOL)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values from scipy.special (struve, y0, y1), 12 digits.
    #[test]
    fn struve_combinations_match_scipy() {
        let cases = [
            // x, H0 − Y0, H1 − Y1
            (0.5, 0.7540746480904613, 1.5236461369125844),
            (3.0, 0.19745613880160773, 0.6954351443946503),
            (7.9, 0.07943396273128647, 0.6464112584234628),
            (8.1, 0.07752233961111521, 0.6459500387557078),
            (30.0, 0.021197310132499828, 0.6373248076852447),
        ];
        for (x, h0, h1) in cases {
            assert!(
                (struve_minus_bessel_0(x) - h0).abs() < 1e-10,
                "x={x}: {}",
                struve_minus_bessel_0(x)
            );
            assert!(
                (struve_minus_bessel_1(x) - h1).abs() < 1e-10,
                "x={x}: {}",
                struve_minus_bessel_1(x)
            );
        }
    }

    #[test]
    fn bessel_values_match_tables() {
        // Abramowitz & Stegun Table 9.1.
        assert!((j0(1.0) - 0.765_197_686_6).abs() < 1e-9);
        assert!((j1(1.0) - 0.440_050_585_7).abs() < 1e-9);
        assert!((y0(1.0) - 0.088_256_964_2).abs() < 1e-9);
        assert!((y1(1.0) + 0.781_212_821_3).abs() < 1e-9);
        assert!((j0(10.0) + 0.245_935_764_5).abs() < 1e-9);
    }
}
