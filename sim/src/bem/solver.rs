//! The frequency-domain radiation–diffraction solver (direct formulation, infinite or
//! finite depth, time factor `e^{−iωt}`, normals into the fluid).
//!
//! Green's second identity with the free-surface Green function
//! `G = −(1/4π)[1/R + 1/R₁ + k 𝒢⁺(k R_h, k(x₃+ξ₃))]` gives for the potential on the
//! hull (docs/bem.md §1.2) `D Φ = S ∂Φ/∂n` with
//! `S_ij = ∫_Γj G(x_i, ξ) dS`, `D_ij = δ_ij/2 + ∫_Γj ∂G/∂n_ξ dS`. The Rankine parts are
//! integrated exactly over each panel (Hess–Smith, at the collocation point and at its
//! mirror image in z = 0) and computed once for all frequencies; the wave part uses the
//! centroid rule, except its `2k/R₁` piece, which reuses the exact image integral.
//! At each frequency `D` is LU-factorised once (faer, partial pivoting) and reused for
//! the six radiation problems (unit-velocity potentials, `∂φ̃_k/∂n = n_k`) and every
//! heading's diffraction problem (`∂Φ_D/∂n = −∂Φ₀/∂n`). Then
//! `A_jk + (i/ω) B_jk = −ρ ∫ φ̃_k n_j dS`, `X_j = −∫ p₀ n_j dS − iωρ ∫ Φ_D n_j dS`
//! (Froude–Krylov + diffraction), and the Haskind excitation
//! `X_j^H = −iωρ ∫ (Φ₀ n_j − φ̃_j ∂Φ₀/∂n) dS` as an independent check.
//! The limits ω → 0 and ω → ∞ use the Rankine kernels `1/R ± 1/R₁` alone. In finite
//! depth (below `kh = KH_DEEP`) the Green function of [`crate::bem::green::finite`]
//! replaces the wave term, the seabed image is integrated exactly like the free-surface
//! one, and the incident wave has the `cosh k(z+h)/cosh kh` profile.
//! Frequencies are independent and solved in parallel (rayon), each with a
//! single-threaded LU.

use std::f64::consts::PI;

use faer::Mat;
use faer::linalg::solvers::Solve;
use num_complex::Complex64;
use rayon::prelude::*;
use thiserror::Error;

use crate::bem::green::finite::{FiniteDepth, KH_DEEP, wavenumber};
use crate::bem::green::rankine::rankine_integral;
use crate::bem::green::table::WaveTable;
use crate::bem::mesh::{Mesh, Panel};
use crate::environment::Environment;
use crate::math::{Mat6, Vec3};

/// Largest mesh accepted (two dense complex N² matrices per frequency in flight:
/// 12,000 panels ≈ 4.6 GB).
pub const MAX_PANELS: usize = 12_000;

/// Errors of the BEM solver.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BemError {
    /// The mesh is empty, too large or lies partly above the free surface.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A frequency is not positive and finite.
    #[error("invalid frequency {0} rad/s: must be finite and > 0")]
    InvalidFrequency(f64),
    /// The influence matrix is singular (a degenerate mesh).
    #[error("singular influence matrix at ω = {omega} rad/s")]
    Singular {
        /// Frequency [rad/s].
        omega: f64,
    },
}

/// Frequency-independent geometry and Rankine integrals for every panel pair.
struct PairData {
    /// `∫ 1/R dS` at the collocation point.
    p: f64,
    /// `∫ 1/R₁ dS` (image of the collocation point in z = 0).
    p_image: f64,
    /// `∫ ∂(1/R)/∂n_ξ dS` (solid angle with sign).
    w: f64,
    /// `∫ ∂(1/R₁)/∂n_ξ dS`.
    w_image: f64,
    /// `∫ 1/|x_s − ξ| dS`, `x_s` the image of the collocation point in the seabed
    /// (finite depth only; 0 otherwise).
    p_seabed: f64,
    /// `∫ ∂(1/|x_s − ξ|)/∂n_ξ dS`.
    w_seabed: f64,
    /// Horizontal distance between collocation point and panel centroid [m].
    rh: f64,
    /// `x₃ + ξ₃` [m] (≤ 0).
    zsum: f64,
    /// `n_ξ,h · (ξ_h − x_h)/R_h` (horizontal part of `∇_ξ R_h · n_ξ`).
    e: f64,
}

