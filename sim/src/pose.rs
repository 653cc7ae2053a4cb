//! Rigid-body pose and kinematics of points fixed to the platform.
//!
//! Convention (as OpenFAST/ElastoDyn for small angles): the body frame coincides with
//! the earth frame at zero displacement, origin at the still-water line on the
//! platform centreline. The rotation is `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (intrinsic
//! z-y'-x'' Tait–Bryan angles), which is exact for large yaw.

use crate::math::{Mat3, Vec3, Vec6};

/// Position and orientation of the platform.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Displacement of the body origin [m], earth frame: (surge, sway, heave).
    pub translation: Vec3,
    /// Tait–Bryan angles [rad]: (roll, pitch, yaw).
    pub angles: Vec3,
}

impl Pose {
    /// Pose from a 6-vector (surge, sway, heave [m], roll, pitch, yaw [rad]).
    pub fn from_dofs(x: &Vec6) -> Self {
        Self {
            translation: Vec3::new(x[0], x[1], x[2]),
            angles: Vec3::new(x[3], x[4], x[5]),
        }
    }

    /// The 6-vector (surge, sway, heave, roll, pitch, yaw).
    pub fn to_dofs(&self) -> Vec6 {
        Vec6::new(
            self.translation.x,
            self.translation.y,
            self.translation.z,
            self.angles.x,
            self.angles.y,
            self.angles.z,
        )
    }

    /// Body-to-earth rotation matrix `Rz(yaw)·Ry(pitch)·Rx(roll)`.
    pub fn rotation(&self) -> Mat3 {
        let (sr, cr) = self.angles.x.sin_cos();
        let (sp, cp) = self.angles.y.sin_cos();
        let (sy, cy) = self.angles.z.sin_cos();
        Mat3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        )
    }

    /// Earth-frame position of a point given in body coordinates.
    pub fn transform_point(&self, body_point: &Vec3) -> Vec3 {
        self.translation + self.rotation() * body_point
    }
}

/// Pose, velocity and acceleration of the platform at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyMotion {
    /// Pose.
    pub pose: Pose,
    /// Linear velocity of the body origin [m/s] and angular velocity [rad/s], earth frame.
    pub velocity: Vec6,
    /// Linear acceleration of the body origin [m/s²] and angular acceleration [rad/s²],
    /// earth frame.
    pub acceleration: Vec6,
}

/// Position, velocity and acceleration of one material point, earth frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointKinematics {
    /// Position [m].
    pub position: Vec3,
    /// Velocity [m/s].
    pub velocity: Vec3,
    /// Acceleration [m/s²].
    pub acceleration: Vec3,
}

impl BodyMotion {
    /// The body at rest in `pose`.
    pub fn at_rest(pose: Pose) -> Self {
        Self {
            pose,
            ..Self::default()
        }
    }

    /// Kinematics of a point fixed to the body (body coordinates `body_point` [m]):
    /// `v = v₀ + ω×r`, `a = a₀ + α×r + ω×(ω×r)` with `r = R·body_point`.
    pub fn point(&self, body_point: &Vec3) -> PointKinematics {
        let r = self.pose.rotation() * body_point;
        let v0 = self.velocity.fixed_rows::<3>(0).into_owned();
        let w = self.velocity.fixed_rows::<3>(3).into_owned();
        let a0 = self.acceleration.fixed_rows::<3>(0).into_owned();
        let alpha = self.acceleration.fixed_rows::<3>(3).into_owned();
        PointKinematics {
            position: self.pose.translation + r,
            velocity: v0 + w.cross(&r),
            acceleration: a0 + alpha.cross(&r) + w.cross(&w.cross(&r)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXACT: f64 = 1e-12;

    #[test]
    fn rotation_is_orthonormal_and_yaw_turns_x_into_y() {
        let pose = Pose {
            translation: Vec3::zeros(),
            angles: Vec3::new(0.3, -0.2, 1.1),
        };
        let r = pose.rotation();
        assert!((r.transpose() * r - Mat3::identity()).norm() < EXACT);
        assert!((r.determinant() - 1.0).abs() < EXACT);
        let yaw = Pose {
            translation: Vec3::zeros(),
            angles: Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        };
        assert!((yaw.transform_point(&Vec3::x()) - Vec3::y()).norm() < EXACT);
    }

    #[test]
    fn positive_pitch_moves_a_point_below_the_origin_towards_minus_x() {
        // OpenFAST sign: pitch positive nose-down about +y: a keel point moves to −x.
        let pitch = Pose {
            translation: Vec3::zeros(),
            angles: Vec3::new(0.0, 0.01, 0.0),
        };
        let keel = pitch.transform_point(&Vec3::new(0.0, 0.0, -20.0));
        assert!(keel.x < 0.0);
    }
}
