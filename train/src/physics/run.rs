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
//!
//! An identifier referenced to commissioning is run on [`Platforms`]: the records
//! as simulated, each read here with its platform's instruments beside its
//! commissioning record ([`super::commissioning`]).

use std::path::Path;

use super::commissioning::{Commissioning, Pool};
use super::features::{Baseline, FeatureConfig, LineGeometry};
use super::identifier::{
    Identifier, LineIntervals, NOMINAL_COVERAGE, PhysicsConfig, PhysicsError, RELIABILITY_LEVELS,
    Records,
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

/// Platforms for an identifier referenced to commissioning: the dataset's records are
/// as simulated, and each is read with its platform's instruments beside the
/// commissioning record it is paired with.
#[derive(Debug, Clone, Copy)]
pub struct Platforms<'a> {
    /// The intact records platforms are commissioned with.
    pub commissioning: &'a Commissioning,
    /// The instruments (`None`: perfect).
    pub sensor: Option<&'a proto::sensor::SensorModel>,
    /// The instruments' seed.
    pub sensor_seed: u64,
    /// Commissioning records per platform (its baseline averages them).
    pub records_per_platform: usize,
}

impl Platforms<'_> {
    /// Record `(kind, index)` (as simulated) as its platform's instruments read it,
    /// and the platform's baseline from commissioning records of `pool` read by the
    /// same instruments, as `features` and `lines` take records.
    ///
    /// # Errors
    /// A commissioning record without features.
    pub fn commission(
        &self,
        record: &proto::Trace,
        platform: (proto::CaseKind, u32),
        pool: Pool,
        (features, lines): (&FeatureConfig, &[LineGeometry]),
    ) -> Result<(proto::Trace, Baseline), super::features::FeatureError> {
        let ks =
            self.commissioning
                .pick(pool, self.sensor_seed, platform, self.records_per_platform);
        let (measured, commissioned) =
            self.commissioning
                .measure(self.sensor, self.sensor_seed, record, platform, &ks);
        let views: Vec<Vec<&[f32]>> = commissioned
            .iter()
            .map(|t| t.channels.iter().map(Vec::as_slice).collect())
            .collect();
        let baseline = super::identifier::baseline(features, &views, record.dt_s, lines)?;
        Ok((measured, baseline))
    }
}

/// Records of a set as the identifier reads them: the dataset's own, or (for
/// platforms) each re-read by its platform's instruments, with its baseline.
enum SetRecords<'a> {
    /// The dataset's records, as they are.
    Dataset(&'a Dataset, Vec<usize>),
    /// Each record, as its platform's instruments read it, and the platform's
    /// baseline from its commissioning records.
    Paired(Vec<(proto::Trace, Baseline)>),
}

impl<'a> SetRecords<'a> {
    /// The records of `ids`; with platforms, each read by its platform's
    /// instruments and given the baseline of commissioning records of `pool`.
    fn of(
        data: &'a Dataset,
        cases: &[DatasetCase],
        ids: &[usize],
        platforms: Option<(&Platforms<'_>, Pool)>,
        features: (&FeatureConfig, &[LineGeometry]),
    ) -> Result<Self, PhysicsError> {
        use rayon::prelude::*;
        let Some((p, pool)) = platforms else {
            return Ok(Self::Dataset(data, ids.to_vec()));
        };
        ids.par_iter()
            .map(|&i| {
                let case = &cases[i];
                let record = proto::Trace {
                    dt_s: data.dt_s,
                    channels: channels(data, i).into_iter().map(<[f32]>::to_vec).collect(),
                };
                p.commission(&record, (case.kind, case.index), pool, features)
                    .map_err(|source| PhysicsError::Features { index: i, source })
            })
            .collect::<Result<_, _>>()
            .map(Self::Paired)
    }

    /// Every record's channels, and the platforms' baselines where paired.
    fn views(&self) -> (Vec<Vec<&[f32]>>, Option<Vec<Baseline>>) {
        fn of(t: &proto::Trace) -> Vec<&[f32]> {
            t.channels.iter().map(Vec::as_slice).collect()
        }
        match self {
            Self::Dataset(data, ids) => (ids.iter().map(|&i| channels(data, i)).collect(), None),
            Self::Paired(pairs) => (
                pairs.iter().map(|(r, _)| of(r)).collect(),
                Some(pairs.iter().map(|(_, b)| b.clone()).collect()),
            ),
        }
    }
}

/// What a run trains on and how.
#[derive(Debug, Clone, Copy)]
pub struct RunInputs<'a> {
    /// The records (as simulated where `platforms` is given, else as measured).
    pub data: &'a Dataset,
    /// Their cases, in the dataset's order.
    pub cases: &'a [DatasetCase],
    /// The identifier's configuration.
    pub config: &'a PhysicsConfig,
    /// The lines' geometry.
    pub lines: &'a [LineGeometry],
    /// At least this many held-out cases calibrate.
    pub calibration: usize,
    /// Seed of the calibration split.
    pub seed: u64,
    /// For an identifier referenced to commissioning, the platforms.
    pub platforms: Option<Platforms<'a>>,
}

