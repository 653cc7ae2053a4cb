//! The irregular sea of a campaign.

use serde::{Deserialize, Serialize};

use crate::ProtoError;

/// Default significant wave height [m] (REFERENCE.md "Wave condition": our default,
/// the paper does not state its sea state).
pub const DEFAULT_HS_M: f64 = 6.0;
/// Default spectral peak period [s] (REFERENCE.md).
pub const DEFAULT_TP_S: f64 = 10.0;
/// Default JONSWAP peak-enhancement factor [-] (REFERENCE.md).
pub const DEFAULT_GAMMA: f64 = 2.87;
/// Default random-phase seed shared by every case of a campaign.
pub const DEFAULT_WAVE_SEED: u64 = 20_140_601;

/// Long-crested JONSWAP sea state (DNV-RP-C205 form), plus an optional uniform current.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SeaState {
    /// Significant wave height [m], ≥ 0 (0 = calm water).
    pub hs_m: f64,
    /// Spectral peak period [s], > 0.
    pub tp_s: f64,
    /// JONSWAP peak-enhancement factor γ [-], in [1, 10].
    pub gamma: f64,
    /// Direction the waves travel towards [deg], 0 = +x (surge).
    pub heading_deg: f64,
    /// Uniform current speed [m/s], ≥ 0, travelling towards `current_heading_deg`.
    #[serde(default)]
    pub current_m_s: f64,
    /// Direction the current flows towards [deg], 0 = +x.
    #[serde(default)]
    pub current_heading_deg: f64,
    /// Seed of the random wave phases.
    pub seed: u64,
}

impl Default for SeaState {
    fn default() -> Self {
        Self {
            hs_m: DEFAULT_HS_M,
            tp_s: DEFAULT_TP_S,
            gamma: DEFAULT_GAMMA,
            heading_deg: 0.0,
            current_m_s: 0.0,
            current_heading_deg: 0.0,
            seed: DEFAULT_WAVE_SEED,
        }
    }
}

impl SeaState {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field at fault.
    pub fn validate(&self) -> Result<(), ProtoError> {
        finite("hs_m", self.hs_m)?;
        finite("tp_s", self.tp_s)?;
        finite("gamma", self.gamma)?;
        finite("heading_deg", self.heading_deg)?;
        finite("current_m_s", self.current_m_s)?;
        finite("current_heading_deg", self.current_heading_deg)?;
        if self.hs_m < 0.0 {
            return Err(out_of_range("hs_m", self.hs_m, "must be >= 0"));
        }
        if self.tp_s <= 0.0 {
            return Err(out_of_range("tp_s", self.tp_s, "must be > 0"));
        }
        if !(1.0..=10.0).contains(&self.gamma) {
            return Err(out_of_range("gamma", self.gamma, "must be in [1, 10]"));
        }
        if self.current_m_s < 0.0 {
            return Err(out_of_range(
                "current_m_s",
                self.current_m_s,
                "must be >= 0",
            ));
        }
        Ok(())
    }
}

pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), ProtoError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ProtoError::NotFinite { field, value })
    }
}

pub(crate) fn out_of_range(field: &'static str, value: f64, reason: &'static str) -> ProtoError {
    ProtoError::OutOfRange {
        field,
        value,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_bad_fields_are_named() {
        assert!(SeaState::default().validate().is_ok());
        let bad = SeaState {
            tp_s: -1.0,
            ..SeaState::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(ProtoError::OutOfRange { field: "tp_s", .. })
        ));
        let nan = SeaState {
            hs_m: f64::NAN,
            ..SeaState::default()
        };
        assert!(matches!(
            nan.validate(),
            Err(ProtoError::NotFinite { field: "hs_m", .. })
        ));
    }
}
