//! The matrices of one frequency: `(S, D)` for the Rankine limits and for the wave
//! Green function (infinite or finite depth) on the prepared panels.

use std::f64::consts::PI;

use faer::Mat;
use num_complex::Complex64;

use super::Prepared;
use crate::bem::green::finite::{FiniteDepth, KH_DEEP};
use crate::bem::green::table::WaveTable;

impl Prepared {
    /// Assembles `(S, D)` for the Rankine kernel `1/R + image_sign/R₁` (no wave term):
    /// `image_sign = +1` is the ω → 0 limit, `−1` the ω → ∞ limit.
    pub(super) fn rankine_matrices(&self, image_sign: f64) -> (Mat<f64>, Mat<f64>) {
        let n = self.len();
        let m = self.rows.len();
        let c = -1.0 / (4.0 * PI);
        let s = Mat::from_fn(m, n, |r, j| {
            let q = &self.pairs[r * n + j];
            c * (q.p + image_sign * q.p_image)
        });
        let d = Mat::from_fn(m, n, |r, j| {
            let q = &self.pairs[r * n + j];
            let jump = if self.rows[r] == j { 0.5 } else { 0.0 };
            jump + c * (q.w + image_sign * q.w_image)
        });
        (s, d)
    }

    /// Whether frequency ω is solved with the finite-depth Green function.
    pub(super) fn uses_finite_depth(&self, k: f64) -> bool {
        self.depth_m.is_finite() && k * self.depth_m < KH_DEEP
    }

    /// Assembles `(S, D)` with the free-surface Green function at frequency `omega`
    /// (wavenumber `k` of the dispersion relation).
    pub(super) fn wave_matrices(&self, omega: f64, k: f64) -> (Mat<Complex64>, Mat<Complex64>) {
        let n = self.len();
        let m = self.rows.len();
        let table = WaveTable::global();
        let c = -1.0 / (4.0 * PI);
        let mut s = Mat::<Complex64>::zeros(m, n);
        let mut d = Mat::<Complex64>::zeros(m, n);
        let finite = self.uses_finite_depth(k).then(|| {
            FiniteDepth::new(
                omega,
                self.env.gravity_m_s2,
                self.depth_m,
                self.r_max,
                self.depth_extent,
            )
        });
        for (r, &i) in self.rows.iter().enumerate() {
            let x3 = self.panels[i].centroid.z;
            for j in 0..n {
                let q = &self.pairs[r * n + j];
                let pj = &self.panels[j];
                let (wave_s, wave_d) = match &finite {
                    None => {
                        let w = table.eval(k * q.rh, (k * q.zsum).min(0.0));
                        // ∇_ξ of k𝒢⁺: horizontal −k 𝒢⁺_r (x_h−ξ_h)/R_h, vertical k(𝒢⁺ + 2/(kR₁)).
                        (
                            w.g * (k * pj.area),
                            (w.dg_dr * q.e + w.g * pj.normal.z) * (k * k * pj.area)
                                + Complex64::new(2.0 * k * pj.normal.z * q.p_image, 0.0),
                        )
                    }
                    Some(fd) => {
                        let t = fd.terms(table, q.rh, x3, pj.centroid.z);
                        (
                            t.value * pj.area + Complex64::new(q.p_seabed, 0.0),
                            (t.d_dr * q.e + t.d_dxi3 * pj.normal.z) * pj.area
                                + Complex64::new(
                                    fd.image_derivative_weight() * pj.normal.z * q.p_image
                                        + q.w_seabed,
                                    0.0,
                                ),
                        )
                    }
                };
                s[(r, j)] = Complex64::new(c * (q.p + q.p_image), 0.0) + wave_s * c;
                let jump = if i == j { 0.5 } else { 0.0 };
                d[(r, j)] = Complex64::new(jump + c * (q.w + q.w_image), 0.0) + wave_d * c;
            }
        }
        (s, d)
    }
}
