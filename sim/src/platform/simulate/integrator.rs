//! One output step of the platform: classic RK4 on `(x, ẋ)`, and the cubic Hermite
//! interpolant of the step that the fairleads follow while the lines take their own
//! substeps.

use crate::math::Vec6;
use crate::pose::{BodyMotion, Pose};

/// Where inside the step an RK4 stage evaluates the loads (sampled at half steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stage {
    /// `t₀` (the first stage).
    Start,
    /// `t₀ + dt/2` (the second and third stages).
    Mid,
    /// `t₀ + dt` (the fourth stage).
    End,
}

impl Stage {
    /// Half steps from the start of the step.
    pub(super) fn half_steps(self) -> usize {
        match self {
            Self::Start => 0,
            Self::Mid => 1,
            Self::End => 2,
        }
    }
}

/// `(x, v)` after one RK4 step of `dt_s` under the acceleration `accel(x, v, stage)`.
pub(super) fn rk4_step(
    x: Vec6,
    v: Vec6,
    dt_s: f64,
    mut accel: impl FnMut(&Vec6, &Vec6, Stage) -> Vec6,
) -> (Vec6, Vec6) {
    let k1v = accel(&x, &v, Stage::Start);
    let k1x = v;
    let k2v = accel(
        &(x + k1x * (0.5 * dt_s)),
        &(v + k1v * (0.5 * dt_s)),
        Stage::Mid,
    );
    let k2x = v + k1v * (0.5 * dt_s);
    let k3v = accel(
        &(x + k2x * (0.5 * dt_s)),
        &(v + k2v * (0.5 * dt_s)),
        Stage::Mid,
    );
    let k3x = v + k2v * (0.5 * dt_s);
    let k4v = accel(&(x + k3x * dt_s), &(v + k3v * dt_s), Stage::End);
    let k4x = v + k3v * dt_s;
    let x1 = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (dt_s / 6.0);
    let v1 = v + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt_s / 6.0);
    (x1, v1)
}

/// The body motion at time `t` in `[t0, t0 + dt_s]` on the cubic Hermite interpolant
/// through `(xa, va)` at `t0` and `(xb, vb)` at `t0 + dt_s`: pose, velocity and
/// acceleration (the derivatives of the same cubic).
pub(super) fn hermite_motion(
    t0: f64,
    dt_s: f64,
    (xa, va): (Vec6, Vec6),
    (xb, vb): (Vec6, Vec6),
) -> impl Fn(f64) -> BodyMotion {
    move |t: f64| {
        let s = ((t - t0) / dt_s).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * s2 - 6.0 * s,
            3.0 * s2 - 4.0 * s + 1.0,
            -6.0 * s2 + 6.0 * s,
            3.0 * s2 - 2.0 * s,
        );
        let (a00, a10, a01, a11) = (
            12.0 * s - 6.0,
            6.0 * s - 4.0,
            -12.0 * s + 6.0,
            6.0 * s - 2.0,
        );
        let pos = xa * h00 + va * (h10 * dt_s) + xb * h01 + vb * (h11 * dt_s);
        let vel = (xa * d00 + xb * d01) / dt_s + va * d10 + vb * d11;
        let acc = (xa * a00 + xb * a01) / (dt_s * dt_s) + (va * a10 + vb * a11) / dt_s;
        BodyMotion {
            pose: Pose::from_dofs(&pos),
            velocity: vel,
            acceleration: acc,
        }
    }
}
