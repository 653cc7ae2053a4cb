//! k-fold cross-validation over the grid cases (the paper's Table 3 and Fig. 8).
//!
//! Each fold is held out once; the network trains on the other folds, with a tenth of
//! them set aside to pick the best epoch, so the held-out fold never influences the
//! model it scores.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use serde::{Deserialize, Serialize};

use crate::artifacts::{RunConfig, read_json, save_config, save_trained, write_json};
use crate::data::{Dataset, damage_groups, grouped_folds, shuffled};
use crate::fit::{Checkpoints, EpochRecord, FitError, TrainConfig, fit, remove_checkpoint, score};
use crate::metrics::{Metrics, Scores};

/// Fraction of the training folds used to select the epoch.
pub const SELECTION_FRACTION: f64 = 0.1;

pub use proto::training::{CrossValidation, FoldResult};

fn mean_scores(s: &[Scores]) -> Scores {
    let n = s.len().max(1) as f64;
    Scores {
        mse: s.iter().map(|x| x.mse).sum::<f64>() / n,
        mae: s.iter().map(|x| x.mae).sum::<f64>() / n,
        r2: s.iter().map(|x| x.r2).sum::<f64>() / n,
    }
}

/// The settings a cross-validation folder was started with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Settings {
    config: TrainConfig,
    folds: usize,
    cases: Vec<usize>,
}

/// File of the settings in a cross-validation folder.
const SETTINGS_FILE: &str = "settings.json";
/// File of a finished fold's result in its folder.
const FOLD_RESULT_FILE: &str = "result.json";

/// Records `settings` in `dir`, or checks them against those recorded there: the
/// checkpoints and results of another cross-validation are refused, never mixed in.
fn claim(dir: &Path, settings: &Settings) -> Result<(), FitError> {
    let path = dir.join(SETTINGS_FILE);
    if path.exists() {
        let recorded: Settings = read_json(&path)?;
        if recorded != *settings {
            return Err(FitError::Invalid(format!(
                "{} holds another cross-validation (other hyper-parameters, folds or cases)",
                dir.display()
            )));
        }
        Ok(())
    } else {
        Ok(write_json(&path, settings)?)
    }
}

/// The folder of fold `fold` (1-based) in a cross-validation folder: its checkpoints
/// while it trains, then its model, history and result (a model folder, as a run's).
pub fn fold_dir(dir: &Path, fold: usize) -> PathBuf {
    dir.join(format!("fold-{fold}"))
}

/// Trains fold `f` (0-based; `held` indexes `cases`) and scores it on its held-out
/// cases; with a folder, from and into [`fold_dir`].
fn train_fold(
    data: &Dataset,
    cases: &[usize],
    held: &[usize],
    f: usize,
    config: &TrainConfig,
    dir: Option<&Path>,
    epoch: impl FnMut(&EpochRecord) -> bool,
) -> Result<FoldResult, FitError> {
    let fold_dir = dir.map(|d| fold_dir(d, f + 1));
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
    let trained = match &fold_dir {
        Some(d) => {
            save_config(
                d,
                &RunConfig {
                    train: config.clone(),
                    samples: data.samples,
                    train_cases: train.len(),
                    validation_cases: selection.len(),
                },
            )?;
            fit(
                data,
                &train,
                &selection,
                config,
                Checkpoints::Resume(d),
                epoch,
            )?
        }
        None => fit(data, &train, &selection, config, Checkpoints::None, epoch)?,
    };
    let (metrics, _) = score(
        &trained.model,
        &trained.normalisation,
        data,
        &held,
        &crate::device::inference()?,
    );
    let r = FoldResult {
        fold: f + 1,
        metrics,
        best_epoch: trained.best_epoch,
    };
    if let Some(d) = &fold_dir {
        save_trained(d, &trained)?;
        write_json(&d.join(FOLD_RESULT_FILE), &r)?;
        // The result is what a restart needs; the resume state is 3× the model.
        remove_checkpoint(d);
    }
    Ok(r)
}

/// Folds of a `k`-fold cross-validation to train at once: `requested`, else one per
/// core on the CPU backend (flex trains a network on one thread, so folds side by side
/// each run at about the speed of one alone, and more folds than cores gain nothing),
/// one on a GPU. Each fold holds its own
/// standardised copy of the data and its activations: ≈ 2 GB at paper scale.
pub fn concurrency(requested: Option<usize>, k: usize) -> usize {
    requested.unwrap_or_else(|| match crate::device::backend() {
        Ok(crate::device::Backend::Flex) => std::thread::available_parallelism()
            .map_or(1, usize::from)
            .min(k)
            .max(1),
        _ => 1,
    })
}

