//! Gaussian-process regression with an anisotropic squared-exponential kernel, its
//! hyper-parameters fitted by maximising the log marginal likelihood.
//!
//! `k(x, x') = σ_f² exp(−½ Σ_j (x_j − x'_j)² / ℓ_j²) + σ_n² δ(x, x')` on standardised
//! inputs and a standardised target (Rasmussen & Williams 2006, *Gaussian Processes
//! for Machine Learning*, eqs. 2.25–2.26 for the prediction, 5.8–5.9 for the
//! likelihood and its gradient). One length scale per input (automatic relevance
//! determination) lets the fit switch off features that carry no information about the
//! target. The gradient of the log marginal likelihood with respect to the log
//! hyper-parameters is `½ tr((ααᵀ − K⁻¹) ∂K/∂θ)`; Adam climbs it.
//!
//! The predictive variance includes σ_n²: the target is a line's true reduction, and
//! σ_n is what the features cannot resolve of it (their sampling noise from a finite
//! record, the instruments' errors), so it belongs in an interval for the truth.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, Side};
use serde::{Deserialize, Serialize};

pub use proto::identification::FitConfig;

/// Bounds of the log length scales (standardised inputs): from a hundredth of a
/// standard deviation to a scale that switches the input off.
const LOG_LENGTH_BOUNDS: (f64, f64) = (-4.6, 6.9);
/// Bounds of log σ_f (standardised target).
const LOG_SIGNAL_BOUNDS: (f64, f64) = (-4.6, 4.6);
/// Bounds of log σ_n: a standardised noise from 10⁻⁴ to 1.
const LOG_NOISE_BOUNDS: (f64, f64) = (-9.2, 0.0);
/// Diagonal jitter that keeps the Cholesky factor of a near-singular K finite.
const JITTER: f64 = 1e-8;
/// Adam's moment decay rates and ε (Kingma & Ba 2015).
const ADAM_BETAS: (f64, f64) = (0.9, 0.999);
const ADAM_EPS: f64 = 1e-8;

/// The kernel's hyper-parameters, as logarithms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hyper {
    /// log σ_f.
    pub log_signal: f64,
    /// log ℓ_j per input.
    pub log_lengths: Vec<f64>,
    /// log σ_n.
    pub log_noise: f64,
}

impl Hyper {
    /// A neutral start for `inputs` standardised inputs: every length the typical
    /// distance between points (√inputs), σ_f = 1, σ_n = 0.1.
    pub fn start(inputs: usize) -> Self {
        Self {
            log_signal: 0.0,
            log_lengths: vec![0.5 * (inputs.max(1) as f64).ln(); inputs],
            log_noise: 0.1f64.ln(),
        }
    }

    fn flat(&self) -> Vec<f64> {
        let mut v = vec![self.log_signal];
        v.extend(&self.log_lengths);
        v.push(self.log_noise);
        v
    }

    fn from_flat(v: &[f64]) -> Self {
        let n = v.len();
        Self {
            log_signal: v[0].clamp(LOG_SIGNAL_BOUNDS.0, LOG_SIGNAL_BOUNDS.1),
            log_lengths: v[1..n - 1]
                .iter()
                .map(|l| l.clamp(LOG_LENGTH_BOUNDS.0, LOG_LENGTH_BOUNDS.1))
                .collect(),
            log_noise: v[n - 1].clamp(LOG_NOISE_BOUNDS.0, LOG_NOISE_BOUNDS.1),
        }
    }
}

/// Why a GP cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpError {
    /// No training points, or inputs of unequal length.
    #[error("{0}")]
    Shape(String),
    /// The kernel matrix is not positive definite (duplicate points and no noise).
    #[error("the kernel matrix is not positive definite")]
    NotPositiveDefinite,
}

