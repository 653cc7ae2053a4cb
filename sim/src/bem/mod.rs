//! Linear potential-flow hydrodynamics by the boundary-element (panel) method.
//!
//! - [`mesh`]: flat-panel meshes and generators (hemisphere, cylinders, box).
//! - [`hydrostatics`]: volume, centre of buoyancy, waterplane, restoring matrix.
//! - [`green`]: free-surface Green function (reference evaluator and table) and the
//!   exact Rankine panel integrals.
//! - [`solver`]: the direct-formulation radiation/diffraction solver.
//! - [`quadrature`], [`special`]: numerical building blocks.
//!
//! Conventions (BEM.md §0): time factor `e^{−iωt}` inside the solver, normals out of
//! the body into the fluid, `β = 0` waves travel towards +x, incident elevation of unit
//! amplitude referenced at the origin. WAMIT files use `e^{+iωt}`: complex amplitudes
//! are conjugated at that boundary.

pub mod green;
pub mod hydrostatics;
pub mod mesh;
pub mod quadrature;
pub mod solver;
pub mod special;
