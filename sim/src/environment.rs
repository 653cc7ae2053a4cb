//! The physical environment every model lives in: gravity, water density and depth
//! (the data type is the model file's, [`proto::model::Environment`]), and the water's
//! viscosity.

pub use proto::model::{Environment, GRAVITY_M_S2, OC4_WATER_DEPTH_M, WATER_DENSITY_KG_M3};

/// Kinematic viscosity of sea water [m²/s] (docs/oc4.md, OpenFAST `KinVisc`).
pub const KINEMATIC_VISCOSITY_M2_S: f64 = 1.464e-5;
