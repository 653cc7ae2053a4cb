//! The training contract: what crosses a process boundary about a training run — the
//! HTTP request that starts one, the hyper-parameters saved beside its weights, the
//! record of each epoch, the scores of the paper's eqs. 11a–c, the cross-validation
//! results, the predictions of the test cases, the run as the API returns it and the
//! store keeps it, and the status a run moves through.
//!
//! The training itself (`train`) and the runner (`coordinator::training`) produce and
//! consume these types; none of them is parsed from untyped JSON on the way.

use serde::{Deserialize, Deserializer, Serialize};

use crate::{LINE_COUNT, ProtoError};

/// Paper: Adam learning rate.
pub const PAPER_LEARNING_RATE: f64 = 0.01;
/// Paper: batch size.
pub const PAPER_BATCH_SIZE: usize = 32;
/// Paper: epochs.
pub const PAPER_EPOCHS: usize = 600;
/// PyTorch's Adam ε (burn's default is 1e-5).
pub const PYTORCH_ADAM_EPSILON: f32 = 1e-8;

/// Most epochs a run may ask for (the paper trains 600).
pub const MAX_EPOCHS: usize = 100_000;
/// Largest Adam learning rate a run may ask for: above it Adam's steps (of the
/// order of the rate per weight) move the network's ReLUs past any data.
pub const MAX_LEARNING_RATE: f64 = 1.0;
/// Largest Adam ε: past it Adam is plain gradient descent with a vanishing step.
pub const MAX_ADAM_EPSILON: f32 = 1.0;
/// Largest batch a run may ask for (the paper's is 32; a batch of the paper's traces
/// takes about 2.3 MB per case in the forward pass alone).
pub const MAX_BATCH_SIZE: usize = 4_096;

/// Hyper-parameters of a training run (saved beside the weights).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Adam learning rate, in (0, 1].
    #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
    pub learning_rate: f64,
    /// Cases per batch.
    #[schema(minimum = 1, maximum = 4096)]
    pub batch_size: usize,
    /// Passes over the training cases.
    #[schema(minimum = 1, maximum = 100_000)]
    pub epochs: usize,
    /// Adam ε, in (0, 1].
    #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
    pub adam_epsilon: f32,
    /// Seed of initialisation and shuffling.
    pub seed: u64,
    /// Stop when the validation loss has not improved for this many epochs
    /// (0: never; the paper trains all its epochs).
    #[schema(maximum = 100_000)]
    pub early_stopping_patience: usize,
    /// Multiply the learning rate by [`TrainConfig::plateau_factor`] when the
    /// validation loss has not improved for this many epochs (0: constant rate, as the
    /// paper).
    #[schema(maximum = 100_000)]
    pub plateau_patience: usize,
    /// Learning-rate factor on a plateau, in (0, 1).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub plateau_factor: f64,
}

/// Starting learning rate of the CPU-practical schedule.
pub const CPU_LEARNING_RATE: f64 = 1e-3;
/// Default learning-rate factor on a validation plateau.
pub const DEFAULT_PLATEAU_FACTOR: f64 = 0.5;

impl TrainConfig {
    /// The CPU-practical schedule: the paper's network, Adam and batch, starting at
    /// learning rate 1e-3, halved after 10 epochs without improvement, training
    /// stopped after 30 (`epochs` stays the upper bound).
    ///
    /// Why not the paper's 0.01: on the full-size network (575,744 inputs to the read-out)
    /// this implementation's first epoch at 0.01 overshoots (training loss 22,692 %²) and
    /// the ReLUs die — the loss then sits at ≈ 2,830 %² ≈ E[y²], i.e. the outputs are ≈ 0
    /// (measured on the paper-scale dataset, 2026-12-13). PyTorch 2.15 does the same on
    /// the same data with the same recipe (the repository's `train/reference/pytorch_table2.py`: epoch 1
    /// training loss 34,547 %², then validation 2,828 → 2,803 %² over four epochs), so
    /// it is the recipe at this learning rate, not this implementation. 1e-3 trains the
    /// paper-scale data, the quick preset and the physics test well.
    pub fn cpu_practical() -> Self {
        Self {
            learning_rate: CPU_LEARNING_RATE,
            early_stopping_patience: 30,
            plateau_patience: 10,
            ..Self::default()
        }
    }