/// A mesh prepared for solving: panel data and the frequency-independent integrals.
///
/// Unknowns are the hull panels followed by the optional lid panels (the interior
/// free surface, for irregular-frequency removal): on lid rows `∂Φ/∂n = 0` and the
/// extended system's exact solution has `Φ = 0` on the lid (it is the interior Green
/// identity, which fails to be enforced at irregular frequencies without the lid;
/// Lee, Newman & Zhu 1996). Pressures are integrated over hull panels only.
pub struct Prepared {
    /// Water depth [m] (infinite for deep water).
    depth_m: f64,
    /// Largest horizontal collocation–panel distance [m].
    r_max: f64,
    /// Deepest panel vertex below z = 0 [m].
    depth_extent: f64,
    panels: Vec<Panel>,
    n_hull: usize,
    /// Pair data of the assembled rows, row-major: `row_index * n + j`.
    pairs: Vec<PairData>,
    /// The collocation rows assembled: every panel, or with mirror symmetry the
    /// panels with y > 0 only (the other half follows by reflection).
    rows: Vec<usize>,
    /// Mirror image (about y = 0) of every panel, when the mesh has that symmetry.
    mirror: Option<Vec<usize>>,
    /// Generalised normals `n_j` (6 per panel) about the reference point.
    normals: Vec<[f64; 6]>,
    env: Environment,
}

/// Everything computed at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResult {
    /// Frequency [rad/s].
    pub omega: f64,
    /// Added mass [kg, kg·m, kg·m²].
    pub added_mass: Mat6,
    /// Radiation damping [kg/s, …].
    pub damping: Mat6,
    /// Excitation per unit wave amplitude for each heading (Froude–Krylov +
    /// diffraction) [N/m, N·m/m], `e^{−iωt}` convention.
    pub excitation: Vec<[Complex64; 6]>,
    /// The same from the Haskind relation (radiation potentials only).
    pub excitation_haskind: Vec<[Complex64; 6]>,
    /// Froude–Krylov part alone.
    pub froude_krylov: Vec<[Complex64; 6]>,
    /// Far-field (Kochin) functions of the six unit-velocity radiation potentials at
    /// the angles [`kochin_angles`] (see [`crate::bem::drift`] for the definition).
    pub kochin_radiation: Vec<[Complex64; 6]>,
    /// Kochin function of the diffraction potential, per heading, at the same angles
    /// (vertical factor: the incident wave's profile, so finite depth is included).
    pub kochin_diffraction: Vec<Vec<Complex64>>,
}

/// Number of far-field angles θ = 2π i / N at which Kochin functions are kept
/// (the drift integrals are trapezoid sums over them: spectrally accurate for the
/// smooth periodic integrands).
pub const KOCHIN_ANGLES: usize = 72;

/// The far-field angles θ_i [rad].
pub fn kochin_angles() -> Vec<f64> {
    (0..KOCHIN_ANGLES)
        .map(|i| 2.0 * PI * i as f64 / KOCHIN_ANGLES as f64)
        .collect()
}

/// Centroid rounding [m] used to match mirror-image panels.
const MIRROR_MATCH_M: f64 = 1e-6;

/// The mirror image about y = 0 of every panel, if every panel has one (by centroid and
/// normal) and none lies on the plane; otherwise `None`.
fn mirror_map(panels: &[Panel]) -> Option<Vec<usize>> {
    use std::collections::HashMap;
    let key = |x: f64, y: f64, z: f64| {
        (
            (x / MIRROR_MATCH_M).round() as i64,
            (y / MIRROR_MATCH_M).round() as i64,
            (z / MIRROR_MATCH_M).round() as i64,
        )
    };
    let index: HashMap<_, usize> = panels
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p.centroid.x, p.centroid.y, p.centroid.z), i))
        .collect();
    let mut mirror = Vec::with_capacity(panels.len());
    for p in panels {
        if p.centroid.y.abs() < MIRROR_MATCH_M {
            return None;
        }
        let j = *index.get(&key(p.centroid.x, -p.centroid.y, p.centroid.z))?;
        let q = &panels[j];
        let reflected = Vec3::new(p.normal.x, -p.normal.y, p.normal.z);
        if (q.normal - reflected).norm() > 1e-9 || (q.area - p.area).abs() > 1e-9 * p.area {
            return None;
        }
        mirror.push(j);
    }
    Some(mirror)
}

