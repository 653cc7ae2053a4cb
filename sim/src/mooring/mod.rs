//! Mooring lines: quasi-static elastic catenary and lumped-mass dynamics.
//!
//! - [`properties`]: the line's material and hydrodynamic coefficients.
//! - [`catenary`]: the quasi-static elastic catenary with seabed contact (and optional
//!   seabed friction), solved for the fairlead force by Newton's method.
//! - [`lumped`]: one lumped-mass dynamic line (MoorDyn's formulation).
//! - `stability`: the largest stable step of its integrator.
//! - [`equilibrium`]: the discrete static equilibrium of a lumped-mass line (Newton on
//!   a block-tridiagonal system), the dynamic line's starting state.
//! - [`system`]: the platform's set of lines — body pose in, 6-DOF load out — both
//!   quasi-static (with the linearised stiffness matrix) and dynamic.
//! - [`oc4`]: the three OC4 DeepCwind lines of docs/oc4.md.
//! - [`error`]: the error type, [`MooringError`].

pub mod catenary;
pub mod equilibrium;
pub mod error;
pub mod lumped;
pub mod oc4;
pub mod properties;
mod stability;
pub mod system;

pub use catenary::{CatenaryProblem, CatenarySolution};
pub use error::MooringError;
pub use lumped::{LumpedLine, LumpedLineParams};
pub use properties::LineProperties;
pub use system::{DynamicMooring, LineLayout, LineStatics, MooringSystem};