    /// Checks the values a request may get wrong.
    ///
    /// # Errors
    /// The first field at fault, named.
    pub fn validate(&self) -> Result<(), ProtoError> {
        let invalid = |field: &'static str, reason: String| ProtoError::Invalid {
            field: field.to_owned(),
            reason,
        };
        if !(self.learning_rate.is_finite()
            && self.learning_rate > 0.0
            && self.learning_rate <= MAX_LEARNING_RATE)
        {
            return Err(invalid(
                "learning_rate",
                format!("must be in (0, {MAX_LEARNING_RATE}]"),
            ));
        }
        if !(1..=MAX_BATCH_SIZE).contains(&self.batch_size) {
            return Err(invalid(
                "batch_size",
                format!("must be in [1, {MAX_BATCH_SIZE}]"),
            ));
        }
        if !(1..=MAX_EPOCHS).contains(&self.epochs) {
            return Err(invalid("epochs", format!("must be in [1, {MAX_EPOCHS}]")));
        }
        if !(self.plateau_factor > 0.0 && self.plateau_factor < 1.0) {
            return Err(invalid("plateau_factor", "must be in (0, 1)".into()));
        }
        if !(self.adam_epsilon.is_finite()
            && self.adam_epsilon > 0.0
            && self.adam_epsilon <= MAX_ADAM_EPSILON)
        {
            return Err(invalid(
                "adam_epsilon",
                format!("must be in (0, {MAX_ADAM_EPSILON}]"),
            ));
        }
        for (field, patience) in [
            ("early_stopping_patience", self.early_stopping_patience),
            ("plateau_patience", self.plateau_patience),
        ] {
            if patience > MAX_EPOCHS {
                return Err(invalid(field, format!("must be at most {MAX_EPOCHS}")));
            }
        }
        Ok(())
    }
}

impl Default for TrainConfig {
    /// The paper's settings.
    fn default() -> Self {
        Self {
            learning_rate: PAPER_LEARNING_RATE,
            batch_size: PAPER_BATCH_SIZE,
            epochs: PAPER_EPOCHS,
            adam_epsilon: PYTORCH_ADAM_EPSILON,
            seed: 2024,
            early_stopping_patience: 0,
            plateau_patience: 0,
            plateau_factor: DEFAULT_PLATEAU_FACTOR,
        }
    }
}

/// One epoch of the history (the paper's Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EpochRecord {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss (MSE, %²) over the epoch's batches.
    pub train_loss: f64,
    /// Validation MSE [%²] after the epoch.
    pub validation_loss: f64,
    /// Wall time of the epoch [s].
    pub seconds: f64,
    /// Learning rate used in the epoch.
    #[serde(default)]
    pub learning_rate: f64,
}

/// MSE, MAE and R² of one set of pairs. In JSON a NaN is `null` (JSON has no NaN),
/// and `null` reads back as NaN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Scores {
    /// Mean squared error [%²].
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub mse: f64,
    /// Mean absolute error [%].
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub mae: f64,
    /// Coefficient of determination [-]; `null` when the actual values are all equal.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub r2: f64,
}

/// Reads a number, or `null` (what serde_json writes for NaN) as NaN.
fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Damage levels detection is scored at [% stiffness reduction] (docs/evaluation.md).
pub const DETECTION_LEVELS_PERCENT: [f64; 2] = [10.0, 20.0];
/// Lines whose true reduction is below this [%] count as intact in detection scores.
pub const INTACT_BELOW_PERCENT: f64 = 5.0;

/// How well damaged lines are told from intact ones at one damage level, every line of
/// every record pooled: a line is *damaged* when its true reduction is at least
/// `level_percent`, *intact* below [`INTACT_BELOW_PERCENT`], and *flagged* when its
/// predicted reduction is at least `decision_percent` (half the level).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Detection {
    /// The damage level [%].
    pub level_percent: f64,
    /// The predicted reduction from which a line is flagged [%].
    pub decision_percent: f64,
    /// Damaged lines in the set.
    pub damaged: usize,
    /// Intact lines in the set.
    pub intact: usize,
    /// Damaged lines flagged / damaged lines; `null` without damaged lines.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub recall: f64,
    /// Intact lines flagged / intact lines; `null` without intact lines.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub false_alarm_rate: f64,
    /// Area under the ROC curve of the predicted reduction as the score, damaged
    /// against intact lines (1 = perfect, 0.5 = chance); `null` without either.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub roc_auc: f64,
    /// Records whose every line is intact: intact platforms (0 in runs scored
    /// before it was counted).
    #[serde(default)]
    pub intact_records: usize,
    /// Intact platforms with any line flagged / intact platforms; `null` without
    /// intact platforms.
    #[serde(default = "nan", deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub platform_false_alarm_rate: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Scores per line and overall (every line's pairs pooled, as the paper's Table 3),
