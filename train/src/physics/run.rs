//! A whole physics-identifier run on a dataset, as [`crate::run`] is for the CNN:
//! train on the grid cases, calibrate on whole damage states held out of them, test
//! on the LHS cases, and write the run folder.
//!
//! ```text
//! RUN/identifier.json   the trained identifier (IdentifierFile)
//! RUN/metrics.json      RunMetrics: calibration set as `validation`, LHS as `test_lhs`
//! RUN/predictions.json  per LHS case: truth, prediction, interval, verdict (CasePrediction)
//! ```

use std::path::Path;

use super::features::LineGeometry;
use super::identifier::{
    Identifier, NOMINAL_COVERAGE, PhysicsConfig, PhysicsError, RELIABILITY_LEVELS,
};
use crate::artifacts::{ArtifactError, write_json};
use crate::data::Dataset;
use crate::dataset_dir::DatasetCase;
use crate::metrics::{Metrics, Uncertainty};
use crate::model::OUTPUTS;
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

/// Trains, calibrates on at least `calibration` grid cases (whole damage states,
/// seeded), tests on the LHS cases, and writes `out`.
///
/// # Errors
/// Too few grid cases, records without features, a GP that cannot be fitted, files.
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
    } = crate::run::split(data, cases, calibration, seed)
        .map_err(|e| PhysicsError::Invalid(e.to_string()))?;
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
    let scored: Vec<(CasePrediction, Vec<[[f64; 2]; OUTPUTS]>)> = ids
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
    let mut coverage = [0.0; OUTPUTS];
    let mut width = [0.0; OUTPUTS];
    let mut flagged = 0.0;
    for (c, id) in &identified {
        for l in 0..OUTPUTS {
            let li = &id.lines[l];
            let truth = f64::from(c.actual_percent[l]);
            if li.lower <= truth && truth <= li.upper {
                coverage[l] += 1.0 / n;
            }
            width[l] += (li.upper - li.lower) / n;
        }
        if id.out_of_distribution {
            flagged += 1.0 / n;
        }
    }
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
    intervals: &[&[[[f64; 2]; OUTPUTS]]],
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
