//! The model file: everything that defines a floating system, as data a user can read,
//! edit and version (TOML on disk, JSON inside a campaign spec).
//!
//! [`ModelSpec::oc4`] is the built-in OC4 DeepCwind system of docs/oc4.md: platform
//! with rigid tower and parked RNA, the large-volume hull solved by the built-in BEM,
//! the Morison members and heave plates, the three catenary lines. `moorsim model
//! --write model.toml` writes it; `moorsim case --model model.toml` reads it back. A
//! user changes the hull (built-in OC4 at another panel size, a WAMIT `.gdf` mesh for
//! the built-in solver, or precomputed WAMIT `.1/.3/.hst` files), the rigid parts
//! (delete the tower and RNA for platform-only: the static solver then finds the new,
//! higher equilibrium), the members, the line type and layout.
//!
//! [`ModelSpec::build`] turns a spec into the [`CaseModel`] the simulation runs; the
//! hydrodynamic database is solved once and cached on disk under a hash of every input
//! that changes it (hull, environment, frequencies, heading, solver version).
//!
//! Here: the spec's types, their defaults, the TOML round trip and the validation;
//! `build` assembles a case model and its database.
//!
//! Positions are `[x, y, z]` in metres in the body frame (origin at the still-water
//! line on the centreline, z up) unless named `anchor` (earth frame).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

mod build;
#[cfg(test)]
mod tests;

pub use build::oc4_model;

use crate::environment::Environment;
use crate::math::Vec3;
use crate::mooring::MooringSystem;
use crate::mooring::properties::LineProperties;
use crate::mooring::system::LineLayout;

/// Members thinner than this [m] are not in a BEM mesh of the hull: their buoyancy is
/// added as a point buoyancy (the OC4 pontoons and braces, D = 1.6 m).
pub const DEFAULT_SLENDER_DIAMETER_M: f64 = 2.0;

/// Errors of loading or building a model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML does not describe a model.
    #[error("model file: {0}")]
    Parse(String),
    /// A value is out of range.
    #[error("model: {field} {reason}")]
    Invalid {
        /// The field at fault.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The hydrodynamic database could not be made.
    #[error("hydrodynamic database: {0}")]
    Hydro(String),
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> ModelError {
    ModelError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

/// Where the hull's frequency-domain hydrodynamics come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum HullSpec {
    /// The built-in OC4 mesh (with interior lids) at `panel_size_m`, solved by the
    /// built-in BEM.
    Oc4 {
        /// Target panel size [m].
        panel_size_m: f64,
    },
    /// A WAMIT `.gdf` mesh (low-order panels, ISX/ISY honoured) solved by the built-in
    /// BEM, with an optional interior-lid `.gdf` against irregular frequencies.
    Gdf {
        /// The hull mesh.
        mesh: PathBuf,
        /// The interior free-surface lid mesh.
        #[serde(default)]
        lid: Option<PathBuf>,
    },
    /// Precomputed WAMIT output `dir/stem.1`, `.3`, `.hst` (first heading used; no
    /// Kochin functions, hence no second-order drift).
    Wamit {
        /// Folder of the files.
        dir: PathBuf,
        /// File stem.
        stem: String,
        /// Displaced volume of the hull the files describe [m³] (WAMIT `.out` VOLX).
        displaced_volume_m3: f64,
    },
}

/// A rigid part of the floating body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Name (for people).
    pub name: String,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass [m], body frame.
    pub cm_m: [f64; 3],
    /// Inertia about the part's centre of mass: Ixx, Iyy, Izz [kg·m²].
    #[serde(default)]
    pub inertia_kg_m2: [f64; 3],
}

/// A slender Morison member (drag on the transverse relative velocity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberSpec {
    /// End A [m].
    pub a_m: [f64; 3],
    /// End B [m].
    pub b_m: [f64; 3],
    /// Diameter [m].
    pub diameter_m: f64,
    /// Transverse drag coefficient [-].
    pub cd: f64,
}

