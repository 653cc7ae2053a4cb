//! Hydrostatics of a wetted-surface mesh by the divergence theorem (docs/bem.md §4).
//!
//! With the normal out of the body and the waterplane not meshed:
//! `V = ∫ x n_x dS = ∫ y n_y dS = ∫ z n_z dS` (their spread is a mesh check),
//! `x_B,i = ∫ x_i² n_i dS / (2V)`, and waterplane integrals `∫_WP f dA = −∫_S f n_z dS`.
//! Every integral uses 2×2 Gauss points per panel, exact for the quadratic integrands
//! on flat panels. The restoring matrix is split into the buoyancy/waterplane part
//! (what a WAMIT `.hst` of an OpenFAST model holds) and the body's own gravity part.

use serde::Serialize;

use crate::bem::mesh::Mesh;
use crate::environment::Environment;
use crate::math::{Mat6, Vec3};

/// Mass and centre of gravity of the floating body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MassModel {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of gravity [m], body frame.
    pub cog_m: Vec3,
}

/// Hydrostatic properties of a mesh about a reference point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hydrostatics {
    /// Displaced volume [m³] (mean of the three estimates).
    pub volume_m3: f64,
    /// The three volume estimates `∫x n_x`, `∫y n_y`, `∫z n_z` [m³].
    pub volume_estimates_m3: [f64; 3],
    /// Centre of buoyancy [m].
    pub centre_of_buoyancy_m: Vec3,
    /// Waterplane area [m²].
    pub waterplane_area_m2: f64,
    /// Reference point of the moments [m].
    pub reference_m: Vec3,
    /// Buoyancy and waterplane restoring matrix about the reference point (no body
    /// gravity) [N/m, N, N·m/rad].
    pub restoring_buoyancy: Mat6,
}

impl Hydrostatics {
    /// Computes the hydrostatics of `mesh` about `reference`.
    pub fn of(mesh: &Mesh, env: &Environment, reference: Vec3) -> Self {
        let mut vol = [0.0; 3];
        let mut first = [0.0; 3]; // ∫ x_i² n_i
        let mut wp = [0.0; 6]; // A, ∫x, ∫y, ∫x², ∫y², ∫xy over the waterplane
        for panel in &mesh.panels {
            let n = panel.normal;
            for (p, w) in panel.gauss_points() {
                for i in 0..3 {
                    vol[i] += p[i] * n[i] * w;
                    first[i] += p[i] * p[i] * n[i] * w;
                }
                let (x, y) = (p.x - reference.x, p.y - reference.y);
                let f = -n.z * w;
                wp[0] += f;
                wp[1] += x * f;
                wp[2] += y * f;
                wp[3] += x * x * f;
                wp[4] += y * y * f;
                wp[5] += x * y * f;
            }
        }
        let volume = (vol[0] + vol[1] + vol[2]) / 3.0;
        let cob = Vec3::new(
            first[0] / (2.0 * volume),
            first[1] / (2.0 * volume),
            first[2] / (2.0 * volume),
        );
        let rg = env.water_density_kg_m3 * env.gravity_m_s2;
        let zb = cob.z - reference.z;
        let mut c = Mat6::zeros();
        c[(2, 2)] = rg * wp[0];
        c[(2, 3)] = rg * wp[2];
        c[(3, 2)] = c[(2, 3)];
        c[(2, 4)] = -rg * wp[1];
        c[(4, 2)] = c[(2, 4)];
        c[(3, 3)] = rg * (wp[4] + volume * zb);
        c[(4, 4)] = rg * (wp[3] + volume * zb);
        c[(3, 4)] = -rg * wp[5];
        c[(4, 3)] = c[(3, 4)];
        c[(3, 5)] = -rg * volume * (cob.x - reference.x);
        c[(4, 5)] = -rg * volume * (cob.y - reference.y);
        Self {
            volume_m3: volume,
            volume_estimates_m3: vol,
            centre_of_buoyancy_m: cob,
            waterplane_area_m2: wp[0],
            reference_m: reference,
            restoring_buoyancy: c,
        }
    }

    /// The body's own gravity contribution to the restoring matrix about the
    /// reference point: `C44 = C55 = −m g (z_G − z_c)`, `C46 = m g (x_G − x_c)`,
    /// `C56 = m g (y_G − y_c)`.
    pub fn restoring_gravity(&self, mass: &MassModel, env: &Environment) -> Mat6 {
        let mg = mass.mass_kg * env.gravity_m_s2;
        let g = mass.cog_m - self.reference_m;
        let mut c = Mat6::zeros();
        c[(3, 3)] = -mg * g.z;
        c[(4, 4)] = -mg * g.z;
        c[(3, 5)] = mg * g.x;
        c[(4, 5)] = mg * g.y;
        c
    }

    /// Total restoring matrix with the body's gravity.
    pub fn restoring_total(&self, mass: &MassModel, env: &Environment) -> Mat6 {
        self.restoring_buoyancy + self.restoring_gravity(mass, env)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bem::mesh::{box_hull, truncated_cylinder};

    const EXACT_REL: f64 = 1e-12;

    #[test]
    fn box_hydrostatics_are_exact() {
        let env = Environment::default();
        let (l, b, t) = (10.0, 4.0, 3.0);
        let h = Hydrostatics::of(&box_hull(l, b, t, 0.7), &env, Vec3::zeros());
        let rg = env.water_density_kg_m3 * env.gravity_m_s2;
        assert!((h.volume_m3 / (l * b * t) - 1.0).abs() < EXACT_REL);
        for v in h.volume_estimates_m3 {
            assert!((v / (l * b * t) - 1.0).abs() < EXACT_REL);
        }
        assert!((h.centre_of_buoyancy_m.z + t / 2.0).abs() < 1e-12);
        assert!((h.restoring_buoyancy[(2, 2)] / (rg * l * b) - 1.0).abs() < EXACT_REL);
        // C44 = ρg (L B³/12 − V t/2), C55 = ρg (B L³/12 − V t/2).
        let c44 = rg * (l * b.powi(3) / 12.0 - l * b * t * t / 2.0);
        let c55 = rg * (b * l.powi(3) / 12.0 - l * b * t * t / 2.0);
        assert!((h.restoring_buoyancy[(3, 3)] / c44 - 1.0).abs() < 1e-10);
        assert!((h.restoring_buoyancy[(4, 4)] / c55 - 1.0).abs() < 1e-10);
    }

    #[test]
    fn cylinder_hydrostatics_are_exact_with_equal_area_polygons() {
        let env = Environment::default();
        let (a, t) = (3.0, 5.0);
        let h = Hydrostatics::of(&truncated_cylinder(a, t, 0.5), &env, Vec3::zeros());
        let pi = std::f64::consts::PI;
        assert!((h.volume_m3 / (pi * a * a * t) - 1.0).abs() < 1e-12);
        assert!((h.waterplane_area_m2 / (pi * a * a) - 1.0).abs() < 1e-12);
        assert!((h.centre_of_buoyancy_m.z + t / 2.0).abs() < 1e-12);
    }
}
