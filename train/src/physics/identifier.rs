//! The physics-guided identifier: per-record features ([`super::features`]), one
//! Gaussian process per line ([`super::gp`]), split-conformal calibration of its
//! intervals, a detection verdict and an out-of-distribution signal.
//!
//! - **Intervals.** A GP's own `μ ± 1.645σ` is right only when its kernel and noise
//!   model are; the instruments' bias and the envelope's corners make that doubtful.
//!   So each line's σ is rescaled by the factor `q` that makes `μ ± qσ` cover the
//!   nominal share of a calibration set of whole damage states the GP never saw
//!   (split-conformal prediction with a normalised score `|y − μ|/σ`; Lei et al. 2018,
//!   doi:10.1080/01621459.2017.1307116, §5.2): coverage holds in expectation over
//!   records exchangeable with the calibration set, whatever the model got wrong.
//! - **Verdict.** A line is damaged when its reduction is at least the detection level
//!   (10 %); its probability is `P(r ≥ level)` under `N(μ, (qσ/z₉₀)²)`, and the
//!   verdict names the lines whose probability is at least one half.
//! - **Out of distribution.** The squared Mahalanobis distance of the standardised
//!   features from the training set (covariance shrunk towards the identity so that a
//!   rank-deficient one stays invertible), against the 99th percentile of the same
//!   distance over the calibration set: beyond it the record is flagged. The GP's
//!   intervals widen there too, since far from the data its variance returns to the
//!   prior's.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use proto::identification::{
    DAMAGE_LEVEL_PERCENT, Identification, LineIdentification, NOMINAL_COVERAGE, PhysicsConfig,
    RELIABILITY_LEVELS, Target, Verdict, Z90,
};

use super::features::{
    Baseline, FeatureConfig, FeatureError, LineGeometry, RecordFeatures, catenary_deficit_index,
    stiffness_loss_index,
};
use super::gp::{Gp, GpError, Hyper};
use crate::model::OUTPUTS;

/// Format tag of an identifier file.
pub const FORMAT: &str = "moorfarm physics identifier 1";
/// Shrinkage of the feature covariance towards the identity (standardised features).
const COVARIANCE_SHRINKAGE: f64 = 0.05;
/// Share of calibration records below the out-of-distribution threshold.
const OOD_QUANTILE: f64 = 0.99;

/// Per line the `[lower, upper]` ends of one central interval [%].
pub type LineIntervals = [[f64; 2]; OUTPUTS];

/// One line's fitted GP as stored: hyper-parameters and standardised targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineModel {
    /// Kernel hyper-parameters.
    pub hyper: Hyper,
    /// Standardised training targets.
    pub y: Vec<f64>,
    /// Target mean [%].
    pub mean: f64,
    /// Target standard deviation [%].
    pub std: f64,
    /// Conformal factor: the interval is `μ ± interval_scale·σ`.
    pub interval_scale: f64,
    /// The feature whose physics estimate is the GP's prior mean (the line's
    /// catenary stiffness loss): the GP models what the catenary leaves over, and far
    /// from its data falls back on the physics rather than on the training mean.
    /// Files written before it have none (prior mean zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior_feature: Option<usize>,
}

/// The prior mean on the regression scale from raw features `raw`: the reduction
/// that the catenary stiffness loss `raw[index]` stands for (0 without one).
fn prior_mean(config: &PhysicsConfig, index: Option<usize>, raw: &[f64]) -> f64 {
    index.map_or(0.0, |k| {
        let percent = 100.0 * (1.0 - (-raw[k]).exp());
        config.target.forward(percent.min(MAX_PRIOR_PERCENT))
    })
}

/// The largest reduction a prior mean stands for [%]: the design's range ends at 90,
/// and the log-stiffness scale is infinite at 100.
const MAX_PRIOR_PERCENT: f64 = 99.0;

/// A trained identifier on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifierFile {
    /// [`FORMAT`].
    pub format: String,
    /// How it was trained.
    pub config: PhysicsConfig,
    /// The lines' geometry.
    pub lines: Vec<LineGeometry>,
    /// Sampling step of the records it was trained on [s].
    pub dt_s: f64,
    /// Samples per channel of the records it was trained on (0: not recorded).
    #[serde(default)]
    pub record_samples: usize,
    /// The features' names.
    pub feature_names: Vec<String>,
    /// Feature means and standard deviations of the training set.
    pub feature_mean: Vec<f64>,
    /// See `feature_mean`.
    pub feature_std: Vec<f64>,
    /// Standardised training features, `[record][feature]`.
    pub x: Vec<Vec<f64>>,
    /// One GP per line.
    pub line_models: Vec<LineModel>,
    /// Inverse shrunk covariance of the standardised features, row-major.
    pub precision: Vec<f64>,
    /// Squared Mahalanobis distance above which a record is out of distribution.
    pub ood_threshold: f64,
    /// The probability of damage from which the verdict calls a line damaged:
    /// calibrated so that at least [`VERDICT_RECALL`] of the calibration set's
    /// damaged lines are called so, and never above ½ (files written before it:
    /// ½, the median's rule).
    #[serde(default = "median_rule")]
    pub decision_probability: f64,
}