/// A heave plate: quadratic drag on the axial relative velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateSpec {
    /// Centre of the plate [m].
    pub point_m: [f64; 3],
    /// Plate normal (unit vector after normalisation).
    pub axis: [f64; 3],
    /// Plate area [m²].
    pub area_m2: f64,
    /// Axial drag coefficient [-].
    pub cd: f64,
}

/// One mooring line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Anchor [m], earth frame.
    pub anchor_m: [f64; 3],
    /// Fairlead [m], body frame.
    pub fairlead_m: [f64; 3],
    /// Unstretched length [m].
    pub length_m: f64,
}

/// The mooring system: one line type, any number of lines (damage reductions apply to
/// lines 1–3 in order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MooringSpec {
    /// The line type.
    pub line_type: LineProperties,
    /// The lines.
    pub lines: Vec<LineSpec>,
}

/// A whole floating system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Name (for people and reports).
    pub name: String,
    /// Gravity, water density, depth.
    pub environment: Environment,
    /// Hull hydrodynamics.
    pub hull: HullSpec,
    /// Frequency step of the database [rad/s]: it is solved at `i·Δω`, `i = 1..=n`
    /// (built-in BEM only).
    #[serde(default = "default_omega_step")]
    pub omega_step_rad_s: f64,
    /// Number of database frequencies `n`.
    #[serde(default = "default_omega_count")]
    pub omega_count: usize,
    /// Rigid parts (platform, tower, RNA …).
    pub parts: Vec<PartSpec>,
    /// Members thinner than this [m] are outside the BEM mesh: their buoyancy is added.
    #[serde(default = "default_slender")]
    pub slender_diameter_m: f64,
    /// Morison members.
    pub members: Vec<MemberSpec>,
    /// Heave plates.
    pub heave_plates: Vec<PlateSpec>,
    /// Mooring lines (empty: a free-floating body).
    pub mooring: MooringSpec,
    /// Mean and slowly varying second-order drift (Newman) when the database has
    /// Kochin functions.
    #[serde(default = "default_true")]
    pub second_order_drift: bool,
}

fn default_omega_step() -> f64 {
    crate::bem::database::DEFAULT_OMEGA_STEP_RAD_S
}

fn default_omega_count() -> usize {
    crate::bem::database::DEFAULT_OMEGA_COUNT
}

fn default_slender() -> f64 {
    DEFAULT_SLENDER_DIAMETER_M
}

fn default_true() -> bool {
    true
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::from(a)
}