/// Generalised normal of a panel about `reference`: `(n, (x − r₀) × n)`.
fn generalised_normal(n: &Vec3, x: &Vec3, reference: &Vec3) -> [f64; 6] {
    let m = (x - reference).cross(n);
    [n.x, n.y, n.z, m.x, m.y, m.z]
}

impl Prepared {
    /// Validates the mesh and computes the frequency-independent integrals.
    ///
    /// # Errors
    /// [`BemError::InvalidMesh`] for an empty or oversized mesh, or panels above z = 0.
    pub fn new(
        hull: &Mesh,
        lid: Option<&Mesh>,
        env: &Environment,
        reference: Vec3,
    ) -> Result<Self, BemError> {
        Self::with_depth(hull, lid, env, reference, f64::INFINITY)
    }

    /// As [`Self::new`] in water of depth `depth_m` (`f64::INFINITY` for deep water).
    ///
    /// # Errors
    /// As [`Self::new`]; also a mesh reaching below the seabed.
    pub fn with_depth(
        hull: &Mesh,
        lid: Option<&Mesh>,
        env: &Environment,
        reference: Vec3,
        depth_m: f64,
    ) -> Result<Self, BemError> {
        Self::with_options(hull, lid, env, reference, depth_m, true)
    }

    /// As [`Self::with_depth`], choosing whether a mirror symmetry about y = 0 (detected
    /// from the panels) is exploited.
    ///
    /// # Errors
    /// As [`Self::with_depth`].
    pub fn with_options(
        hull: &Mesh,
        lid: Option<&Mesh>,
        env: &Environment,
        reference: Vec3,
        depth_m: f64,
        use_symmetry: bool,
    ) -> Result<Self, BemError> {
        if depth_m.is_nan() || depth_m <= 0.0 {
            return Err(BemError::InvalidMesh(format!(
                "water depth {depth_m} m must be > 0"
            )));
        }
        let mut panels = hull.panels.clone();
        let n_hull = panels.len();
        if let Some(lid) = lid {
            panels.extend_from_slice(&lid.panels);
        }
        let mesh = Mesh {
            panels,
            symmetry: hull.symmetry,
        };
        let n = mesh.len();
        if n == 0 || n > MAX_PANELS {
            return Err(BemError::InvalidMesh(format!(
                "{n} panels (need 1..={MAX_PANELS})"
            )));
        }
        let tol = 1e-9 * (1.0 + mesh.max_radius());
        if let Some(k) = mesh
            .panels
            .iter()
            .position(|p| p.vertices.iter().any(|v| v.z > tol) || !p.area.is_finite())
        {
            return Err(BemError::InvalidMesh(format!(
                "panel {k} lies above the free surface z = 0 or is degenerate; clip the hull first"
            )));
        }
        let mirror = if use_symmetry {
            mirror_map(&mesh.panels)
        } else {
            None
        };
        let rows: Vec<usize> = match &mirror {
            Some(_) => (0..n)
                .filter(|&i| mesh.panels[i].centroid.y > 0.0)
                .collect(),
            None => (0..n).collect(),
        };
        let pairs: Vec<PairData> = (0..rows.len() * n)
            .into_par_iter()
            .map(|idx| {
                let (i, j) = (rows[idx / n], idx % n);
                let xi = mesh.panels[i].centroid;
                let pj = &mesh.panels[j];
                let direct = rankine_integral(pj, &xi);
                let image_point = Vec3::new(xi.x, xi.y, -xi.z);
                let image = rankine_integral(pj, &image_point);
                let (p_seabed, w_seabed) = if depth_m.is_finite() {
                    let seabed_point = Vec3::new(xi.x, xi.y, -xi.z - 2.0 * depth_m);
                    let sb = rankine_integral(pj, &seabed_point);
                    (sb.potential, -pj.normal.dot(&sb.gradient))
                } else {
                    (0.0, 0.0)
                };
                let dh = Vec3::new(pj.centroid.x - xi.x, pj.centroid.y - xi.y, 0.0);
                let rh = dh.norm();
                let e = if rh > 0.0 {
                    pj.normal.dot(&dh) / rh
                } else {
                    0.0
                };
                PairData {
                    p: direct.potential,
                    // ∂/∂n_ξ (1/|x − ξ|) = n_ξ·(x − ξ)/R³ = −n_ξ·∇_x ∫ 1/R.
                    w: -pj.normal.dot(&direct.gradient),
                    p_image: image.potential,
                    // 1/R₁ = 1/|x' − ξ|: same formula at the mirrored field point.
                    w_image: -pj.normal.dot(&image.gradient),
                    p_seabed,
                    w_seabed,
                    rh,
                    zsum: xi.z + pj.centroid.z,
                    e,
                }
            })
            .collect();
        let normals = mesh
            .panels
            .iter()
            .enumerate()
            .map(|(k, p)| {
                if k < n_hull {
                    generalised_normal(&p.normal, &p.centroid, &reference)
                } else {
                    [0.0; 6] // lid rows: ∂Φ/∂n = 0 for every problem
                }
            })
            .collect();
        if depth_m.is_finite() {
            if let Some(k) = mesh
                .panels
                .iter()
                .position(|p| p.vertices.iter().any(|v| v.z < -depth_m - tol))
            {
                return Err(BemError::InvalidMesh(format!(
                    "panel {k} lies below the seabed at z = {}",
                    -depth_m
                )));
            }
        }
        let r_max = pairs.iter().map(|q: &PairData| q.rh).fold(0.0, f64::max);
        let depth_extent = mesh
            .panels
            .iter()
            .flat_map(|p| p.vertices.iter().map(|v| -v.z))
            .fold(0.0, f64::max);
        Ok(Self {
            rows,
            mirror,
            depth_m,
            r_max,
            depth_extent,
            panels: mesh.panels,
            n_hull,
            pairs,
            normals,
            env: *env,
        })
    }