/// The verdict's rule for files written before it was calibrated: a line is
/// damaged when its reduction is more likely above the damage level than below.
const MEDIAN_RULE: f64 = 0.5;

fn median_rule() -> f64 {
    MEDIAN_RULE
}

/// The share of damaged lines (at least [`DAMAGE_LEVEL_PERCENT`]) the verdict is
/// calibrated to call damaged: the detection target. Missing a failing line costs
/// more than an inspection, so the verdict trades a little of its specificity for it.
pub const VERDICT_RECALL: f64 = 0.99;

/// The largest probability `p` such that, by the conformal argument, a new damaged
/// line exchangeable with `damaged` (their probabilities of damage) has
/// `P(p_damaged ≥ p) ≥ recall`: the ⌊(1 − recall)(n + 1)⌋-th smallest of them; ½ where
/// that rank is 0 (too few damaged lines to say) or above ½.
fn decision_probability(mut damaged: Vec<f64>, recall: f64) -> f64 {
    damaged.sort_by(f64::total_cmp);
    let rank = ((1.0 - recall) * (damaged.len() + 1) as f64).floor() as usize;
    if rank == 0 {
        return MEDIAN_RULE;
    }
    damaged[rank - 1].min(MEDIAN_RULE)
}

/// Why an identifier cannot be trained or used.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// A record gives no features.
    #[error("record {index}: {source}")]
    Features {
        /// Which record.
        index: usize,
        /// Why.
        source: FeatureError,
    },
    /// A GP cannot be fitted.
    #[error("line {line}: {source}")]
    Gp {
        /// Which line (1-based).
        line: usize,
        /// Why.
        source: GpError,
    },
    /// Inconsistent inputs.
    #[error("{0}")]
    Invalid(String),
}

/// Records to train or calibrate on: channels in the trace layout, reductions [%],
/// and for an identifier referenced to commissioning each record's platform's
/// [`Baseline`].
#[derive(Debug, Clone, Copy)]
pub struct Records<'a> {
    /// Each record's channels.
    pub channels: &'a [Vec<&'a [f32]>],
    /// Each record's platform's baseline, where the identifier needs them.
    pub baselines: Option<&'a [Baseline]>,
    /// Each record's reductions of lines 1–3 [%].
    pub labels: &'a [[f32; OUTPUTS]],
}

/// A record's features as `config` takes them: corrected by `baseline` when
/// `config.commissioning` is set (an error without one, or with one of other lines).
fn record_features(
    config: &FeatureConfig,
    channels: &[&[f32]],
    baseline: Option<&Baseline>,
    dt_s: f64,
    lines: &[LineGeometry],
) -> Result<Vec<f64>, FeatureError> {
    if !config.commissioning {
        return config.features(channels, dt_s, lines);
    }
    let baseline = baseline.ok_or(FeatureError::NoCommissioning)?;
    if baseline.tension_offset_kn.len() != lines.len() || baseline.records == 0 {
        return Err(FeatureError::Baseline {
            lines: baseline.tension_offset_kn.len(),
            records: baseline.records,
            needed: lines.len(),
        });
    }
    config.features_against(channels, dt_s, lines, Some(baseline))
}

/// A platform's baseline from its commissioning records (`records`, each in the
/// trace layout at `dt_s`; intact lines, the instruments it keeps): per line the mean
/// deficit of the measured tension below the intact catenary at the measured
/// fairlead positions. For an intact line that deficit is the load cell's offset, the
/// tension the position reference's offset stands for, and a share of the sea's
/// (the mean of the dynamic tension, about 2 kN in the field envelope's seas, which
/// averaging several commissioning seas steadies).
///
/// # Errors
/// No records, a record without features, features without the catenary.
pub fn baseline(
    config: &FeatureConfig,
    records: &[Vec<&[f32]>],
    dt_s: f64,
    lines: &[LineGeometry],
) -> Result<Baseline, FeatureError> {
    let indices: Option<Vec<usize>> = (0..lines.len())
        .map(|i| catenary_deficit_index(config, i))
        .collect();
    let (Some(indices), false) = (indices, records.is_empty()) else {
        return Err(FeatureError::NoCommissioning);
    };
    let deficits = records
        .par_iter()
        .map(|r| {
            let f = config.features(r, dt_s, lines)?;
            Ok(indices.iter().map(|&k| f[k]).collect::<Vec<f64>>())
        })
        .collect::<Result<Vec<_>, FeatureError>>()?;
    let n = deficits.len() as f64;
    Ok(Baseline {
        records: deficits.len(),
        tension_offset_kn: (0..lines.len())
            .map(|i| deficits.iter().map(|d| d[i]).sum::<f64>() / n)
            .collect(),
    })
}

/// A trained identifier, ready to predict.
pub struct Identifier {
    file: IdentifierFile,
    gps: Vec<Gp>,
}

fn standard_normal_cdf(x: f64) -> f64 {
    0.5 * (1.0 + erf(x / std::f64::consts::SQRT_2))
}

/// Error function (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7).
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x >= 0.0 { y } else { -y }
}

