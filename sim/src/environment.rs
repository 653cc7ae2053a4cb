//! The physical environment every model lives in: gravity, water density and depth.

use serde::{Deserialize, Serialize};

/// Standard gravity [m/s²] (docs/oc4.md "Environment", OpenFAST `Gravity`).
pub const GRAVITY_M_S2: f64 = 9.80665;
/// Sea-water density [kg/m³] (docs/oc4.md, OpenFAST `WtrDens`).
pub const WATER_DENSITY_KG_M3: f64 = 1025.0;
/// Water depth of the OC4 site [m] (docs/oc4.md, OpenFAST `WtrDpth`).
pub const OC4_WATER_DEPTH_M: f64 = 200.0;
/// Kinematic viscosity of sea water [m²/s] (docs/oc4.md, OpenFAST `KinVisc`).
pub const KINEMATIC_VISCOSITY_M2_S: f64 = 1.464e-5;

/// Gravity, water density and depth (flat seabed at `z = −water_depth_m`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Environment {
    /// Gravitational acceleration [m/s²], acting towards −z.
    pub gravity_m_s2: f64,
    /// Water density [kg/m³].
    pub water_density_kg_m3: f64,
    /// Water depth [m]; the seabed is the plane `z = −water_depth_m`.
    pub water_depth_m: f64,
}

impl Default for Environment {
    /// The OC4 site of docs/oc4.md.
    fn default() -> Self {
        Self {
            gravity_m_s2: GRAVITY_M_S2,
            water_density_kg_m3: WATER_DENSITY_KG_M3,
            water_depth_m: OC4_WATER_DEPTH_M,
        }
    }
}

impl Environment {
    /// z of the seabed [m], earth frame.
    pub fn seabed_z_m(&self) -> f64 {
        -self.water_depth_m
    }
}
