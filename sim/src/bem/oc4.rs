//! The BEM mesh of the OC4 DeepCwind semi-submersible (docs/oc4.md, OpenFAST
//! HydroDyn member table): the large-volume members only.
//!
//! Divisions cluster (cosine spacing) towards the waterline, the keel and the
//! heave-plate rims, where the potential varies fastest (docs/bem.md §7 mesh rules).
//!
//! Meshed: the main column (D = 6.5 m, keel at −20 m), the three upper offset
//! columns (D = 12 m, −14 m to the waterline) and the three base columns
//! (D = 24 m, −20 m to −14 m) with their bottoms and the annular tops around the upper
//! columns. Not meshed: the D = 1.6 m pontoons and braces, which carry Morison loads in
//! the time domain (as in OpenFAST's HydroDyn model of this platform). Their volume,
//! about 360 m³ (13,917 − 13,557 m³, docs/oc4.md and docs/bem.md §4), and the waterplane of
//! the three braces that pierce z = 0 are therefore missing from the hydrostatics here:
//! the mesh displaces 2.6 % less than the published 13,917 m³ and its C33 is
//! 2.4 % below the OC4 report's 3.836e6 N/m (3.745e6 expected for the columns alone).

use crate::bem::mesh::Spacing;
use crate::bem::mesh::{
    Mesh, Symmetry, annulus, azimuthal_divisions, column_lid, cylinder_wall, divisions,
};

/// Main column radius [m] (D = 6.5 m).
pub const MAIN_COLUMN_RADIUS_M: f64 = 3.25;
/// Draft of the main column and the base columns (keel) [m].
pub const KEEL_DEPTH_M: f64 = 20.0;
/// Upper offset column radius [m] (D = 12 m).
pub const UPPER_COLUMN_RADIUS_M: f64 = 6.0;
/// Base column radius [m] (D = 24 m).
pub const BASE_COLUMN_RADIUS_M: f64 = 12.0;
/// Depth of the top of the base columns [m].
pub const BASE_COLUMN_TOP_DEPTH_M: f64 = 14.0;
/// Offset-column axes [m] (x, y).
pub const OFFSET_COLUMNS_M: [[f64; 2]; 3] = [[14.43376, 25.0], [-28.86751, 0.0], [14.43376, -25.0]];
/// The offset-column axes as meshed [m]: the column on the −x axis of
/// [`OFFSET_COLUMNS_M`] and its rotations by ±120° about z, so that the mesh is
/// exactly three-fold symmetric and the solver can use the whole `D_3` group. The
/// published axes of the other two columns are these rounded to 1e-5 m.
pub fn meshed_offset_columns() -> [[f64; 2]; 3] {
    let radius = -OFFSET_COLUMNS_M[1][0];
    let (x, y) = (0.5 * radius, 0.5 * 3.0_f64.sqrt() * radius);
    [[x, y], [-radius, 0.0], [x, -y]]
}

/// Default panel size [m]: the cost/accuracy choice of the panel-size study
/// (BENCHMARKS.md, "BEM: the default OC4 database").
pub const DEFAULT_PANEL_SIZE_M: f64 = 2.0;

/// The OC4 hull mesh for a target panel size [m].
pub fn oc4_hull(panel_size: f64) -> Mesh {
    let mut mesh = Mesh::default();
    let a = MAIN_COLUMN_RADIUS_M;
    let n_main = azimuthal_divisions(a, panel_size);
    mesh.extend(cylinder_wall(
        0.0,
        0.0,
        a,
        -KEEL_DEPTH_M,
        0.0,
        n_main,
        divisions(KEEL_DEPTH_M, panel_size, 2),
        Spacing::Cosine,
    ));
    mesh.extend(annulus(
        0.0,
        0.0,
        0.0,
        a,
        -KEEL_DEPTH_M,
        -1.0,
        n_main,
        divisions(a, panel_size, 1),
        Spacing::TowardsEnd,
    ));
    for [cx, cy] in meshed_offset_columns() {
        let (ru, rb) = (UPPER_COLUMN_RADIUS_M, BASE_COLUMN_RADIUS_M);
        let n_up = azimuthal_divisions(ru, panel_size);
        let n_base = azimuthal_divisions(rb, panel_size);
        let top = BASE_COLUMN_TOP_DEPTH_M;
        mesh.extend(cylinder_wall(
            cx,
            cy,
            ru,
            -top,
            0.0,
            n_up,
            divisions(top, panel_size, 2),
            Spacing::Cosine,
        ));
        mesh.extend(cylinder_wall(
            cx,
            cy,
            rb,
            -KEEL_DEPTH_M,
            -top,
            n_base,
            divisions(KEEL_DEPTH_M - top, panel_size, 2),
            Spacing::Cosine,
        ));
        mesh.extend(annulus(
            cx,
            cy,
            ru,
            rb,
            -top,
            1.0,
            n_base,
            divisions(rb - ru, panel_size, 1),
            Spacing::Cosine,
        ));
        mesh.extend(annulus(
            cx,
            cy,
            0.0,
            rb,
            -KEEL_DEPTH_M,
            -1.0,
            n_base,
            divisions(rb, panel_size, 1),
            Spacing::TowardsEnd,
        ));
    }
    mesh.symmetry = Symmetry {
        mirror_y: true,
        rotation: 3,
    };
    mesh
}

/// Interior free-surface lids of the four surface-piercing columns.
pub fn oc4_lid(panel_size: f64) -> Mesh {
    let mut lid = column_lid(0.0, 0.0, MAIN_COLUMN_RADIUS_M, panel_size);
    for [cx, cy] in meshed_offset_columns() {
        lid.extend(column_lid(cx, cy, UPPER_COLUMN_RADIUS_M, panel_size));
    }
    lid
}