/// and detection at [`DETECTION_LEVELS_PERCENT`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Metrics {
    /// Lines 1–3.
    pub lines: [Scores; LINE_COUNT],
    /// All lines pooled.
    pub overall: Scores,
    /// Detection of damaged lines at 10 % and 20 % (absent in runs recorded before it
    /// was scored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detection: Option<[Detection; 2]>,
    /// How the model's intervals and out-of-distribution flag behaved (models that
    /// give intervals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty>,
}

/// How well a model's intervals cover the truths of a set, how wide they are, and how
/// many records it flagged as outside what it was trained on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Uncertainty {
    /// The intervals' nominal coverage (0.9).
    pub nominal_coverage: f64,
    /// Share of truths inside the interval, lines 1–3.
    pub coverage: [f64; LINE_COUNT],
    /// Mean interval width, lines 1–3 [points of reduction].
    pub mean_width: [f64; LINE_COUNT],
    /// Share of records flagged out of distribution.
    pub out_of_distribution_share: f64,
    /// The reliability diagram: observed coverage at several nominal ones, from the
    /// model's calibrated predictive distribution (absent in runs scored before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<[Reliability; crate::identification::RELIABILITY_LEVELS.len()]>,
    /// How the identifier's verdict (the lines it names damaged) fared (absent in
    /// runs scored before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<VerdictScores>,
}

/// How the verdicts of a set fared: the lines they name damaged against the truths,
/// at [`crate::identification::DAMAGE_LEVEL_PERCENT`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct VerdictScores {
    /// Lines at or above the damage level the verdict names / such lines; `null`
    /// without them.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub recall: f64,
    /// Lines below [`INTACT_BELOW_PERCENT`] the verdict names / such lines; `null`
    /// without them.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub false_alarm_rate: f64,
    /// Records whose every line is below [`INTACT_BELOW_PERCENT`] that the verdict
    /// calls damaged / such records; `null` without them.
    #[serde(deserialize_with = "null_as_nan")]
    #[schema(value_type = Option<f64>)]
    pub platform_false_alarm_rate: f64,
}

/// One point of a reliability diagram: the share of truths inside the central
/// intervals of one nominal coverage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Reliability {
    /// Nominal coverage of the intervals (0.5 … 0.99).
    pub nominal: f64,
    /// Observed coverage, lines 1–3.
    pub observed: [f64; LINE_COUNT],
    /// Mean interval width, lines 1–3 [points of reduction].
    pub mean_width: [f64; LINE_COUNT],
}

/// One cross-validation fold's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FoldResult {
    /// 1-based fold.
    pub fold: usize,
    /// Scores on the held-out fold.
    pub metrics: Metrics,
    /// Epoch kept.
    pub best_epoch: usize,
}

/// All folds and their mean (the Table-3 layout: rows = folds + mean, columns = MSE,
/// MAE, R² per line and overall).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CrossValidation {
    /// Per fold.
    pub folds: Vec<FoldResult>,
    /// Mean over folds.
    pub mean: Metrics,
}

/// Scores of a finished main fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RunMetrics {
    /// Epoch of the kept model.
    pub best_epoch: usize,
    /// On the validation split.
    pub validation: Metrics,
    /// On the LHS test cases (absent without them).
    pub test_lhs: Option<Metrics>,
    /// The LHS test errors by the sea state the cases were simulated in (Hs × Tp
    /// bins; absent where the cases' seas are unknown).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub test_lhs_by_sea: Vec<SeaBin>,
    /// The named test sets of the request (`test_campaigns`), in its order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub test_sets: Vec<TestSetScores>,
}

/// Width of the Hs bins of [`SeaBin`] [m].
pub const SEA_BIN_HS_M: f64 = 2.0;
/// Width of the Tp bins of [`SeaBin`] [s].
pub const SEA_BIN_TP_S: f64 = 2.0;

