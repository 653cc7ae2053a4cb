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
/// Shortest output step accepted [s]. The coupled case integrates at its own internal
/// step and samples it; an output step below 1 ms resolves nothing a 3–25 s wave or a
/// line's snap load (tens of ms) has, and only inflates the trace.
pub const MIN_OUTPUT_DT_S: f64 = 1e-3;
/// Largest binary trace [bytes] a case may produce: the coordinator's upload limit.
/// A 3 h record at the paper's 0.05 s step is 7.8 MB; at 0.02 s it would be 19 MB.
pub const MAX_TRACE_BYTES: usize = 16 << 20;

/// Duration, output step and discretisation of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Simulated time after the static equilibrium [s]: at least one output step, at
    /// most 10,800 s, and short enough that the trace fits the upload limit.
    #[schema(maximum = 10_800.0)]
    pub duration_s: f64,
    /// Output sampling step [s].
    #[schema(minimum = 0.001)]
    pub dt_s: f64,
    /// Lumped-mass segments per mooring line.
    #[schema(minimum = 1, maximum = 2000)]
    pub segments: u32,
    /// A line losing stiffness part-way through the record (a monitoring scenario):
    /// absent, every case keeps its reductions to the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damage_step: Option<DamageStep>,
}

/// From `at_s` on, each line's stiffness reduction is the larger of the case's and
/// `reductions` (a damage event weakens lines; it never repairs one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DamageStep {
    /// When the lines lose their stiffness [s], inside the record.
    #[schema(exclusive_minimum = 0.0)]
    pub at_s: f64,
    /// The reductions of lines 1–3 from then on (fractions).
    pub reductions: crate::Reductions,
}

impl DamageStep {
    /// The reductions from `at_s` on of a case that starts with `before`.
    #[must_use]
    pub fn after(&self, before: &crate::Reductions) -> crate::Reductions {
        let mut out = *before;
        for (o, s) in out.0.iter_mut().zip(&self.reductions.0) {
            if s.fraction() > o.fraction() {
                *o = *s;
            }
        }
        out
    }
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            duration_s: DEFAULT_DURATION_S,
            dt_s: DEFAULT_OUTPUT_DT_S,
            segments: DEFAULT_SEGMENTS,
            damage_step: None,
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
        if self.dt_s < MIN_OUTPUT_DT_S {
            return Err(out_of_range("dt_s", self.dt_s, "must be at least 0.001 s"));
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
        if let Some(step) = &self.damage_step {
            finite("damage_step.at_s", step.at_s)?;
            if !(step.at_s > 0.0 && step.at_s < self.duration_s) {
                return Err(out_of_range(
                    "damage_step.at_s",
                    step.at_s,
                    "must lie inside the record: in (0, duration_s)",
                ));
            }
        }
        let bytes = self.trace_bytes();
        if bytes > MAX_TRACE_BYTES {
            return Err(ProtoError::TooLarge {
                field: "duration_s",
                what: format!(
                    "{} samples (duration_s / dt_s + 1) make a {bytes}-byte trace, over the \
                     {MAX_TRACE_BYTES}-byte upload limit: shorten the record or coarsen dt_s",
                    self.sample_count()
                ),
            });
        }
        Ok(())
    }

    /// Number of output samples including t = 0: `round(duration / dt) + 1`.
    /// Saturates instead of wrapping for settings that [`Self::validate`] refuses.
    pub fn sample_count(&self) -> usize {
        // For validated settings duration/dt is finite, positive and at most
        // 10800 / 0.001, so the cast is exact; `as` saturates (and maps NaN to 0)
        // for anything else.
        ((self.duration_s / self.dt_s).round() as usize).saturating_add(1)
    }

    /// Size of the binary trace of one case [bytes] (header, 9 `f32` per sample,
    /// CRC trailer); saturating.
    pub fn trace_bytes(&self) -> usize {
        self.sample_count()
            .saturating_mul(4 * crate::trace::CHANNELS)
            .saturating_add(crate::trace::BINARY_HEADER_BYTES + crate::trace::BINARY_TRAILER_BYTES)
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
            // The subnormal step that made `sample_count` wrap to 0.
            SimSettings {
                dt_s: 5e-324,
                ..Default::default()
            },
            SimSettings {
                dt_s: 1e-6,
                duration_s: MAX_DURATION_S,
                ..Default::default()
            },
        ] {
            assert!(s.validate().is_err(), "{s:?} accepted");
        }
    }

    #[test]
    fn a_trace_over_the_upload_limit_is_refused_naming_the_duration() {
        // 3 h at 0.02 s: 540,001 samples × 36 bytes ≈ 19.4 MB > 16 MiB.
        let long = SimSettings {
            duration_s: MAX_DURATION_S,
            dt_s: 0.02,
            ..Default::default()
        };
        assert_eq!(long.sample_count(), 540_001);
        match long.validate() {
            Err(ProtoError::TooLarge { field, what }) => {
                assert_eq!(field, "duration_s");
                assert!(what.contains("540001 samples"), "{what}");
            }
            other => panic!("{other:?}"),
        }
        // 3 h at the paper's 0.05 s fits (216,001 samples, 7.8 MB).
        let paper = SimSettings {
            duration_s: MAX_DURATION_S,
            ..Default::default()
        };
        assert!(paper.validate().is_ok());
        assert!(paper.trace_bytes() < MAX_TRACE_BYTES);
    }

    #[test]
    fn sample_count_saturates_instead_of_wrapping() {
        let s = SimSettings {
            dt_s: 5e-324,
            ..Default::default()
        };
        assert_eq!(s.sample_count(), usize::MAX);
        assert_eq!(s.trace_bytes(), usize::MAX);
    }
}
