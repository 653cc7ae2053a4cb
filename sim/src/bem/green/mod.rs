//! The free-surface Green function and the Rankine panel integrals.
//!
//! - [`exact`]: reference evaluation of the infinite-depth wave term 𝒢⁺ (slow).
//! - [`finite`]: the finite-depth Green function.
//! - [`table`]: the interpolation table used in assembly (fast).
//! - [`rankine`]: exact integrals of `1/R` and its gradient over flat panels.

pub mod exact;
pub mod finite;
pub mod rankine;
pub mod table;

pub use exact::{WaveTerm, wave_term_exact};
