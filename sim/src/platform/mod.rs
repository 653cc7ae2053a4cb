//! The floating platform in the time domain: mass model, Morison members, the case
//! simulation (Cummins equation coupled to the dynamic mooring lines) and its trace.
//!
//! - [`mass`]: rigid-body mass matrix of platform, tower and RNA.
//! - [`members`]: Morison drag strips and heave plates.
//! - [`simulate`]: static equilibrium and the time integration of one case.
//! - [`trace`]: the 9-channel output (defined in `proto`, re-exported here).

pub mod mass;
pub mod members;
pub mod simulate;
pub use proto::trace;