/// A fitted GP: the training inputs, hyper-parameters and the factors a prediction
/// needs.
#[derive(Debug, Clone)]
pub struct Gp {
    hyper: Hyper,
    /// Training inputs, standardised, `[point][input]`.
    x: Vec<Vec<f64>>,
    /// `K⁻¹ y`.
    alpha: Vec<f64>,
    /// Lower Cholesky factor of K, row-major.
    l: Vec<f64>,
    /// Inverse squared length scales.
    inv_l2: Vec<f64>,
}

/// A fitted GP on disk: enough to rebuild its factors exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GpFile {
    /// Hyper-parameters.
    pub hyper: Hyper,
    /// Standardised training inputs.
    pub x: Vec<Vec<f64>>,
    /// Standardised training targets.
    pub y: Vec<f64>,
}

fn check(x: &[Vec<f64>], y: &[f64]) -> Result<usize, GpError> {
    let p = x.first().map_or(0, Vec::len);
    if x.is_empty() || x.len() != y.len() || x.iter().any(|r| r.len() != p) {
        return Err(GpError::Shape(format!(
            "{} input rows of unequal length or not matching {} targets",
            x.len(),
            y.len()
        )));
    }
    Ok(p)
}

/// The signal part of the kernel matrix over `x`, and K with the noise.
fn kernel(x: &[Vec<f64>], hyper: &Hyper) -> (Mat<f64>, Mat<f64>) {
    let n = x.len();
    let s2 = (2.0 * hyper.log_signal).exp();
    let inv: Vec<f64> = hyper.log_lengths.iter().map(|l| (-2.0 * l).exp()).collect();
    let kf = Mat::from_fn(n, n, |a, b| s2 * (-0.5 * sq_dist(&x[a], &x[b], &inv)).exp());
    let noise = (2.0 * hyper.log_noise).exp() + JITTER;
    let k = Mat::from_fn(n, n, |a, b| kf[(a, b)] + if a == b { noise } else { 0.0 });
    (kf, k)
}

fn sq_dist(a: &[f64], b: &[f64], inv_l2: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(inv_l2)
        .map(|((u, v), w)| (u - v) * (u - v) * w)
        .sum()
}

/// The log marginal likelihood of `y` under `hyper`, and its gradient with respect to
/// the flat log hyper-parameters.
fn likelihood(x: &[Vec<f64>], y: &[f64], hyper: &Hyper) -> Result<(f64, Vec<f64>), GpError> {
    let n = x.len();
    let p = hyper.log_lengths.len();
    let (kf, k) = kernel(x, hyper);
    let llt = k
        .llt(Side::Lower)
        .map_err(|_| GpError::NotPositiveDefinite)?;
    let ycol = Mat::from_fn(n, 1, |i, _| y[i]);
    let alpha = llt.solve(&ycol);
    let kinv = llt.inverse();
    let l = llt.L();
    let log_det: f64 = (0..n).map(|i| l[(i, i)].ln()).sum::<f64>() * 2.0;
    let fit: f64 = (0..n).map(|i| y[i] * alpha[(i, 0)]).sum();
    let lml = -0.5 * fit - 0.5 * log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
    // M = (ααᵀ − K⁻¹) ⊙ K_f, and tr(W) for the noise.
    let mut grad = vec![0.0; p + 2];
    let mut trace_w = 0.0;
    let inv: Vec<f64> = hyper.log_lengths.iter().map(|l| (-2.0 * l).exp()).collect();
    for a in 0..n {
        trace_w += alpha[(a, 0)] * alpha[(a, 0)] - kinv[(a, a)];
        for b in 0..n {
            let w = alpha[(a, 0)] * alpha[(b, 0)] - kinv[(a, b)];
            let m = w * kf[(a, b)];
            grad[0] += m;
            for j in 0..p {
                let d = x[a][j] - x[b][j];
                grad[1 + j] += 0.5 * m * d * d * inv[j];
            }
        }
    }
    grad[p + 1] = (2.0 * hyper.log_noise).exp() * trace_w;
    Ok((lml, grad))
}

