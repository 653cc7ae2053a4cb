//! A whole physics-identifier run on a dataset, as [`crate::run`] is for the CNN:
//! train on the grid cases, calibrate on whole damage states held out (by default a
//! share of the LHS states, whose off-grid reductions the grid-trained GPs must
//! interpolate), test on the remaining LHS cases, and write the run folder.
//!
//! ```text
//! RUN/identifier.json   the trained identifier (IdentifierFile)
//! RUN/metrics.json      RunMetrics: calibration set as `validation`, LHS as `test_lhs`
//! RUN/predictions.json  per LHS case: truth, prediction, interval, verdict (CasePrediction)
//! ```

use std::path::Path;

use super::features::LineGeometry;
use super::identifier::{
    Identifier, LineIntervals, NOMINAL_COVERAGE, PhysicsConfig, PhysicsError, RELIABILITY_LEVELS,
};
use crate::artifacts::{ArtifactError, write_json};
use crate::data::Dataset;
use crate::dataset_dir::DatasetCase;
use crate::metrics::{Metrics, Uncertainty};
use crate::model::OUTPUTS;
use proto::identification::CalibrationSet;
use proto::training::{CasePrediction, Reliability};

pub use proto::training::RunMetrics;

/// The identifier file's name in a run folder.
pub const IDENTIFIER_FILE: &str = "identifier.json";

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsRunError {
    /// Training or scoring.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// Files.
    #[error(transparent)]
    Artifact(#[from] ArtifactError),
}

/// The channel slices of example `i`.
fn channels(data: &Dataset, i: usize) -> Vec<&[f32]> {
    data.examples[i].input.chunks(data.samples).collect()
}

/// Trains on the grid cases, calibrates on at least `calibration` held-out cases
/// (whole damage states, seeded; LHS states or grid states as `config.calibrate_on`
/// says), tests on the LHS cases that did not calibrate, and writes `out`.
///
/// # Errors
/// Too few cases to split, records without features, a GP that cannot be fitted,
/// files.
pub fn run(
    data: &Dataset,
    cases: &[DatasetCase],
    config: &PhysicsConfig,
    lines: &[LineGeometry],
    calibration: usize,
    seed: u64,
    out: &Path,
) -> Result<(Identifier, RunMetrics, Vec<CasePrediction>), PhysicsRunError> {
    let crate::run::Split {
        train,
        held_out: cal,
        lhs,
    } = match config.calibrate_on {
        CalibrationSet::Lhs => crate::run::split_lhs(data, cases, calibration, seed),
        CalibrationSet::Grid => crate::run::split(data, cases, calibration, seed),
    }
    .map_err(|e| PhysicsError::Invalid(format!("calibration split: {e}")))?;
    let views = |ids: &[usize]| ids.iter().map(|&i| channels(data, i)).collect::<Vec<_>>();
    let identifier = Identifier::fit(
        config,
        lines,
        data.dt_s,
        (&views(&train), &data.labels(&train)),
        (&views(&cal), &data.labels(&cal)),
    )?;
    std::fs::create_dir_all(out).map_err(|source| ArtifactError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    write_json(&out.join(IDENTIFIER_FILE), identifier.file())?;
    let (validation, _) = evaluate(&identifier, data, cases, &cal)?;
    let (test_lhs, predictions) = if lhs.is_empty() {
        (None, Vec::new())
    } else {
        let (m, p) = evaluate(&identifier, data, cases, &lhs)?;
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
        best_epoch: 0,
        validation,
        test_lhs,
        test_lhs_by_sea: seas.map_or_else(Vec::new, |s| crate::metrics::by_sea_state(&s)),
        test_sets: Vec::new(),
    };
    write_json(&out.join("predictions.json"), &predictions)?;
    write_json(&out.join("metrics.json"), &summary)?;
    Ok((identifier, summary, predictions))
}

/// Scores `identifier` on cases `ids`: the regression and detection metrics of the
/// point predictions, the intervals' coverage and width, the reliability diagram, the
/// share flagged out of distribution; one [`CasePrediction`] (with its
/// identification) per case in `ids` order.
///
/// # Errors
/// A record without features.
pub fn evaluate(
    identifier: &Identifier,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
) -> Result<(Metrics, Vec<CasePrediction>), PhysicsError> {
    use rayon::prelude::*;
    let scored: Vec<(CasePrediction, Vec<LineIntervals>)> = ids
        .par_iter()
        .map(|&i| {
            let (identification, intervals) = identifier
                .identify_at(&channels(data, i), data.dt_s, &RELIABILITY_LEVELS)
                .map_err(|source| PhysicsError::Features { index: i, source })?;
            let predicted_percent = std::array::from_fn(|l| identification.lines[l].percent as f32);
            Ok((
                CasePrediction {
                    id: cases[i].id,
                    actual_percent: data.examples[i].label,
                    predicted_percent,
                    identification: Some(identification),
                },
                intervals,
            ))
        })
        .collect::<Result<_, PhysicsError>>()?;
    let actual: Vec<[f32; OUTPUTS]> = scored.iter().map(|(c, _)| c.actual_percent).collect();
    let predicted: Vec<[f32; OUTPUTS]> = scored.iter().map(|(c, _)| c.predicted_percent).collect();
    let mut metrics = crate::metrics::metrics(&actual, &predicted);
    let mut u = uncertainty(scored.iter().map(|(c, _)| c));
    u.reliability = Some(reliability(
        &actual,
        &scored.iter().map(|(_, i)| i.as_slice()).collect::<Vec<_>>(),
    ));
    metrics.uncertainty = Some(u);
    Ok((metrics, scored.into_iter().map(|(c, _)| c).collect()))
}

/// Coverage and width of the 90 % intervals, and the out-of-distribution share, of
/// the predictions that carry an identification.
pub fn uncertainty<'a>(scored: impl IntoIterator<Item = &'a CasePrediction>) -> Uncertainty {
    let identified: Vec<(&CasePrediction, &proto::identification::Identification)> = scored
        .into_iter()
        .filter_map(|c| c.identification.as_ref().map(|i| (c, i)))
        .collect();
    let n = identified.len().max(1) as f64;
    let mut covered = [0usize; OUTPUTS];
    let mut width = [0.0; OUTPUTS];
    let mut flagged = 0usize;
    for (c, id) in &identified {
        for l in 0..OUTPUTS {
            let li = &id.lines[l];
            let truth = f64::from(c.actual_percent[l]);
            if li.lower <= truth && truth <= li.upper {
                covered[l] += 1;
            }
            width[l] += (li.upper - li.lower) / n;
        }
        if id.out_of_distribution {
            flagged += 1;
        }
    }
    // Shares from counts: a sum of 1/n can pass 1.
    let coverage = covered.map(|k| k as f64 / n);
    let flagged = flagged as f64 / n;
    Uncertainty {
        nominal_coverage: NOMINAL_COVERAGE,
        coverage,
        mean_width: width,
        out_of_distribution_share: flagged,
        reliability: None,
    }
}

/// The reliability diagram of intervals at [`RELIABILITY_LEVELS`]: `intervals[case]
/// [level][line]` against the truths `actual[case][line]`.
pub fn reliability(
    actual: &[[f32; OUTPUTS]],
    intervals: &[&[LineIntervals]],
) -> [Reliability; RELIABILITY_LEVELS.len()] {
    let n = actual.len().max(1) as f64;
    std::array::from_fn(|k| {
        let nominal = RELIABILITY_LEVELS[k].0;
        let mut observed = [0.0; OUTPUTS];
        let mut mean_width = [0.0; OUTPUTS];
        for (truth, per_level) in actual.iter().zip(intervals) {
            for l in 0..OUTPUTS {
                let [lo, hi] = per_level[k][l];
                if lo <= f64::from(truth[l]) && f64::from(truth[l]) <= hi {
                    observed[l] += 1.0 / n;
                }
                mean_width[l] += (hi - lo) / n;
            }
        }
        Reliability {
            nominal,
            observed,
            mean_width,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::super::identifier::synthetic::{DT_S, config, oc4_lines, record};
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Grid levels per line of the synthetic campaign [%].
    const LEVELS: [f32; 4] = [0.0, 30.0, 60.0, 90.0];
    /// Seas per grid damage state.
    const REPLICATES: usize = 2;
    /// LHS test damage states.
    const LHS: usize = 40;

    /// A synthetic campaign in the shape a coordinator exports: 4³ grid states in 2
    /// seas each, and 40 random LHS states.
    fn campaign() -> (Dataset, Vec<DatasetCase>) {
        let lines = oc4_lines();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut labels: Vec<(proto::CaseKind, [f32; 3])> = Vec::new();
        for a in LEVELS {
            for b in LEVELS {
                for c in LEVELS {
                    for _ in 0..REPLICATES {
                        labels.push((proto::CaseKind::Grid, [a, b, c]));
                    }
                }
            }
        }
        for _ in 0..LHS {
            labels.push((
                proto::CaseKind::Lhs,
                std::array::from_fn(|_| 90.0 * rng.random::<f32>()),
            ));
        }
        let traces: Vec<proto::Trace> = labels
            .iter()
            .map(|(_, r)| proto::Trace {
                dt_s: DT_S,
                channels: record(&mut rng, *r, &lines),
            })
            .collect();
        let fractions: Vec<[f64; 3]> = labels
            .iter()
            .map(|(_, r)| r.map(|v| f64::from(v) / 100.0))
            .collect();
        let cases = labels
            .iter()
            .zip(&fractions)
            .enumerate()
            .map(|(i, ((kind, _), f))| DatasetCase {
                id: i as i64 + 1,
                kind: *kind,
                index: i as u32,
                reductions: *f,
                wave_seed: None,
                sea_state: None,
                trace: format!("traces/{i}.bin"),
            })
            .collect();
        (Dataset::from_traces(&traces, &fractions).unwrap(), cases)
    }

    #[test]
    fn a_run_trains_calibrates_tests_and_writes_a_folder_that_reloads() {
        let (data, cases) = campaign();
        let out = std::env::temp_dir().join(format!("moorfarm-physics-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let grid = LEVELS.len().pow(3) * REPLICATES;
        let _ = grid;
        let (identifier, metrics, predictions) =
            run(&data, &cases, &config(), &oc4_lines(), LHS / 2, 5, &out).unwrap();
        // Every LHS case that did not calibrate scored, with its identification.
        assert_eq!(predictions.len(), LHS / 2);
        assert!(predictions.iter().all(|p| p.identification.is_some()));
        let test = metrics.test_lhs.unwrap();
        for (l, s) in test.lines.iter().enumerate() {
            // What this checks is the run's wiring: a label joined to the wrong record
            // or a split that leaks would give R² near 0 or 1. Trained on a grid, the
            // GP interpolates between 30-point steps: it scored R² 0.946–0.978, MAE
            // 2.7–4.5 (trained on random states the identifier's own test reaches MAE
            // < 2; the grid design's cost, docs/identification.md).
            assert!(s.r2 > 0.9 && s.r2 < 0.999, "line {}: R² {}", l + 1, s.r2);
        }
        let u = test.uncertainty.unwrap();
        assert!(u.coverage.iter().all(|c| (0.6..=1.0).contains(c)), "{u:?}");
        let reliability = u.reliability.unwrap();
        // Wider nominal coverage, wider intervals and no fewer truths inside.
        for pair in reliability.windows(2) {
            for l in 0..3 {
                assert!(pair[1].mean_width[l] > pair[0].mean_width[l]);
                assert!(pair[1].observed[l] >= pair[0].observed[l]);
            }
        }
        // The 90 % point of the diagram is the interval the identification gives.
        let ninety = reliability
            .iter()
            .find(|r| r.nominal == NOMINAL_COVERAGE)
            .unwrap();
        for l in 0..3 {
            assert!((ninety.observed[l] - u.coverage[l]).abs() < 1e-12);
            assert!((ninety.mean_width[l] - u.mean_width[l]).abs() < 1e-9);
        }
        // The folder holds what predicts the same again.
        let file: super::super::IdentifierFile =
            crate::artifacts::read_json(&out.join(IDENTIFIER_FILE)).unwrap();
        let reloaded = Identifier::from_file(file).unwrap();
        let lhs0 = (0..cases.len())
            .find(|&i| cases[i].id == predictions[0].id)
            .unwrap();
        let again = reloaded.identify(&channels(&data, lhs0), DT_S).unwrap();
        assert_eq!(Some(&again), predictions[0].identification.as_ref());
        assert_eq!(
            identifier.identify(&channels(&data, lhs0), DT_S).unwrap(),
            again
        );
        let stored: Vec<CasePrediction> =
            crate::artifacts::read_json(&out.join("predictions.json")).unwrap();
        assert_eq!(stored, predictions);
        let _ = std::fs::remove_dir_all(&out);
    }
}
