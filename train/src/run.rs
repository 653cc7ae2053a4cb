//! A whole training run on a dataset: split the grid cases, write the config, train
//! with checkpoints, test on the LHS cases, write predictions and metrics. Shared by
//! the `train fit` command and the coordinator's training runs. [`evaluate`] scores a
//! trained model on any cases of any dataset of its record length (`train evaluate`:
//! e.g. the LHS cases of another campaign, in other wave trains).

use std::path::Path;

use proto::CaseKind;

use crate::artifacts::{RunConfig, save_config, save_trained, write_json};
use crate::data::{Dataset, damage_groups, grouped_split};
use crate::dataset_dir::DatasetCase;
use crate::fit::{Checkpoints, EpochRecord, FitError, TrainConfig, Trained, fit};
use crate::metrics::Metrics;

pub use proto::training::{CasePrediction, RunMetrics};

/// Trains on `data` (cases described by `cases`, same order) into `out`; a run
/// interrupted earlier in `out` continues from its last checkpoint.
///
/// # Errors
/// Too few grid cases for the split, training failure, unwritable folder.
pub fn run(
    data: &Dataset,
    cases: &[DatasetCase],
    config: &TrainConfig,
    validation: usize,
    out: &Path,
    on_epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<(Trained, RunMetrics, Vec<CasePrediction>), FitError> {
    let Split {
        train,
        held_out: val,
        lhs,
    } = split(data, cases, validation, config.seed)
        .map_err(|e| FitError::Invalid(e.to_string()))?;
    save_config(
        out,
        &RunConfig {
            train: config.clone(),
            samples: data.samples,
            train_cases: train.len(),
            validation_cases: val.len(),
        },
    )?;
    // Resumes from `out/last/` when an earlier run into `out` was interrupted.
    let trained = fit(
        data,
        &train,
        &val,
        config,
        Checkpoints::Resume(out),
        on_epoch,
    )?;
    save_trained(out, &trained)?;
    let (validation_metrics, _) = evaluate(&trained, data, cases, &val)?;
    let (test_lhs, predictions) = if lhs.is_empty() {
        (None, Vec::new())
    } else {
        let (m, p) = evaluate(&trained, data, cases, &lhs)?;
        (Some(m), p)
    };
    let seas: Option<Vec<_>> = lhs
        .iter()
        .zip(&predictions)
        .map(|(&i, p)| {
            cases[i]
                .sea_state
                .map(|s| (s.hs_m, s.tp_s, p.actual_percent, p.predicted_percent))
        })
        .collect();
    let summary = RunMetrics {
        best_epoch: trained.best_epoch,
        validation: validation_metrics,
        test_lhs,
        test_lhs_by_sea: seas.map_or_else(Vec::new, |s| crate::metrics::by_sea_state(&s)),
        test_sets: Vec::new(),
    };
    write_json(&out.join("predictions.json"), &predictions)?;
    write_json(&out.join("metrics.json"), &summary)?;
    Ok((trained, summary, predictions))
}

/// A run's cases: the grid cases split into training and held-out damage states, and
/// the LHS (test) cases; positions in the dataset.
pub(crate) struct Split {
    /// Grid cases trained on.
    pub train: Vec<usize>,
    /// Grid cases held out (validation or calibration).
    pub held_out: Vec<usize>,
    /// The LHS cases.
    pub lhs: Vec<usize>,
}

/// Splits `cases` as every run does: at least `held_out` grid cases, in whole damage
/// states — replicates of one state (several seas) stay on one side, else a model is
/// validated on the damage it trained on — seeded by `seed`.
///
/// # Errors
/// Too few grid cases for the split.
pub(crate) fn split(
    data: &Dataset,
    cases: &[DatasetCase],
    held_out: usize,
    seed: u64,
) -> Result<Split, crate::data::DataError> {
    let of_kind = |kind| of_kind(cases, kind);
    let grid = of_kind(CaseKind::Grid);
    let (tr, ho) = grouped_split(&damage_groups(data, &grid), held_out, seed)?;
    Ok(Split {
        train: tr.iter().map(|&k| grid[k]).collect(),
        held_out: ho.iter().map(|&k| grid[k]).collect(),
        lhs: of_kind(CaseKind::Lhs),
    })
}

/// The positions of the cases of `kind`.
fn of_kind(cases: &[DatasetCase], kind: CaseKind) -> Vec<usize> {
    (0..cases.len())
        .filter(|&i| cases[i].kind == kind)
        .collect()
}

/// Splits `cases` for a model calibrated off the grid: every grid case trains, at
/// least `held_out` LHS cases calibrate — whole damage states, seeded by `seed` — and
/// the other LHS cases test.
///
/// # Errors
/// Too few LHS damage states to leave some on each side.
pub(crate) fn split_lhs(
    data: &Dataset,
    cases: &[DatasetCase],
    held_out: usize,
    seed: u64,
) -> Result<Split, crate::data::DataError> {
    let of_kind = |kind| of_kind(cases, kind);
    let lhs = of_kind(CaseKind::Lhs);
    let (test, cal) = grouped_split(&damage_groups(data, &lhs), held_out, seed)?;
    Ok(Split {
        train: of_kind(CaseKind::Grid),
        held_out: cal.iter().map(|&k| lhs[k]).collect(),
        lhs: test.iter().map(|&k| lhs[k]).collect(),
    })
}

/// Scores `trained` on cases `ids` of `data` (described by `cases`, same order): the
/// metrics of eqs. 11a–c and one prediction per case, in `ids` order.
///
/// # Errors
/// Records of another length than the model was trained on; an unavailable backend.
pub fn evaluate(
    trained: &Trained,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
) -> Result<(Metrics, Vec<CasePrediction>), FitError> {
    evaluate_reporting(trained, data, cases, ids, &|_| {})
}

/// As [`evaluate`], calling `on_records` with the number of records of each block as
/// it is scored (for a progress display).
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_reporting(
    trained: &Trained,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
    on_records: &dyn Fn(usize),
) -> Result<(Metrics, Vec<CasePrediction>), FitError> {
    if data.samples != trained.samples {
        return Err(FitError::Invalid(format!(
            "the dataset's records have {} samples per channel, the model was trained on {}",
            data.samples, trained.samples
        )));
    }
    let device = crate::device::inference()?;
    let (metrics, predicted) = crate::fit::score_reporting(
        &trained.model,
        &trained.normalisation,
        data,
        ids,
        &device,
        on_records,
    );
    let predictions = ids
        .iter()
        .zip(&predicted)
        .map(|(&i, p)| CasePrediction {
            id: cases[i].id,
            actual_percent: data.examples[i].label,
            predicted_percent: *p,
            identification: None,
        })
        .collect();
    Ok((metrics, predictions))
}