/// Test errors of the cases whose sea fell in one Hs × Tp bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SeaBin {
    /// Hs range `[from, to)` [m].
    pub hs_m: [f64; 2],
    /// Tp range `[from, to)` [s].
    pub tp_s: [f64; 2],
    /// Cases in the bin.
    pub cases: usize,
    /// Mean absolute error over the bin's lines [%].
    pub mae: f64,
    /// Largest absolute error of a line in the bin [%].
    pub max_error: f64,
}

/// A cross-validation as far as it got: the finished folds (in fold order), how many
/// are planned while it runs, and the mean once every fold is done.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CrossValidationState {
    /// The finished folds, in fold order.
    pub folds: Vec<FoldResult>,
    /// Folds planned (while the cross-validation runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub folds_planned: Option<usize>,
    /// Mean over the folds (when all are done).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<Metrics>,
}

impl CrossValidationState {
    /// A cross-validation of `k` folds, none finished yet.
    #[must_use]
    pub fn planned(k: usize) -> Self {
        Self {
            folds: Vec::new(),
            folds_planned: Some(k),
            mean: None,
        }
    }

    /// Adds a finished fold, keeping fold order (folds trained at once finish in any
    /// order).
    pub fn add_fold(&mut self, fold: FoldResult) {
        self.folds.push(fold);
        self.folds.sort_by_key(|f| f.fold);
    }

    /// The finished cross-validation.
    #[must_use]
    pub fn finished(cv: CrossValidation) -> Self {
        Self {
            folds: cv.folds,
            folds_planned: None,
            mean: Some(cv.mean),
        }
    }

    /// The complete result, once the mean is known.
    #[must_use]
    pub fn complete(&self) -> Option<CrossValidation> {
        self.mean.map(|mean| CrossValidation {
            folds: self.folds.clone(),
            mean,
        })
    }
}

/// What a training run has scored so far: the main fit's scores and, when it has one,
/// its cross-validation (partial while it runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TrainingMetrics {
    /// The main fit's scores.
    #[serde(flatten)]
    pub run: RunMetrics,
    /// The cross-validation, when the run has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_validation: Option<CrossValidationState>,
}

/// One test case's prediction (the paper's Fig. 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CasePrediction {
    /// Case id.
    pub id: i64,
    /// Actual reductions [%].
    pub actual_percent: [f32; LINE_COUNT],
    /// Predicted reductions [%].
    pub predicted_percent: [f32; LINE_COUNT],
    /// Intervals, verdict and out-of-distribution flag (models that give them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<crate::identification::Identification>,
}

/// `POST /v1/campaigns/{id}/training-runs` answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TrainingRunCreated {
    /// The run's id (also its model's id once done).
    pub id: i64,
}

/// `POST /v1/models/{id}/predict` answer: the three lines' stiffness reductions a
/// trained model reads in a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Prediction {
    /// Reductions of lines 1–3 as fractions.
    pub reductions: [f64; LINE_COUNT],
    /// The same in percent, as the model outputs them.
    pub percent: [f32; LINE_COUNT],
    /// Lower ends of the 90 % intervals, lines 1–3 [%] (models that give intervals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<[f64; LINE_COUNT]>,
    /// Upper ends of the 90 % intervals, lines 1–3 [%].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<[f64; LINE_COUNT]>,
    /// Probability that each line's reduction is at least the damage level
    /// ([`crate::identification::DAMAGE_LEVEL_PERCENT`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_damaged: Option<[f64; LINE_COUNT]>,
    /// Intact, or which lines are damaged, with its probability.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<crate::identification::Verdict>,
    /// The record lies outside what the model was trained on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub out_of_distribution: Option<bool>,
    /// Squared Mahalanobis distance of the record's features from the training set,
    /// over the out-of-distribution threshold (> 1: flagged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ood_score: Option<f64>,
}

impl Prediction {
    /// A point prediction [%] without intervals (the CNN's).
    #[must_use]
    pub fn point(percent: [f32; LINE_COUNT]) -> Self {
        Self {
            reductions: percent.map(|v| f64::from(v) / 100.0),
            percent,
            lower: None,
            upper: None,
            p_damaged: None,
            verdict: None,
            out_of_distribution: None,
            ood_score: None,
        }
    }

