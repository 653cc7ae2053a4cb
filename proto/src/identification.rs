//! The physics identifier's vocabulary: how one is trained (features, the Gaussian
//! processes' fit, the regression scale; a training request carries it) and what it
//! says about a record (per line a reduction with its 90 % interval and the
//! probability of damage, a verdict, an out-of-distribution flag; the API's
//! predictions carry it). The identifier itself is `train::physics`
//! (docs/identification.md).

use serde::{Deserialize, Serialize};

use crate::ProtoError;

/// Nominal coverage of the intervals.
pub const NOMINAL_COVERAGE: f64 = 0.90;
/// Reduction from which a line counts as damaged [%].
pub const DAMAGE_LEVEL_PERCENT: f64 = 10.0;
/// The standard normal quantile of a central 90 % interval (of 0.95).
pub const Z90: f64 = 1.644_853_626_951_472_2;
/// The nominal coverages of a reliability diagram, each with the standard normal
/// quantile of `(1 + coverage)/2` (the half-width of a central interval in σ).
pub const RELIABILITY_LEVELS: [(f64, f64); 7] = [
    (0.50, 0.674_489_750_196_081_7),
    (0.60, 0.841_621_233_572_914_2),
    (0.70, 1.036_433_389_493_789_6),
    (0.80, 1.281_551_565_544_600_5),
    (NOMINAL_COVERAGE, Z90),
    (0.95, 1.959_963_984_540_054),
    (0.99, 2.575_829_303_548_900_4),
];

/// How an identifier is trained.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Features.
    pub features: FeatureConfig,
    /// The GPs' hyper-parameter fit.
    pub gp: FitConfig,
    /// The scale the GPs regress on.
    pub target: Target,
    /// Which held-out records calibrate the intervals.
    pub calibrate_on: CalibrationSet,
}

/// Which held-out records calibrate the intervals (split-conformal prediction covers
/// the nominal share of records exchangeable with the calibration set, and only
/// those).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CalibrationSet {
    /// Part of the Latin-hypercube damage states (whole states), the rest testing:
    /// states between the grid's levels, as the platform meets them. A grid-trained
    /// model interpolates there, and only such records show what that costs.
    #[default]
    Lhs,
    /// Grid damage states held out of the fit: on the grid's levels, where every
    /// other line's level was trained on, so the intervals come out too narrow for
    /// states between the levels.
    Grid,
}

/// The scale a line's GP regresses on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// The reduction r [%] itself.
    Reduction,
    /// The log of the remaining stiffness, `u = −ln(1 − r)`: what the line's
    /// responses scale with (EA(1 − r)), so equal steps of u change the record
    /// about equally, from an intact line to one that has lost 90 % of its
    /// stiffness, where r itself crowds its largest effects into its last steps.
    #[default]
    LogStiffness,
}

/// Largest reduction the log-stiffness scale maps [%] (keeps u finite).
const MAX_REDUCTION_PERCENT: f64 = 99.9;

impl Target {
    /// The regression scale of a reduction [%].
    pub fn forward(self, percent: f64) -> f64 {
        match self {
            Self::Reduction => percent,
            Self::LogStiffness => -(1.0 - percent.min(MAX_REDUCTION_PERCENT) / 100.0).ln(),
        }
    }

    /// The reduction [%] of a value on the regression scale.
    pub fn inverse(self, value: f64) -> f64 {
        match self {
            Self::Reduction => value,
            Self::LogStiffness => 100.0 * (1.0 - (-value).exp()),
        }
    }
}

/// How features are taken from a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureConfig {
    /// Seconds dropped at the start of a record (the start-up transient) [s].
    pub skip_s: f64,
    /// Samples per Welch segment.
    pub segment: usize,
    /// Frequency bands `[low, high)` [Hz].
    pub bands_hz: Vec<[f64; 2]>,
    /// Add per band the log variance of `dᵢ` and the coherence of the tension with
    /// the motion.
    pub extended: bool,
    /// How tension per unit motion is read per band.
    pub transfer: Transfer,
    /// Include the quasi-static signature (mean tension and offsets): the strongest
    /// with exact instruments, and exactly what a load cell's or a position
    /// reference's constant bias shifts.
    pub quasi_static: bool,
    /// Correct every record by its platform's [`Baseline`]: each line's tension less
    /// the load cell's constant offset estimated from the platform's commissioning
    /// records, in which the quasi-static signature would otherwise drown. Needs the
    /// catenary features, and a baseline with every record.
    pub commissioning: bool,
    /// Add to the quasi-static signature each line's mean tension deficit below its
    /// intact quasi-static catenary at the fairlead's momentary position (5 s
    /// averages): the stiffness loss at the same position, with the catenary's
    /// dependence on the offset taken out by physics rather than learned. Left out
    /// of a request, on (as every other field, the default's); an identifier file
    /// written before it existed is recognised by its feature names and reads as
    /// off.
    pub catenary: bool,
}