/// The `q`-quantile of the conformal scores as split-conformal prediction takes it:
/// the ⌈(n + 1) q⌉-th smallest (the largest when that exceeds n).
fn conformal_quantile(mut scores: Vec<f64>, q: f64) -> f64 {
    scores.sort_by(f64::total_cmp);
    let n = scores.len();
    let rank = (((n + 1) as f64) * q).ceil() as usize;
    scores[rank.clamp(1, n) - 1]
}

/// Inverse of a symmetric positive-definite `p × p` matrix, row-major.
fn spd_inverse(a: &[f64], p: usize) -> Option<Vec<f64>> {
    use faer::linalg::solvers::DenseSolveCore;
    let m = faer::Mat::from_fn(p, p, |i, j| a[i * p + j]);
    let inv = m.llt(faer::Side::Lower).ok()?.inverse();
    Some((0..p * p).map(|k| inv[(k / p, k % p)]).collect())
}

/// Reads a file written before the catenary features existed as it was written:
/// such a file's configuration has no `catenary` field and so reads as on, but its
/// stored feature names are those of the configuration with it off.
fn legacy_catenary(features: &mut FeatureConfig, stored_names: &[String], lines: usize) {
    if features.catenary && features.names(lines) != stored_names {
        let legacy = FeatureConfig {
            catenary: false,
            ..features.clone()
        };
        if legacy.names(lines) == stored_names {
            *features = legacy;
        }
    }
}

fn mahalanobis2(precision: &[f64], x: &[f64]) -> f64 {
    let p = x.len();
    (0..p)
        .map(|i| x[i] * (0..p).map(|j| precision[i * p + j] * x[j]).sum::<f64>())
        .sum()
}

impl Identifier {
    /// The features of every record of `records`, corrected by its platform's
    /// baseline where `config.commissioning` says so.
    fn features_of(
        config: &FeatureConfig,
        records: &Records<'_>,
        dt_s: f64,
        lines: &[LineGeometry],
    ) -> Result<Vec<Vec<f64>>, PhysicsError> {
        if config.commissioning
            && records
                .baselines
                .is_none_or(|c| c.len() != records.channels.len())
        {
            return Err(PhysicsError::Invalid(format!(
                "an identifier referenced to commissioning needs a platform baseline \
                 with each of the {} records",
                records.channels.len()
            )));
        }
        records
            .channels
            .par_iter()
            .enumerate()
            .map(|(index, ch)| {
                let baseline = records.baselines.map(|b| &b[index]);
                record_features(config, ch, baseline, dt_s, lines)
                    .map_err(|source| PhysicsError::Features { index, source })
            })
            .collect()
    }

    /// Trains on `train` records with reductions `train_labels` [%], calibrates the
    /// intervals and the out-of-distribution threshold on `calibration` (records of
    /// damage states not in `train`).
    ///
    /// # Errors
    /// Records without features, a GP that cannot be fitted, empty sets.
    pub fn fit(
        config: &PhysicsConfig,
        lines: &[LineGeometry],
        dt_s: f64,
        train: &Records<'_>,
        calibration: &Records<'_>,
    ) -> Result<Self, PhysicsError> {
        let mut identifier = Self::train(config, lines, dt_s, train)?;
        identifier.calibrate(calibration)?;
        Ok(identifier)
    }

