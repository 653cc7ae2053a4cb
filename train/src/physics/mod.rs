//! The physics-guided identifier: what damage changes in a record, read as quantities
//! that do not depend on the wave train, and a Gaussian process per line that maps
//! them to the line's stiffness reduction with a calibrated interval
//! (docs/identification.md).
//!
//! - [`spectra`]: Welch auto- and cross-spectra.
//! - [`features`]: a record's per-line quasi-static and dynamic signatures.
//! - [`gp`]: Gaussian-process regression, hyper-parameters by marginal likelihood.
//! - [`commissioning`]: platforms, their commissioning records and shared
//!   instrument offsets.
//! - [`identifier`]: training, calibration, verdict, out-of-distribution signal.
//! - [`monitor`]: a long record identified window by window, and a line's onset.
//! - [`run`]: a whole run on a dataset folder.

pub mod commissioning;
pub mod features;
pub mod gp;
pub mod identifier;
pub mod monitor;
pub mod run;
pub mod spectra;

pub use features::{FeatureConfig, LineGeometry};
pub use identifier::{Identification, Identifier, IdentifierFile, PhysicsConfig, Verdict};
