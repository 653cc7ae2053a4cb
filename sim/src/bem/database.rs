//! The hydrodynamic database of one hull: everything the time domain needs from the
//! frequency domain, from the built-in solver or from WAMIT files.

use num_complex::Complex64;
use serde::Serialize;

use crate::bem::hydrostatics::Hydrostatics;
use crate::bem::mesh::Mesh;
use crate::bem::solver::{BemError, Prepared};
use crate::environment::Environment;
use crate::math::{Mat6, Vec3};

/// Frequency-domain hydrodynamic coefficients of a rigid hull about a reference point
/// (the body origin). Complex amplitudes use the solver's `e^{−iωt}` convention.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HydroDatabase {
    /// Water density [kg/m³] and gravity [m/s²] the data were computed with.
    pub water_density_kg_m3: f64,
    /// Gravity [m/s²].
    pub gravity_m_s2: f64,
    /// Water depth [m] (`f64::INFINITY` for deep water).
    pub water_depth_m: f64,
    /// Wave frequencies [rad/s], increasing.
    pub omegas: Vec<f64>,
    /// Wave headings [rad] (direction of travel, 0 = +x).
    pub headings_rad: Vec<f64>,
    /// Added mass per frequency.
    pub added_mass: Vec<Mat6>,
    /// Radiation damping per frequency.
    pub damping: Vec<Mat6>,
    /// Excitation per frequency, heading and DOF, per unit wave amplitude.
    pub excitation: Vec<Vec<[Complex64; 6]>>,
    /// Infinite-frequency added mass.
    pub added_mass_inf: Mat6,
    /// Zero-frequency added mass.
    pub added_mass_zero: Mat6,
    /// Buoyancy and waterplane restoring matrix (no body gravity), as in a WAMIT
    /// `.hst` of an OpenFAST model.
    pub restoring: Mat6,
    /// Kochin functions of the radiation potentials per frequency, at
    /// [`crate::bem::solver::kochin_angles`], deep or finite depth (empty when read
    /// from WAMIT files, which do not carry them).
    pub kochin_radiation: Vec<Vec<[Complex64; 6]>>,
    /// Kochin functions of the diffraction potential per frequency and heading.
    pub kochin_diffraction: Vec<Vec<Vec<Complex64>>>,
}

impl HydroDatabase {
    /// Solves the hull (with optional interior lid) at every frequency and heading in
    /// water of depth `depth_m` (`f64::INFINITY` for deep water).
    ///
    /// The ω → 0 and ω → ∞ limits are solved without the seabed (its static image
    /// changes them by ~(size/2h)³, 1e-3 for the OC4 in 200 m).
    ///
    /// # Errors
    /// Invalid mesh or frequency, or a singular system.
    pub fn compute(
        hull: &Mesh,
        lid: Option<&Mesh>,
        env: &Environment,
        depth_m: f64,
        omegas: &[f64],
        headings_rad: &[f64],
    ) -> Result<Self, BemError> {
        let reference = Vec3::zeros();
        let prep = Prepared::with_depth(hull, lid, env, reference, depth_m)?;
        let results = prep.solve_frequencies(omegas, headings_rad)?;
        let hydrostatics = Hydrostatics::of(hull, env, reference);
        Ok(Self {
            water_density_kg_m3: env.water_density_kg_m3,
            gravity_m_s2: env.gravity_m_s2,
            water_depth_m: depth_m,
            omegas: omegas.to_vec(),
            headings_rad: headings_rad.to_vec(),
            added_mass: results.iter().map(|r| r.added_mass).collect(),
            damping: results.iter().map(|r| r.damping).collect(),
            excitation: results.iter().map(|r| r.excitation.clone()).collect(),
            added_mass_inf: prep.limit_added_mass(-1.0)?,
            added_mass_zero: prep.limit_added_mass(1.0)?,
            restoring: hydrostatics.restoring_buoyancy,
            kochin_radiation: results.iter().map(|r| r.kochin_radiation.clone()).collect(),
            kochin_diffraction: results
                .iter()
                .map(|r| r.kochin_diffraction.clone())
                .collect(),
        })
    }
}
