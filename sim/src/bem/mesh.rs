//! Panel meshes of the wetted hull surface.
//!
//! A mesh is a list of flat quadrilateral panels (a triangle repeats its last vertex)
//! whose normals point out of the body into the fluid, with vertices counter-clockwise
//! seen from the fluid (the WAMIT `.gdf` convention). Generators build the bodies of
//! the verification cases (hemisphere, vertical cylinders, boxes) and the OC4 hull
//! ([`crate::bem::oc4_mesh`]).
//!
//! Cylinder walls use vertices on a circle of the *equal-area radius*
//! `a·√(θ/sin θ)` (θ = 2π/N): the inscribed polygon then has the circle's area, so
//! volumes and waterplane areas are exact instead of `O(1/N²)` low.

use std::f64::consts::{PI, TAU};

use crate::math::Vec3;

/// A flat panel: vertices, centroid, unit normal (into the fluid), area, radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panel {
    /// Vertices [m], counter-clockwise seen from the fluid (v[3] = v[2] for a triangle).
    pub vertices: [Vec3; 4],
    /// Area-weighted centroid [m] (the collocation point).
    pub centroid: Vec3,
    /// Unit normal, out of the body into the fluid.
    pub normal: Vec3,
    /// Area [m²].
    pub area: f64,
    /// Largest centroid–vertex distance [m].
    pub radius: f64,
}

impl Panel {
    /// Panel from four vertices (counter-clockwise seen from the fluid). Non-planar
    /// quadrilaterals are projected onto their mean plane (normal from the diagonals).
    pub fn new(vertices: [Vec3; 4]) -> Self {
        let [a, b, c, d] = vertices;
        let cross = (c - a).cross(&(d - b));
        let normal = cross / cross.norm();
        // Two triangles (a, b, c) and (a, c, d).
        let t1 = 0.5 * (b - a).cross(&(c - a)).dot(&normal);
        let t2 = 0.5 * (c - a).cross(&(d - a)).dot(&normal);
        let area = t1 + t2;
        let centroid = ((a + b + c) * t1 + (a + c + d) * t2) / (3.0 * area);
        // Project onto the mean plane through the centroid.
        let projected = vertices.map(|v| v - normal * (v - centroid).dot(&normal));
        let radius = projected
            .iter()
            .map(|v| (v - centroid).norm())
            .fold(0.0, f64::max);
        Self {
            vertices: projected,
            centroid,
            normal,
            area,
            radius,
        }
    }

    /// The same panel with its normal flipped (vertex order reversed).
    pub fn flipped(&self) -> Self {
        let [a, b, c, d] = self.vertices;
        if c == d {
            Panel::new([a, c, b, b])
        } else {
            Panel::new([d, c, b, a])
        }
    }

    /// 2×2 Gauss points and weights of the bilinear map of the panel.
    pub fn gauss_points(&self) -> [(Vec3, f64); 4] {
        let g = 1.0 / 3.0_f64.sqrt();
        let [a, b, c, d] = self.vertices;
        let n = self.normal;
        [(-g, -g), (g, -g), (g, g), (-g, g)].map(|(s, t)| {
            let p = (a * (1.0 - s) * (1.0 - t)
                + b * (1.0 + s) * (1.0 - t)
                + c * (1.0 + s) * (1.0 + t)
                + d * (1.0 - s) * (1.0 + t))
                / 4.0;
            let ds = ((b - a) * (1.0 - t) + (c - d) * (1.0 + t)) / 4.0;
            let dt = ((d - a) * (1.0 - s) + (c - b) * (1.0 + s)) / 4.0;
            (p, ds.cross(&dt).dot(&n))
        })
    }
}

/// Symmetries a mesh has (used to check inputs and, where the solver exploits them,
/// to cut work).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Symmetry {
    /// Mirror symmetric about the plane y = 0.
    pub mirror_y: bool,
    /// n-fold rotational symmetry about the z axis (1 = none).
    pub rotation: u32,
}

/// A wetted-surface mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// The panels.
    pub panels: Vec<Panel>,
    /// Its symmetry.
    pub symmetry: Symmetry,
}

impl Mesh {
    /// Number of panels.
    pub fn len(&self) -> usize {
        self.panels.len()
    }

