//! The finite-depth free-surface Green function (water depth `h`, flat seabed).
//!
//! Delhommeau's form (Capytaine theory manual, "Green function in finite depth",
//! docs/bem.md §2.3d): with `K = ω²/g`, `k tanh kh = K`, `r = R_h`, `Z = x₃ + ξ₃`,
//! `z₁ = x₃ − ξ₃`,
//! ```text
//! −4πG = L(r, z₁) + L(r, 2h + Z),
//! L(r, z) = 1/√(r²+z²) + ½∫₀^∞ F(κ) e^{−2κh} (e^{κz} + e^{−κz}) J₀(κr) dκ,
//! F(κ) = (κ + K)(1 + tanh κh)/(κ tanh κh − K) = (A/h)/(κ − k) + 2 + R(κ),
//! A = kh(1 + tanh kh)² / (tanh kh + kh(1 − tanh² kh)).
//! ```
//! The pole gives four infinite-depth wave terms `(A/4h) 𝒢⁺(kr, ·)` (the shared table),
//! the constant 2 gives four Rankine images. Instead of a Prony fit of the remainder
//! `R(κ)` we split off its `1/κ` tail exactly: `R = c(1 − e^{−κh})/κ + R_s` with
//! `c = 4K − A/h`, whose transform is closed form,
//! `∫₀^∞ c(1 − e^{−κh})/κ e^{−κa} J₀(κr) dκ = c ln[(a + h + √((a+h)² + r²))/(a + √(a² + r²))]`,
//! and which carries the logarithmic free-surface behaviour the Prony sum misses; the
//! rest `R_s = O(1/κ²)` is smooth and its transform
//! `U(r, a) = ∫₀^∞ R_s(κ) e^{−κa} J₀(κr) dκ` is tabulated per frequency on the few
//! `(r, a)` ranges a mesh needs (a = 2h ∓ z₁, −Z, 4h + Z) by adaptive quadrature.
//! Every term tends to the infinite-depth function as `h → ∞` (A/4h → k, c → 0).

use num_complex::Complex64;

use super::table::WaveTable;
use crate::bem::quadrature::adaptive;
use crate::bem::special::j0;

/// Above this `kh` the deep-water Green function is used: the finite-depth wave
/// corrections are `O(e^{−2kh})` < 3e-9. What it ignores there is the seabed's
/// short-wave image effect on the near field, which matters only for a keel clearance
/// comparable to the body size (a 1e-3 effect for the OC4 in 200 m). The shifted wave
/// terms reach `|z| = 4kh = 40`, inside the wave table.
pub const KH_DEEP: f64 = 10.0;
/// Upper limit of the tabulated κ integral, in units of 1/h (beyond it R_s ≈ b/κ²,
/// integrated analytically).
const KAPPA_MAX_H: f64 = 60.0;
/// Half-width of the window around the pole κ = k where R_s is evaluated as the mean
/// of its neighbours (the pole subtraction cancels ~1/δ terms there).
const POLE_WINDOW_REL: f64 = 1e-6;
/// Absolute tolerance of the U integrals [1/m], relative to 1/h.
const U_TOL_REL: f64 = 1e-10;
/// Table spacing in r and a, as a fraction of min(h, 1/k).
const GRID_STEP_REL: f64 = 1.0 / 40.0;

/// Real root `k` of the dispersion relation `ω²/g = k tanh(kh)` (Newton from the deep
/// or shallow-water guess, whichever is closer).
pub fn wavenumber(omega: f64, g: f64, h: f64) -> f64 {
    let big_k = omega * omega / g;
    if !h.is_finite() {
        return big_k;
    }
    let mut k = if big_k * h > 1.0 {
        big_k
    } else {
        omega / (g * h).sqrt()
    };
    for _ in 0..50 {
        let t = (k * h).tanh();
        let f = k * t - big_k;
        let df = t + k * h * (1.0 - t * t);
        let dk = f / df;
        k -= dk;
        if dk.abs() < 1e-15 * k {
            break;
        }
    }
    k
}

/// A 2-D cubic-interpolation table of `U(r, a)` over one a-range, on a uniform grid.
struct UTable {
    r0: f64,
    dr: f64,
    nr: usize,
    a0: f64,
    da: f64,
    na: usize,
    values: Vec<f64>,
}

