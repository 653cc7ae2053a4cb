//! The platform's mooring system: line layouts attached to a rigid-body pose.
//!
//! [`MooringSystem`] is quasi-static (each line an elastic catenary): pose in, 6-DOF
//! load and per-line statics out, plus the linearised 6×6 stiffness matrix by central
//! differences. [`DynamicMooring`] holds one [`LumpedLine`] per line and advances them
//! with the platform's motion.
//!
//! Loads are the force and moment the lines exert on the body, earth frame, moments
//! about the body's reference point (the body origin: still-water line on the
//! centreline at zero displacement). Stiffness is `K = −∂F/∂x` in the DOF order
//! surge, sway, heave, roll, pitch, yaw.

use crate::environment::Environment;
use crate::math::{Mat6, Vec3, Vec6};
use crate::mooring::lumped::catenary_between;
use crate::mooring::{LineProperties, LumpedLine, LumpedLineParams, MooringError};
use crate::pose::{BodyMotion, Pose};

/// Central-difference step in translation for the stiffness matrix [m]. The catenary
/// is smooth on this scale (O(h²) error ≈ 1e-7 relative) while the solver's 1e-10 L
/// tolerance keeps round-off below 1e-5 relative.
const FD_STEP_TRANSLATION_M: f64 = 0.01;
/// Central-difference step in rotation [rad] (a fairlead 41 m away moves 4 mm).
const FD_STEP_ROTATION_RAD: f64 = 1e-4;

/// Where one line is attached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineLayout {
    /// Anchor position on the seabed [m], earth frame.
    pub anchor_m: Vec3,
    /// Fairlead position [m], body frame.
    pub fairlead_body_m: Vec3,
    /// Unstretched length [m].
    pub unstretched_length_m: f64,
}

/// Quasi-static state of one line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineStatics {
    /// Fairlead tension magnitude [N].
    pub fairlead_tension_n: f64,
    /// Horizontal force at the fairlead [N].
    pub horizontal_force_n: f64,
    /// Vertical force at the fairlead [N].
    pub vertical_force_n: f64,
    /// Unstretched length resting on the seabed [m].
    pub grounded_length_m: f64,
    /// Anchor tension [N].
    pub anchor_tension_n: f64,
    /// Fairlead position [m], earth frame.
    pub fairlead_m: Vec3,
    /// Force the line exerts on the body at the fairlead [N], earth frame.
    pub force_on_body_n: Vec3,
}

/// Lines of one line type attached to a rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct MooringSystem {
    /// Gravity, water density, depth.
    pub env: Environment,
    /// The line type (all lines share it).
    pub props: LineProperties,
    /// Line attachment points and lengths.
    pub lines: Vec<LineLayout>,
    /// Axial stiffness multiplier `1 − r` per line.
    pub stiffness_factors: Vec<f64>,
}

impl MooringSystem {
    /// Checks the line type and every layout.
    ///
    /// # Errors
    /// The first invalid parameter.
    pub fn validate(&self) -> Result<(), MooringError> {
        crate::mooring::properties::validate(&self.props, &self.env)?;
        if self.stiffness_factors.len() != self.lines.len() {
            return Err(MooringError::invalid(
                "stiffness_factors",
                self.stiffness_factors.len() as f64,
                "need one per line",
            ));
        }
        for (line, &factor) in self.lines.iter().zip(&self.stiffness_factors) {
            let l = line.unstretched_length_m;
            if !(l.is_finite() && l > 0.0) {
                return Err(MooringError::invalid(
                    "unstretched_length_m",
                    l,
                    "must be finite and > 0",
                ));
            }
            if !(factor.is_finite() && factor > 0.0 && factor <= 1.0) {
                return Err(MooringError::invalid(
                    "stiffness_factor",
                    factor,
                    "must be in (0, 1]",
                ));
            }
        }
        Ok(())
    }

    /// Quasi-static state of every line for the body in `pose`.
    ///
    /// # Errors
    /// Invalid parameters or an unreachable anchor.
    pub fn line_statics(&self, pose: &Pose) -> Result<Vec<LineStatics>, MooringError> {
        self.validate()?;
        self.lines
            .iter()
            .zip(&self.stiffness_factors)
            .map(|(line, &factor)| {
                let fairlead = pose.transform_point(&line.fairlead_body_m);
                let sol = catenary_between(
                    &self.props,
                    &self.env,
                    line.anchor_m,
                    fairlead,
                    line.unstretched_length_m,
                    self.props.ea_n * factor,
                    self.props.seabed_friction,
                )?;
                let towards_anchor = Vec3::new(
                    line.anchor_m.x - fairlead.x,
                    line.anchor_m.y - fairlead.y,
                    0.0,
                );
                let e = if towards_anchor.norm() > 0.0 {
                    towards_anchor / towards_anchor.norm()
                } else {
                    Vec3::zeros()
                };
                Ok(LineStatics {
                    fairlead_tension_n: sol.fairlead_tension_n(),
                    horizontal_force_n: sol.horizontal_force_n,
                    vertical_force_n: sol.vertical_force_n,
                    grounded_length_m: sol.grounded_length_m(),
                    anchor_tension_n: sol.anchor_tension_n(),
                    fairlead_m: fairlead,
                    force_on_body_n: e * sol.horizontal_force_n - Vec3::z() * sol.vertical_force_n,
                })
            })
            .collect()
    }

    /// Total quasi-static load of the lines on the body [N, N·m]: force and moment
    /// about the displaced body origin.
    ///
    /// # Errors
    /// As [`Self::line_statics`].
    pub fn static_load(&self, pose: &Pose) -> Result<Vec6, MooringError> {
        let statics = self.line_statics(pose)?;
        Ok(sum_loads(
            pose,
            statics.iter().map(|s| (s.fairlead_m, s.force_on_body_n)),
        ))
    }