    /// Whether there are no panels.
    pub fn is_empty(&self) -> bool {
        self.panels.is_empty()
    }

    /// Appends another mesh's panels (the symmetry is the caller's to set).
    pub fn extend(&mut self, other: Mesh) {
        self.panels.extend(other.panels);
    }

    /// Adds a panel, flipping it if its normal points against `outward`.
    fn push_oriented(&mut self, vertices: [Vec3; 4], outward: Vec3) {
        let p = Panel::new(vertices);
        if p.area.abs() < 1e-14 {
            return;
        }
        self.panels.push(if p.normal.dot(&outward) < 0.0 {
            p.flipped()
        } else {
            p
        });
    }

    /// Largest panel radius [m].
    pub fn max_radius(&self) -> f64 {
        self.panels.iter().map(|p| p.radius).fold(0.0, f64::max)
    }

    /// The mesh moved by `offset`.
    pub fn translated(&self, offset: Vec3) -> Mesh {
        Mesh {
            panels: self
                .panels
                .iter()
                .map(|p| Panel::new(p.vertices.map(|v| v + offset)))
                .collect(),
            symmetry: Symmetry::default(),
        }
    }
}

/// How divisions are distributed along an edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Equal divisions.
    Uniform,
    /// Cosine clustering towards both ends (`(1 − cos(π i/n))/2`): refines sharp
    /// edges and the waterline, where the potential varies fastest.
    Cosine,
    /// Sine clustering towards the far end only (`sin(π i/(2n))`): disc rims.
    TowardsEnd,
}

impl Spacing {
    /// Position `i/n` mapped to [0, 1].
    pub fn at(self, i: usize, n: usize) -> f64 {
        let t = i as f64 / n as f64;
        match self {
            Spacing::Uniform => t,
            Spacing::Cosine => 0.5 * (1.0 - (PI * t).cos()),
            Spacing::TowardsEnd => (0.5 * PI * t).sin(),
        }
    }
}

/// Equal-area radius of an N-gon replacing a circle of radius `a`.
fn equal_area_radius(a: f64, n: usize) -> f64 {
    let theta = TAU / n as f64;
    a * (theta / theta.sin()).sqrt()
}

/// Floating hemisphere of radius `a` centred at the origin below z = 0:
/// `n_polar` rings from the waterline to the pole, `n_azimuth` panels per ring.
pub fn hemisphere(a: f64, n_polar: usize, n_azimuth: usize) -> Mesh {
    let mut mesh = Mesh {
        symmetry: Symmetry {
            mirror_y: n_azimuth % 2 == 0,
            rotation: n_azimuth as u32,
        },
        ..Mesh::default()
    };
    let point = |alpha: f64, psi: f64| {
        Vec3::new(
            a * alpha.sin() * psi.cos(),
            a * alpha.sin() * psi.sin(),
            -a * alpha.cos(),
        )
    };
    for i in 0..n_polar {
        let (a0, a1) = (
            PI / 2.0 * i as f64 / n_polar as f64,
            PI / 2.0 * (i + 1) as f64 / n_polar as f64,
        );
        for j in 0..n_azimuth {
            let (p0, p1) = sector(j, n_azimuth);
            let v = [point(a0, p0), point(a1, p0), point(a1, p1), point(a0, p1)];
            let verts = if i == 0 { [v[0], v[1], v[2], v[2]] } else { v };
            let mid = point(0.5 * (a0 + a1), 0.5 * (p0 + p1));
            mesh.push_oriented(verts, mid);
        }
    }
    mesh
}

/// Wall of a vertical circular cylinder (axis through `(cx, cy)`) from `z0` to `z1`,
/// normals pointing away from the axis, `n_azimuth` panels around, `n_vertical` up.
#[allow(clippy::too_many_arguments)] // geometry of one wall, all scalars
pub fn cylinder_wall(
    cx: f64,
    cy: f64,
    a: f64,
    z0: f64,
    z1: f64,
    n_azimuth: usize,
    n_vertical: usize,
    spacing: Spacing,
) -> Mesh {
    let mut mesh = Mesh::default();
    let ra = equal_area_radius(a, n_azimuth);
    for i in 0..n_vertical {
        let za = z0 + (z1 - z0) * spacing.at(i, n_vertical);
        let zb = z0 + (z1 - z0) * spacing.at(i + 1, n_vertical);
        for j in 0..n_azimuth {
            let (p0, p1) = sector(j, n_azimuth);
            let at = |psi: f64, z: f64| Vec3::new(cx + ra * psi.cos(), cy + ra * psi.sin(), z);
            let pm = 0.5 * (p0 + p1);
            mesh.push_oriented(
                [at(p0, za), at(p1, za), at(p1, zb), at(p0, zb)],
                Vec3::new(pm.cos(), pm.sin(), 0.0),
            );
        }
    }
    mesh
}