    /// Number of unknowns (hull and lid panels).
    pub fn len(&self) -> usize {
        self.panels.len()
    }

    /// Whether there are no unknowns (never, once prepared).
    pub fn is_empty(&self) -> bool {
        self.panels.is_empty()
    }

    /// Number of hull panels.
    pub fn hull_len(&self) -> usize {
        self.n_hull
    }

    /// Assembles `(S, D)` for the Rankine kernel `1/R + image_sign/R₁` (no wave term):
    /// `image_sign = +1` is the ω → 0 limit, `−1` the ω → ∞ limit.
    fn rankine_matrices(&self, image_sign: f64) -> (Mat<Complex64>, Mat<Complex64>) {
        let n = self.len();
        let m = self.rows.len();
        let c = -1.0 / (4.0 * PI);
        let s = Mat::from_fn(m, n, |r, j| {
            let q = &self.pairs[r * n + j];
            Complex64::new(c * (q.p + image_sign * q.p_image), 0.0)
        });
        let d = Mat::from_fn(m, n, |r, j| {
            let q = &self.pairs[r * n + j];
            let jump = if self.rows[r] == j { 0.5 } else { 0.0 };
            Complex64::new(jump + c * (q.w + image_sign * q.w_image), 0.0)
        });
        (s, d)
    }

    /// Whether frequency ω is solved with the finite-depth Green function.
    fn uses_finite_depth(&self, k: f64) -> bool {
        self.depth_m.is_finite() && k * self.depth_m < KH_DEEP
    }

