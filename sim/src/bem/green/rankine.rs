//! Exact integrals of `1/|M − ξ|` and of its gradient over a flat polygonal panel
//! (Hess & Smith 1964; Newman 1986; the formulas of docs/bem.md §2.4).
//!
//! For vertices `P_k` counter-clockwise about the unit normal `n`, `Z = (M − c)·n`,
//! `r_k = |M − P_k|`, edge length `d_k`, unit edge `p_k`, inward edge normal
//! `a_k = n × p_k`, `Y_k = (M − P_k)·a_k`:
//! ```text
//! L_k = ln[(r_k + r_{k+1} + d_k)/(r_k + r_{k+1} − d_k)]
//! Θ_k = atan[2 Y_k d_k / ((r_k + r_{k+1})² − d_k² + 2|Z|(r_k + r_{k+1}))]
//! ∫∫ 1/|M−ξ| dS = Σ Y_k L_k − 2|Z| Σ Θ_k,   Ω = 2 Σ Θ_k,
//! ∇_M ∫∫ 1/|M−ξ| dS = Σ L_k a_k − sign(Z) Ω n
//! ```
//! Far from the panel (`|M − c| > 7 × radius`, Capytaine's switch) the one-point rule
//! `A/|M − c|` is used instead.

use crate::bem::mesh::Panel;
use crate::math::Vec3;

/// Beyond this multiple of the panel radius the one-point rule is used.
pub const FAR_FIELD_RATIO: f64 = 7.0;
/// Edges shorter than this fraction of the panel radius are degenerate (triangles
/// stored as quadrilaterals) and skipped.
const DEGENERATE_EDGE_REL: f64 = 1e-6;

/// `∫∫_panel 1/|M − ξ| dS` and its gradient with respect to `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankineIntegral {
    /// Potential integral [m].
    pub potential: f64,
    /// Gradient with respect to the field point [-].
    pub gradient: Vec3,
}

/// Exact (near field) or one-point (far field) integral over `panel` at `m`.
pub fn rankine_integral(panel: &Panel, m: &Vec3) -> RankineIntegral {
    let rel = m - panel.centroid;
    let dist = rel.norm();
    if dist > FAR_FIELD_RATIO * panel.radius {
        return RankineIntegral {
            potential: panel.area / dist,
            gradient: -rel * (panel.area / (dist * dist * dist)),
        };
    }
    rankine_integral_exact(panel, m)
}

/// The Hess–Smith formulas (any distance).
pub fn rankine_integral_exact(panel: &Panel, m: &Vec3) -> RankineIntegral {
    let n = panel.normal;
    let z = (m - panel.centroid).dot(&n);
    let vertices = &panel.vertices;
    let mut sum_yl = 0.0;
    let mut sum_theta = 0.0;
    let mut grad = Vec3::zeros();
    let tiny = DEGENERATE_EDGE_REL * panel.radius;
    for k in 0..4 {
        let pk = vertices[k];
        let pk1 = vertices[(k + 1) % 4];
        let edge = pk1 - pk;
        let d = edge.norm();
        if d < tiny {
            continue;
        }
        let p = edge / d;
        let a = n.cross(&p);
        let rk = (m - pk).norm();
        let rk1 = (m - pk1).norm();
        let y = (m - pk).dot(&a);
        let s = rk + rk1;
        let den = s - d;
        let l = if den > tiny * 1e-6 {
            ((s + d) / den).ln()
        } else {
            0.0 // M on the edge itself: Y_k = 0 there and the term vanishes.
        };
        let theta = (2.0 * y * d / (s * s - d * d + 2.0 * z.abs() * s)).atan();
        sum_yl += y * l;
        sum_theta += theta;
        grad += a * l;
    }
    let omega = 2.0 * sum_theta;
    let sign_z = if z > 0.0 {
        1.0
    } else if z < 0.0 {
        -1.0
    } else {
        0.0
    };
    RankineIntegral {
        potential: sum_yl - 2.0 * z.abs() * sum_theta,
        gradient: grad - n * (sign_z * omega),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bem::quadrature::gauss_legendre;

    fn unit_square() -> Panel {
        Panel::new([
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ])
    }

    /// Brute-force tensor Gauss quadrature of 1/|M − ξ| over the unit square.
    fn brute(m: &Vec3) -> (f64, Vec3) {
        let (x, w) = gauss_legendre(200);
        let mut pot = 0.0;
        let mut grad = Vec3::zeros();
        for (xi, wi) in x.iter().zip(&w) {
            for (yj, wj) in x.iter().zip(&w) {
                let q = Vec3::new(0.5 * (xi + 1.0), 0.5 * (yj + 1.0), 0.0);
                let r = m - q;
                let d = r.norm();
                let wt = 0.25 * wi * wj;
                pot += wt / d;
                grad -= r * (wt / (d * d * d));
            }
        }
        (pot, grad)
    }

    #[test]
    fn unit_square_at_its_centroid() {
        // docs/bem.md §2.4: ∫∫ 1/r dS = 4 ln(1 + √2).
        let v = rankine_integral_exact(&unit_square(), &Vec3::new(0.5, 0.5, 0.0));
        assert!((v.potential - 4.0 * (1.0 + 2.0_f64.sqrt()).ln()).abs() < 1e-12);
        assert!(v.gradient.norm() < 1e-12);
    }

    #[test]
    fn matches_brute_force_above_below_and_outside() {
        for m in [
            Vec3::new(0.3, 0.6, 0.4),
            Vec3::new(0.3, 0.6, -0.7),
            Vec3::new(1.8, -0.4, 0.25),
            Vec3::new(2.5, 0.5, 0.0),
        ] {
            let exact = rankine_integral_exact(&unit_square(), &m);
            let (pot, grad) = brute(&m);
            assert!(
                (exact.potential - pot).abs() < 1e-8,
                "{m:?}: {} vs {pot}",
                exact.potential
            );
            assert!(
                (exact.gradient - grad).norm() < 1e-7,
                "{m:?}: {:?} vs {grad:?}",
                exact.gradient
            );
        }
    }

    #[test]
    fn solid_angle_of_a_plane_seen_from_just_above_is_two_pi() {
        let v = rankine_integral_exact(&unit_square(), &Vec3::new(0.5, 0.5, 1e-9));
        // −∇·n = Ω for a point just above: 2π.
        assert!((-v.gradient.z - 2.0 * std::f64::consts::PI).abs() < 1e-6);
    }
}