/// How a band's tension-per-motion is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Transfer {
    /// One input at a time: the gain `Σ|S_dT| / Σ S_dd` and phase `arg Σ S_dT`
    /// along the line, the gain `Σ|S_zT| / Σ S_zz` vertically (docs/identification.md's
    /// data point). Where the sea moves `dᵢ` and `zᵢ` together, each gain carries part
    /// of the other's response, in a share that depends on the sea.
    Siso,
    /// Both inputs at once: `T = H_d d + H_z z` per frequency, `H` from the band's
    /// summed 2 × 2 spectral matrix of (d, z) and the cross-spectra with T
    /// (least squares in the frequency domain, Bendat & Piersol 2010, *Random Data*,
    /// ch. 7): the line's own transfer functions, whatever the mix of motions.
    #[default]
    Mimo,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self {
            skip_s: 60.0,
            segment: 2048,
            bands_hz: vec![[0.004, 0.03], [0.07, 0.12], [0.12, 0.2]],
            extended: true,
            transfer: Transfer::Mimo,
            quasi_static: true,
            commissioning: false,
            catenary: true,
        }
    }
}

impl FeatureConfig {
    /// The features' names, in order.
    pub fn names(&self, lines: usize) -> Vec<String> {
        let mut names = Vec::new();
        for i in 1..=lines {
            if self.quasi_static {
                let tension = if self.commissioning {
                    "mean tension less the commissioning offset"
                } else {
                    "mean tension"
                };
                names.extend([
                    format!("line {i} {tension} [kN]"),
                    format!("line {i} mean along-line offset [m]"),
                    format!("line {i} mean vertical offset [m]"),
                ]);
                if self.catenary {
                    names.extend([
                        format!("line {i} tension deficit below the intact catenary [kN]"),
                        format!("line {i} catenary stiffness loss ln(EA/EA') [-]"),
                    ]);
                }
            }
            for [lo, hi] in &self.bands_hz {
                let band = format!("{lo}–{hi} Hz");
                match self.transfer {
                    Transfer::Siso => names.extend([
                        format!("line {i} tension/offset gain {band} [kN/m]"),
                        format!("line {i} tension/offset phase {band} [rad]"),
                        format!("line {i} tension/vertical gain {band} [kN/m]"),
                    ]),
                    Transfer::Mimo => names.extend([
                        format!("line {i} |H_d| {band} [kN/m]"),
                        format!("line {i} arg H_d {band} [rad]"),
                        format!("line {i} |H_z| {band} [kN/m]"),
                        format!("line {i} arg H_z {band} [rad]"),
                    ]),
                }
                if self.extended {
                    names.extend([
                        format!("line {i} log10 offset variance {band} [log m²]"),
                        format!("line {i} motion–tension coherence {band} [-]"),
                    ]);
                }
            }
        }
        names.push("heave standard deviation [m]".into());
        names
    }
}

/// How hyper-parameters are fitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FitConfig {
    /// Adam iterations.
    pub iterations: usize,
    /// Adam's step on the log hyper-parameters, decayed to a tenth by a cosine.
    pub learning_rate: f64,
    /// Most points the likelihood is climbed on (evenly spaced through the training
    /// set; the final model conditions on all of them): the climb costs O(n³) per
    /// iteration.
    pub max_fit_points: usize,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            iterations: 200,
            learning_rate: 0.1,
            max_fit_points: 600,
        }
    }
}

/// One line's identification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct LineIdentification {
    /// Predicted stiffness reduction [%].
    pub percent: f64,
    /// Lower end of the 90 % interval [%].
    pub lower: f64,
    /// Upper end of the 90 % interval [%].
    pub upper: f64,
    /// Probability that the reduction is at least the damage level.
    pub p_damaged: f64,
}

/// Whether the platform's lines are intact, and if not which.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum Verdict {
    /// No line is damaged; `probability`: that every line is below the damage level.
    Intact {
        /// Probability.
        probability: f64,
    },
    /// These lines (1-based) are damaged; `probability`: of exactly this set.
    Damaged {
        /// Lines.
        lines: Vec<usize>,
        /// Probability.
        probability: f64,
    },
}