    /// Assembles `(S, D)` with the free-surface Green function at frequency `omega`
    /// (wavenumber `k` of the dispersion relation).
    fn wave_matrices(&self, omega: f64, k: f64) -> (Mat<Complex64>, Mat<Complex64>) {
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

    /// Solves `D Φ = S U` for the columns of `u` from the assembled rows of `S` and `D`.
    ///
    /// With mirror symmetry (rows `A` = panels with y > 0, `B` their images) the system
    /// is `[[P, Q], [Q, P]]` with `P = D[A, A]`, `Q = D[A, B]`, and the right-hand side of
    /// the B rows is `S[A, :]` applied to the mirrored boundary data; it splits into
    /// `(P + Q) Φ₊ = (r_A + r_B)/2`, `(P − Q) Φ₋ = (r_A − r_B)/2`, `Φ_A = Φ₊ + Φ₋`,
    /// `Φ_B = Φ₊ − Φ₋`: two LUs of half size, a quarter of the work.
    fn solve(
        &self,
        s: &Mat<Complex64>,
        d: &Mat<Complex64>,
        u: &Mat<Complex64>,
        omega: f64,
    ) -> Result<Mat<Complex64>, BemError> {
        let phi = match &self.mirror {
            None => d.partial_piv_lu().solve(s * u),
            Some(mirror) => {
                let n = self.len();
                let m = self.rows.len();
                let u_mirrored = Mat::from_fn(n, u.ncols(), |j, c| u[(mirror[j], c)]);
                let r_a = s * u;
                let r_b = s * &u_mirrored;
                let plus = Mat::from_fn(m, m, |r, c| {
                    d[(r, self.rows[c])] + d[(r, mirror[self.rows[c]])]
                });
                let minus = Mat::from_fn(m, m, |r, c| {
                    d[(r, self.rows[c])] - d[(r, mirror[self.rows[c]])]
                });
                let half = Complex64::new(0.5, 0.0);
                let rhs_plus =
                    Mat::from_fn(m, u.ncols(), |r, c| (r_a[(r, c)] + r_b[(r, c)]) * half);
                let rhs_minus =
                    Mat::from_fn(m, u.ncols(), |r, c| (r_a[(r, c)] - r_b[(r, c)]) * half);
                let x_plus = plus.partial_piv_lu().solve(&rhs_plus);
                let x_minus = minus.partial_piv_lu().solve(&rhs_minus);
                let mut phi = Mat::<Complex64>::zeros(n, u.ncols());
                for (r, &i) in self.rows.iter().enumerate() {
                    for c in 0..u.ncols() {
                        phi[(i, c)] = x_plus[(r, c)] + x_minus[(r, c)];
                        phi[(mirror[i], c)] = x_plus[(r, c)] - x_minus[(r, c)];
                    }
                }
                phi
            }
        };
        if phi
            .col_iter()
            .flat_map(|c| c.iter().copied().collect::<Vec<_>>())
            .any(|z| !z.re.is_finite() || !z.im.is_finite())
        {
            return Err(BemError::Singular { omega });
        }
        Ok(phi)
    }

    /// Whether the solve exploits the mirror symmetry y = 0.
    pub fn uses_mirror_symmetry(&self) -> bool {
        self.mirror.is_some()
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

    /// The generalised-normal radiation boundary data: column k holds `n_k`.
    fn radiation_rhs(&self) -> Mat<Complex64> {
        Mat::from_fn(self.len(), 6, |p, k| {
            Complex64::new(self.normals[p][k], 0.0)
        })
    }

    /// Infinite-frequency (`image_sign = −1`) or zero-frequency (`+1`) added mass.
    ///
    /// # Errors
    /// [`BemError::Singular`] for a degenerate mesh.
    pub fn limit_added_mass(&self, image_sign: f64) -> Result<Mat6, BemError> {
        let (s, d) = self.rankine_matrices(image_sign);
        let phi = self.solve(&s, &d, &self.radiation_rhs(), 0.0)?;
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
        let previous = faer::get_global_parallelism();
        faer::set_global_parallelism(faer::Par::Seq);
        let out = omegas
            .par_iter()
            .map(|&w| self.solve_frequency(w, headings))
            .collect();
        faer::set_global_parallelism(previous);
        out
    }
}