/// Cubic Lagrange weights on equispaced nodes −1, 0, 1, 2 at `t ∈ [0, 1]`, and their
/// derivatives with respect to `t`.
#[inline]
fn uniform_cubic(t: f64) -> ([f64; 4], [f64; 4]) {
    let (tm, tp, t2) = (t - 1.0, t + 1.0, t - 2.0);
    let w = [
        -t * tm * t2 / 6.0,
        tp * tm * t2 / 2.0,
        -tp * t * t2 / 2.0,
        tp * t * tm / 6.0,
    ];
    let dw = [
        -(3.0 * t * t - 6.0 * t + 2.0) / 6.0,
        (3.0 * t * t - 4.0 * t - 1.0) / 2.0,
        -(3.0 * t * t - 2.0 * t - 2.0) / 2.0,
        (3.0 * t * t - 1.0) / 6.0,
    ];
    (w, dw)
}

impl UTable {
    fn build(
        r_max: f64,
        a_min: f64,
        a_max: f64,
        step: f64,
        f: &(impl Fn(f64, f64) -> f64 + Sync),
    ) -> Self {
        // One spare node before (a only) and two after each range, for the stencil.
        let nr = ((r_max / step).ceil() as usize + 3).max(4);
        let a0 = (a_min - step).max(0.0);
        let na = (((a_max - a0) / step).ceil() as usize + 3).max(4);
        // Sequential: built inside the per-frequency rayon tasks.
        let values = (0..nr * na)
            .map(|idx| f((idx / na) as f64 * step, a0 + (idx % na) as f64 * step))
            .collect();
        Self {
            r0: 0.0,
            dr: step,
            nr,
            a0,
            da: step,
            na,
            values,
        }
    }

    /// Cell start index (so that nodes i−1..i+2 exist) and position in the cell.
    #[inline]
    fn locate(x: f64, x0: f64, dx: f64, n: usize) -> (usize, f64) {
        let u = ((x - x0) / dx).max(0.0);
        let i = (u.floor() as usize).clamp(1, n - 3);
        (i - 1, u - i as f64)
    }

    /// `(U, ∂U/∂r, ∂U/∂a)` by tensor cubic interpolation.
    fn eval(&self, r: f64, a: f64) -> [f64; 3] {
        let (ir, tr) = Self::locate(r, self.r0, self.dr, self.nr);
        let (ia, ta) = Self::locate(a, self.a0, self.da, self.na);
        let (wr, dwr) = uniform_cubic(tr);
        let (wa, dwa) = uniform_cubic(ta);
        let mut out = [0.0; 3];
        for i in 0..4 {
            let row = (ir + i) * self.na + ia;
            let (mut v0, mut v1) = (0.0, 0.0);
            for j in 0..4 {
                let v = self.values[row + j];
                v0 += wa[j] * v;
                v1 += dwa[j] * v;
            }
            out[0] += wr[i] * v0;
            out[1] += dwr[i] * v0;
            out[2] += wr[i] * v1;
        }
        out[1] /= self.dr;
        out[2] /= self.da;
        out
    }
}

/// The finite-depth Green function at one frequency, for a mesh of given extent.
pub struct FiniteDepth {
    /// Water depth [m].
    pub h: f64,
    /// Wavenumber [1/m].
    pub k: f64,
    /// `A(kh)/(4h)` [1/m], the weight of the pole (wave) terms (→ k in deep water).
    pub wave_weight: f64,
    /// `c = 4K − A/h` [1/m], the weight of the logarithmic tail.
    pub tail: f64,
    near: UTable,
    mid: UTable,
    far: UTable,
}

/// The value and the derivatives of the smooth part of `−4πG` with respect to `r` and
/// to the source height `ξ₃`, plus the weight of `1/R₁` in `∂(−4πG)/∂ξ₃` that the caller
/// integrates exactly over the panel.
#[derive(Debug, Clone, Copy)]
pub struct FiniteTerms {
    /// Value (complex: wave terms).
    pub value: Complex64,
    /// `∂/∂r`.
    pub d_dr: Complex64,
    /// `∂/∂ξ₃` without the `coefficient/R₁` part.
    pub d_dxi3: Complex64,
}

