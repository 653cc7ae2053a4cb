//! Material and hydrodynamic properties of a mooring line type: the OC4 chain and the
//! physical checks of any line type (the data type is the model file's,
//! [`proto::model::LineProperties`]).

pub use proto::model::LineProperties;

use crate::environment::Environment;
use crate::mooring::MooringError;

/// OC4 line diameter [m] (docs/oc4.md; paper Table 1).
pub const OC4_DIAMETER_M: f64 = 0.0766;
/// OC4 line mass per length in air [kg/m] (docs/oc4.md; paper Table 1).
pub const OC4_MASS_PER_LENGTH_KG_M: f64 = 113.35;
/// OC4 line axial stiffness EA [N] (docs/oc4.md; paper Table 1: 753.6 MN).
pub const OC4_EA_N: f64 = 7.536e8;
/// MoorDyn transverse drag coefficient of the OpenFAST OC4 model [-].
pub const OC4_CD_NORMAL: f64 = 2.0;
/// MoorDyn transverse added-mass coefficient [-].
pub const OC4_CA_NORMAL: f64 = 0.8;
/// MoorDyn axial (tangential) drag coefficient [-].
pub const OC4_CD_AXIAL: f64 = 0.4;
/// MoorDyn axial added-mass coefficient [-].
pub const OC4_CA_AXIAL: f64 = 0.25;
/// Internal axial damping as a fraction of critical for the highest axial mode of the
/// discretised line (docs/oc4.md: "internal damping set to critical", MoorDyn BA = −1).
pub const OC4_INTERNAL_DAMPING_RATIO: f64 = 1.0;
/// Seabed contact stiffness [Pa/m] (MoorDyn `kbot` of the OpenFAST model).
pub const OC4_SEABED_STIFFNESS_PA_M: f64 = 3.0e6;
/// Seabed contact damping [Pa·s/m] (MoorDyn `cbot` of the OpenFAST model).
pub const OC4_SEABED_DAMPING_PA_S_M: f64 = 3.0e5;

/// The OC4 DeepCwind chain of docs/oc4.md (OpenFAST MoorDyn coefficients).
pub fn oc4_line_type() -> LineProperties {
    LineProperties {
        diameter_m: OC4_DIAMETER_M,
        mass_per_length_kg_m: OC4_MASS_PER_LENGTH_KG_M,
        ea_n: OC4_EA_N,
        cd_normal: OC4_CD_NORMAL,
        ca_normal: OC4_CA_NORMAL,
        cd_axial: OC4_CD_AXIAL,
        ca_axial: OC4_CA_AXIAL,
        internal_damping_ratio: OC4_INTERNAL_DAMPING_RATIO,
        seabed_stiffness_pa_m: OC4_SEABED_STIFFNESS_PA_M,
        seabed_damping_pa_s_m: OC4_SEABED_DAMPING_PA_S_M,
        seabed_friction: 0.0,
    }
}

/// Checks that every property of `line` is finite and physical in `env`.
///
/// # Errors
/// [`MooringError::InvalidParameter`] naming the first property at fault.
pub fn validate(line: &LineProperties, env: &Environment) -> Result<(), MooringError> {
    let positive = [
        ("diameter_m", line.diameter_m),
        ("mass_per_length_kg_m", line.mass_per_length_kg_m),
        ("ea_n", line.ea_n),
    ];
    for (name, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(MooringError::invalid(name, value, "must be finite and > 0"));
        }
    }
    let non_negative = [
        ("cd_normal", line.cd_normal),
        ("ca_normal", line.ca_normal),
        ("cd_axial", line.cd_axial),
        ("ca_axial", line.ca_axial),
        ("internal_damping_ratio", line.internal_damping_ratio),
        ("seabed_stiffness_pa_m", line.seabed_stiffness_pa_m),
        ("seabed_damping_pa_s_m", line.seabed_damping_pa_s_m),
        ("seabed_friction", line.seabed_friction),
    ];
    for (name, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return Err(MooringError::invalid(
                name,
                value,
                "must be finite and >= 0",
            ));
        }
    }
    let w = line.submerged_weight_n_m(env);
    if w <= 0.0 {
        return Err(MooringError::invalid(
            "submerged_weight_n_m",
            w,
            "the line must be heavier than the water it displaces",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oc4_apparent_mass_matches_the_oc4_report() {
        // OC4 report (Robertson et al. 2014) Table 4-1: mass in water 108.63 kg/m.
        let env = Environment::default();
        let apparent = oc4_line_type().submerged_weight_n_m(&env) / env.gravity_m_s2;
        assert!((apparent - 108.63).abs() < 0.01, "{apparent}");
    }
}
