//! Rigid-body mass properties of the OC4 system: platform, tower and parked
//! rotor-nacelle assembly as one rigid body (docs/oc4.md "Mass").

use crate::math::{Mat3, Mat6, Vec3};

/// Platform mass incl. ballast [kg] (paper Table 1, OC4 report).
pub const PLATFORM_MASS_KG: f64 = 1.3473e7;
/// Platform centre of mass [m] (paper Table 1: 13.46 m below SWL).
pub const PLATFORM_CM_M: [f64; 3] = [0.0, 0.0, -13.46];
/// Platform roll and pitch inertia about its CM [kg·m²].
pub const PLATFORM_ROLL_PITCH_INERTIA_KG_M2: f64 = 6.827e9;
/// Platform yaw inertia about its CM [kg·m²].
pub const PLATFORM_YAW_INERTIA_KG_M2: f64 = 1.226e10;
/// Rigid tower mass [kg] (OpenFAST ElastoDyn).
pub const TOWER_MASS_KG: f64 = 249_718.0;
/// Tower centre of mass height [m].
pub const TOWER_CM_Z_M: f64 = 43.35;
/// Rotor-nacelle assembly mass [kg].
pub const RNA_MASS_KG: f64 = 350_000.0;
/// Rotor-nacelle assembly height [m].
pub const RNA_Z_M: f64 = 89.35;

/// A rigid body part: mass, centre of mass and inertia about its own centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidPart {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass [m], body frame.
    pub cm_m: Vec3,
    /// Inertia tensor about the part's centre of mass [kg·m²].
    pub inertia_cm: Mat3,
}

/// Mass properties of the assembled rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass [kg].
    pub mass_kg: f64,
    /// Centre of gravity [m], body frame.
    pub cog_m: Vec3,
    /// 6×6 mass matrix about the body origin (SWL on the centreline).
    pub matrix: Mat6,
}

/// Skew matrix `[r]×` with `[r]× v = r × v`.
fn skew(r: &Vec3) -> Mat3 {
    Mat3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Assembles parts into the mass matrix about the origin: `[[m I, −m[r]×], [m[r]×, I_o]]`
/// with `I_o = Σ (I_cm + m(|r|² I − r rᵀ))`.
pub fn assemble(parts: &[RigidPart]) -> MassProperties {
    let mut matrix = Mat6::zeros();
    let mut mass = 0.0;
    let mut moment = Vec3::zeros();
    for p in parts {
        let m = p.mass_kg;
        let r = p.cm_m;
        mass += m;
        moment += r * m;
        let s = skew(&r) * m;
        let inertia = p.inertia_cm + (Mat3::identity() * r.norm_squared() - r * r.transpose()) * m;
        for i in 0..3 {
            matrix[(i, i)] += m;
            for j in 0..3 {
                matrix[(i, 3 + j)] -= s[(i, j)];
                matrix[(3 + i, j)] += s[(i, j)];
                matrix[(3 + i, 3 + j)] += inertia[(i, j)];
            }
        }
    }
    MassProperties {
        mass_kg: mass,
        cog_m: moment / mass,
        matrix,
    }
}

/// The OC4 platform with its rigid tower and parked RNA. The tower and RNA are point
/// masses (their own inertia about their CM — a few 1e7 kg·m² — is below 1 % of the
/// 1e10 kg·m² their offsets contribute); `with_turbine = false` models the platform
/// alone (docs/oc4.md: it then floats about 1.5 m higher).
pub fn oc4_mass(with_turbine: bool) -> MassProperties {
    let platform = RigidPart {
        mass_kg: PLATFORM_MASS_KG,
        cm_m: Vec3::from(PLATFORM_CM_M),
        inertia_cm: Mat3::from_diagonal(&Vec3::new(
            PLATFORM_ROLL_PITCH_INERTIA_KG_M2,
            PLATFORM_ROLL_PITCH_INERTIA_KG_M2,
            PLATFORM_YAW_INERTIA_KG_M2,
        )),
    };
    let mut parts = vec![platform];
    if with_turbine {
        parts.push(RigidPart {
            mass_kg: TOWER_MASS_KG,
            cm_m: Vec3::new(0.0, 0.0, TOWER_CM_Z_M),
            inertia_cm: Mat3::zeros(),
        });
        parts.push(RigidPart {
            mass_kg: RNA_MASS_KG,
            cm_m: Vec3::new(0.0, 0.0, RNA_Z_M),
            inertia_cm: Mat3::zeros(),
        });
    }
    assemble(&parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_with_parallel_axis_terms() {
        let m = oc4_mass(true);
        assert!((m.matrix - m.matrix.transpose()).amax() < 1e-6);
        assert!(m.matrix.symmetric_eigenvalues().min() > 0.0);
        assert!((m.mass_kg - 14_072_718.0).abs() < 1e-6);
        // Pitch inertia about the origin = I_cm + Σ m z².
        let expected = PLATFORM_ROLL_PITCH_INERTIA_KG_M2
            + PLATFORM_MASS_KG * 13.46_f64.powi(2)
            + TOWER_MASS_KG * TOWER_CM_Z_M.powi(2)
            + RNA_MASS_KG * RNA_Z_M.powi(2);
        assert!((m.matrix[(4, 4)] / expected - 1.0).abs() < 1e-12);
        // Surge–pitch coupling m z_G.
        assert!((m.matrix[(0, 4)] - m.mass_kg * m.cog_m.z).abs() < 1e-3 * m.mass_kg);
    }
}