impl ModelSpec {
    /// The OC4 DeepCwind system of docs/oc4.md with the default panel size.
    pub fn oc4() -> Self {
        use crate::bem::oc4::{BASE_COLUMN_RADIUS_M, DEFAULT_PANEL_SIZE_M, KEEL_DEPTH_M};
        use crate::mooring::oc4::{OC4_ANCHORS_M, OC4_FAIRLEADS_M, OC4_LINE_LENGTH_M};
        use crate::platform::mass as m;
        use crate::platform::members::{HEAVE_PLATE_AXIAL_CD, oc4_members};
        let members = oc4_members()
            .into_iter()
            .map(|mm| MemberSpec {
                a_m: mm.a_m.into(),
                b_m: mm.b_m.into(),
                diameter_m: mm.diameter_m,
                cd: mm.cd,
            })
            .collect();
        let plate_area = std::f64::consts::PI * BASE_COLUMN_RADIUS_M * BASE_COLUMN_RADIUS_M;
        Self {
            name: "OC4 DeepCwind semi-submersible (platform, rigid tower, parked RNA)".into(),
            environment: Environment::default(),
            hull: HullSpec::Oc4 {
                panel_size_m: DEFAULT_PANEL_SIZE_M,
            },
            omega_step_rad_s: default_omega_step(),
            omega_count: default_omega_count(),
            parts: vec![
                PartSpec {
                    name: "platform".into(),
                    mass_kg: m::PLATFORM_MASS_KG,
                    cm_m: m::PLATFORM_CM_M,
                    inertia_kg_m2: [
                        m::PLATFORM_ROLL_PITCH_INERTIA_KG_M2,
                        m::PLATFORM_ROLL_PITCH_INERTIA_KG_M2,
                        m::PLATFORM_YAW_INERTIA_KG_M2,
                    ],
                },
                PartSpec {
                    name: "tower".into(),
                    mass_kg: m::TOWER_MASS_KG,
                    cm_m: [0.0, 0.0, m::TOWER_CM_Z_M],
                    inertia_kg_m2: [0.0; 3],
                },
                PartSpec {
                    name: "rna".into(),
                    mass_kg: m::RNA_MASS_KG,
                    cm_m: [0.0, 0.0, m::RNA_Z_M],
                    inertia_kg_m2: [0.0; 3],
                },
            ],
            slender_diameter_m: DEFAULT_SLENDER_DIAMETER_M,
            members,
            heave_plates: crate::bem::oc4::OFFSET_COLUMNS_M
                .iter()
                .map(|[x, y]| PlateSpec {
                    point_m: [*x, *y, -KEEL_DEPTH_M],
                    axis: [0.0, 0.0, 1.0],
                    area_m2: plate_area,
                    cd: HEAVE_PLATE_AXIAL_CD,
                })
                .collect(),
            mooring: MooringSpec {
                line_type: LineProperties::oc4(),
                lines: (0..3)
                    .map(|i| LineSpec {
                        anchor_m: OC4_ANCHORS_M[i],
                        fairlead_m: OC4_FAIRLEADS_M[i],
                        length_m: OC4_LINE_LENGTH_M,
                    })
                    .collect(),
            },
            second_order_drift: true,
        }
    }

    /// The OC4 platform without tower and RNA.
    pub fn oc4_platform_only() -> Self {
        let mut spec = Self::oc4();
        spec.name = "OC4 DeepCwind semi-submersible (platform only)".into();
        spec.parts.retain(|p| p.name == "platform");
        spec
    }

    /// Parses a TOML model file.
    ///
    /// # Errors
    /// Syntax errors, unknown fields, or [`Self::validate`] failures.
    pub fn from_toml(text: &str) -> Result<Self, ModelError> {
        let spec: Self = toml::from_str(text).map_err(|e| ModelError::Parse(e.to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The model as TOML.
    ///
    /// # Errors
    /// Only if serialisation fails (non-finite numbers).
    pub fn to_toml(&self) -> Result<String, ModelError> {
        toml::to_string(self).map_err(|e| ModelError::Parse(e.to_string()))
    }

    /// Reads a TOML model file; relative paths inside it are taken relative to the
    /// file's folder.
    ///
    /// # Errors
    /// As [`Self::from_toml`], or the file cannot be read.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_owned(),
            source,
        })?;
        let mut spec = Self::from_toml(&text)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let rebase = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        match &mut spec.hull {
            HullSpec::Oc4 { .. } => {}
            HullSpec::Gdf { mesh, lid } => {
                rebase(mesh);
                if let Some(l) = lid {
                    rebase(l);
                }
            }
            HullSpec::Wamit { dir, .. } => rebase(dir),
        }
        Ok(spec)
    }