/// In words for a table or a log: `intact (p 0.93)`, `damaged: lines 1, 3 (p 0.48)`.
impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Intact { probability } => write!(f, "intact (p {probability:.2})"),
            Self::Damaged { lines, probability } => {
                let names: Vec<String> = lines.iter().map(usize::to_string).collect();
                let noun = if lines.len() == 1 { "line" } else { "lines" };
                write!(
                    f,
                    "damaged: {noun} {} (p {probability:.2})",
                    names.join(", ")
                )
            }
        }
    }
}

/// A platform's baseline: its load cells' constant offsets, estimated from its
/// commissioning records (intact lines, read by the instruments it keeps) as each
/// line's mean tension deficit below its intact catenary there. An identifier
/// referenced to commissioning takes them off every later record's tensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Baseline {
    /// Commissioning records the offsets are averaged over.
    pub records: usize,
    /// Per line, the load cell's estimated constant offset [kN].
    pub tension_offset_kn: Vec<f64>,
}

/// A record's identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Identification {
    /// Per line.
    pub lines: Vec<LineIdentification>,
    /// The verdict at [`DAMAGE_LEVEL_PERCENT`].
    pub verdict: Verdict,
    /// Squared Mahalanobis distance of the record's features from the training set,
    /// over the out-of-distribution threshold (> 1: flagged).
    pub ood_score: f64,
    /// The record lies outside what the identifier was trained on.
    pub out_of_distribution: bool,
}

/// One window's identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WindowIdentification {
    /// Start of the window in the record [s].
    pub start_s: f64,
    /// End of the window [s].
    pub end_s: f64,
    /// What the identifier said about it.
    pub identification: Identification,
}

/// A long record identified window by window (`train monitor`, `POST
/// /v1/models/{id}/monitor`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Monitoring {
    /// Window length [s].
    pub window_s: f64,
    /// Step between window starts [s].
    pub step_s: f64,
    /// Per line, the start of the window from which it is judged damaged for good
    /// (windows out of distribution aside); `null` when the last window judges it
    /// intact [s].
    pub onset_s: [Option<f64>; crate::LINE_COUNT],
    /// Every window, in order.
    pub windows: Vec<WindowIdentification>,
}

/// One long record a training run followed window by window: which case, its damage
/// event, and what the identifier said.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MonitoredRecord {
    /// The monitoring set's name.
    pub name: String,
    /// Its campaign.
    pub campaign_id: i64,
    /// The case.
    pub case_id: i64,
    /// The lines' reductions at the start of the record (fractions).
    pub reductions: crate::Reductions,
    /// The damage event part-way through, if the campaign has one.
    pub damage_step: Option<crate::settings::DamageStep>,
    /// Every window, and each line's onset.
    pub monitoring: Monitoring,
}

/// Most Adam iterations of a GP fit a request may ask for.
pub const MAX_GP_ITERATIONS: usize = 10_000;
/// Most points a GP's likelihood may be climbed on (each iteration is O(n³)).
pub const MAX_FIT_POINTS: usize = 3_000;
/// Longest start of a record the features may skip [s]: the longest record.
pub const MAX_SKIP_S: f64 = crate::settings::MAX_DURATION_S;
/// Highest edge of a feature band [Hz]: a floating platform's motions and its lines'
/// tensions hold nothing above a few hertz (the Nyquist frequency of the default
/// 0.05 s record is 10 Hz).
pub const MAX_BAND_HZ: f64 = 10.0;
/// Largest step of the Gaussian processes' hyper-parameter ascent (Adam on log
/// parameters: a step of 1 is a factor e per iteration).
pub const MAX_GP_LEARNING_RATE: f64 = 1.0;
/// Fewest samples per Welch segment.
pub const MIN_SEGMENT: usize = 16;
/// Most samples per Welch segment.
pub const MAX_SEGMENT: usize = 1 << 20;
/// Most frequency bands.
pub const MAX_BANDS: usize = 32;

