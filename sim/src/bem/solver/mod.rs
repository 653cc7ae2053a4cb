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
//!
//! Here: the problem set-up ([`Prepared`]: panels, normals, the frequency-independent
//! Rankine integrals, the symmetry group) and the results; `assembly` builds the
//! matrices of one frequency, `frequency` solves and integrates, `symmetry` finds the
//! mesh's dihedral group and splits the solve into its irreducible parts.

use std::f64::consts::PI;

use num_complex::Complex64;
use rayon::prelude::*;
use thiserror::Error;

use crate::bem::green::rankine::rankine_integral;
use crate::bem::mesh::{Mesh, Panel};
use crate::environment::Environment;
use crate::math::{Mat6, Vec3};

mod assembly;
mod frequency;
mod symmetry;

use symmetry::Group;
pub use symmetry::MAX_ROTATION_ORDER;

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
    /// The caller's progress callback asked the solve to stop.
    #[error("the solve was stopped before every frequency was solved")]
    Stopped,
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
    /// The collocation rows assembled: every panel, or with a symmetry group one
    /// representative per orbit (the other rows follow by the group's action).
    rows: Vec<usize>,
    /// The dihedral group the solve exploits, when the mesh has one.
    group: Option<Group>,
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

    /// As [`Self::with_depth`], choosing whether the mesh's symmetry group (mirror
    /// y = 0 and rotations about the z axis, detected from the panels) is exploited.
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
        let group = if use_symmetry {
            Group::detect(&mesh.panels)
        } else {
            None
        };
        let rows: Vec<usize> = match &group {
            Some(group) => group.representatives(),
            None => (0..n).collect(),
        };
        let pairs = Self::pair_data(&mesh, &rows, depth_m);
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
            group,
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

    /// The frequency-independent integrals of every assembled row against every panel.
    fn pair_data(mesh: &Mesh, rows: &[usize], depth_m: f64) -> Vec<PairData> {
        let n = mesh.len();
        (0..rows.len() * n)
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
            .collect()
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
}