/// Trains on the grid cases, calibrates on at least `calibration` held-out cases
/// (whole damage states, seeded; LHS states or grid states as `config.calibrate_on`
/// says), tests on the LHS cases that did not calibrate, and writes `out`.
///
/// # Errors
/// Too few cases to split, records without features, a GP that cannot be fitted,
/// files.
pub fn run(
    inputs: &RunInputs<'_>,
    out: &Path,
) -> Result<(Identifier, RunMetrics, Vec<CasePrediction>), PhysicsRunError> {
    run_reporting(inputs, out, &|_| {})
}

/// The stages [`run_reporting`] reports, in order.
pub const RUN_STAGES: [&str; 5] = [
    "training records' features",
    "calibration records' features",
    "Gaussian processes fitted and intervals calibrated",
    "calibration set scored",
    "LHS test scored",
];

/// As [`run`], calling `on_stage` with each of [`RUN_STAGES`] as it is done (for a
/// progress display).
///
/// # Errors
/// As [`run`].
pub fn run_reporting(
    inputs: &RunInputs<'_>,
    out: &Path,
    on_stage: &dyn Fn(&str),
) -> Result<(Identifier, RunMetrics, Vec<CasePrediction>), PhysicsRunError> {
    let RunInputs {
        data,
        cases,
        config,
        lines,
        calibration,
        seed,
        platforms,
    } = *inputs;
    if config.features.commissioning != platforms.is_some() {
        return Err(PhysicsError::Invalid(format!(
            "features.commissioning is {} but {} commissioning records were given",
            config.features.commissioning,
            if platforms.is_some() { "" } else { "no" }
        ))
        .into());
    }
    let crate::run::Split {
        train,
        held_out: cal,
        lhs,
    } = match config.calibrate_on {
        CalibrationSet::Lhs => crate::run::split_lhs(data, cases, calibration, seed),
        CalibrationSet::Grid => crate::run::split(data, cases, calibration, seed),
    }
    .map_err(|e| PhysicsError::Invalid(format!("calibration split: {e}")))?;
    let fit_platforms = platforms.as_ref().map(|p| (p, Pool::Fit));
    let features = (&config.features, lines);
    let identifier = {
        let train_records = SetRecords::of(data, cases, &train, fit_platforms, features)?;
        on_stage(RUN_STAGES[0]);
        let cal_records = SetRecords::of(data, cases, &cal, fit_platforms, features)?;
        on_stage(RUN_STAGES[1]);
        let (train_views, train_baselines) = train_records.views();
        let (cal_views, cal_baselines) = cal_records.views();
        Identifier::fit(
            config,
            lines,
            data.dt_s,
            &Records {
                channels: &train_views,
                baselines: train_baselines.as_deref(),
                labels: &data.labels(&train),
            },
            &Records {
                channels: &cal_views,
                baselines: cal_baselines.as_deref(),
                labels: &data.labels(&cal),
            },
        )?
    };
    on_stage(RUN_STAGES[2]);
    std::fs::create_dir_all(out).map_err(|source| ArtifactError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    write_json(&out.join(IDENTIFIER_FILE), identifier.file())?;
    let (validation, _) = evaluate(&identifier, data, cases, &cal, fit_platforms)?;
    on_stage(RUN_STAGES[3]);
    let (test_lhs, predictions) = if lhs.is_empty() {
        (None, Vec::new())
    } else {
        let test_platforms = platforms.as_ref().map(|p| (p, Pool::Test));
        let (m, p) = evaluate(&identifier, data, cases, &lhs, test_platforms)?;
        (Some(m), p)
    };
    on_stage(RUN_STAGES[4]);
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

/// Scores `identifier` on cases `ids` (for platforms, each paired with a
/// commissioning record of the pool given): the regression and detection metrics of
/// the point predictions, the intervals' coverage and width, the reliability diagram,
/// the share flagged out of distribution; one [`CasePrediction`] (with its
/// identification) per case in `ids` order.
///
/// # Errors
/// A record without features.
pub fn evaluate(
    identifier: &Identifier,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
    platforms: Option<(&Platforms<'_>, Pool)>,
) -> Result<(Metrics, Vec<CasePrediction>), PhysicsError> {
    evaluate_reporting(identifier, data, cases, ids, platforms, &|| {})
}

/// As [`evaluate`], calling `on_record` as each record is identified (from the worker
/// threads; for a progress display).
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_reporting(
    identifier: &Identifier,
    data: &Dataset,
    cases: &[DatasetCase],
    ids: &[usize],
    platforms: Option<(&Platforms<'_>, Pool)>,
    on_record: &(dyn Fn() + Sync),
) -> Result<(Metrics, Vec<CasePrediction>), PhysicsError> {
    use rayon::prelude::*;
    let file = identifier.file();
    let records = SetRecords::of(
        data,
        cases,
        ids,
        platforms,
        (&file.config.features, &file.lines),
    )?;
    let (views, baselines) = records.views();
    let scored: Vec<(CasePrediction, Vec<LineIntervals>)> = ids
        .par_iter()
        .enumerate()
        .map(|(k, &i)| {
            let baseline = baselines.as_ref().map(|b| &b[k]);
            let (identification, intervals) = identifier
                .identify_at(&views[k], baseline, data.dt_s, &RELIABILITY_LEVELS)
                .map_err(|source| PhysicsError::Features { index: i, source })?;
            on_record();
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

/// `named / of` of a `[named, of]` count; NaN when `of` is 0.
fn share([named, of]: [usize; 2]) -> f64 {
    crate::metrics::share(named, of)
}

/// Coverage and width of the 90 % intervals, the verdicts' recall and false alarms,
/// and the out-of-distribution share, of the predictions that carry an
/// identification.
pub fn uncertainty<'a>(scored: impl IntoIterator<Item = &'a CasePrediction>) -> Uncertainty {
    let identified: Vec<(&CasePrediction, &proto::identification::Identification)> = scored
        .into_iter()
        .filter_map(|c| c.identification.as_ref().map(|i| (c, i)))
        .collect();
    let n = identified.len().max(1) as f64;
    let mut covered = [0usize; OUTPUTS];
    let mut width = [0.0; OUTPUTS];
    let mut flagged = 0usize;
    // Verdict counts: (named, of) for damaged lines, intact lines, intact records.
    let (mut damaged, mut intact, mut platforms) = ([0usize; 2], [0usize; 2], [0usize; 2]);
    for (c, id) in &identified {
        let named: &[usize] = match &id.verdict {
            proto::identification::Verdict::Damaged { lines, .. } => lines,
            proto::identification::Verdict::Intact { .. } => &[],
        };
        for (l, truth) in c.actual_percent.iter().enumerate() {
            let truth = f64::from(*truth);
            let count = if truth >= proto::identification::DAMAGE_LEVEL_PERCENT {
                &mut damaged
            } else if truth < crate::metrics::INTACT_BELOW_PERCENT {
                &mut intact
            } else {
                continue;
            };
            count[1] += 1;
            count[0] += usize::from(named.contains(&(l + 1)));
        }
        if c.actual_percent
            .iter()
            .all(|&r| f64::from(r) < crate::metrics::INTACT_BELOW_PERCENT)
        {
            platforms[1] += 1;
            platforms[0] += usize::from(!named.is_empty());
        }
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
        verdict: Some(proto::training::VerdictScores {
            recall: share(damaged),
            false_alarm_rate: share(intact),
            platform_false_alarm_rate: share(platforms),
        }),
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

    #[test]
    fn verdicts_are_scored_per_line_and_per_intact_platform() {
        use proto::identification::{Identification, LineIdentification, Verdict};
        let case = |actual: [f32; 3], named: &[usize]| {
            let line = LineIdentification {
                percent: 0.0,
                lower: 0.0,
                upper: 1.0,
                p_damaged: 0.0,
            };
            CasePrediction {
                id: 0,
                actual_percent: actual,
                predicted_percent: [0.0; 3],
                identification: Some(Identification {
                    lines: vec![line; 3],
                    verdict: if named.is_empty() {
                        Verdict::Intact { probability: 1.0 }
                    } else {
                        Verdict::Damaged {
                            lines: named.to_vec(),
                            probability: 1.0,
                        }
                    },
                    ood_score: 0.0,
                    out_of_distribution: false,
                }),
            }
        };
        let scored = [
            // Intact platform, line 3 called damaged.
            case([0.0, 0.0, 0.0], &[3]),
            // Intact platform, rightly so.
            case([1.0, 0.0, 4.0], &[]),
            // Line 1 damaged and found, line 2 at 7 % (neither class) named too,
            // line 3 at 12 % missed.
            case([50.0, 7.0, 12.0], &[1, 2]),
        ];
        let v = uncertainty(&scored).verdict.unwrap();
        assert_eq!(v.recall, 0.5, "one of the two lines at ≥ 10 %");
        assert!(
            (v.false_alarm_rate - 1.0 / 6.0).abs() < 1e-12,
            "one of six intact lines"
        );
        assert_eq!(
            v.platform_false_alarm_rate, 0.5,
            "one of two intact platforms"
        );
    }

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
        campaign_of(|rng, r| proto::Trace {
            dt_s: DT_S,
            channels: record(rng, r, &lines),
        })
    }

    /// The campaign's design, each record made by `make` from reductions [%].
    fn campaign_of(
        mut make: impl FnMut(&mut ChaCha8Rng, [f32; 3]) -> proto::Trace,
    ) -> (Dataset, Vec<DatasetCase>) {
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
        let traces: Vec<proto::Trace> = labels.iter().map(|(_, r)| make(&mut rng, *r)).collect();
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
        let config = config();
        let lines = oc4_lines();
        let inputs = RunInputs {
            data: &data,
            cases: &cases,
            config: &config,
            lines: &lines,
            calibration: LHS / 2,
            seed: 5,
            platforms: None,
        };
        let (identifier, metrics, predictions) = run(&inputs, &out).unwrap();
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
        let again = reloaded
            .identify(&channels(&data, lhs0), None, DT_S)
            .unwrap();
        assert_eq!(Some(&again), predictions[0].identification.as_ref());
        assert_eq!(
            identifier
                .identify(&channels(&data, lhs0), None, DT_S)
                .unwrap(),
            again
        );
        let stored: Vec<CasePrediction> =
            crate::artifacts::read_json(&out.join("predictions.json")).unwrap();
        assert_eq!(stored, predictions);
        let _ = std::fs::remove_dir_all(&out);
    }

    /// A record of the OC4 lines as quasi-static catenaries of stiffness `EA(1 − r)`:
    /// the platform drifts slowly about a random mean offset and moves at wave
    /// frequency in a random sea; each line's tension is its catenary's at its
    /// fairlead.
    fn catenary_record(rng: &mut ChaCha8Rng, r: [f32; 3], lines: &[LineGeometry]) -> proto::Trace {
        const SAMPLES: usize = 2400;
        let mean = [
            6.0 * (rng.random::<f64>() - 0.5),
            6.0 * (rng.random::<f64>() - 0.5),
        ];
        let slow: Vec<(f64, f64, f64)> = (0..4)
            .map(|k| {
                let f = 0.006 + 0.004 * f64::from(k);
                (
                    f,
                    rng.random::<f64>() * std::f64::consts::TAU,
                    0.4 + rng.random::<f64>(),
                )
            })
            .collect();
        let waves: Vec<(f64, f64, f64)> = (0..6)
            .map(|k| {
                let f = 0.07 + 0.02 * f64::from(k);
                (
                    f,
                    rng.random::<f64>() * std::f64::consts::TAU,
                    0.1 + 0.2 * rng.random::<f64>(),
                )
            })
            .collect();
        let weak: Vec<super::super::features::IntactCatenary> = lines
            .iter()
            .zip(r)
            .map(|(l, r)| {
                let c = l.catenary.unwrap();
                super::super::features::IntactCatenary {
                    ea_n: c.ea_n * (1.0 - f64::from(r) / 100.0),
                    ..c
                }
            })
            .collect();
        let mut channels: Vec<Vec<f32>> = (0..9).map(|_| Vec::with_capacity(SAMPLES)).collect();
        for s in 0..SAMPLES {
            let t = s as f64 * DT_S;
            let motion = |phase: f64| {
                slow.iter()
                    .chain(&waves)
                    .map(|(f, p, a)| a * (std::f64::consts::TAU * f * t + p + phase).sin())
                    .sum::<f64>()
            };
            let x = [mean[0] + motion(0.0), mean[1] + motion(1.3), 0.0];
            for (c, v) in x.iter().enumerate() {
                channels[c].push(*v as f32);
            }
            for rotation in &mut channels[3..6] {
                rotation.push(0.0);
            }
            for (i, (line, catenary)) in lines.iter().zip(&weak).enumerate() {
                let f = line.fairlead_m;
                let tension = catenary
                    .tension_n([f[0] + x[0], f[1] + x[1], f[2]])
                    .unwrap();
                channels[6 + i].push(tension as f32);
            }
        }
        proto::Trace {
            dt_s: DT_S,
            channels,
        }
    }

    #[test]
    fn commissioning_takes_the_load_cells_offsets_off_a_platforms_records() {
        use sim::model::ModelFile as _;
        let lines = LineGeometry::of_model(&proto::model::ModelSpec::oc4()).unwrap();
        let (truth, cases) = campaign_of(|rng, r| catenary_record(rng, r, &lines));
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let commissioning = Commissioning {
            traces: (0..12)
                .map(|_| catenary_record(&mut rng, [0.0; 3], &lines))
                .collect(),
        };
        // Load cells 1 % off (1σ, about 10 kN: the tension a 20 % stiffness loss
        // takes off at a fixed position) and 2 % noise; no other instrument error.
        let sensor = proto::sensor::SensorModel {
            noise_fraction: 0.02,
            tension_bias_fraction: 0.01,
            ..proto::sensor::SensorModel::perfect()
        };
        let mut config = config();
        config.features.catenary = true;
        let out =
            std::env::temp_dir().join(format!("moorfarm-commissioning-run-{}", std::process::id()));
        let mae = |m: &RunMetrics| {
            let t = m.test_lhs.as_ref().unwrap();
            t.lines.iter().map(|l| l.mae).sum::<f64>() / 3.0
        };
        // Each record through its own instruments, no commissioning.
        let measured: Vec<proto::Trace> = cases
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let t = proto::Trace {
                    dt_s: DT_S,
                    channels: channels(&truth, i)
                        .into_iter()
                        .map(<[f32]>::to_vec)
                        .collect(),
                };
                proto::sensor::measured(Some(&sensor), 3, t, c.kind, c.index)
            })
            .collect();
        let fractions: Vec<[f64; 3]> = cases.iter().map(|c| c.reductions).collect();
        let plain_data = Dataset::from_traces(&measured, &fractions).unwrap();
        let plain = RunInputs {
            data: &plain_data,
            cases: &cases,
            config: &config,
            lines: &lines,
            calibration: LHS / 2,
            seed: 5,
            platforms: None,
        };
        let (_, uncorrected, _) = run(&plain, &out.join("plain")).unwrap();
        let mut referenced = config.clone();
        referenced.features.commissioning = true;
        let platforms = RunInputs {
            data: &truth,
            config: &referenced,
            platforms: Some(Platforms {
                commissioning: &commissioning,
                sensor: Some(&sensor),
                sensor_seed: 3,
                records_per_platform: 3,
            }),
            ..plain
        };
        let (identifier, corrected, predictions) = run(&platforms, &out.join("platforms")).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        let (before, after) = (mae(&uncorrected), mae(&corrected));
        eprintln!("MAE {before:.2} points uncorrected, {after:.2} corrected");
        // The records are exact catenaries: once the offsets are off, what is left
        // is the 2 % noise and the commissioning seas' spread (it scored 0.07 points
        // against 7.5 uncorrected, the offsets' 10 kN being a 20 % loss at the
        // smallest reductions).
        assert!(
            after < 0.5 && before > 10.0 * after,
            "MAE {before} uncorrected, {after} corrected"
        );
        // An identifier referenced to commissioning refuses a record without its
        // platform's baseline.
        let lhs0 = cases
            .iter()
            .position(|c| c.id == predictions[0].id)
            .unwrap();
        assert!(matches!(
            identifier.identify(&channels(&truth, lhs0), None, DT_S),
            Err(super::super::features::FeatureError::NoCommissioning)
        ));
    }
}
