//! The three catenary lines of the OC4 DeepCwind semi-submersible (docs/oc4.md,
//! OC4 Phase II definition report NREL/TP-5000-60601 and the OpenFAST r-test MoorDyn
//! input of `5MW_OC4Semi_WSt_WavesWN`).

use proto::Reductions;

use crate::environment::Environment;
use crate::math::Vec3;
use crate::mooring::system::{LineLayout, MooringSystem};

/// Unstretched line length of the OC4 report and the paper's Table 1 [m].
pub const OC4_LINE_LENGTH_M: f64 = 835.5;
/// Unstretched line length in OpenFAST's input files and the OC4 report's stiffness
/// derivation (eq. 5-15) [m].
pub const OC4_OPENFAST_LINE_LENGTH_M: f64 = 835.35;

/// Anchor positions [m], earth frame (line 2 upwind on −x).
pub const OC4_ANCHORS_M: [[f64; 3]; 3] = [
    [418.8, 725.383, -200.0],
    [-837.6, 0.0, -200.0],
    [418.8, -725.383, -200.0],
];
/// Fairlead positions [m], body frame.
pub const OC4_FAIRLEADS_M: [[f64; 3]; 3] = [
    [20.434, 35.393, -14.0],
    [-40.868, 0.0, -14.0],
    [20.434, -35.393, -14.0],
];

/// The three OC4 line layouts with the given unstretched length.
pub fn oc4_layout(length_m: f64) -> [LineLayout; 3] {
    [0, 1, 2].map(|i| LineLayout {
        anchor_m: Vec3::from(OC4_ANCHORS_M[i]),
        fairlead_body_m: Vec3::from(OC4_FAIRLEADS_M[i]),
        unstretched_length_m: length_m,
    })
}

impl MooringSystem {
    /// The OC4 system of docs/oc4.md with line length `length_m` and damage `reductions`.
    pub fn oc4(length_m: f64, reductions: &Reductions) -> Self {
        Self {
            env: Environment::default(),
            props: crate::mooring::properties::oc4_line_type(),
            lines: oc4_layout(length_m).to_vec(),
            stiffness_factors: reductions.stiffness_factors().to_vec(),
        }
    }

    /// The intact OC4 system with the paper's line length.
    pub fn oc4_intact() -> Self {
        Self::oc4(OC4_LINE_LENGTH_M, &Reductions::INTACT)
    }
}
