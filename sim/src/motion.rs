//! Prescribed platform motion: a sinusoid in one degree of freedom.
//!
//! Used to drive the mooring lines alone (`moorsim mooring`) and in tests: every
//! fairlead moves with the rigid-body motion of the platform.

use std::f64::consts::TAU;

use crate::math::Vec6;
use crate::pose::{BodyMotion, Pose};

/// A platform degree of freedom, in the order of [`Vec6`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    /// Translation along x [m].
    Surge,
    /// Translation along y [m].
    Sway,
    /// Translation along z [m].
    Heave,
    /// Rotation about x [rad].
    Roll,
    /// Rotation about y [rad].
    Pitch,
    /// Rotation about z [rad].
    Yaw,
}

impl Dof {
    /// All six, in [`Vec6`] order.
    pub const ALL: [Dof; 6] = [
        Dof::Surge,
        Dof::Sway,
        Dof::Heave,
        Dof::Roll,
        Dof::Pitch,
        Dof::Yaw,
    ];

    /// Index in a [`Vec6`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lowercase name (`surge`, …, `yaw`).
    pub fn name(self) -> &'static str {
        ["surge", "sway", "heave", "roll", "pitch", "yaw"][self.index()]
    }

    /// Whether this is a rotation.
    pub fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

impl std::str::FromStr for Dof {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Dof::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                format!("unknown DOF '{s}': expected surge, sway, heave, roll, pitch or yaw")
            })
    }
}

/// `x_dof(t) = amplitude · sin(2π t / period)` about a base pose, all other DOFs fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinusoidalMotion {
    /// The moving DOF.
    pub dof: Dof,
    /// Amplitude [m] or [rad].
    pub amplitude: f64,
    /// Period [s].
    pub period_s: f64,
    /// Pose about which the body oscillates.
    pub base: Pose,
}

impl SinusoidalMotion {
    /// Body motion at time `t` [s]. For a single rotation the Tait–Bryan rate equals the
    /// angular velocity about that axis (exact for roll or yaw alone, and for pitch
    /// alone).
    pub fn at(&self, t: f64) -> BodyMotion {
        let w = TAU / self.period_s;
        let (s, c) = (w * t).sin_cos();
        let k = self.dof.index();
        let mut x = self.base.to_dofs();
        x[k] += self.amplitude * s;
        let mut velocity = Vec6::zeros();
        velocity[k] = self.amplitude * w * c;
        let mut acceleration = Vec6::zeros();
        acceleration[k] = -self.amplitude * w * w * s;
        BodyMotion {
            pose: Pose::from_dofs(&x),
            velocity,
            acceleration,
        }
    }
}