    /// Trains the GPs on `train` records: an identifier whose intervals are the GPs'
    /// own `μ ± z₉₀σ` until [`Self::calibrate`] rescales them (and sets the
    /// out-of-distribution threshold). An identifier referenced to commissioning
    /// needs training to estimate the calibration platforms' baselines with.
    ///
    /// # Errors
    /// Records without features, a GP that cannot be fitted, fewer than 2 records.
    pub fn train(
        config: &PhysicsConfig,
        lines: &[LineGeometry],
        dt_s: f64,
        train: &Records<'_>,
    ) -> Result<Self, PhysicsError> {
        if lines.len() != OUTPUTS {
            return Err(PhysicsError::Invalid(format!(
                "the identifier needs {OUTPUTS} lines, the model has {}",
                lines.len()
            )));
        }
        if train.channels.len() < 2 {
            return Err(PhysicsError::Invalid(format!(
                "{} training records: need at least 2",
                train.channels.len()
            )));
        }
        if train.labels.len() != train.channels.len() {
            return Err(PhysicsError::Invalid("a label per record is needed".into()));
        }
        let raw = Self::features_of(&config.features, train, dt_s, lines)?;
        let p = raw[0].len();
        let n = raw.len();
        let mut mean = vec![0.0; p];
        let mut std = vec![0.0; p];
        for r in &raw {
            for j in 0..p {
                mean[j] += r[j] / n as f64;
            }
        }
        for r in &raw {
            for j in 0..p {
                std[j] += (r[j] - mean[j]).powi(2) / n as f64;
            }
        }
        let std: Vec<f64> = std
            .iter()
            .map(|v| if v.sqrt() > 0.0 { v.sqrt() } else { 1.0 })
            .collect();
        let x: Vec<Vec<f64>> = raw
            .iter()
            .map(|r| (0..p).map(|j| (r[j] - mean[j]) / std[j]).collect())
            .collect();
        let fitted: Vec<Result<(LineModel, Gp), PhysicsError>> = (0..OUTPUTS)
            .into_par_iter()
            .map(|l| {
                let prior = stiffness_loss_index(&config.features, l);
                let targets: Vec<f64> = train
                    .labels
                    .iter()
                    .zip(&raw)
                    .map(|(y, r)| {
                        config.target.forward(f64::from(y[l])) - prior_mean(config, prior, r)
                    })
                    .collect();
                let tm = targets.iter().sum::<f64>() / n as f64;
                let ts = (targets.iter().map(|t| (t - tm).powi(2)).sum::<f64>() / n as f64)
                    .sqrt()
                    .max(f64::MIN_POSITIVE);
                let y: Vec<f64> = targets.iter().map(|t| (t - tm) / ts).collect();
                let (gp, _) = Gp::fit(&x, &y, &config.gp).map_err(|source| PhysicsError::Gp {
                    line: l + 1,
                    source,
                })?;
                Ok((
                    LineModel {
                        hyper: gp.hyper().clone(),
                        y,
                        mean: tm,
                        std: ts,
                        interval_scale: Z90,
                        prior_feature: prior,
                    },
                    gp,
                ))
            })
            .collect();
        let (line_models, gps): (Vec<LineModel>, Vec<Gp>) = fitted
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
        // Feature covariance, shrunk, and its inverse.
        let mut cov = vec![0.0; p * p];
        for r in &x {
            for i in 0..p {
                for j in 0..p {
                    cov[i * p + j] += r[i] * r[j] / n as f64;
                }
            }
        }
        for i in 0..p {
            for j in 0..p {
                let identity = if i == j { 1.0 } else { 0.0 };
                cov[i * p + j] =
                    (1.0 - COVARIANCE_SHRINKAGE) * cov[i * p + j] + COVARIANCE_SHRINKAGE * identity;
            }
        }
        let precision = spd_inverse(&cov, p)
            .ok_or_else(|| PhysicsError::Invalid("the feature covariance is singular".into()))?;
        Ok(Self {
            file: IdentifierFile {
                format: FORMAT.into(),
                config: config.clone(),
                lines: lines.to_vec(),
                dt_s,
                record_samples: train.channels[0].iter().map(|c| c.len()).min().unwrap_or(0),
                feature_names: config.features.names(lines.len()),
                feature_mean: mean,
                feature_std: std,
                x,
                line_models,
                precision,
                ood_threshold: f64::INFINITY,
                decision_probability: MEDIAN_RULE,
            },
            gps,
        })
    }

    /// Calibrates the intervals (a conformal scale per line) and the
    /// out-of-distribution threshold on `calibration`: records of damage states
    /// training never saw, with their platforms' baselines where the identifier is
    /// referenced to commissioning.
    ///
    /// # Errors
    /// No records, labels or baselines missing, records without features.
    pub fn calibrate(&mut self, calibration: &Records<'_>) -> Result<(), PhysicsError> {
        let config = self.file.config.clone();
        if calibration.channels.is_empty() || calibration.labels.len() != calibration.channels.len()
        {
            return Err(PhysicsError::Invalid(format!(
                "{} calibration records with {} labels: need at least 1, a label each",
                calibration.channels.len(),
                calibration.labels.len()
            )));
        }
        let identifier = &mut *self;
        let lines = identifier.file.lines.clone();
        let dt_s = identifier.file.dt_s;
        let mut line_models = std::mem::take(&mut identifier.file.line_models);
        let cal = Self::features_of(&config.features, calibration, dt_s, &lines)?;
        let standardised: Vec<Vec<f64>> = cal.iter().map(|f| identifier.standardise(f)).collect();
        for (l, model) in line_models.iter_mut().enumerate() {
            let scores: Vec<f64> = standardised
                .iter()
                .zip(&cal)
                .zip(calibration.labels)
                .map(|((z, r), y)| {
                    let (m, s) = identifier.gps[l].predict(z);
                    let mu =
                        prior_mean(&config, model.prior_feature, r) + model.mean + model.std * m;
                    let sigma = (model.std * s).max(f64::MIN_POSITIVE);
                    (config.target.forward(f64::from(y[l])) - mu).abs() / sigma
                })
                .collect();
            model.interval_scale = conformal_quantile(scores, NOMINAL_COVERAGE);
        }
        let distances: Vec<f64> = standardised
            .iter()
            .map(|z| mahalanobis2(&identifier.file.precision, z))
            .collect();
        identifier.file.ood_threshold = conformal_quantile(distances, OOD_QUANTILE);
        identifier.file.line_models = line_models;
        // The verdict's threshold, from the calibrated predictive distributions of
        // the calibration set's damaged lines.
        let mut damaged = Vec::new();
        for (raw, y) in cal.iter().zip(calibration.labels) {
            let (identification, _) = identifier.identify_features(raw, &[]);
            for (line, truth) in identification.lines.iter().zip(y) {
                if f64::from(*truth) >= DAMAGE_LEVEL_PERCENT {
                    damaged.push(line.p_damaged);
                }
            }
        }
        identifier.file.decision_probability = decision_probability(damaged, VERDICT_RECALL);
        Ok(())
    }

