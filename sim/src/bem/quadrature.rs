//! Numerical quadrature: Gauss–Legendre rules and an adaptive integrator.
//!
//! Used to build the Green-function table and by the reference ("exact") Green
//! function evaluator; the hot assembly loops never integrate numerically.

use std::sync::OnceLock;

/// Points of the fixed Gauss–Legendre rule used by [`adaptive`].
const GAUSS_POINTS: usize = 10;
/// Differences below this multiple of the estimate's magnitude are round-off.
const ROUND_OFF_REL: f64 = 1e-14;
/// Deepest bisection of [`adaptive`] (2⁻³⁰ of the interval).
const MAX_DEPTH: u32 = 30;

/// Nodes and weights of the `n`-point Gauss–Legendre rule on [−1, 1], by Newton's
/// method on `P_n` from the Tricomi initial guesses.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            // Legendre recurrence for P_n(x) and P_{n−1}(x).
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 1 { 1.0 } else { p0 };
            dp = nf * (x * pn - pn1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes[i] = -x;
        nodes[n - 1 - i] = x;
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        weights[i] = w;
        weights[n - 1 - i] = w;
    }
    (nodes, weights)
}

fn rule() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre(GAUSS_POINTS))
}

fn fixed(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (x, w) = rule();
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    x.iter()
        .zip(w)
        .map(|(xi, wi)| wi * f(mid + half * xi))
        .sum::<f64>()
        * half
}

/// `∫_a^b f` to an absolute tolerance `tol`, by recursive bisection of a 10-point
/// Gauss–Legendre rule (accept where whole-interval and two-halves estimates agree).
pub fn adaptive(f: &impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn recurse(f: &impl Fn(f64) -> f64, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
        let m = 0.5 * (a + b);
        let left = fixed(f, a, m);
        let right = fixed(f, m, b);
        let estimate = left + right;
        // Accept at the requested tolerance, or once the difference is round-off.
        let floor = ROUND_OFF_REL * (left.abs() + right.abs());
        if depth >= MAX_DEPTH || (estimate - whole).abs() <= tol.max(floor) {
            return left + right;
        }
        recurse(f, a, m, left, 0.5 * tol, depth + 1) + recurse(f, m, b, right, 0.5 * tol, depth + 1)
    }
    if a == b {
        return 0.0;
    }
    recurse(f, a, b, fixed(f, a, b), tol, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rule_integrates_polynomials_exactly() {
        let (x, w) = gauss_legendre(7);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        // Degree 12 is exact for 7 points: ∫x¹² = 2/13.
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(12)).sum();
        assert!((s - 2.0 / 13.0).abs() < 1e-14);
    }

    #[test]
    fn adaptive_handles_a_near_singular_integrand() {
        // ∫_0^1 1/√(ε² + t²) dt = asinh(1/ε).
        let eps = 1e-6;
        let v = adaptive(&|t: f64| 1.0 / (eps * eps + t * t).sqrt(), 0.0, 1.0, 1e-12);
        assert!((v - (1.0 / eps).asinh()).abs() < 1e-9, "{v}");
    }
}
