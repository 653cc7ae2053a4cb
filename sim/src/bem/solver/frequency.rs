//! Solving one frequency: the LU (split by the mesh's symmetry group), the radiation and
//! diffraction problems, the forces, the Haskind check and the Kochin functions; the
//! zero- and infinite-frequency limits; many frequencies in parallel.

use std::f64::consts::PI;

use faer::Mat;
use faer::linalg::solvers::Solve;
use num_complex::Complex64;
use rayon::prelude::*;

use super::symmetry::Scalar;
use super::{BemError, FrequencyResult, Prepared, kochin_angles};
use crate::bem::green::finite::wavenumber;
use crate::math::Mat6;

impl Prepared {
    /// Solves `D Φ = S U` for the columns of `u` from the assembled rows of `S` and `D`:
    /// one LU of the whole system, or with a symmetry group one per irreducible
    /// representation (see `symmetry`).
    fn solve(
        &self,
        s: &Mat<Complex64>,
        d: &Mat<Complex64>,
        u: &Mat<Complex64>,
        omega: f64,
    ) -> Result<Mat<Complex64>, BemError> {
        let phi = self.solve_system(s, d, u);
        if phi
            .col_iter()
            .flat_map(|c| c.iter().copied().collect::<Vec<_>>())
            .any(|z| !z.re.is_finite() || !z.im.is_finite())
        {
            return Err(BemError::Singular { omega });
        }
        Ok(phi)
    }

    /// `Φ = D⁻¹ S U` in the scalar of the kernels (real for the Rankine limits).
    fn solve_system<T: Scalar>(&self, s: &Mat<T>, d: &Mat<T>, u: &Mat<T>) -> Mat<T> {
        match &self.group {
            None => d.partial_piv_lu().solve(s * u),
            Some(group) => group.solve(s, d, u),
        }
    }

    /// Order of the symmetry group the solve exploits: 1 (none), 2 (the mirror
    /// y = 0), `2n` for the dihedral group `D_n` (6 for the OC4 hull).
    pub fn symmetry_order(&self) -> usize {
        self.group.as_ref().map_or(1, |g| g.order())
    }

    /// `−ρ ∫ φ̃_k n_j dS` for the six unit-velocity potentials (columns 0..6 of `phi`).
    fn radiation_integrals(&self, phi: &Mat<Complex64>) -> [[Complex64; 6]; 6] {
        let rho = self.env.water_density_kg_m3;
        let mut out = [[Complex64::new(0.0, 0.0); 6]; 6];
        for (p, panel) in self.panels[..self.n_hull].iter().enumerate() {
            let nj = &self.normals[p];
            for (j, row) in out.iter_mut().enumerate() {
                for (k, cell) in row.iter_mut().enumerate() {
                    *cell -= phi[(p, k)] * (rho * nj[j] * panel.area);
                }
            }
        }
        out
    }

    /// Infinite-frequency (`image_sign = −1`) or zero-frequency (`+1`) added mass.
    /// The Rankine kernels are real, so is the whole solve (a quarter of the complex
    /// LU's flops).
    ///
    /// # Errors
    /// [`BemError::Singular`] for a degenerate mesh.
    pub fn limit_added_mass(&self, image_sign: f64) -> Result<Mat6, BemError> {
        let (s, d) = self.rankine_matrices(image_sign);
        let u = Mat::from_fn(self.len(), 6, |p, k| self.normals[p][k]);
        let phi = self.solve_system(&s, &d, &u);
        if phi.col_iter().any(|c| c.iter().any(|v| !v.is_finite())) {
            return Err(BemError::Singular { omega: 0.0 });
        }
        let phi = Mat::from_fn(phi.nrows(), 6, |i, k| Complex64::new(phi[(i, k)], 0.0));
        let f = self.radiation_integrals(&phi);
        Ok(Mat6::from_fn(|j, k| f[j][k].re))
    }

