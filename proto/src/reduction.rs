//! Per-line axial-stiffness reductions: the damage the campaign varies.
//!
//! A reduction `r` of line `i` means its axial stiffness is `EA·(1 − r)`. The paper
//! (section 3.1.2) samples `r` in 10 % steps from 0 % to 90 %; a 100 % reduction would
//! be a parted line, which is a different failure mode and not modelled, so values
//! above [`StiffnessReduction::MAX`] are rejected rather than clamped.

use serde::{Deserialize, Serialize};

use crate::ProtoError;

/// Number of mooring lines of the OC4 semi-submersible.
pub const LINE_COUNT: usize = 3;

/// One line's axial-stiffness loss as a fraction in `[0, 0.9]`.
///
/// Construct with [`StiffnessReduction::new`], which validates; serde goes through the
/// same validation, so a deserialised value is always in range.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct StiffnessReduction(f64);

/// On the wire a plain number in `[0, 0.9]`, as serde (through `new`) accepts it.
impl utoipa::PartialSchema for StiffnessReduction {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        utoipa::openapi::schema::ObjectBuilder::new()
            .schema_type(utoipa::openapi::schema::Type::Number)
            .minimum(Some(Self::MIN))
            .maximum(Some(Self::MAX))
            .description(Some("Axial-stiffness reduction of one line (a fraction)"))
            .into()
    }
}

impl utoipa::ToSchema for StiffnessReduction {}

impl StiffnessReduction {
    /// Smallest reduction: an intact line.
    pub const MIN: f64 = 0.0;
    /// Largest reduction the design of experiments uses (paper: 90 %).
    pub const MAX: f64 = 0.9;
    /// An intact line.
    pub const INTACT: Self = Self(0.0);

    /// Validates a fraction (0.25 = 25 % loss of EA).
    ///
    /// # Errors
    /// [`ProtoError::NotFinite`] for NaN/∞, [`ProtoError::ReductionOutOfRange`] outside
    /// `[MIN, MAX]`.
    pub fn new(fraction: f64) -> Result<Self, ProtoError> {
        if !fraction.is_finite() {
            return Err(ProtoError::NotFinite {
                field: "stiffness_reduction",
                value: fraction,
            });
        }
        if !(Self::MIN..=Self::MAX).contains(&fraction) {
            return Err(ProtoError::ReductionOutOfRange {
                value: fraction,
                min: Self::MIN,
                max: Self::MAX,
            });
        }
        Ok(Self(fraction))
    }

    /// The fraction of EA lost, in `[0, 0.9]`.
    pub fn fraction(self) -> f64 {
        self.0
    }

    /// The reduction in percent (the unit the paper's metrics use).
    pub fn percent(self) -> f64 {
        self.0 * 100.0
    }

    /// Multiplier of the intact axial stiffness: `1 − r`.
    pub fn stiffness_factor(self) -> f64 {
        1.0 - self.0
    }
}

impl TryFrom<f64> for StiffnessReduction {
    type Error = ProtoError;
    fn try_from(value: f64) -> Result<Self, Self::Error> {
        Self::new(value)
    }
}

impl From<StiffnessReduction> for f64 {
    fn from(value: StiffnessReduction) -> Self {
        value.0
    }
}

/// The reductions of lines 1, 2 and 3 (array index 0, 1, 2).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(transparent)]
pub struct Reductions(pub [StiffnessReduction; LINE_COUNT]);

impl Reductions {
    /// All lines intact.
    pub const INTACT: Self = Self([StiffnessReduction::INTACT; LINE_COUNT]);

    /// Validates three fractions.
    ///
    /// # Errors
    /// The first invalid value's [`ProtoError`].
    pub fn from_fractions(fractions: [f64; LINE_COUNT]) -> Result<Self, ProtoError> {
        let [a, b, c] = fractions;
        Ok(Self([
            StiffnessReduction::new(a)?,
            StiffnessReduction::new(b)?,
            StiffnessReduction::new(c)?,
        ]))
    }

    /// Validates a slice, which must hold exactly [`LINE_COUNT`] fractions.
    ///
    /// # Errors
    /// [`ProtoError::WrongCount`] or the first invalid value's error.
    pub fn from_slice(fractions: &[f64]) -> Result<Self, ProtoError> {
        let arr: [f64; LINE_COUNT] = fractions.try_into().map_err(|_| ProtoError::WrongCount {
            field: "reductions",
            expected: LINE_COUNT,
            got: fractions.len(),
        })?;
        Self::from_fractions(arr)
    }

    /// The three fractions.
    pub fn as_fractions(&self) -> [f64; LINE_COUNT] {
        self.0.map(StiffnessReduction::fraction)
    }

    /// The three stiffness multipliers `1 − r`.
    pub fn stiffness_factors(&self) -> [f64; LINE_COUNT] {
        self.0.map(StiffnessReduction::stiffness_factor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_closed_range() {
        assert!(StiffnessReduction::new(0.0).is_ok());
        assert!(StiffnessReduction::new(0.9).is_ok());
        assert_eq!(
            StiffnessReduction::new(0.25).map(|r| r.stiffness_factor()),
            Ok(0.75)
        );
    }

    #[test]
    fn rejects_out_of_range_and_non_finite_without_clamping() {
        for bad in [-0.01, 0.9000001, 1.0, 50.0, f64::NAN, f64::INFINITY] {
            assert!(StiffnessReduction::new(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn deserialisation_validates() {
        assert!(serde_json::from_str::<StiffnessReduction>("0.5").is_ok());
        assert!(serde_json::from_str::<StiffnessReduction>("1.5").is_err());
        assert!(serde_json::from_str::<Reductions>("[0.1, 0.2, 0.95]").is_err());
        assert!(serde_json::from_str::<Reductions>("[0.1, 0.2]").is_err());
    }

    #[test]
    fn slice_needs_three_values() {
        assert!(matches!(
            Reductions::from_slice(&[0.1, 0.2]),
            Err(ProtoError::WrongCount { got: 2, .. })
        ));
    }
}