    /// A physics identifier's answer: the point prediction with its intervals,
    /// probabilities, verdict and out-of-distribution flag.
    #[must_use]
    pub fn identified(id: &crate::identification::Identification) -> Self {
        let line = |l: usize| id.lines.get(l).copied();
        let each = |f: fn(&crate::identification::LineIdentification) -> f64| {
            std::array::from_fn(|l| line(l).map_or(f64::NAN, |x| f(&x)))
        };
        let percent: [f64; LINE_COUNT] = each(|x| x.percent);
        Self {
            lower: Some(each(|x| x.lower)),
            upper: Some(each(|x| x.upper)),
            p_damaged: Some(each(|x| x.p_damaged)),
            verdict: Some(id.verdict.clone()),
            out_of_distribution: Some(id.out_of_distribution),
            ood_score: Some(id.ood_score),
            ..Self::point(percent.map(|v| v as f32))
        }
    }
}

/// Default share of the grid cases held out for validation (paper: 200 of 1,000).
pub const DEFAULT_VALIDATION_FRACTION: f64 = 0.2;

/// Most cross-validation folds a request may ask for.
pub const MAX_CV_FOLDS: usize = 20;

/// Whether `k` is a valid number of cross-validation folds: 0 (none) or 2 to
/// [`MAX_CV_FOLDS`].
#[must_use]
pub fn valid_folds(k: usize) -> bool {
    k == 0 || (2..=MAX_CV_FOLDS).contains(&k)
}

/// The request that starts a training run: `POST /v1/campaigns/{id}/training-runs`
/// body, a campaign's `train_when_complete`, and the `request` of the stored run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
#[schema(example = json!({
    "config": {"learning_rate": 0.001, "batch_size": 8, "epochs": 2},
    "allow_incomplete": true
}))]
pub struct TrainingRequest {
    /// Hyper-parameters (paper defaults).
    pub config: TrainConfig,
    /// Share of the grid cases held out for validation.
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub validation_fraction: f64,
    /// Train although cases are still queued, leased or failed.
    pub allow_incomplete: bool,
    /// After the main run, k-fold cross-validation over the grid cases (the paper's
    /// Table 3: 5); 0 skips it, else 2–20.
    #[schema(maximum = 20)]
    pub cross_validation_folds: usize,
    /// Folds trained at once (default: one per core on the
    /// CPU backend, one on a GPU (`train::cv::concurrency`); ≈ 2 GB of memory each at
    /// paper scale). The results do
    /// not depend on it.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 20)]
    pub concurrent_folds: Option<usize>,
    /// Epochs each cross-validation fold trains at most (default: the main fit's
    /// `config.epochs`; early stopping may end a fold sooner). A budget for the folds
    /// on a CPU, where each fold costs as much as the main fit.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 100_000)]
    pub cross_validation_epochs: Option<usize>,
    /// The instruments the records are read through, for training and testing alike
    /// (docs/sensors.md); absent: perfect instruments (the simulated truth), `{}`:
    /// the documented defaults.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor: Option<crate::sensor::SensorModel>,
    /// Seed of the instruments' errors (each record's own seed is drawn from it and the
    /// case: [`crate::sensor::record_seed`]).
    #[serde(skip_serializing_if = "is_default_sensor_seed")]
    pub sensor_seed: u64,
    /// Further campaigns the trained model is scored on, every done case of each (the
    /// evaluation protocol's named test sets: the paper's one-wave-train protocol, seas
    /// outside the envelope …; docs/evaluation.md). Their records must have the
    /// training campaign's length.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[schema(max_items = 16)]
    pub test_campaigns: Vec<TestCampaign>,
    /// Train the physics-guided identifier (docs/identification.md) instead of the
    /// paper's CNN: features per line, a Gaussian process per line on the grid cases,
    /// intervals calibrated on held-out damage states (by default half the LHS
    /// states, the other half testing; with `calibrate_on: grid`,
    /// `validation_fraction` of the grid cases), a verdict and an out-of-distribution
    /// flag. `{}` takes its defaults
    /// (900 s records); `config`, the cross-validation and `concurrent_folds` do not
    /// apply to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physics: Option<crate::identification::PhysicsConfig>,
    /// Campaigns of long records (typically with a damage event part-way,
    /// `settings.damage_step`) that the trained physics identifier follows window by
    /// window, every done case of each; written to the run folder
    /// (`monitoring.json`) and shown in the report. Only with `physics`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[schema(max_items = 16)]
    pub monitoring: Vec<TestCampaign>,
    /// The platforms' commissioning records, for a physics identifier referenced to
    /// commissioning (`physics.features.commissioning`): every record trained, tested
    /// or monitored becomes a platform whose instruments' constant offsets it shares
    /// with a few intact records of this campaign, from which its baseline is
    /// estimated (docs/identification.md). Only with `physics`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commissioning: Option<CommissioningRequest>,
}