impl FiniteDepth {
    /// Prepares the Green function for `omega` [rad/s] in depth `h` [m] for a mesh whose
    /// collocation–panel horizontal distances are below `r_max` and whose panels lie in
    /// `z ∈ [−depth_extent, 0]`.
    pub fn new(omega: f64, g: f64, h: f64, r_max: f64, depth_extent: f64) -> Self {
        let big_k = omega * omega / g;
        let k = wavenumber(omega, g, h);
        let t = (k * h).tanh();
        let a_coef = k * h * (1.0 + t) * (1.0 + t) / (t + k * h * (1.0 - t * t));
        let tail = 4.0 * big_k - a_coef / h;
        // R_s(κ) = F − (A/h)/(κ−k) − 2 − c(1 − e^{−κh})/κ.
        let r_s_raw = move |kappa: f64| {
            let tk = (kappa * h).tanh();
            let f = (kappa + big_k) * (1.0 + tk) / (kappa * tk - big_k);
            let tail_term = if kappa * h < 1e-8 {
                tail * h
            } else {
                tail * (-(kappa * h)).exp_m1() / -kappa
            };
            f - (a_coef / h) / (kappa - k) - 2.0 - tail_term
        };
        let r_s = move |kappa: f64| {
            let d = POLE_WINDOW_REL * k;
            if (kappa - k).abs() < d {
                0.5 * (r_s_raw(k - d) + r_s_raw(k + d))
            } else {
                r_s_raw(kappa)
            }
        };
        // Large-κ behaviour R_s ≈ b/κ², b = 4K² − (A/h) k.
        let b = 4.0 * big_k * big_k - (a_coef / h) * k;
        let kappa_max = KAPPA_MAX_H / h;
        let u = move |r: f64, a: f64| {
            let integrand = |kappa: f64| r_s(kappa) * (-kappa * a).exp() * j0(kappa * r);
            // Break at the pole so the adaptive rule sees a smooth function on each side.
            let tol = U_TOL_REL / h;
            let head = adaptive(&integrand, 0.0, k, tol) + adaptive(&integrand, k, kappa_max, tol);
            head + b * (-kappa_max * a).exp() * j0(kappa_max * r) / kappa_max
        };
        let step = (GRID_STEP_REL * h.min(1.0 / k)).clamp(0.5, 10.0);
        let far_step = (h / 20.0).max(step);
        let d = depth_extent.max(1.0);
        Self {
            h,
            k,
            wave_weight: a_coef / (4.0 * h),
            tail,
            near: UTable::build(r_max, 0.0, 2.0 * d, step, &u),
            mid: UTable::build(r_max, 2.0 * h - d, 2.0 * h + d, far_step, &u),
            far: UTable::build(r_max, 4.0 * h - 2.0 * d, 4.0 * h, far_step, &u),
        }
    }

    fn u(&self, r: f64, a: f64) -> [f64; 3] {
        if a < self.h {
            self.near.eval(r, a)
        } else if a < 3.0 * self.h {
            self.mid.eval(r, a)
        } else {
            self.far.eval(r, a)
        }
    }

    /// Coefficient of `1/R₁` in `∂(−4πG)/∂ξ₃` beyond the Rankine image itself: the main
    /// wave term's `2(A/4h)/R₁` and the tail's `(c/2)/R₁`.
    pub fn image_derivative_weight(&self) -> f64 {
        2.0 * self.wave_weight + 0.5 * self.tail
    }

