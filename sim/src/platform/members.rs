//! Morison members of the OC4 hull (docs/oc4.md, OpenFAST HydroDyn member table) and
//! their quadratic drag on the relative velocity.
//!
//! Each member is cut into strips; a strip below the mean free surface feels the
//! transverse drag `½ ρ C_d D |v⊥| v⊥` per unit length, with `v⊥` the part of the
//! water-minus-body velocity normal to the member axis. The base columns' bottoms carry
//! the heave-plate axial drag `½ ρ C_d,ax (πD²/4) |v∥| v∥` (HydroDyn joint coefficient
//! 9.6). Added mass and Froude–Krylov loads are not added here: potential flow (the BEM
//! database) supplies them for the large members, as in the OpenFAST model. The slender
//! pontoons and braces get drag only (their inertia loads are small: D = 1.6 m).
//! Wave kinematics are evaluated at the strips' mean positions (small-motion
//! approximation) and nothing above the mean free surface is loaded (no stretching).

use crate::math::Vec3;

/// Strip length [m] of the drag discretisation.
pub const STRIP_LENGTH_M: f64 = 4.0;
/// Heave-plate axial drag coefficient (HydroDyn joint coefficient, docs/oc4.md).
pub const HEAVE_PLATE_AXIAL_CD: f64 = 9.6;

/// A cylindrical member between two points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Member {
    /// End A [m], body frame.
    pub a_m: Vec3,
    /// End B [m], body frame.
    pub b_m: Vec3,
    /// Diameter [m].
    pub diameter_m: f64,
    /// Transverse drag coefficient [-].
    pub cd: f64,
}

/// A drag strip: midpoint, axis, length, diameter, drag coefficient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Midpoint [m], body frame.
    pub point_m: Vec3,
    /// Unit axis, body frame.
    pub axis: Vec3,
    /// Length [m].
    pub length_m: f64,
    /// `½ ρ C_d D L` [kg/m]: force = this · |v⊥| v⊥.
    pub drag_factor: f64,
}

/// An axial (heave-plate) drag point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialPlate {
    /// Position [m], body frame.
    pub point_m: Vec3,
    /// Unit axis (plate normal), body frame.
    pub axis: Vec3,
    /// `½ ρ C_d,ax A` [kg/m].
    pub drag_factor: f64,
}

fn rotate_z(p: [f64; 3], angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c * p[0] - s * p[1], s * p[0] + c * p[1], p[2])
}

/// The OC4 members of docs/oc4.md.
pub fn oc4_members() -> Vec<Member> {
    let mut members = vec![Member {
        a_m: Vec3::new(0.0, 0.0, -20.0),
        b_m: Vec3::new(0.0, 0.0, 10.0),
        diameter_m: 6.5,
        cd: 0.56,
    }];
    for [x, y] in crate::bem::oc4::OFFSET_COLUMNS_M {
        members.push(Member {
            a_m: Vec3::new(x, y, -14.0),
            b_m: Vec3::new(x, y, 12.0),
            diameter_m: 12.0,
            cd: 0.61,
        });
        members.push(Member {
            a_m: Vec3::new(x, y, -20.0),
            b_m: Vec3::new(x, y, -14.0),
            diameter_m: 24.0,
            cd: 0.68,
        });
    }
    let slender: [([f64; 3], [f64; 3]); 5] = [
        ([9.2376, 22.0, 10.0], [-23.6713, 3.0, 10.0]),
        ([4.04145, 19.0, -17.0], [-18.4752, 6.0, -17.0]),
        ([1.625, 2.815, 10.0], [11.43376, 19.80385, 10.0]),
        ([1.625, 2.815, -17.0], [8.43376, 14.6077, -17.0]),
        ([1.625, 2.815, -16.2], [11.43376, 19.80385, 9.13]),
    ];
    for (a, b) in slender {
        for k in 0..3 {
            let angle = 2.0 * std::f64::consts::PI / 3.0 * k as f64;
            members.push(Member {
                a_m: rotate_z(a, angle),
                b_m: rotate_z(b, angle),
                diameter_m: 1.6,
                cd: 0.63,
            });
        }
    }
    members
}

/// Strips of the submerged parts (below z = 0 in the body frame at rest) of `members`.
pub fn strips(members: &[Member], rho: f64) -> Vec<Strip> {
    let mut out = Vec::new();
    for m in members {
        let (mut a, mut b) = (m.a_m, m.b_m);
        if a.z > b.z {
            std::mem::swap(&mut a, &mut b);
        }
        if a.z >= 0.0 {
            continue;
        }
        if b.z > 0.0 {
            // Clip at the mean free surface.
            b = a + (b - a) * (-a.z / (b.z - a.z));
        }
        let length = (b - a).norm();
        if length <= 0.0 {
            continue;
        }
        let axis = (b - a) / length;
        let n = (length / STRIP_LENGTH_M).ceil().max(1.0) as usize;
        let dl = length / n as f64;
        for i in 0..n {
            out.push(Strip {
                point_m: a + axis * ((i as f64 + 0.5) * dl),
                axis,
                length_m: dl,
                drag_factor: 0.5 * rho * m.cd * m.diameter_m * dl,
            });
        }
    }
    out
}

/// Heave plates at the base-column bottoms.
pub fn oc4_heave_plates(rho: f64) -> Vec<AxialPlate> {
    let area = std::f64::consts::PI * crate::bem::oc4::BASE_COLUMN_RADIUS_M.powi(2);
    crate::bem::oc4::OFFSET_COLUMNS_M
        .iter()
        .map(|[x, y]| AxialPlate {
            point_m: Vec3::new(*x, *y, -crate::bem::oc4::KEEL_DEPTH_M),
            axis: Vec3::z(),
            drag_factor: 0.5 * rho * HEAVE_PLATE_AXIAL_CD * area,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn submerged_strips_cover_the_wetted_member_lengths() {
        let members = oc4_members();
        assert_eq!(members.len(), 7 + 15);
        let s = strips(&members, 1025.0);
        assert!(s.iter().all(|s| s.point_m.z < 0.0));
        // Main column 20 m + 3 × 14 m upper + 3 × 6 m base + lower pontoons and braces.
        let total: f64 = s.iter().map(|s| s.length_m).sum();
        let columns = 20.0 + 3.0 * 14.0 + 3.0 * 6.0;
        assert!(
            total > columns + 3.0 * (26.0 + 14.0) && total < columns + 3.0 * 80.0,
            "{total}"
        );
    }
}
