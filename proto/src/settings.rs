//! Simulation settings shared by every case of a campaign.

use serde::{Deserialize, Serialize};

use crate::ProtoError;
use crate::sea_state::{finite, out_of_range};

/// Default simulated duration [s]: 900 s gives the paper's 18,001 samples.
pub const DEFAULT_DURATION_S: f64 = 900.0;
/// Default output step [s] (paper section 3.1.1: 0.05 s after its convergence study).
pub const DEFAULT_OUTPUT_DT_S: f64 = 0.05;
/// Default number of lumped-mass segments per mooring line.
pub const DEFAULT_SEGMENTS: u32 = 20;
/// Largest number of segments per line accepted (beyond this the explicit line
/// integrator's step, which shrinks as 1/N, makes a case impractically slow).
pub const MAX_SEGMENTS: u32 = 2_000;
/// Longest simulated duration accepted [s] (3 h, the usual design storm length).
pub const MAX_DURATION_S: f64 = 10_800.0;

/// Duration, output step and discretisation of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Simulated time after the static equilibrium [s].
    pub duration_s: f64,
    /// Output sampling step [s].
    pub dt_s: f64,
    /// Lumped-mass segments per mooring line.
    pub segments: u32,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            duration_s: DEFAULT_DURATION_S,
            dt_s: DEFAULT_OUTPUT_DT_S,
            segments: DEFAULT_SEGMENTS,
        }
    }
}

impl SimSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field at fault.
    pub fn validate(&self) -> Result<(), ProtoError> {
        finite("duration_s", self.duration_s)?;
        finite("dt_s", self.dt_s)?;
        if self.dt_s <= 0.0 {
            return Err(out_of_range("dt_s", self.dt_s, "must be > 0"));
        }
        if self.duration_s < self.dt_s || self.duration_s > MAX_DURATION_S {
            return Err(out_of_range(
                "duration_s",
                self.duration_s,
                "must be at least one output step and at most 10800 s",
            ));
        }
        if self.segments == 0 || self.segments > MAX_SEGMENTS {
            return Err(out_of_range(
                "segments",
                f64::from(self.segments),
                "must be in [1, 2000]",
            ));
        }
        Ok(())
    }

    /// Number of output samples including t = 0: `round(duration / dt) + 1`.
    pub fn sample_count(&self) -> usize {
        // duration/dt is validated finite and positive, so the cast is exact for
        // every accepted duration (at most 10800 / dt samples).
        (self.duration_s / self.dt_s).round() as usize + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_gives_the_papers_18001_samples() {
        let s = SimSettings::default();
        assert!(s.validate().is_ok());
        assert_eq!(s.sample_count(), 18_001);
    }

    #[test]
    fn rejects_bad_settings() {
        for s in [
            SimSettings {
                dt_s: 0.0,
                ..Default::default()
            },
            SimSettings {
                duration_s: f64::NAN,
                ..Default::default()
            },
            SimSettings {
                segments: 0,
                ..Default::default()
            },
            SimSettings {
                duration_s: 1e6,
                ..Default::default()
            },
        ] {
            assert!(s.validate().is_err(), "{s:?} accepted");
        }
    }
}
