//! Verification tests of the physics engine against independent references.
//!
//! One integration-test binary with a module per subsystem.

mod cli;
mod mooring;
