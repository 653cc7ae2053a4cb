//! Type aliases for the small dense linear algebra of the engine (nalgebra).
//!
//! 3-vectors and 6×6 matrices are nalgebra's statically sized types; large panel
//! matrices (the BEM) use faer instead.

/// A 3-vector [unit as documented at the use site].
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3×3 matrix.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// A 6-vector: generalised force (Fx, Fy, Fz, Mx, My, Mz) or displacement
/// (surge, sway, heave, roll, pitch, yaw).
pub type Vec6 = nalgebra::Vector6<f64>;
/// A 6×6 matrix (stiffness, mass, damping) in the DOF order of [`Vec6`].
pub type Mat6 = nalgebra::Matrix6<f64>;