impl Gp {
    /// Fits the hyper-parameters on (at most `config.max_fit_points` of) `x`, `y`, then
    /// conditions on all points.
    ///
    /// # Errors
    /// Shapes that do not match, or a kernel matrix that is not positive definite.
    pub fn fit(x: &[Vec<f64>], y: &[f64], config: &FitConfig) -> Result<(Self, f64), GpError> {
        let p = check(x, y)?;
        let n = x.len();
        let m = n.min(config.max_fit_points.max(1));
        let picked: Vec<usize> = (0..m).map(|k| k * n / m).collect();
        let xs: Vec<Vec<f64>> = picked.iter().map(|&i| x[i].clone()).collect();
        let ys: Vec<f64> = picked.iter().map(|&i| y[i]).collect();
        let mut theta = Hyper::start(p).flat();
        let (mut m, mut v) = (vec![0.0; theta.len()], vec![0.0; theta.len()]);
        let mut best = (f64::NEG_INFINITY, Hyper::start(p));
        for it in 0..config.iterations {
            let hyper = Hyper::from_flat(&theta);
            let (lml, grad) = likelihood(&xs, &ys, &hyper)?;
            if lml > best.0 {
                best = (lml, hyper.clone());
            }
            let progress = it as f64 / config.iterations.max(1) as f64;
            let lr = config.learning_rate * (0.55 + 0.45 * (std::f64::consts::PI * progress).cos());
            let t = (it + 1) as i32;
            for i in 0..theta.len() {
                // Ascent: the gradient is of the likelihood.
                m[i] = ADAM_BETAS.0 * m[i] + (1.0 - ADAM_BETAS.0) * grad[i];
                v[i] = ADAM_BETAS.1 * v[i] + (1.0 - ADAM_BETAS.1) * grad[i] * grad[i];
                let mh = m[i] / (1.0 - ADAM_BETAS.0.powi(t));
                let vh = v[i] / (1.0 - ADAM_BETAS.1.powi(t));
                theta[i] += lr * mh / (vh.sqrt() + ADAM_EPS);
            }
            theta = Hyper::from_flat(&theta).flat();
        }
        let gp = Self::condition(best.1, x.to_vec(), y)?;
        Ok((gp, best.0))
    }

