//! Reference evaluation of the infinite-depth wave term `𝒢⁺(r, z)` and `∂𝒢⁺/∂r`.
//!
//! Dimensionless arguments `r = k R_h ≥ 0`, `z = k (x₃ + ξ₃) ≤ 0`, time factor
//! `e^{−iωt}` (docs/bem.md §2.1). With `X = r`, `Y = −z` (Newman 1985, "F-form"):
//! ```text
//! Re 𝒢⁺ = −2 ∫₀^Y e^{t−Y} (X²+t²)^{−½} dt − π e^{−Y} [(H₀−Y₀)(X) + 2 Y₀(X)]
//! Re ∂𝒢⁺/∂r = 2X ∫₀^Y e^{t−Y} (X²+t²)^{−3/2} dt − π e^{−Y} [2/π − (H₁−Y₁)(X) − 2 Y₁(X)]
//! Im 𝒢⁺ = 2π e^{z} J₀(r),   Im ∂𝒢⁺/∂r = −2π e^{z} J₁(r)
//! ```
//! The integrals are computed as their singular parts in closed form
//! (`e^{−Y} asinh(Y/X)`, `e^{−Y} Y/(X²√(X²+Y²))`) plus smooth remainders
//! `e^{−Y}∫₀^Y (e^t − 1)(…) dt` integrated adaptively. Slow (microseconds), accurate to
//! ~1e-12: it builds the interpolation table and checks it in tests.

use num_complex::Complex64;

use crate::bem::quadrature::adaptive;
use crate::bem::special::{j0, j1, struve_minus_bessel_0, struve_minus_bessel_1, y0, y1};

/// Absolute tolerance of the remainder integrals (relative to their O(1) scale).
const REMAINDER_TOL: f64 = 1e-13;
/// Smallest horizontal argument used: at `r = 0` the two logarithmic terms cancel
/// analytically; evaluating at 1e-10 instead leaves an error below 1e-9.
const MIN_R: f64 = 1e-10;

/// `𝒢⁺` and its horizontal derivative at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveTerm {
    /// `𝒢⁺(r, z)`.
    pub g: Complex64,
    /// `∂𝒢⁺/∂r`.
    pub dg_dr: Complex64,
}

/// The parts of the F-form that depend on `r` alone.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RadialPart {
    /// `max(r, MIN_R)`.
    pub x: f64,
    /// `r` as given (0 on the axis).
    r: f64,
    h0_y0: f64,
    h1_y1: f64,
    y0: f64,
    y1: f64,
    j0: f64,
    j1: f64,
}

impl RadialPart {
    pub(crate) fn new(r: f64) -> Self {
        let x = r.max(MIN_R);
        Self {
            x,
            r,
            h0_y0: struve_minus_bessel_0(x),
            h1_y1: struve_minus_bessel_1(x),
            y0: y0(x),
            y1: y1(x),
            j0: j0(r),
            j1: j1(r),
        }
    }

    /// Integrand of the remainder `∫ (e^t − 1)(X²+t²)^{−½} dt`.
    pub(crate) fn integrand0(&self, t: f64) -> f64 {
        t.exp_m1() / (self.x * self.x + t * t).sqrt()
    }

    /// Integrand of the remainder `∫ (e^t − 1)(X²+t²)^{−3/2} dt`.
    pub(crate) fn integrand1(&self, t: f64) -> f64 {
        let q = self.x * self.x + t * t;
        t.exp_m1() / (q * q.sqrt())
    }

    /// `𝒢⁺` and `∂𝒢⁺/∂r` at depth `y = −z ≥ 0` from the two remainder integrals
    /// `rem0 = ∫₀^y (e^t−1)(X²+t²)^{−½} dt`, `rem1 = ∫₀^y (e^t−1)(X²+t²)^{−3/2} dt`.
    pub(crate) fn combine(&self, y: f64, rem0: f64, rem1: f64) -> WaveTerm {
        let x = self.x;
        let ey = (-y).exp();
        let i0 = ey * (y / x).asinh() + ey * rem0;
        let i1 = ey * y / (x * x * (x * x + y * y).sqrt()) + ey * rem1;
        let pi = std::f64::consts::PI;
        let re_g = -2.0 * i0 - pi * ey * (self.h0_y0 + 2.0 * self.y0);
        let re_dg = 2.0 * x * i1 - pi * ey * (2.0 / pi - self.h1_y1 - 2.0 * self.y1);
        WaveTerm {
            g: Complex64::new(re_g, 2.0 * pi * ey * self.j0),
            dg_dr: Complex64::new(
                if self.r == 0.0 { 0.0 } else { re_dg },
                -2.0 * pi * ey * self.j1,
            ),
        }
    }
}