    /// Checks every number for range and finiteness.
    ///
    /// # Errors
    /// The first field at fault.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(field, format!("= {v} must be finite and > 0")))
            }
        };
        let finite3 = |field: &str, v: &[f64; 3]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(invalid(field, "must be three finite numbers"))
            }
        };
        let env = &self.environment;
        positive("environment.gravity_m_s2", env.gravity_m_s2)?;
        positive("environment.water_density_kg_m3", env.water_density_kg_m3)?;
        positive("environment.water_depth_m", env.water_depth_m)?;
        match &self.hull {
            HullSpec::Oc4 { panel_size_m } => {
                if !(panel_size_m.is_finite() && (0.5..=20.0).contains(panel_size_m)) {
                    return Err(invalid(
                        "hull.panel_size_m",
                        format!("= {panel_size_m} must be in [0.5, 20] m"),
                    ));
                }
            }
            HullSpec::Gdf { .. } => {}
            HullSpec::Wamit {
                displaced_volume_m3,
                ..
            } => positive("hull.displaced_volume_m3", *displaced_volume_m3)?,
        }
        positive("omega_step_rad_s", self.omega_step_rad_s)?;
        if !(2..=400).contains(&self.omega_count) {
            return Err(invalid("omega_count", "must be in [2, 400]"));
        }
        if self.parts.is_empty() {
            return Err(invalid("parts", "needs at least one rigid part"));
        }
        for (i, p) in self.parts.iter().enumerate() {
            positive(&format!("parts[{i}].mass_kg"), p.mass_kg)?;
            finite3(&format!("parts[{i}].cm_m"), &p.cm_m)?;
            if p.inertia_kg_m2
                .iter()
                .any(|v| !(v.is_finite() && *v >= 0.0))
            {
                return Err(invalid(
                    format!("parts[{i}].inertia_kg_m2"),
                    "must be finite and ≥ 0",
                ));
            }
        }
        positive("slender_diameter_m", self.slender_diameter_m)?;
        for (i, m) in self.members.iter().enumerate() {
            finite3(&format!("members[{i}].a_m"), &m.a_m)?;
            finite3(&format!("members[{i}].b_m"), &m.b_m)?;
            positive(&format!("members[{i}].diameter_m"), m.diameter_m)?;
            if !(m.cd.is_finite() && m.cd >= 0.0) {
                return Err(invalid(format!("members[{i}].cd"), "must be ≥ 0"));
            }
        }
        for (i, p) in self.heave_plates.iter().enumerate() {
            finite3(&format!("heave_plates[{i}].point_m"), &p.point_m)?;
            finite3(&format!("heave_plates[{i}].axis"), &p.axis)?;
            if v3(p.axis).norm() < 1e-9 {
                return Err(invalid(
                    format!("heave_plates[{i}].axis"),
                    "must not be zero",
                ));
            }
            positive(&format!("heave_plates[{i}].area_m2"), p.area_m2)?;
            if !(p.cd.is_finite() && p.cd >= 0.0) {
                return Err(invalid(format!("heave_plates[{i}].cd"), "must be ≥ 0"));
            }
        }
        for (i, l) in self.mooring.lines.iter().enumerate() {
            finite3(&format!("mooring.lines[{i}].anchor_m"), &l.anchor_m)?;
            finite3(&format!("mooring.lines[{i}].fairlead_m"), &l.fairlead_m)?;
            positive(&format!("mooring.lines[{i}].length_m"), l.length_m)?;
        }
        self.mooring_system()
            .validate()
            .map_err(|e| invalid("mooring", e.to_string()))?;
        Ok(())
    }

    /// The database frequencies [rad/s].
    pub fn omegas(&self) -> Vec<f64> {
        crate::bem::database::uniform_omegas(self.omega_step_rad_s, self.omega_count)
    }

    /// The intact mooring system.
    pub fn mooring_system(&self) -> MooringSystem {
        let mut env = self.environment;
        // The lines see the same seabed as the hull.
        env.water_depth_m = self.environment.water_depth_m;
        MooringSystem {
            env,
            props: self.mooring.line_type,
            lines: self
                .mooring
                .lines
                .iter()
                .map(|l| LineLayout {
                    anchor_m: v3(l.anchor_m),
                    fairlead_body_m: v3(l.fairlead_m),
                    unstretched_length_m: l.length_m,
                })
                .collect(),
            stiffness_factors: vec![1.0; self.mooring.lines.len()],
        }
    }
}