impl PhysicsConfig {
    /// Checks the values a request may get wrong (whether the records are long enough
    /// for the segments is known only once they are read).
    ///
    /// # Errors
    /// The first field at fault, named by its path in the request.
    pub fn validate(&self) -> Result<(), ProtoError> {
        let invalid = |field: &str, reason: String| ProtoError::Invalid {
            field: format!("physics.{field}"),
            reason,
        };
        let f = &self.features;
        if !(f.skip_s.is_finite() && (0.0..=MAX_SKIP_S).contains(&f.skip_s)) {
            return Err(invalid(
                "features.skip_s",
                format!("must be in [0, {MAX_SKIP_S}] s (the longest record)"),
            ));
        }
        if !(MIN_SEGMENT..=MAX_SEGMENT).contains(&f.segment) {
            return Err(invalid(
                "features.segment",
                format!("must be in [{MIN_SEGMENT}, {MAX_SEGMENT}] samples"),
            ));
        }
        if f.bands_hz.is_empty() || f.bands_hz.len() > MAX_BANDS {
            return Err(invalid(
                "features.bands_hz",
                format!("needs 1 to {MAX_BANDS} bands"),
            ));
        }
        for (k, [lo, hi]) in f.bands_hz.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && *lo >= 0.0 && lo < hi && *hi <= MAX_BAND_HZ) {
                return Err(invalid(
                    &format!("features.bands_hz[{k}]"),
                    format!("must be [low, high) with 0 ≤ low < high ≤ {MAX_BAND_HZ} [Hz]"),
                ));
            }
        }
        if f.commissioning && !(f.quasi_static && f.catenary) {
            return Err(invalid(
                "features.commissioning",
                "corrects by the catenary deficit: needs features.quasi_static and features.catenary"
                    .into(),
            ));
        }
        let g = &self.gp;
        if !(1..=MAX_GP_ITERATIONS).contains(&g.iterations) {
            return Err(invalid(
                "gp.iterations",
                format!("must be in [1, {MAX_GP_ITERATIONS}]"),
            ));
        }
        if !(g.learning_rate.is_finite()
            && g.learning_rate > 0.0
            && g.learning_rate <= MAX_GP_LEARNING_RATE)
        {
            return Err(invalid(
                "gp.learning_rate",
                format!("must be in (0, {MAX_GP_LEARNING_RATE}]"),
            ));
        }
        if !(2..=MAX_FIT_POINTS).contains(&g.max_fit_points) {
            return Err(invalid(
                "gp.max_fit_points",
                format!("must be in [2, {MAX_FIT_POINTS}]"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_stiffness_scale_inverts_and_the_defaults_are_valid() {
        for r in [0.0, 10.0, 50.0, 90.0] {
            let t = Target::LogStiffness;
            assert!((t.inverse(t.forward(r)) - r).abs() < 1e-9);
        }
        // u = −ln(1 − r): half the stiffness lost is ln 2.
        assert!((Target::LogStiffness.forward(50.0) - std::f64::consts::LN_2).abs() < 1e-12);
        PhysicsConfig::default().validate().unwrap();
    }

    #[test]
    fn a_verdict_reads_in_words() {
        let intact = Verdict::Intact { probability: 0.934 };
        assert_eq!(intact.to_string(), "intact (p 0.93)");
        let one = Verdict::Damaged {
            lines: vec![2],
            probability: 0.5,
        };
        assert_eq!(one.to_string(), "damaged: line 2 (p 0.50)");
        let two = Verdict::Damaged {
            lines: vec![1, 3],
            probability: 0.479,
        };
        assert_eq!(two.to_string(), "damaged: lines 1, 3 (p 0.48)");
    }

    #[test]
    fn a_bad_field_is_named_with_its_path() {
        let mut c = PhysicsConfig::default();
        c.features.bands_hz[1] = [0.2, 0.1];
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with("physics.features.bands_hz[1]"), "{e}");
        let mut c = PhysicsConfig::default();
        c.gp.iterations = 0;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .starts_with("physics.gp.iterations")
        );
        let json = r#"{"features": {"segment": 4}}"#;
        let c: PhysicsConfig = serde_json::from_str(json).unwrap();
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .starts_with("physics.features.segment")
        );
    }

    #[test]
    fn a_partial_request_takes_the_defaults_of_the_fields_it_leaves_out() {
        // Commissioning needs the catenary features: a request that asks only for
        // commissioning gets them from the defaults and is valid.
        let c: PhysicsConfig =
            serde_json::from_str(r#"{"features": {"commissioning": true}}"#).unwrap();
        assert!(c.features.catenary && c.features.quasi_static);
        c.validate().unwrap();
        let off: PhysicsConfig =
            serde_json::from_str(r#"{"features": {"commissioning": true, "catenary": false}}"#)
                .unwrap();
        assert!(
            off.validate()
                .unwrap_err()
                .to_string()
                .starts_with("physics.features.commissioning")
        );
    }
}