    /// An identifier from its file (the GPs re-conditioned on the stored points).
    ///
    /// # Errors
    /// A file of another format, or inconsistent contents.
    pub fn from_file(mut file: IdentifierFile) -> Result<Self, PhysicsError> {
        if file.format != FORMAT {
            return Err(PhysicsError::Invalid(format!(
                "not a {FORMAT} file (format {:?})",
                file.format
            )));
        }
        if file.line_models.len() != OUTPUTS || file.lines.len() != OUTPUTS {
            return Err(PhysicsError::Invalid(format!(
                "{} line models for {} lines: need {OUTPUTS}",
                file.line_models.len(),
                file.lines.len()
            )));
        }
        legacy_catenary(
            &mut file.config.features,
            &file.feature_names,
            file.lines.len(),
        );
        if file.config.features.names(file.lines.len()) != file.feature_names {
            return Err(PhysicsError::Invalid(
                "the stored feature names are not the configuration's".into(),
            ));
        }
        let gps = file
            .line_models
            .iter()
            .enumerate()
            .map(|(l, m)| {
                Gp::condition(m.hyper.clone(), file.x.clone(), &m.y).map_err(|source| {
                    PhysicsError::Gp {
                        line: l + 1,
                        source,
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { file, gps })
    }

    /// The identifier as stored.
    pub fn file(&self) -> &IdentifierFile {
        &self.file
    }

    fn standardise(&self, raw: &[f64]) -> Vec<f64> {
        raw.iter()
            .zip(self.file.feature_mean.iter().zip(&self.file.feature_std))
            .map(|(v, (m, s))| (v - m) / s)
            .collect()
    }

    /// Whether it needs the platform's commissioning record beside each record.
    pub fn needs_commissioning(&self) -> bool {
        self.file.config.features.commissioning
    }

    /// A platform's baseline from its commissioning records, as this identifier
    /// reads records ([`baseline`]).
    ///
    /// # Errors
    /// As [`baseline`].
    pub fn baseline(&self, records: &[Vec<&[f32]>], dt_s: f64) -> Result<Baseline, FeatureError> {
        baseline(&self.file.config.features, records, dt_s, &self.file.lines)
    }

    /// Identifies one record (`channels` in the trace layout); `baseline` is the
    /// platform's ([`Self::baseline`]), which an identifier referenced to
    /// commissioning needs (and any other ignores).
    ///
    /// # Errors
    /// A record without features (too short, too few channels), or no baseline
    /// where one is needed.
    pub fn identify(
        &self,
        channels: &[&[f32]],
        baseline: Option<&Baseline>,
        dt_s: f64,
    ) -> Result<Identification, FeatureError> {
        Ok(self.identify_at(channels, baseline, dt_s, &[])?.0)
    }

    /// Identifies one record, and gives besides its central intervals at each of
    /// `levels` (nominal coverage, standard normal quantile `z` of `(1 + coverage)/2`)
    /// as `[lower, upper]` [%] per line: the calibrated predictive distribution
    /// `N(μ, (qσ/z₉₀)²)` on the regression scale, of which the 90 % interval is the
    /// conformal one. What a reliability diagram checks.
    ///
    /// # Errors
    /// A record without features (too short, too few channels).
    pub fn identify_at(
        &self,
        channels: &[&[f32]],
        baseline: Option<&Baseline>,
        dt_s: f64,
        levels: &[(f64, f64)],
    ) -> Result<(Identification, Vec<LineIntervals>), FeatureError> {
        let raw = record_features(
            &self.file.config.features,
            channels,
            baseline,
            dt_s,
            &self.file.lines,
        )?;
        Ok(self.identify_features(&raw, levels))
    }

    /// [`Self::identify_at`] from a record's raw features.
    fn identify_features(
        &self,
        raw: &[f64],
        levels: &[(f64, f64)],
    ) -> (Identification, Vec<LineIntervals>) {
        let z = self.standardise(raw);
        let target = self.file.config.target;
        // Per line (μ, σ) on the regression scale, σ such that μ ± z₉₀σ is the
        // calibrated 90 % interval.
        let predictive: Vec<(f64, f64)> = self
            .gps
            .iter()
            .zip(&self.file.line_models)
            .map(|(gp, model)| {
                let (m, s) = gp.predict(&z);
                let mu = prior_mean(&self.file.config, model.prior_feature, raw)
                    + model.mean
                    + model.std * m;
                let half = model.interval_scale * model.std * s;
                (mu, (half / Z90).max(f64::MIN_POSITIVE))
            })
            .collect();
        // The scale is monotone: an interval's ends map to the reduction's. A
        // reduction is never negative: clamping the ends at 0 moves no truth out of
        // an interval.
        let interval = |mu: f64, half: f64| {
            [
                target.inverse(mu - half).max(0.0),
                target.inverse(mu + half).max(0.0),
            ]
        };
        let at_levels = levels
            .iter()
            .map(|&(_, zq)| {
                std::array::from_fn(|l| {
                    predictive
                        .get(l)
                        .map_or([f64::NAN; 2], |&(mu, sigma)| interval(mu, zq * sigma))
                })
            })
            .collect();
        let level = target.forward(DAMAGE_LEVEL_PERCENT);
        let lines: Vec<LineIdentification> = predictive
            .iter()
            .map(|&(mu, sigma)| {
                let [lower, upper] = interval(mu, Z90 * sigma);
                LineIdentification {
                    percent: target.inverse(mu).max(0.0),
                    lower,
                    upper,
                    p_damaged: 1.0 - standard_normal_cdf((level - mu) / sigma),
                }
            })
            .collect();
        let damaged: Vec<usize> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| l.p_damaged >= self.file.decision_probability)
            .map(|(i, _)| i + 1)
            .collect();
        let probability: f64 = lines
            .iter()
            .enumerate()
            .map(|(i, l)| {
                if damaged.contains(&(i + 1)) {
                    l.p_damaged
                } else {
                    1.0 - l.p_damaged
                }
            })
            .product();
        let verdict = if damaged.is_empty() {
            Verdict::Intact { probability }
        } else {
            Verdict::Damaged {
                lines: damaged,
                probability,
            }
        };
        let ood_score = mahalanobis2(&self.file.precision, &z) / self.file.ood_threshold;
        (
            Identification {
                lines,
                verdict,
                ood_score,
                out_of_distribution: ood_score > 1.0,
            },
            at_levels,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_function_matches_tabulated_values() {
        // Abramowitz & Stegun table 7.1: erf(0.5) = 0.520499878, erf(1) = 0.842700793,
        // erf(2) = 0.995322265.
        for (x, v) in [
            (0.5, 0.520_499_878),
            (1.0, 0.842_700_793),
            (2.0, 0.995_322_265),
        ] {
            assert!((erf(x) - v).abs() < 2e-7, "erf({x})");
            assert!((erf(-x) + v).abs() < 2e-7, "erf(-{x})");
        }
    }

    #[test]
    fn the_verdicts_threshold_keeps_the_recall_it_is_calibrated_for() {
        // 199 damaged lines: the ⌊0.01·200⌋ = 2nd smallest probability; a new line
        // drawn from the same distribution falls below it with probability 2/200.
        let mut p: Vec<f64> = (0..199).map(|k| f64::from(k) / 199.0).collect();
        p.reverse();
        assert_eq!(decision_probability(p.clone(), 0.99), 1.0 / 199.0);
        // Too few damaged lines to bound a 1 % miss rate: the median's rule.
        assert_eq!(decision_probability(p[..50].to_vec(), 0.99), MEDIAN_RULE);
        // Confident calibration lines never make the verdict stricter than ½.
        assert_eq!(decision_probability(vec![0.99; 300], 0.99), MEDIAN_RULE);
        // On draws from a known distribution the threshold misses about 1 %.
        let draws: Vec<f64> = (1..=999).map(|k| f64::from(k) / 1000.0).collect();
        let t = decision_probability(draws, 0.99);
        assert!((t - 0.01).abs() < 1e-12, "{t}");
    }

    #[test]
    fn a_file_from_before_the_catenary_features_reads_as_written() {
        let written = FeatureConfig {
            catenary: false,
            ..FeatureConfig::default()
        };
        let names = written.names(OUTPUTS);
        // Its configuration has no `catenary` field, so it parses as on.
        let mut read = FeatureConfig::default();
        legacy_catenary(&mut read, &names, OUTPUTS);
        assert_eq!(read, written);
        // A file with the catenary features keeps them.
        let mut current = FeatureConfig::default();
        let names = current.names(OUTPUTS);
        legacy_catenary(&mut current, &names, OUTPUTS);
        assert!(current.catenary);
    }

    #[test]
    fn the_log_stiffness_scale_inverts_and_is_monotone() {
        let t = Target::LogStiffness;
        for r in [0.0, 10.0, 50.0, 90.0] {
            assert!((t.inverse(t.forward(r)) - r).abs() < 1e-9, "{r}");
        }
        assert!((t.forward(90.0) - 10f64.ln()).abs() < 1e-12);
        assert!(t.forward(99.99).is_finite());
        assert_eq!(Target::Reduction.forward(42.0), 42.0);
    }

    #[test]
    fn the_reliability_levels_are_the_normal_quantiles_of_their_coverage() {
        for (coverage, z) in RELIABILITY_LEVELS {
            let central = 2.0 * standard_normal_cdf(z) - 1.0;
            assert!((central - coverage).abs() < 1e-6, "{coverage}: {central}");
        }
    }

    #[test]
    fn the_conformal_quantile_is_the_finite_sample_rank() {
        // n = 9, q = 0.9: rank ⌈10 · 0.9⌉ = 9, the largest; n = 19: rank 18.
        let nine: Vec<f64> = (1..=9).map(f64::from).collect();
        assert_eq!(conformal_quantile(nine, 0.9), 9.0);
        let nineteen: Vec<f64> = (1..=19).map(f64::from).collect();
        assert_eq!(conformal_quantile(nineteen, 0.9), 18.0);
    }
}

#[cfg(test)]
pub(crate) mod synthetic {
    //! A synthetic problem with a known answer: the platform surges and sways in a
    //! random sea; each line's tension responds to its along-line fairlead motion with
    //! a stiffness `k₀(1 − r/2)` [kN/m]; measurement noise on tension. The reduction
    //! is a smooth function of the measured gain, so the identifier must find it to
    //! the noise, and its intervals must cover the nominal share.
    use super::super::gp::FitConfig;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    pub(crate) const DT_S: f64 = 0.5;
    const SAMPLES: usize = 2400;
    const K0_N_PER_M: f64 = 80e3;

    pub(crate) fn oc4_lines() -> Vec<LineGeometry> {
        let anchors = [
            [418.8, 725.383, -200.0],
            [-837.6, 0.0, -200.0],
            [418.8, -725.383, -200.0],
        ];
        let fairleads = [
            [20.434, 35.393, -14.0],
            [-40.868, 0.0, -14.0],
            [20.434, -35.393, -14.0],
        ];
        (0..3)
            .map(|i| {
                LineGeometry::from_spec(&proto::model::LineSpec {
                    anchor_m: anchors[i],
                    fairlead_m: fairleads[i],
                    length_m: 835.5,
                })
                .unwrap()
            })
            .collect()
    }

    pub(crate) fn config() -> PhysicsConfig {
        PhysicsConfig {
            features: FeatureConfig {
                skip_s: 0.0,
                segment: 256,
                bands_hz: vec![[0.01, 0.05], [0.05, 0.15], [0.15, 0.3]],
                extended: true,
                transfer: super::super::features::Transfer::Mimo,
                quasi_static: true,
                commissioning: false,
                // The synthetic lines are linear springs, not catenaries.
                catenary: false,
            },
            gp: FitConfig {
                iterations: 120,
                ..FitConfig::default()
            },
            target: Target::LogStiffness,
            calibrate_on: proto::identification::CalibrationSet::Lhs,
        }
    }

    /// A record of reductions `r` [%] in a sea of random phases and amplitude.
    pub(crate) fn record(
        rng: &mut ChaCha8Rng,
        r: [f32; 3],
        lines: &[LineGeometry],
    ) -> Vec<Vec<f32>> {
        record_with(rng, |_| r, SAMPLES, lines)
    }

    /// A record of `samples` samples whose reductions at time t [s] are `r(t)`.
    pub(crate) fn record_with(
        rng: &mut ChaCha8Rng,
        r: impl Fn(f64) -> [f32; 3],
        samples: usize,
        lines: &[LineGeometry],
    ) -> Vec<Vec<f32>> {
        let amplitude = 0.5 + rng.random::<f64>();
        let comps: Vec<(f64, f64, f64, f64)> = (0..30)
            .map(|k| {
                let f = 0.01 + 0.01 * k as f64;
                (
                    f,
                    rng.random::<f64>() * std::f64::consts::TAU,
                    rng.random::<f64>() * std::f64::consts::TAU,
                    amplitude / (1.0 + k as f64 / 10.0),
                )
            })
            .collect();
        let mut ch: Vec<Vec<f32>> = (0..9).map(|_| Vec::with_capacity(samples)).collect();
        for s in 0..samples {
            let t = s as f64 * DT_S;
            let r = r(t);
            let (mut x, mut y) = (0.0, 0.0);
            for (f, px, py, a) in &comps {
                x += a * (std::f64::consts::TAU * f * t + px).sin();
                y += 0.7 * a * (std::f64::consts::TAU * f * t + py).sin();
            }
            ch[0].push(x as f32);
            ch[1].push(y as f32);
            for c in &mut ch[2..6] {
                c.push(0.0);
            }
            for (i, line) in lines.iter().enumerate() {
                let d = x * line.outward[0] + y * line.outward[1];
                let k = K0_N_PER_M * (1.0 - 0.005 * f64::from(r[i]));
                let noise = 2e3 * (rng.random::<f64>() - 0.5);
                ch[6 + i].push((1.0e6 + k * d + noise) as f32);
            }
        }
        ch
    }

    fn set(seed: u64, n: usize, lines: &[LineGeometry]) -> (Vec<Vec<Vec<f32>>>, Vec<[f32; 3]>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let labels: Vec<[f32; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| 90.0 * rng.random::<f32>()))
            .collect();
        let records = labels.iter().map(|r| record(&mut rng, *r, lines)).collect();
        (records, labels)
    }

    fn views(records: &[Vec<Vec<f32>>]) -> Vec<Vec<&[f32]>> {
        records
            .iter()
            .map(|r| r.iter().map(Vec::as_slice).collect())
            .collect()
    }

    /// An identifier trained on `train.1` records of seed `train.0` and calibrated on
    /// `calibration.1` records of seed `calibration.0`.
    fn trained(
        train: (u64, usize),
        calibration: (u64, usize),
        lines: &[LineGeometry],
    ) -> Identifier {
        let (records, labels) = set(train.0, train.1, lines);
        let (cal, cal_labels) = set(calibration.0, calibration.1, lines);
        let (train_views, cal_views) = (views(&records), views(&cal));
        Identifier::fit(
            &config(),
            lines,
            DT_S,
            &Records {
                channels: &train_views,
                baselines: None,
                labels: &labels,
            },
            &Records {
                channels: &cal_views,
                baselines: None,
                labels: &cal_labels,
            },
        )
        .unwrap()
    }

    #[test]
    fn the_identifier_recovers_the_reduction_with_calibrated_intervals() {
        let lines = oc4_lines();
        let id = trained((1, 120), (2, 60), &lines);
        let (test, test_y) = set(3, 200, &lines);
        let mut covered = [0usize; 3];
        let mut abs = [0.0f64; 3];
        for (rec, y) in views(&test).iter().zip(&test_y) {
            let out = id.identify(rec, None, DT_S).unwrap();
            for l in 0..3 {
                let truth = f64::from(y[l]);
                abs[l] += (out.lines[l].percent - truth).abs() / test_y.len() as f64;
                if (out.lines[l].lower..=out.lines[l].upper).contains(&truth) {
                    covered[l] += 1;
                }
            }
        }
        for l in 0..3 {
            // The tension noise (±1 kN uniform) against a 0.4 kN/m-per-point gain over
            // ≈ 19 segments resolves the reduction to well under 2 points.
            assert!(abs[l] < 2.0, "line {}: MAE {}", l + 1, abs[l]);
            // Split-conformal coverage with 60 calibration records is ≥ 90 % in
            // expectation, spread ±4 % (binomial over 200 test records, 2σ) plus the
            // calibration set's own spread (Beta, ±4 % at 2σ): 80–99 %.
            let c = covered[l] as f64 / test_y.len() as f64;
            assert!((0.80..=0.99).contains(&c), "line {}: coverage {c}", l + 1);
        }
    }

    #[test]
    fn the_monitor_finds_a_step_in_stiffness_at_the_right_window() {
        use super::super::monitor::{monitor, onset};
        let lines = oc4_lines();
        let id = trained((7, 120), (8, 60), &lines);
        // 80 minutes of one sea; line 1 goes from 5 % to 50 % at 2,100 s.
        let step_s = 2100.0;
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let long = record_with(
            &mut rng,
            |t| {
                if t < step_s {
                    [5.0, 20.0, 0.0]
                } else {
                    [50.0, 20.0, 0.0]
                }
            },
            4 * SAMPLES,
            &lines,
        );
        let window_s = SAMPLES as f64 * DT_S;
        let windows = monitor(&id, &views(&[long])[0], None, DT_S, window_s, 150.0).unwrap();
        assert_eq!(windows.len(), 25);
        assert_eq!(
            super::super::monitor::window_count(4 * SAMPLES, DT_S, window_s, 150.0),
            25
        );
        for w in &windows {
            let l1 = &w.identification.lines[0];
            if w.end_s <= step_s {
                assert!(l1.p_damaged < 0.5 && l1.percent < 10.0, "before: {w:?}");
            } else if w.start_s >= step_s {
                assert!(
                    l1.p_damaged >= 0.5 && (l1.percent - 50.0).abs() < 5.0,
                    "after: {w:?}"
                );
            }
            // Line 2 stays at 20 % in every window the step does not cut.
            if w.end_s <= step_s || w.start_s >= step_s {
                let l2 = w.identification.lines[1].percent;
                assert!((l2 - 20.0).abs() < 5.0, "{w:?}");
            }
        }
        // A window the step cuts in two is unlike any stationary record.
        assert!(windows.iter().any(|w| {
            w.start_s < step_s && step_s < w.end_s && w.identification.out_of_distribution
        }));
        let first = onset(&windows, 1).expect("line 1 is damaged at the end");
        assert!(
            first.start_s <= step_s && step_s <= first.end_s,
            "onset window {} – {} s, step at {step_s} s",
            first.start_s,
            first.end_s
        );
        // Line 2 was damaged from the start; line 3 never is (only windows that the
        // step cuts, flagged, say otherwise).
        assert_eq!(onset(&windows, 2).map(|w| w.start_s), Some(0.0));
        assert!(onset(&windows, 3).is_none());
    }

    #[test]
    fn a_record_from_a_shifted_sea_is_flagged_out_of_distribution() {
        let lines = oc4_lines();
        let id = trained((4, 80), (5, 40), &lines);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let normal = record(&mut rng, [30.0; 3], &lines);
        // The same platform in a sea ten times rougher than any it trained on.
        let mut rough = record(&mut rng, [30.0; 3], &lines);
        for channel in rough.iter_mut().take(2) {
            for v in channel {
                *v *= 10.0;
            }
        }
        let (motions, tensions) = rough.split_at_mut(6);
        for (line, tension) in lines.iter().zip(tensions) {
            let k = K0_N_PER_M * 0.85;
            for (s, v) in tension.iter_mut().enumerate() {
                let d = f64::from(motions[0][s]) * line.outward[0]
                    + f64::from(motions[1][s]) * line.outward[1];
                *v = (1.0e6 + k * d) as f32;
            }
        }
        let inside = id.identify(&views(&[normal])[0], None, DT_S).unwrap();
        let outside = id.identify(&views(&[rough])[0], None, DT_S).unwrap();
        assert!(
            outside.ood_score > 5.0 * inside.ood_score.max(0.1),
            "{} vs {}",
            outside.ood_score,
            inside.ood_score
        );
        assert!(outside.out_of_distribution, "{}", outside.ood_score);
    }
}