/// The azimuths bounding sector `j` of `n` equal sectors [rad].
fn sector(j: usize, n: usize) -> (f64, f64) {
    (TAU * j as f64 / n as f64, TAU * (j + 1) as f64 / n as f64)
}

/// Horizontal annulus (or disc when `r_inner = 0`) at height `z` about `(cx, cy)`,
/// normals along `normal_z_sign · ẑ`.
#[allow(clippy::too_many_arguments)] // geometry of one annulus, all scalars
pub fn annulus(
    cx: f64,
    cy: f64,
    r_inner: f64,
    r_outer: f64,
    z: f64,
    normal_z_sign: f64,
    n_azimuth: usize,
    n_radial: usize,
    spacing: Spacing,
) -> Mesh {
    let mut mesh = Mesh::default();
    let outer = equal_area_radius(r_outer, n_azimuth);
    let inner = if r_inner > 0.0 {
        equal_area_radius(r_inner, n_azimuth)
    } else {
        0.0
    };
    for i in 0..n_radial {
        let ra = inner + (outer - inner) * spacing.at(i, n_radial);
        let rb = inner + (outer - inner) * spacing.at(i + 1, n_radial);
        for j in 0..n_azimuth {
            let (p0, p1) = sector(j, n_azimuth);
            let at = |r: f64, psi: f64| Vec3::new(cx + r * psi.cos(), cy + r * psi.sin(), z);
            let v = [at(ra, p0), at(rb, p0), at(rb, p1), at(ra, p1)];
            let verts = if ra == 0.0 {
                [v[0], v[1], v[2], v[2]]
            } else {
                v
            };
            mesh.push_oriented(verts, Vec3::new(0.0, 0.0, normal_z_sign));
        }
    }
    mesh
}

/// Fraction of a waterline radius the lid of a column covers (the lid must not
/// touch the hull).
pub const LID_COVERAGE: f64 = 0.95;
/// Lid depth below the free surface as a fraction of the waterline diameter: deep
/// enough to keep the wave term's free-surface singularity off the lid self-terms,
/// shallow enough to push the thin layer's irregular frequency far above the band
/// (docs/bem.md §3: 12 m column, lid at 0.3 m → about 5.7 rad/s).
pub const LID_DEPTH_REL: f64 = 0.025;

/// Interior free-surface lid of a surface-piercing vertical column (or the hemisphere)
/// of waterline radius `a` at `(cx, cy)`: a disc just below z = 0, normal down.
pub fn column_lid(cx: f64, cy: f64, a: f64, panel_size: f64) -> Mesh {
    let depth = LID_DEPTH_REL * 2.0 * a;
    let r = LID_COVERAGE * (a * a - depth * depth).max(0.0).sqrt();
    annulus(
        cx,
        cy,
        0.0,
        r,
        -depth,
        -1.0,
        azimuthal_divisions(r, panel_size),
        divisions(r, panel_size, 1),
        Spacing::Uniform,
    )
}

/// Divisions of a length for a target panel size (at least `min`).
pub fn divisions(length: f64, panel_size: f64, min: usize) -> usize {
    ((length / panel_size).ceil() as usize).max(min)
}

/// Azimuthal divisions of a circle of radius `a` for a target panel size, rounded up
/// to a multiple of 6 so that the mesh keeps mirror and 3-fold symmetry.
pub fn azimuthal_divisions(a: f64, panel_size: f64) -> usize {
    divisions(TAU * a, panel_size, 6).div_ceil(6) * 6
}

