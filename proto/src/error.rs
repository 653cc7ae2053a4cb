//! Validation errors for raw input turned into domain values.

use thiserror::Error;

/// What validation of raw (wire, CLI, file) input can reject.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProtoError {
    /// A stiffness reduction outside the physically meaningful range.
    #[error("stiffness reduction {value} is outside [{min}, {max}] (a fraction, not a percentage)")]
    ReductionOutOfRange {
        /// The rejected value.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// A value that must be a finite number was NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// Name of the field, with its unit suffix.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value outside its allowed range.
    #[error("{field} = {value} is out of range: {reason}")]
    OutOfRange {
        /// Name of the field, with its unit suffix.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the allowed range is.
        reason: &'static str,
    },
    /// A value that makes something too large to handle.
    #[error("{field}: {what}")]
    TooLarge {
        /// Name of the field.
        field: &'static str,
        /// What would be too large, and the limit.
        what: String,
    },
    /// A value that breaks a rule of its field.
    #[error("{field} {reason}")]
    Invalid {
        /// Name of the field (a dotted path where it is nested).
        field: String,
        /// The rule it breaks.
        reason: String,
    },
    /// A list with the wrong number of entries.
    #[error("expected {expected} values for {field}, got {got}")]
    WrongCount {
        /// Name of the field.
        field: &'static str,
        /// Expected count.
        expected: usize,
        /// Count given.
        got: usize,
    },
}