/// Where a training run's platforms are commissioned from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CommissioningRequest {
    /// A campaign of intact records in seas of the envelope (`design.grid_levels` 1,
    /// no LHS cases).
    pub campaign_id: i64,
    /// Commissioning records per platform, averaged into its baseline (1–100).
    #[serde(default = "default_records_per_platform")]
    #[schema(minimum = 1, maximum = 100)]
    pub records_per_platform: usize,
}

/// Commissioning records a platform's baseline averages unless asked otherwise.
pub const DEFAULT_RECORDS_PER_PLATFORM: usize = 4;
/// Most commissioning records per platform.
pub const MAX_RECORDS_PER_PLATFORM: usize = 100;

fn default_records_per_platform() -> usize {
    DEFAULT_RECORDS_PER_PLATFORM
}

/// Most named test sets of one training run.
pub const MAX_TEST_CAMPAIGNS: usize = 16;
/// Longest name of a test or monitoring set [characters].
pub const MAX_SET_NAME_CHARS: usize = 100;

/// A named test set: a campaign the model never trained on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TestCampaign {
    /// Its name in metrics and reports (1–100 characters).
    #[schema(min_length = 1, max_length = 100)]
    pub name: String,
    /// The campaign.
    pub campaign_id: i64,
}

/// A trained model's scores on a named test set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TestSetScores {
    /// The test set's name.
    pub name: String,
    /// Its campaign.
    pub campaign_id: i64,
    /// Cases scored (every done case of the campaign).
    pub cases: usize,
    /// Per line, overall and detection.
    pub metrics: Metrics,
    /// By sea state (Hs × Tp bins).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_sea: Vec<SeaBin>,
}

/// Default seed of the instruments' errors.
pub const DEFAULT_SENSOR_SEED: u64 = 20_261_218;

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if signature
fn is_default_sensor_seed(seed: &u64) -> bool {
    *seed == DEFAULT_SENSOR_SEED
}

impl Default for TrainingRequest {
    fn default() -> Self {
        Self {
            config: TrainConfig::default(),
            validation_fraction: DEFAULT_VALIDATION_FRACTION,
            allow_incomplete: false,
            cross_validation_folds: 0,
            concurrent_folds: None,
            cross_validation_epochs: None,
            sensor: None,
            sensor_seed: DEFAULT_SENSOR_SEED,
            test_campaigns: Vec::new(),
            physics: None,
            monitoring: Vec::new(),
            commissioning: None,
        }
    }
}

