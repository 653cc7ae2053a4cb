//! Linear potential-flow hydrodynamics by the boundary-element (panel) method.
//!
//! - [`mesh`]: flat-panel meshes and generators (hemisphere, cylinders, box).
//! - [`oc4`]: the OC4 DeepCwind hull mesh and its lids.
//! - [`hydrostatics`]: volume, centre of buoyancy, waterplane, restoring matrix.
//! - [`green`]: free-surface Green function (reference evaluator and table) and the
//!   exact Rankine panel integrals.
//! - [`solver`]: the direct-formulation radiation/diffraction solver.
//! - [`drift`]: mean drift force from the Kochin functions.
//! - [`database`]: the hydrodynamic database of a hull.
//! - [`gdf`]: WAMIT `.gdf` meshes.
//! - [`wamit`]: WAMIT `.1`, `.3`, `.hst` files.
//! - [`quadrature`], [`special`]: numerical building blocks.
//!
//! Conventions (docs/bem.md §0): time factor `e^{−iωt}` inside the solver, normals out of
//! the body into the fluid, `β = 0` waves travel towards +x, incident elevation of unit
//! amplitude referenced at the origin. WAMIT files use `e^{+iωt}`: complex amplitudes
//! are conjugated at that boundary.

pub mod database;
pub mod drift;
pub mod gdf;
pub mod green;
pub mod hydrostatics;
pub mod mesh;
pub mod oc4;
pub mod quadrature;
pub mod solver;
pub mod special;
pub mod wamit;