    /// The GP with `hyper` conditioned on `x`, `y`.
    ///
    /// # Errors
    /// Shapes that do not match, or a kernel matrix that is not positive definite.
    pub fn condition(hyper: Hyper, x: Vec<Vec<f64>>, y: &[f64]) -> Result<Self, GpError> {
        let p = check(&x, y)?;
        if hyper.log_lengths.len() != p {
            return Err(GpError::Shape(format!(
                "{} length scales for {p} inputs",
                hyper.log_lengths.len()
            )));
        }
        let n = x.len();
        let (_, k) = kernel(&x, &hyper);
        let llt = k
            .llt(Side::Lower)
            .map_err(|_| GpError::NotPositiveDefinite)?;
        let alpha = llt.solve(Mat::from_fn(n, 1, |i, _| y[i]));
        let lf = llt.L();
        let mut l = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                l[i * n + j] = lf[(i, j)];
            }
        }
        let inv_l2 = hyper.log_lengths.iter().map(|l| (-2.0 * l).exp()).collect();
        Ok(Self {
            alpha: (0..n).map(|i| alpha[(i, 0)]).collect(),
            hyper,
            x,
            l,
            inv_l2,
        })
    }

    /// The GP as stored.
    pub fn file(&self, y: &[f64]) -> GpFile {
        GpFile {
            hyper: self.hyper.clone(),
            x: self.x.clone(),
            y: y.to_vec(),
        }
    }

    /// The hyper-parameters.
    pub fn hyper(&self) -> &Hyper {
        &self.hyper
    }

    /// Predictive mean and standard deviation (noise included) at standardised `x`.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let n = self.x.len();
        let s2 = (2.0 * self.hyper.log_signal).exp();
        let ks: Vec<f64> = self
            .x
            .iter()
            .map(|xi| s2 * (-0.5 * sq_dist(xi, x, &self.inv_l2)).exp())
            .collect();
        let mean: f64 = ks.iter().zip(&self.alpha).map(|(k, a)| k * a).sum();
        // v = L⁻¹ k*, forward substitution.
        let mut v = ks;
        for i in 0..n {
            let row = &self.l[i * n..i * n + i];
            let s: f64 = row.iter().zip(&v[..i]).map(|(a, b)| a * b).sum();
            v[i] = (v[i] - s) / self.l[i * n + i];
        }
        let explained: f64 = v.iter().map(|x| x * x).sum();
        let var = s2 - explained + (2.0 * self.hyper.log_noise).exp();
        (mean, var.max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn normal(rng: &mut impl Rng) -> f64 {
        let u: f64 = 1.0 - rng.random::<f64>();
        let v: f64 = rng.random();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }

    /// y = sin(2 x₀) + 0.05 ε, x₁ irrelevant, 200 points.
    fn problem(seed: u64, n: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<Vec<f64>> = (0..n)
            .map(|_| vec![normal(&mut rng), normal(&mut rng)])
            .collect();
        let y = x
            .iter()
            .map(|r| (2.0 * r[0]).sin() + 0.05 * normal(&mut rng))
            .collect();
        (x, y)
    }

    #[test]
    fn the_likelihood_gradient_matches_finite_differences() {
        let (x, y) = problem(1, 40);
        let hyper = Hyper {
            log_signal: 0.2,
            log_lengths: vec![-0.3, 0.4],
            log_noise: -1.5,
        };
        let (_, grad) = likelihood(&x, &y, &hyper).unwrap();
        let theta = hyper.flat();
        for i in 0..theta.len() {
            let h = 1e-5;
            let mut up = theta.clone();
            up[i] += h;
            let mut down = theta.clone();
            down[i] -= h;
            let lu = likelihood(&x, &y, &Hyper::from_flat(&up)).unwrap().0;
            let ld = likelihood(&x, &y, &Hyper::from_flat(&down)).unwrap().0;
            let fd = (lu - ld) / (2.0 * h);
            assert!(
                (fd - grad[i]).abs() < 1e-5 * (1.0 + fd.abs()),
                "θ{i}: {fd} vs {}",
                grad[i]
            );
        }
    }

    #[test]
    fn the_fit_finds_the_noise_the_relevant_input_and_a_calibrated_spread() {
        let (x, y) = problem(2, 200);
        let (gp, _) = Gp::fit(&x, &y, &FitConfig::default()).unwrap();
        let h = gp.hyper();
        // The noise is 0.05; the irrelevant input's length scale grows far beyond the
        // relevant one's.
        let noise = h.log_noise.exp();
        assert!((0.035..0.07).contains(&noise), "σ_n {noise}");
        assert!(
            h.log_lengths[1] > h.log_lengths[0] + 1.5,
            "{:?}",
            h.log_lengths
        );
        // On fresh points the standardised errors have unit spread: the 90 % interval
        // (±1.645σ) covers 90 % to the binomial spread of 1,000 points (±3σ: ±2.9 %).
        let (xt, yt) = problem(3, 1000);
        let mut covered = 0;
        let mut se = 0.0;
        for (xi, yi) in xt.iter().zip(&yt) {
            let (m, s) = gp.predict(xi);
            se += (m - yi) * (m - yi);
            if (m - yi).abs() <= 1.645 * s {
                covered += 1;
            }
        }
        let rmse = (se / 1000.0).sqrt();
        assert!(rmse < 0.08, "rmse {rmse}");
        let coverage = f64::from(covered) / 1000.0;
        assert!((0.871..=0.929).contains(&coverage), "coverage {coverage}");
    }
}