impl TrainingRequest {
    /// Checks every field that needs no other campaign to judge (the campaigns it
    /// names are checked where they are known: the coordinator's store).
    ///
    /// # Errors
    /// [`ProtoError::Invalid`] naming the first field at fault by its path in the
    /// request.
    pub fn validate(&self) -> Result<(), ProtoError> {
        let invalid = |field: &str, reason: String| ProtoError::Invalid {
            field: field.to_owned(),
            reason,
        };
        self.config.validate().map_err(|e| match e {
            ProtoError::Invalid { field, reason } => invalid(&format!("config.{field}"), reason),
            other => invalid("config", other.to_string()),
        })?;
        if !valid_folds(self.cross_validation_folds) {
            return Err(invalid(
                "cross_validation_folds",
                format!("must be 0 (none) or in [2, {MAX_CV_FOLDS}]"),
            ));
        }
        if self
            .concurrent_folds
            .is_some_and(|k| !(1..=MAX_CV_FOLDS).contains(&k))
        {
            return Err(invalid(
                "concurrent_folds",
                format!("must be in [1, {MAX_CV_FOLDS}] (or absent: one per core)"),
            ));
        }
        if self
            .cross_validation_epochs
            .is_some_and(|e| !(1..=MAX_EPOCHS).contains(&e))
        {
            return Err(invalid(
                "cross_validation_epochs",
                format!("must be in [1, {MAX_EPOCHS}] (or absent: the main fit's epochs)"),
            ));
        }
        if let Some(sensor) = &self.sensor {
            sensor.validate("sensor.")?;
        }
        if !(self.validation_fraction > 0.0 && self.validation_fraction < 1.0) {
            return Err(invalid("validation_fraction", "must be in (0, 1)".into()));
        }
        for (list, sets) in [
            ("test_campaigns", &self.test_campaigns),
            ("monitoring", &self.monitoring),
        ] {
            if sets.len() > MAX_TEST_CAMPAIGNS {
                return Err(invalid(
                    list,
                    format!("at most {MAX_TEST_CAMPAIGNS} campaigns"),
                ));
            }
            for (i, set) in sets.iter().enumerate() {
                if set.name.trim().is_empty() || set.name.chars().count() > MAX_SET_NAME_CHARS {
                    return Err(invalid(
                        &format!("{list}[{i}].name"),
                        format!("must be 1–{MAX_SET_NAME_CHARS} characters"),
                    ));
                }
            }
        }
        if self.physics.is_none() && !self.monitoring.is_empty() {
            return Err(invalid(
                "monitoring",
                "needs `physics`: the CNN gives no probabilities to follow".into(),
            ));
        }
        let referenced = self
            .physics
            .as_ref()
            .is_some_and(|p| p.features.commissioning);
        match (&self.commissioning, referenced) {
            (Some(_), false) => {
                return Err(invalid(
                    "commissioning",
                    "needs `physics` with `features.commissioning`: only that identifier corrects records by their platform's baseline".into(),
                ));
            }
            (None, true) => {
                return Err(invalid(
                    "physics.features.commissioning",
                    "needs `commissioning`: the campaign of intact records the platforms are commissioned with".into(),
                ));
            }
            (Some(c), true)
                if !(1..=MAX_RECORDS_PER_PLATFORM).contains(&c.records_per_platform) =>
            {
                return Err(invalid(
                    "commissioning.records_per_platform",
                    format!("must be in [1, {MAX_RECORDS_PER_PLATFORM}]"),
                ));
            }
            _ => {}
        }
        if let Some(physics) = &self.physics {
            physics.validate()?;
            if self.cross_validation_folds != 0 {
                return Err(invalid(
                    "cross_validation_folds",
                    "must be 0 with `physics`: its intervals are calibrated on held-out damage states instead".into(),
                ));
            }
        }
        Ok(())
    }

    /// Which identifier the run trains, for people: `CNN` or `physics`.
    #[must_use]
    pub fn identifier_name(&self) -> &'static str {
        if self.physics.is_some() {
            "physics"
        } else {
            "CNN"
        }
    }

    /// The hyper-parameters each cross-validation fold trains with: the main fit's,
    /// with [`Self::cross_validation_epochs`] epochs where it is set.
    pub fn fold_config(&self) -> TrainConfig {
        let mut config = self.config.clone();
        if let Some(epochs) = self.cross_validation_epochs {
            config.epochs = epochs;
        }
        config
    }
}

/// Where a training run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum TrainingStatus {
    /// Waiting for its turn (one run at a time on a machine).
    Queued,
    /// Training, testing or cross-validating.
    Running,
    /// Finished: its metrics and model are there.
    Done,
    /// Failed, with the reason in `error`.
    Failed,
    /// Cancelled after an epoch.
    Cancelled,
}

impl TrainingStatus {
    /// Every status, in the order a run moves through them.
    pub const ALL: [Self; 5] = [
        Self::Queued,
        Self::Running,
        Self::Done,
        Self::Failed,
        Self::Cancelled,
    ];

    /// The wire and database spelling.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Done => "done",
            Self::Failed => "failed",
            Self::Cancelled => "cancelled",
        }
    }

    /// The status spelled `s`, if any.
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.as_str() == s)
    }

    /// Whether the run has ended (done, failed or cancelled).
    #[must_use]
    pub fn is_finished(self) -> bool {
        matches!(self, Self::Done | Self::Failed | Self::Cancelled)
    }

    /// Whether the run is still to end (queued or running).
    #[must_use]
    pub fn is_active(self) -> bool {
        !self.is_finished()
    }
}