    /// All terms of `−4πG` except `1/|x − ξ|`, the free-surface image `1/|x − ξ'|` and
    /// the seabed image `1/√(r² + (x₃+ξ₃+2h)²)` (the caller integrates those exactly over
    /// the panel), for horizontal distance `r` and heights `x3`, `xi3` (≤ 0).
    pub fn terms(&self, table: &WaveTable, r: f64, x3: f64, xi3: f64) -> FiniteTerms {
        let (h, k, ww) = (self.h, self.k, self.wave_weight);
        let z_sum = x3 + xi3;
        let z1 = x3 - xi3;
        let mut value = Complex64::new(0.0, 0.0);
        let mut d_dr = Complex64::new(0.0, 0.0);
        let mut d_dxi3 = Complex64::new(0.0, 0.0);
        // Rankine images 1/√(r² + s²) with ds/dξ₃ = sign.
        // (The seabed image 1/√(r² + (Z+2h)²) is the caller's: integrated exactly.)
        for (s, sign) in [
            (z1 - 2.0 * h, -1.0),
            (z1 + 2.0 * h, -1.0),
            (z_sum + 4.0 * h, 1.0),
        ] {
            let rho = r.hypot(s);
            let inv3 = 1.0 / (rho * rho * rho);
            value += 1.0 / rho;
            d_dr -= r * inv3;
            d_dxi3 -= sign * s * inv3;
        }
        // Wave terms (A/4h) 𝒢⁺(kr, kζ) with dζ/dξ₃ = sign; the main one (ζ = Z) leaves
        // its 2/R₁ to the caller.
        for (zeta, sign, main) in [
            (z_sum, 1.0, true),
            (-(z_sum + 4.0 * h), -1.0, false),
            (z1 - 2.0 * h, -1.0, false),
            (-(z1 + 2.0 * h), 1.0, false),
        ] {
            let w = table.eval(k * r, (k * zeta).min(0.0));
            value += w.g * ww;
            d_dr += w.dg_dr * (ww * k);
            let rankine_part = if main { 0.0 } else { 2.0 / (k * r.hypot(zeta)) };
            d_dxi3 += (w.g + rankine_part) * (ww * k * sign);
        }
        // Logarithmic tail ½ c ln[(a+h+ρ₁)/(a+ρ₀)] and the tabulated remainder ½U(r, a),
        // for a = 2h − z₁, 2h + z₁, −Z, 4h + Z (da/dξ₃ = +1, −1, −1, +1).
        let c = self.tail;
        for (a, sign, singular) in [
            (2.0 * h - z1, 1.0, false),
            (2.0 * h + z1, -1.0, false),
            (-z_sum, -1.0, true),
            (4.0 * h + z_sum, 1.0, false),
        ] {
            let a = a.max(0.0);
            let rho0 = r.hypot(a);
            let rho1 = r.hypot(a + h);
            let log = ((a + h + rho1) / (a + rho0)).ln();
            value += 0.5 * c * log;
            d_dr += 0.5 * c * r * (1.0 / (rho1 * (a + h + rho1)) - 1.0 / (rho0 * (a + rho0)));
            let d_da = if singular {
                1.0 / rho1 // the −1/ρ₀ = −1/R₁ part goes to the caller (exact)
            } else {
                1.0 / rho1 - 1.0 / rho0
            };
            d_dxi3 += 0.5 * c * d_da * sign;
            let [uv, ur, ua] = self.u(r, a);
            value += 0.5 * uv;
            d_dr += 0.5 * ur;
            d_dxi3 += 0.5 * ua * sign;
        }
        FiniteTerms {
            value,
            d_dr,
            d_dxi3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_cubic_reproduces_cubics_and_their_slopes() {
        let f = |x: f64| 0.3 * x * x * x - x * x + 2.0 * x - 5.0;
        let df = |x: f64| 0.9 * x * x - 2.0 * x + 2.0;
        let t = 0.37;
        let (w, dw) = uniform_cubic(t);
        let nodes = [-1.0, 0.0, 1.0, 2.0];
        let v: f64 = nodes.iter().zip(&w).map(|(x, w)| w * f(*x)).sum();
        let d: f64 = nodes.iter().zip(&dw).map(|(x, w)| w * f(*x)).sum();
        assert!((v - f(t)).abs() < 1e-12 && (d - df(t)).abs() < 1e-12);
    }

    #[test]
    fn dispersion_relation_is_solved() {
        for (omega, h) in [(0.05, 200.0), (0.3, 200.0), (1.0, 200.0), (2.0, 10.0)] {
            let k = wavenumber(omega, 9.80665, h);
            assert!((k * (k * h).tanh() - omega * omega / 9.80665).abs() < 1e-14);
        }
    }
}
