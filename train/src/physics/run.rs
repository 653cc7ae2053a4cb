//! A whole physics-identifier run on a dataset, as [`crate::run`] is for the CNN:
//! train on the grid cases, calibrate on whole damage states held out of them, test
//! on the LHS cases, and write the run folder.
//!
//! ```text
//! RUN/identifier.json   the trained identifier (IdentifierFile)
//! RUN/metrics.json      RunMetrics: calibration set as `validation`, LHS as `test_lhs`
//! RUN/predictions.json  per LHS case: truth, prediction, interval, verdict
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::features::LineGeometry;
use super::identifier::{
    Identification, Identifier, NOMINAL_COVERAGE, PhysicsConfig, PhysicsError,
};
use crate::artifacts::{ArtifactError, write_json};
use crate::data::Dataset;
use crate::dataset_dir::DatasetCase;
use crate::metrics::{Metrics, Uncertainty};
use crate::model::OUTPUTS;

pub use proto::training::RunMetrics;

/// The identifier file's name in a run folder.
pub const IDENTIFIER_FILE: &str = "identifier.json";

/// One scored case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedCase {
    /// Case id.
    pub id: i64,
    /// Actual reductions [%].
    pub actual_percent: [f32; OUTPUTS],
    /// What the identifier said.
    pub identification: Identification,
}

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
) -> Result<(Identifier, RunMetrics, Vec<IdentifiedCase>), PhysicsRunError> {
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
            cases[i].sea_state.map(|s| {
                (
                    s.hs_m,
                    s.tp_s,
                    p.actual_percent,
                    p.identification
                        .lines
                        .iter()
                        .map(|l| l.percent as f32)
                        .collect::<Vec<_>>()
                        .try_into()
                        .unwrap_or([f32::NAN; OUTPUTS]),
                )
            })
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
/// point predictions, the intervals' coverage and width, the share flagged out of
/// distribution; one [`IdentifiedCase`] per case in `ids` order.
///
/// # Errors
/// A record without features.
pub fn evaluate(
    identifier: &Identifier,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
) -> Result<(Metrics, Vec<IdentifiedCase>), PhysicsError> {
    use rayon::prelude::*;
    let scored: Vec<IdentifiedCase> = ids
        .par_iter()
        .map(|&i| {
            let identification = identifier
                .identify(&channels(data, i), data.dt_s)
                .map_err(|source| PhysicsError::Features { index: i, source })?;
            Ok(IdentifiedCase {
                id: cases[i].id,
                actual_percent: data.examples[i].label,
                identification,
            })
        })
        .collect::<Result<_, PhysicsError>>()?;
    let actual: Vec<[f32; OUTPUTS]> = scored.iter().map(|c| c.actual_percent).collect();
    let predicted: Vec<[f32; OUTPUTS]> = scored
        .iter()
        .map(|c| std::array::from_fn(|l| c.identification.lines[l].percent as f32))
        .collect();
    let mut metrics = crate::metrics::metrics(&actual, &predicted);
    metrics.uncertainty = Some(uncertainty(&scored));
    Ok((metrics, scored))
}

/// Coverage and width of the intervals, and the out-of-distribution share.
pub fn uncertainty(scored: &[IdentifiedCase]) -> Uncertainty {
    let n = scored.len().max(1) as f64;
    let mut coverage = [0.0; OUTPUTS];
    let mut width = [0.0; OUTPUTS];
    let mut flagged = 0.0;
    for c in scored {
        for l in 0..OUTPUTS {
            let li = &c.identification.lines[l];
            let truth = f64::from(c.actual_percent[l]);
            if li.lower <= truth && truth <= li.upper {
                coverage[l] += 1.0 / n;
            }
            width[l] += (li.upper - li.lower) / n;
        }
        if c.identification.out_of_distribution {
            flagged += 1.0 / n;
        }
    }
    Uncertainty {
        nominal_coverage: NOMINAL_COVERAGE,
        coverage,
        mean_width: width,
        out_of_distribution_share: flagged,
    }
}