impl std::fmt::Display for TrainingStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A training run as the API returns it and the store keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TrainingRun {
    /// Run id (also the model id of `POST /v1/models/{id}/predict`).
    pub id: i64,
    /// Campaign.
    pub campaign_id: i64,
    /// Where the run is.
    pub status: TrainingStatus,
    /// The start request.
    pub request: TrainingRequest,
    /// Epochs finished (of the main training).
    pub epoch: i64,
    /// What the run is doing now (`training`, `cross-validation fold 2/5, epoch 13:
    /// train 0.412, selection 0.530 %²`, …), for people.
    pub phase: String,
    /// The last epoch's losses (the whole history, one record per epoch, is
    /// `GET /v1/training-runs/{id}/history`, in pages: a run's document stays the
    /// same size however many epochs it trains).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_epoch: Option<EpochRecord>,
    /// Scores when done; while a cross-validation runs, the main fit's with the folds
    /// finished so far.
    pub metrics: Option<TrainingMetrics>,
    /// Why it failed or was restarted.
    pub error: Option<String>,
    /// Times it was restarted after a coordinator restart.
    pub restarts: i64,
    /// Run folder relative to the data dir.
    pub dir: String,
    /// Created [Unix ms].
    pub created_ms: i64,
    /// Started [Unix ms].
    pub started_ms: Option<i64>,
    /// Finished [Unix ms].
    pub finished_ms: Option<i64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_undefined_r2_survives_json() {
        let s = Scores {
            mse: 1.0,
            mae: 1.0,
            r2: f64::NAN,
        };
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, r#"{"mse":1.0,"mae":1.0,"r2":null}"#);
        let back: Scores = serde_json::from_str(&json).unwrap();
        assert!(back.r2.is_nan());
    }

    #[test]
    fn stored_metrics_of_every_stage_read_back_typed_and_write_the_same_json() {
        // As the runner stored them before the types: the main fit's scores with
        // `cross_validation` absent, planned, partial and finished.
        let scores = r#"{"mse":0.5,"mae":0.25,"r2":0.99}"#;
        let metrics = format!(r#"{{"lines":[{scores},{scores},{scores}],"overall":{scores}}}"#);
        let fold = format!(r#"{{"fold":1,"metrics":{metrics},"best_epoch":3}}"#);
        let run = format!(r#""best_epoch":7,"validation":{metrics},"test_lhs":null"#);
        for cv in [
            String::new(),
            r#","cross_validation":{"folds":[],"folds_planned":5}"#.to_string(),
            format!(r#","cross_validation":{{"folds":[{fold}],"folds_planned":5}}"#),
            format!(r#","cross_validation":{{"folds":[{fold}],"mean":{metrics}}}"#),
        ] {
            let json = format!("{{{run}{cv}}}");
            let typed: TrainingMetrics = serde_json::from_str(&json).unwrap();
            assert_eq!(serde_json::to_string(&typed).unwrap(), json);
        }
    }

    #[test]
    fn folds_stay_in_fold_order_and_the_mean_completes_the_result() {
        let m = Metrics {
            lines: [Scores {
                mse: 1.0,
                mae: 1.0,
                r2: 0.5,
            }; LINE_COUNT],
            overall: Scores {
                mse: 1.0,
                mae: 1.0,
                r2: 0.5,
            },
            detection: None,
            uncertainty: None,
        };
        let mut cv = CrossValidationState::planned(3);
        for fold in [2, 1] {
            cv.add_fold(FoldResult {
                fold,
                metrics: m,
                best_epoch: 1,
            });
        }
        assert_eq!(cv.folds.iter().map(|f| f.fold).collect::<Vec<_>>(), [1, 2]);
        assert!(cv.complete().is_none());
        let done = CrossValidationState::finished(CrossValidation {
            folds: cv.folds.clone(),
            mean: m,
        });
        assert_eq!(done.complete().unwrap().folds.len(), 2);
    }

    #[test]
    fn statuses_spell_as_before_and_parse_back() {
        for s in TrainingStatus::ALL {
            assert_eq!(TrainingStatus::parse(s.as_str()), Some(s));
            assert_eq!(serde_json::to_string(&s).unwrap(), format!("\"{s}\""));
        }
        assert!(TrainingStatus::Running.is_active() && TrainingStatus::Done.is_finished());
        assert_eq!(TrainingStatus::parse("paused"), None);
    }

    #[test]
    fn the_paper_config_is_valid_and_bad_fields_are_named() {
        TrainConfig::default().validate().unwrap();
        TrainConfig::cpu_practical().validate().unwrap();
        let bad = TrainConfig {
            batch_size: 0,
            ..TrainConfig::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.starts_with("batch_size must be in [1, "), "{e}");
    }
}