/// Cross-validates over `cases` (indices into `data`) with `k` seeded folds, training
/// up to `concurrency` folds at once, each on a thread of its own (a fold's result does
/// not depend on what trains beside it). `on_epoch(fold, record)` sees every epoch of
/// every fold (1-based fold; called from the folds' threads) and returns whether to go
/// on; `on_fold` sees each fold's result as it finishes, on the calling thread.
///
/// With a folder, every fold trains with per-epoch checkpoints in
/// [`fold_dir`]`(dir, fold)` and leaves its model, history and result there: an
/// interrupted cross-validation started again into the same folder keeps the folds
/// already finished and resumes those in progress from their last epoch, ending as an
/// uninterrupted one.
///
/// # Errors
/// Too few cases for `k` folds, a failing fold (the folds training beside it stop after
/// their epoch in progress), a stop asked by `on_epoch`, or a folder holding folds of
/// other settings.
#[allow(clippy::too_many_arguments)]
pub fn cross_validate(
    data: &Dataset,
    cases: &[usize],
    k: usize,
    config: &TrainConfig,
    dir: Option<&Path>,
    concurrency: usize,
    on_epoch: impl Fn(usize, &EpochRecord) -> bool + Sync,
    mut on_fold: impl FnMut(&FoldResult),
) -> Result<CrossValidation, FitError> {
    // Replicates of one damage state (several seas) stay in one fold.
    let parts = grouped_folds(&damage_groups(data, cases), k, config.seed)
        .map_err(|e| FitError::Invalid(e.to_string()))?;
    if let Some(d) = dir {
        claim(
            d,
            &Settings {
                config: config.clone(),
                folds: k,
                cases: cases.to_vec(),
            },
        )?;
    }
    let mut results: Vec<Option<FoldResult>> = vec![None; k];
    let mut pending = Vec::with_capacity(k);
    for (f, result) in results.iter_mut().enumerate() {
        match dir.map(|d| fold_dir(d, f + 1).join(FOLD_RESULT_FILE)) {
            Some(path) if path.exists() => {
                let r: FoldResult = read_json(&path)?;
                on_fold(&r);
                *result = Some(r);
            }
            _ => pending.push(f),
        }
    }
    let stop = AtomicBool::new(false);
    let next = AtomicUsize::new(0);
    let mut failure: Option<FitError> = None;
    std::thread::scope(|scope| {
        let (send, receive) = mpsc::channel();
        for _ in 0..concurrency.clamp(1, pending.len().max(1)) {
            let send = send.clone();
            let (stop, next, pending, parts, on_epoch) =
                (&stop, &next, &pending, &parts, &on_epoch);
            scope.spawn(move || {
                while let Some(&f) = pending.get(next.fetch_add(1, Ordering::SeqCst)) {
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let epoch =
                        |r: &EpochRecord| on_epoch(f + 1, r) && !stop.load(Ordering::SeqCst);
                    let outcome = train_fold(data, cases, &parts[f], f, config, dir, epoch);
                    if outcome.is_err() {
                        stop.store(true, Ordering::SeqCst);
                    }
                    if send.send(outcome).is_err() {
                        break;
                    }
                }
            });
        }
        drop(send);
        for outcome in receive {
            match outcome {
                Ok(r) => {
                    on_fold(&r);
                    let f = r.fold - 1;
                    results[f] = Some(r);
                }
                // The cause, not the stops it caused in the folds beside it.
                Err(e) => {
                    let cause = !matches!(e, FitError::Cancelled(_));
                    if failure.is_none()
                        || (cause && matches!(failure, Some(FitError::Cancelled(_))))
                    {
                        failure = Some(e);
                    }
                }
            }
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let results: Vec<FoldResult> = results.into_iter().flatten().collect();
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
        // Detection is scored per held-out set; a mean of rates over folds of
        // different sizes would not be a rate of anything.
        detection: None,
        uncertainty: None,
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

/// Mean R² of lines 1–3 on unseen wave conditions published for condition monitoring
/// of mooring lines (2026: a domain-adversarial ResNet-18 on a fluid–structure
/// dataset; docs/identification.md), the method and its ResNet-18 baseline.
pub const PUBLISHED_UNSEEN_WAVE_R2: [(&str, [f64; 3]); 2] = [
    (
        "domain-adversarial ResNet-18 (2026)",
        [0.8188, 0.9960, 0.8697],
    ),
    ("ResNet-18 baseline (2026)", [0.6189, 0.9948, 0.8227]),
];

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::random_dataset;

    /// Scores equal up to the last digit JSON keeps (a finished fold is read back).
    fn same(a: &CrossValidation, b: &CrossValidation) -> bool {
        let close = |x: &Scores, y: &Scores| {
            [(x.mse, y.mse), (x.mae, y.mae), (x.r2, y.r2)]
                .iter()
                .all(|(p, q)| {
                    (p.is_nan() && q.is_nan()) || (p - q).abs() <= 1e-12 * p.abs().max(1.0)
                })
        };
        let all = |m: &Metrics, n: &Metrics| {
            m.lines.iter().zip(&n.lines).all(|(x, y)| close(x, y)) && close(&m.overall, &n.overall)
        };
        a.folds.len() == b.folds.len()
            && a.folds.iter().zip(&b.folds).all(|(x, y)| {
                x.fold == y.fold && x.best_epoch == y.best_epoch && all(&x.metrics, &y.metrics)
            })
            && all(&a.mean, &b.mean)
    }

    /// Six tiny random cases, four epochs, and their 3-fold CV one fold at a time.
    fn tiny_cv() -> (Dataset, Vec<usize>, TrainConfig, CrossValidation) {
        let data = random_dataset(6, 40);
        let cases: Vec<usize> = (0..6).collect();
        let config = TrainConfig {
            learning_rate: 3e-3,
            batch_size: 2,
            epochs: 4,
            ..TrainConfig::default()
        };
        let straight =
            cross_validate(&data, &cases, 3, &config, None, 1, |_, _| true, |_| {}).unwrap();
        (data, cases, config, straight)
    }

    /// The 3-fold CV of [`tiny_cv`] into a fresh folder `name-PID`, `concurrency` folds
    /// at once, stopped in fold `fold` after its epoch 2.
    fn stopped_in(
        name: &str,
        data: &Dataset,
        config: &TrainConfig,
        concurrency: usize,
        fold: usize,
    ) -> (PathBuf, Result<CrossValidation, FitError>) {
        let dir = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cases: Vec<usize> = (0..data.len()).collect();
        let stopped = cross_validate(
            data,
            &cases,
            3,
            config,
            Some(&dir),
            concurrency,
            |f, r| !(f == fold && r.epoch == 2),
            |_| {},
        );
        (dir, stopped)
    }

    #[test]
    fn an_interrupted_cross_validation_resumed_ends_as_an_uninterrupted_one() {
        let (data, cases, config, straight) = tiny_cv();
        // Stopped in fold 2 after its epoch 2 (as a cancel or a crash would leave it).
        let (dir, stopped) = stopped_in("moorfarm-cv", &data, &config, 1, 2);
        assert!(matches!(stopped, Err(FitError::Cancelled(2))));
        assert!(fold_dir(&dir, 1).join(FOLD_RESULT_FILE).exists());
        assert!(
            !fold_dir(&dir, 1).join("last").exists(),
            "a finished fold drops its resume state"
        );
        // A finished fold's folder is a model folder (`train predict --model` takes it).
        let fold_1 = crate::artifacts::load_trained(&fold_dir(&dir, 1)).unwrap();
        assert_eq!(fold_1.samples, 40);
        let (seen, mut reported) = (std::sync::Mutex::new(Vec::new()), Vec::new());
        let resumed = cross_validate(
            &data,
            &cases,
            3,
            &config,
            Some(&dir),
            1,
            |fold, r| {
                seen.lock().unwrap().push((fold, r.epoch));
                true
            },
            |f| reported.push(f.fold),
        )
        .unwrap();
        assert_eq!(
            seen.into_inner().unwrap(),
            [(2, 3), (2, 4), (3, 1), (3, 2), (3, 3), (3, 4)],
            "fold 1 kept, fold 2 resumed at epoch 3"
        );
        assert_eq!(reported, [1, 2, 3]);
        assert!(same(&resumed, &straight), "{resumed:?}\n{straight:?}");
        // A folder of another cross-validation is refused, not mixed in.
        let other = TrainConfig {
            learning_rate: 1e-2,
            ..config.clone()
        };
        let again = |k, c: &TrainConfig| {
            cross_validate(&data, &cases, k, c, Some(&dir), 1, |_, _| true, |_| {})
        };
        assert!(matches!(again(3, &other), Err(FitError::Invalid(_))));
        assert!(matches!(again(2, &config), Err(FitError::Invalid(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn folds_trained_at_once_give_the_sequential_results_and_resume_the_same() {
        let (data, cases, config, straight) = tiny_cv();
        let threads = std::sync::Mutex::new(std::collections::HashSet::new());
        let mut reported = Vec::new();
        let parallel = cross_validate(
            &data,
            &cases,
            3,
            &config,
            None,
            3,
            |_, _| {
                threads.lock().unwrap().insert(std::thread::current().id());
                true
            },
            |f| reported.push(f.fold),
        )
        .unwrap();
        assert_eq!(
            threads.into_inner().unwrap().len(),
            3,
            "one thread per fold"
        );
        reported.sort_unstable();
        assert_eq!(reported, [1, 2, 3]);
        assert!(same(&parallel, &straight), "{parallel:?}\n{straight:?}");
        // A stop in one fold ends the cross-validation; resumed two folds at a time,
        // the folds end as the sequential ones.
        let (dir, stopped) = stopped_in("moorfarm-cv-par", &data, &config, 2, 1);
        assert!(
            matches!(stopped, Err(FitError::Cancelled(_))),
            "{stopped:?}"
        );
        let resumed = cross_validate(
            &data,
            &cases,
            3,
            &config,
            Some(&dir),
            2,
            |_, _| true,
            |_| {},
        )
        .unwrap();
        assert!(same(&resumed, &straight), "{resumed:?}\n{straight:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