    /// Linearised stiffness `K = −∂F/∂x` about `pose` by central differences.
    ///
    /// # Errors
    /// As [`Self::line_statics`] at any perturbed pose.
    pub fn stiffness_matrix(&self, pose: &Pose) -> Result<Mat6, MooringError> {
        let x0 = pose.to_dofs();
        let mut k = Mat6::zeros();
        for j in 0..6 {
            let h = if j < 3 {
                FD_STEP_TRANSLATION_M
            } else {
                FD_STEP_ROTATION_RAD
            };
            let mut plus = x0;
            plus[j] += h;
            let mut minus = x0;
            minus[j] -= h;
            let fp = self.static_load(&Pose::from_dofs(&plus))?;
            let fm = self.static_load(&Pose::from_dofs(&minus))?;
            k.set_column(j, &(-(fp - fm) / (2.0 * h)));
        }
        Ok(k)
    }
}

/// Sum of point forces as a 6-vector: force and moment about the body origin.
fn sum_loads(pose: &Pose, forces: impl Iterator<Item = (Vec3, Vec3)>) -> Vec6 {
    let mut load = Vec6::zeros();
    for (point, force) in forces {
        let moment = (point - pose.translation).cross(&force);
        for a in 0..3 {
            load[a] += force[a];
            load[a + 3] += moment[a];
        }
    }
    load
}

/// The dynamic lines of a [`MooringSystem`], moving with the body.
#[derive(Debug, Clone)]
pub struct DynamicMooring {
    layouts: Vec<LineLayout>,
    lines: Vec<LumpedLine>,
}

impl DynamicMooring {
    /// Builds every line at rest in its static equilibrium for the body in `pose`.
    ///
    /// # Errors
    /// Invalid parameters, an unreachable anchor or a failed equilibrium.
    pub fn at_rest(
        system: &MooringSystem,
        pose: &Pose,
        params: LumpedLineParams,
    ) -> Result<Self, MooringError> {
        system.validate()?;
        let lines = system
            .lines
            .iter()
            .zip(&system.stiffness_factors)
            .map(|(layout, &factor)| {
                LumpedLine::at_rest(
                    &system.props,
                    &system.env,
                    layout.anchor_m,
                    pose.transform_point(&layout.fairlead_body_m),
                    layout.unstretched_length_m,
                    factor,
                    params,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            layouts: system.lines.clone(),
            lines,
        })
    }

    /// Multiplies each line's axial stiffness by its `ratios` entry (in (0, 1]: a
    /// line losing stiffness mid-record; lines beyond the ratios keep theirs).
    pub fn weaken(&mut self, ratios: &[f64]) {
        for (line, &ratio) in self.lines.iter_mut().zip(ratios) {
            line.weaken(ratio);
        }
    }

    /// Advances every line to `t_end` with the body following `motion(t)`.
    ///
    /// The lines advance in lockstep with the smallest internal step among them, so
    /// the body motion is evaluated once per substep for all lines.
    ///
    /// # Errors
    /// [`MooringError::NonFinite`] if a line diverges.
    pub fn step_to(
        &mut self,
        t_end: f64,
        motion: &impl Fn(f64) -> BodyMotion,
    ) -> Result<(), MooringError> {
        let Some(t0) = self.lines.first().map(LumpedLine::time_s) else {
            return Ok(());
        };
        let span = t_end - t0;
        if span <= 0.0 {
            return Ok(());
        }
        let substeps = (span / self.internal_dt_s()).ceil().max(1.0) as usize;
        let h = span / substeps as f64;
        for k in 0..substeps {
            let body = motion(t0 + k as f64 * h);
            for (line, layout) in self.lines.iter_mut().zip(&self.layouts) {
                line.substep(h, &body.point(&layout.fairlead_body_m));
            }
        }
        let body = motion(t_end);
        for (line, layout) in self.lines.iter_mut().zip(&self.layouts) {
            line.finish_step(t_end, h, &body.point(&layout.fairlead_body_m))?;
        }
        Ok(())
    }

    /// Load of all lines on the body [N, N·m], moments about the body origin of `pose`.
    pub fn body_load(&self, pose: &Pose) -> Vec6 {
        sum_loads(
            pose,
            self.lines.iter().zip(&self.layouts).map(|(line, layout)| {
                (
                    pose.transform_point(&layout.fairlead_body_m),
                    line.fairlead_force(),
                )
            }),
        )
    }

    /// Sets every line's clock to `t` [s] (after a settling run).
    pub fn reset_time(&mut self, t: f64) {
        for line in &mut self.lines {
            line.set_time_s(t);
        }
    }

    /// Sets a uniform current [m/s] (earth frame) seen by every line's drag.
    pub fn set_current(&mut self, current: Vec3) {
        for line in &mut self.lines {
            line.set_current(current);
        }
    }

    /// Fairlead tension of each line [N].
    pub fn fairlead_tensions_n(&self) -> Vec<f64> {
        self.lines
            .iter()
            .map(LumpedLine::fairlead_tension_n)
            .collect()
    }

    /// The lines.
    pub fn lines(&self) -> &[LumpedLine] {
        &self.lines
    }

    /// The smallest internal step of the lines [s].
    pub fn internal_dt_s(&self) -> f64 {
        self.lines
            .iter()
            .map(LumpedLine::internal_dt_s)
            .fold(f64::INFINITY, f64::min)
    }
}
