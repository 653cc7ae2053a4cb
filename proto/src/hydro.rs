//! The hydrodynamic database of one hull, as data: everything the time domain needs
//! from the frequency domain. The coordinator solves it once per campaign and serves
//! it to every worker ([`crate::api::HydroPayload`]); the physics engine computes it
//! (`sim::bem::database`) or reads it from WAMIT files, and caches it on disk in this
//! shape.
//!
//! Matrices are 6×6 about the body origin, DOF order surge, sway, heave, roll, pitch,
//! yaw; as JSON a matrix is its 36 entries column by column, a complex number
//! `[re, im]`. Complex amplitudes use the solver's `e^{−iωt}` convention.

use nalgebra::Matrix6;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Frequency-domain hydrodynamic coefficients of a rigid hull about a reference point
/// (the body origin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HydroDatabase {
    /// Water density [kg/m³] the data were computed with.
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
    pub added_mass: Vec<Matrix6<f64>>,
    /// Radiation damping per frequency.
    pub damping: Vec<Matrix6<f64>>,
    /// Excitation per frequency, heading and DOF, per unit wave amplitude.
    pub excitation: Vec<Vec<[Complex64; 6]>>,
    /// Infinite-frequency added mass.
    pub added_mass_inf: Matrix6<f64>,
    /// Zero-frequency added mass.
    pub added_mass_zero: Matrix6<f64>,
    /// Buoyancy and waterplane restoring matrix (no body gravity), as in a WAMIT
    /// `.hst` of an OpenFAST model.
    pub restoring: Matrix6<f64>,
    /// Kochin functions of the radiation potentials per frequency, at the solver's
    /// Kochin angles, deep or finite depth (empty when read from WAMIT files, which do
    /// not carry them).
    pub kochin_radiation: Vec<Vec<[Complex64; 6]>>,
    /// Kochin functions of the diffraction potential per frequency and heading.
    pub kochin_diffraction: Vec<Vec<Vec<Complex64>>>,
    /// Mean drift load per unit wave amplitude squared [N/m², N·m/m²] per frequency and
    /// heading, when it comes with the data (WAMIT `.8`/`.9`); empty for the built-in
    /// solver, whose drift is computed per case from the Kochin functions and the
    /// damaged system's motions.
    #[serde(default)]
    pub mean_drift: Vec<Vec<[f64; 6]>>,
}
