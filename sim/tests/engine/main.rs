//! Verification tests of the physics engine against independent references.
//!
//! One integration-test binary with a module per subsystem.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod bem;
mod case;
mod cli;
mod hydro_io;
mod mooring;
mod radiation;