    /// Solves one frequency for the given wave headings [rad].
    ///
    /// # Errors
    /// [`BemError::InvalidFrequency`] or [`BemError::Singular`].
    pub fn solve_frequency(
        &self,
        omega: f64,
        headings: &[f64],
    ) -> Result<FrequencyResult, BemError> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(BemError::InvalidFrequency(omega));
        }
        let (g, rho) = (self.env.gravity_m_s2, self.env.water_density_kg_m3);
        let k = wavenumber(omega, g, self.depth_m);
        let finite = self.uses_finite_depth(k);
        let (s, d) = self.wave_matrices(omega, k);
        let h = self.depth_m;
        // Vertical profile of the incident wave and of its z-derivative / k:
        // deep water e^{kz}; finite depth cosh k(z+h)/cosh kh, sinh k(z+h)/cosh kh.
        let profile = |z: f64| {
            if finite {
                let ch = (k * h).cosh();
                ((k * (z + h)).cosh() / ch, (k * (z + h)).sinh() / ch)
            } else {
                let e = (k * z).exp();
                (e, e)
            }
        };
        let n = self.len();
        let nh = headings.len();
        // Incident wave at each panel: Φ₀ = −i(g/ω) e^{kz} e^{ik(x cos β + y sin β)}.
        let incident = |p: usize, beta: f64| {
            let c = self.panels[p].centroid;
            let phase = k * (c.x * beta.cos() + c.y * beta.sin());
            let (vertical, vertical_dz) = profile(c.z);
            let wave = Complex64::new(phase.cos(), phase.sin());
            let e = wave * vertical;
            let phi0 = Complex64::new(0.0, -g / omega) * e;
            let grad = [
                phi0 * Complex64::new(0.0, k * beta.cos()),
                phi0 * Complex64::new(0.0, k * beta.sin()),
                Complex64::new(0.0, -g / omega) * wave * (k * vertical_dz),
            ];
            let nrm = self.panels[p].normal;
            let dphi0_dn = grad[0] * nrm.x + grad[1] * nrm.y + grad[2] * nrm.z;
            (phi0, dphi0_dn, e * (rho * g))
        };
        let mut u = Mat::<Complex64>::zeros(n, 6 + nh);
        for p in 0..n {
            for kk in 0..6 {
                u[(p, kk)] = Complex64::new(self.normals[p][kk], 0.0);
            }
            if p < self.n_hull {
                for (h, &beta) in headings.iter().enumerate() {
                    u[(p, 6 + h)] = -incident(p, beta).1;
                }
            }
        }
        let phi = self.solve(&s, &d, &u, omega)?;
        let f = self.radiation_integrals(&phi);
        let added_mass = Mat6::from_fn(|j, kk| f[j][kk].re);
        let damping = Mat6::from_fn(|j, kk| omega * f[j][kk].im);
        let mut excitation = Vec::with_capacity(nh);
        let mut haskind = Vec::with_capacity(nh);
        let mut fk_all = Vec::with_capacity(nh);
        let minus_i_omega_rho = Complex64::new(0.0, -omega * rho);
        for (h, &beta) in headings.iter().enumerate() {
            let mut x = [Complex64::new(0.0, 0.0); 6];
            let mut xh = [Complex64::new(0.0, 0.0); 6];
            let mut fk = [Complex64::new(0.0, 0.0); 6];
            for p in 0..self.n_hull {
                let (phi0, dphi0_dn, p0) = incident(p, beta);
                let area = self.panels[p].area;
                let nj = &self.normals[p];
                for j in 0..6 {
                    let froude = -p0 * (nj[j] * area);
                    fk[j] += froude;
                    x[j] += froude + minus_i_omega_rho * phi[(p, 6 + h)] * (nj[j] * area);
                    xh[j] += minus_i_omega_rho * (phi0 * nj[j] - phi[(p, j)] * dphi0_dn) * area;
                }
            }
            excitation.push(x);
            haskind.push(xh);
            fk_all.push(fk);
        }
        // Kochin functions H(θ) = (1/4π) ∫ (∂Φ/∂n − Φ ∂/∂n_ξ) e^{kζ − ik(ξ₁cosθ + ξ₂sinθ)} dS
        // over the hull (Green's identity in the far field; the lid carries Φ = 0).
        // In finite depth the vertical factor is the incident wave's
        // cosh k(ζ+h)/cosh kh (see crate::bem::drift for the normalisation).
        let angles = kochin_angles();
        let mut kochin_radiation = Vec::with_capacity(angles.len());
        let mut kochin_diffraction = vec![Vec::with_capacity(angles.len()); nh];
        for &theta in &angles {
            let (ct, st) = (theta.cos(), theta.sin());
            let mut hr = [Complex64::new(0.0, 0.0); 6];
            let mut hd = vec![Complex64::new(0.0, 0.0); nh];
            for p in 0..self.n_hull {
                let panel = &self.panels[p];
                let c = panel.centroid;
                let phase = -k * (c.x * ct + c.y * st);
                let wave = Complex64::new(phase.cos(), phase.sin()) * panel.area;
                // E = f(ζ) e^{−ik(ξ·e_θ)} with the incident wave's vertical profile f.
                let (vertical, vertical_dz) = profile(c.z);
                let e = wave * vertical;
                let n = panel.normal;
                // n·∇_ξ E
                let dn_e = wave
                    * Complex64::new(n.z * k * vertical_dz, -k * (n.x * ct + n.y * st) * vertical);
                for kk in 0..6 {
                    hr[kk] += u[(p, kk)] * e - phi[(p, kk)] * dn_e;
                }
                for (h, value) in hd.iter_mut().enumerate() {
                    *value += u[(p, 6 + h)] * e - phi[(p, 6 + h)] * dn_e;
                }
            }
            let scale = 1.0 / (4.0 * PI);
            kochin_radiation.push(hr.map(|v| v * scale));
            for (h, value) in hd.into_iter().enumerate() {
                kochin_diffraction[h].push(value * scale);
            }
        }
        Ok(FrequencyResult {
            omega,
            added_mass,
            damping,
            excitation,
            excitation_haskind: haskind,
            froude_krylov: fk_all,
            kochin_radiation,
            kochin_diffraction,
        })
    }

    /// Solves many frequencies in parallel (each with a single-threaded LU).
    ///
    /// # Errors
    /// The first frequency's error.
    pub fn solve_frequencies(
        &self,
        omegas: &[f64],
        headings: &[f64],
    ) -> Result<Vec<FrequencyResult>, BemError> {
        sequential_lu(|| self.frequencies_in_parallel(omegas, headings, &|| true))
    }

    /// As [`Self::solve_frequencies`], and also the infinite- and zero-frequency added
    /// mass ([`Self::limit_added_mass`]) in the same parallel set (a database needs
    /// both; two more systems keep the cores busy while the last frequencies finish).
    ///
    /// # Errors
    /// The first frequency's or limit's error.
    pub fn solve_with_limits(
        &self,
        omegas: &[f64],
        headings: &[f64],
    ) -> Result<(Vec<FrequencyResult>, [Mat6; 2]), BemError> {
        self.solve_with_limits_reporting(omegas, headings, &|| true)
    }

    /// As [`Self::solve_with_limits`], calling `on_solved` (from the solving thread)
    /// as each frequency is done, for a progress display; once it answers `false`
    /// no further frequency is started and the solve ends with [`BemError::Stopped`].
    ///
    /// # Errors
    /// The first frequency's or limit's error.
    pub fn solve_with_limits_reporting(
        &self,
        omegas: &[f64],
        headings: &[f64],
        on_solved: &(dyn Fn() -> bool + Sync),
    ) -> Result<(Vec<FrequencyResult>, [Mat6; 2]), BemError> {
        sequential_lu(|| {
            let (results, (inf, zero)) = rayon::join(
                || self.frequencies_in_parallel(omegas, headings, on_solved),
                || {
                    rayon::join(
                        || self.limit_added_mass(-1.0),
                        || self.limit_added_mass(1.0),
                    )
                },
            );
            Ok((results?, [inf?, zero?]))
        })
    }

    fn frequencies_in_parallel(
        &self,
        omegas: &[f64],
        headings: &[f64],
        on_solved: &(dyn Fn() -> bool + Sync),
    ) -> Result<Vec<FrequencyResult>, BemError> {
        let stopped = std::sync::atomic::AtomicBool::new(false);
        omegas
            .par_iter()
            .map(|&w| {
                if stopped.load(std::sync::atomic::Ordering::Relaxed) {
                    return Err(BemError::Stopped);
                }
                let result = self.solve_frequency(w, headings);
                if !on_solved() {
                    stopped.store(true, std::sync::atomic::Ordering::Relaxed);
                }
                result
            })
            .collect()
    }
}

/// Runs `work` with faer's LUs single-threaded (the parallelism is rayon's, across
/// frequencies and representations), then restores faer's setting.
fn sequential_lu<T>(work: impl FnOnce() -> T) -> T {
    let previous = faer::get_global_parallelism();
    faer::set_global_parallelism(faer::Par::Seq);
    let out = work();
    faer::set_global_parallelism(previous);
    out
}
