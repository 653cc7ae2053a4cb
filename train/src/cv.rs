//! k-fold cross-validation over the grid cases (the paper's Table 3 and Fig. 8).
//!
//! Each fold is held out once; the network trains on the other folds, with a tenth of
//! them set aside to pick the best epoch, so the held-out fold never influences the
//! model it scores.

use serde::{Deserialize, Serialize};

use crate::data::{Dataset, folds, shuffled};
use crate::fit::{EpochRecord, FitError, TrainConfig, fit, predict_cases};
use crate::metrics::{Metrics, Scores, metrics};
use crate::model::OUTPUTS;

/// Fraction of the training folds used to select the epoch.
pub const SELECTION_FRACTION: f64 = 0.1;

/// One fold's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldResult {
    /// 1-based fold.
    pub fold: usize,
    /// Scores on the held-out fold.
    pub metrics: Metrics,
    /// Epoch kept.
    pub best_epoch: usize,
}

/// All folds and their mean (Table 3 layout: rows = folds + mean, columns = MSE, MAE,
/// R² per line and overall).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossValidation {
    /// Per fold.
    pub folds: Vec<FoldResult>,
    /// Mean over folds.
    pub mean: Metrics,
}

fn mean_scores(s: &[Scores]) -> Scores {
    let n = s.len().max(1) as f64;
    Scores {
        mse: s.iter().map(|x| x.mse).sum::<f64>() / n,
        mae: s.iter().map(|x| x.mae).sum::<f64>() / n,
        r2: s.iter().map(|x| x.r2).sum::<f64>() / n,
    }
}

/// Cross-validates over `cases` (indices into `data`) with `k` seeded folds.
/// `on_epoch(fold, record)` sees every epoch of every fold (1-based fold) and returns
/// whether to go on; `on_fold` sees each fold's result.
///
/// # Errors
/// Too few cases for `k` folds, a failing fold, or a stop asked by `on_epoch`.
pub fn cross_validate(
    data: &Dataset,
    cases: &[usize],
    k: usize,
    config: &TrainConfig,
    mut on_epoch: impl FnMut(usize, &EpochRecord) -> bool,
    mut on_fold: impl FnMut(&FoldResult),
) -> Result<CrossValidation, FitError> {
    let parts = folds(cases.len(), k, config.seed).map_err(|e| FitError::Invalid(e.to_string()))?;
    let mut results = Vec::with_capacity(k);
    for (f, held) in parts.iter().enumerate() {
        let held: Vec<usize> = held.iter().map(|&i| cases[i]).collect();
        let rest: Vec<usize> = cases
            .iter()
            .copied()
            .filter(|c| !held.contains(c))
            .collect();
        let order = shuffled(rest.len(), config.seed.wrapping_add(1000 + f as u64));
        let n_sel =
            ((rest.len() as f64 * SELECTION_FRACTION).round() as usize).clamp(1, rest.len() - 1);
        let selection: Vec<usize> = order[..n_sel].iter().map(|&i| rest[i]).collect();
        let train: Vec<usize> = order[n_sel..].iter().map(|&i| rest[i]).collect();
        let trained = fit(data, &train, &selection, config, None, |r| {
            on_epoch(f + 1, r)
        })?;
        let inputs: Vec<Vec<f32>> = trained.normalisation.apply_all(data);
        let predicted = predict_cases(
            &trained.model,
            &inputs,
            data,
            &held,
            config.batch_size,
            &crate::device::inference()?,
        );
        let actual: Vec<[f32; OUTPUTS]> = held.iter().map(|&i| data.examples[i].label).collect();
        let r = FoldResult {
            fold: f + 1,
            metrics: metrics(&actual, &predicted),
            best_epoch: trained.best_epoch,
        };
        on_fold(&r);
        results.push(r);
    }
    let mean = Metrics {
        lines: std::array::from_fn(|l| {
            mean_scores(
                &results
                    .iter()
                    .map(|r| r.metrics.lines[l])
                    .collect::<Vec<_>>(),
            )
        }),
        overall: mean_scores(
            &results
                .iter()
                .map(|r| r.metrics.overall)
                .collect::<Vec<_>>(),
        ),
    };
    Ok(CrossValidation {
        folds: results,
        mean,
    })
}

/// The paper's Table 3 (5-fold CV of the CNN: MSE, MAE, R² per line and overall,
/// stiffness reduction in percent) for side-by-side reports.
pub const PAPER_TABLE_3_OVERALL: Scores = Scores {
    mse: 0.4635,
    mae: 0.4788,
    r2: 0.9994,
};

/// The paper's Table 3 per fold: MSE of lines 1–3, MAE of lines 1–3, R² of lines 1–3
/// (stiffness reduction in percent).
pub const PAPER_TABLE_3: [[f64; 9]; 5] = [
    [
        0.6284, 0.1416, 0.2179, 0.6666, 0.2563, 0.3332, 0.9992, 0.9998, 0.9998,
    ],
    [
        1.0910, 0.3811, 0.9078, 0.8066, 0.5300, 0.6390, 0.9987, 0.9996, 0.9989,
    ],
    [
        0.7272, 0.2535, 0.5218, 0.6627, 0.4207, 0.5740, 0.9991, 0.9997, 0.9993,
    ],
    [
        0.1152, 0.6983, 0.4631, 0.2341, 0.4903, 0.5081, 0.9999, 0.9991, 0.9994,
    ],
    [
        0.3775, 0.1634, 0.2652, 0.4367, 0.2820, 0.3419, 0.9995, 0.9998, 0.9997,
    ],
];

/// Markdown table of a cross-validation in the Table-3 layout.
pub fn table_3_markdown(cv: &CrossValidation) -> String {
    let mut out = String::from(
        "| fold | MSE L1 | MAE L1 | R² L1 | MSE L2 | MAE L2 | R² L2 | MSE L3 | MAE L3 | R² L3 | MSE | MAE | R² |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let row = |name: String, m: &Metrics| {
        let mut r = format!("| {name} ");
        for s in m.lines.iter().chain(std::iter::once(&m.overall)) {
            r.push_str(&format!("| {:.4} | {:.4} | {:.4} ", s.mse, s.mae, s.r2));
        }
        r.push_str("|\n");
        r
    };
    for f in &cv.folds {
        out.push_str(&row(f.fold.to_string(), &f.metrics));
    }
    out.push_str(&row("mean".into(), &cv.mean));
    out.push_str(&format!(
        "| paper (overall) | | | | | | | | | | {:.4} | {:.4} | {:.4} |\n",
        PAPER_TABLE_3_OVERALL.mse, PAPER_TABLE_3_OVERALL.mae, PAPER_TABLE_3_OVERALL.r2
    ));
    out
}