/// `𝒢⁺(r, z)` and `∂𝒢⁺/∂r` by the F-form (see the module docs). `r ≥ 0`, `z ≤ 0`,
/// not both zero.
pub fn wave_term_exact(r: f64, z: f64) -> WaveTerm {
    let radial = RadialPart::new(r);
    let y = (-z).max(0.0);
    // Integrate e^{−y}·(remainder integrand) so the tolerance is relative to the
    // O(1) result even where e^t is huge.
    let ey = (-y).exp();
    let rem0 = adaptive(&|t: f64| ey * radial.integrand0(t), 0.0, y, REMAINDER_TOL) / ey;
    let rem1 = adaptive(&|t: f64| ey * radial.integrand1(t), 0.0, y, REMAINDER_TOL) / ey;
    radial.combine(y, rem0, rem1)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// docs/bem.md §2.2 reference values (adaptive quadrature, |err| < 1e-9, given to 6
    /// decimals): r, z, Re 𝒢⁺, Im 𝒢⁺, Re ∂𝒢⁺/∂r, Im ∂𝒢⁺/∂r.
    pub(crate) const REFERENCE: [[f64; 6]; 10] = [
        [0.01, -0.01, 7.574732, 6.220511, -59.445814, -0.031103],
        [0.1, -0.1, 2.508078, 5.671057, -6.821542, -0.283908],
        [0.5, -0.2, -0.358986, 4.827711, -3.946650, -1.246286],
        [1.0, -0.5, -2.005493, 2.916126, -1.629512, -1.677008],
        [2.0, -1.0, -2.106440, 0.517513, 0.162780, -1.333073],
        [5.0, -0.3, 1.045486, -0.826659, 0.763248, 1.524782],
        [10.0, -2.0, -0.245394, -0.209128, 0.231174, -0.036966],
        [0.3, -3.0, -0.986872, 0.305822, 0.015366, -0.046397],
        [20.0, -0.1, -0.455907, 0.949579, -0.936010, -0.379964],
        [50.0, -1.0, 0.186681, 0.129008, -0.130481, 0.225394],
    ];
    /// The reference values are rounded to 6 decimals.
    const ROUNDING_TOL: f64 = 6e-7;

    #[test]
    fn exact_wave_term_matches_the_bem_reference_table() {
        for [r, z, re, im, dre, dim] in REFERENCE {
            let w = wave_term_exact(r, z);
            for (got, want, what) in [
                (w.g.re, re, "Re G"),
                (w.g.im, im, "Im G"),
                (w.dg_dr.re, dre, "Re dG/dr"),
                (w.dg_dr.im, dim, "Im dG/dr"),
            ] {
                assert!(
                    (got - want).abs() < ROUNDING_TOL,
                    "{what}({r}, {z}) = {got}, want {want}"
                );
            }
        }
    }

    #[test]
    fn free_surface_limit_has_the_logarithmic_singularity() {
        // 𝒢⁺(r, 0) = −2 ln(r/2) − 2γ + 2πi + O(r) (docs/bem.md §2.1).
        let r = 1e-4;
        let w = wave_term_exact(r, 0.0);
        let euler_gamma = 0.577_215_664_901_532_9;
        let expected = -2.0 * (r / 2.0).ln() - 2.0 * euler_gamma;
        assert!((w.g.re - expected).abs() < 1e-3, "{} vs {expected}", w.g.re);
        assert!((w.g.im - 2.0 * std::f64::consts::PI).abs() < 1e-6);
    }
}