/// Truncated vertical cylinder of radius `a` and draft `draft` (wall + bottom disc).
pub fn truncated_cylinder(a: f64, draft: f64, panel_size: f64) -> Mesh {
    let n_az = azimuthal_divisions(a, panel_size);
    let mut mesh = cylinder_wall(
        0.0,
        0.0,
        a,
        -draft,
        0.0,
        n_az,
        divisions(draft, panel_size, 1),
        Spacing::Uniform,
    );
    mesh.extend(annulus(
        0.0,
        0.0,
        0.0,
        a,
        -draft,
        -1.0,
        n_az,
        divisions(a, panel_size, 1),
        Spacing::Uniform,
    ));
    mesh.symmetry = Symmetry {
        mirror_y: true,
        rotation: n_az as u32,
    };
    mesh
}

/// Rectangular box `length × beam`, draft `draft`, centred on the z axis.
pub fn box_hull(length: f64, beam: f64, draft: f64, panel_size: f64) -> Mesh {
    let mut mesh = Mesh::default();
    let (nx, ny, nz) = (
        divisions(length, panel_size, 1),
        divisions(beam, panel_size, 1),
        divisions(draft, panel_size, 1),
    );
    let (hx, hy) = (0.5 * length, 0.5 * beam);
    let lerp = |a: f64, b: f64, i: usize, n: usize| a + (b - a) * i as f64 / n as f64;
    // Bottom.
    for i in 0..nx {
        for j in 0..ny {
            let (x0, x1) = (lerp(-hx, hx, i, nx), lerp(-hx, hx, i + 1, nx));
            let (y0, y1) = (lerp(-hy, hy, j, ny), lerp(-hy, hy, j + 1, ny));
            mesh.push_oriented(
                [
                    Vec3::new(x0, y0, -draft),
                    Vec3::new(x1, y0, -draft),
                    Vec3::new(x1, y1, -draft),
                    Vec3::new(x0, y1, -draft),
                ],
                -Vec3::z(),
            );
        }
    }
    // Sides x = ±hx and y = ±hy.
    for k in 0..nz {
        let (z0, z1) = (lerp(-draft, 0.0, k, nz), lerp(-draft, 0.0, k + 1, nz));
        for j in 0..ny {
            let (y0, y1) = (lerp(-hy, hy, j, ny), lerp(-hy, hy, j + 1, ny));
            for sx in [-1.0, 1.0] {
                mesh.push_oriented(
                    [
                        Vec3::new(sx * hx, y0, z0),
                        Vec3::new(sx * hx, y1, z0),
                        Vec3::new(sx * hx, y1, z1),
                        Vec3::new(sx * hx, y0, z1),
                    ],
                    Vec3::x() * sx,
                );
            }
        }
        for i in 0..nx {
            let (x0, x1) = (lerp(-hx, hx, i, nx), lerp(-hx, hx, i + 1, nx));
            for sy in [-1.0, 1.0] {
                mesh.push_oriented(
                    [
                        Vec3::new(x0, sy * hy, z0),
                        Vec3::new(x1, sy * hy, z0),
                        Vec3::new(x1, sy * hy, z1),
                        Vec3::new(x0, sy * hy, z1),
                    ],
                    Vec3::y() * sy,
                );
            }
        }
    }
    mesh.symmetry = Symmetry {
        mirror_y: true,
        rotation: 2,
    };
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_square_panel_geometry() {
        let p = Panel::new([
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ]);
        assert!((p.area - 1.0).abs() < 1e-15);
        assert!((p.normal - Vec3::z()).norm() < 1e-15);
        assert!((p.centroid - Vec3::new(0.5, 0.5, 0.0)).norm() < 1e-15);
        let total: f64 = p.gauss_points().iter().map(|(_, w)| w).sum();
        assert!((total - 1.0).abs() < 1e-14);
    }

    #[test]
    fn hemisphere_normals_point_out_and_area_converges() {
        let mesh = hemisphere(1.0, 20, 40);
        assert!(mesh.panels.iter().all(|p| p.normal.dot(&p.centroid) > 0.0));
        let area: f64 = mesh.panels.iter().map(|p| p.area).sum();
        // Inscribed panels: area is O(h²) below 2π.
        assert!((area / TAU - 1.0).abs() < 5e-3, "{area}");
    }
}
