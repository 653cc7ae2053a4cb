//! Regression metrics of the paper (eqs. 11a–c), per line and overall.
//!
//! ```text
//! MSE = (1/n) Σ (y − ŷ)²      MAE = (1/n) Σ |y − ŷ|      R² = 1 − Σ (y − ŷ)² / Σ (y − ȳ)²
//! ```
//! "Overall" pools every line's values into one set of n·3 pairs (R² about the pooled
//! mean), as the paper's Table 3 reports a single overall figure. The types are the
//! training contract's (`proto::training`); this module computes them.

pub use proto::training::{
    DETECTION_LEVELS_PERCENT, Detection, INTACT_BELOW_PERCENT, Metrics, SEA_BIN_HS_M, SEA_BIN_TP_S,
    Scores, SeaBin, Uncertainty,
};

use crate::model::OUTPUTS;

/// Scores of `(actual, predicted)` pairs; R² is NaN when the actual values are all
/// equal.
pub fn scores(pairs: impl Iterator<Item = (f64, f64)> + Clone) -> Scores {
    let n = pairs.clone().count().max(1) as f64;
    let mean = pairs.clone().map(|p| p.0).sum::<f64>() / n;
    let (mut se, mut ae, mut tot) = (0.0, 0.0, 0.0);
    for (y, p) in pairs {
        se += (y - p) * (y - p);
        ae += (y - p).abs();
        tot += (y - mean) * (y - mean);
    }
    Scores {
        mse: se / n,
        mae: ae / n,
        r2: if tot > 0.0 { 1.0 - se / tot } else { f64::NAN },
    }
}

/// Per-line and overall scores of `actual` vs `predicted` rows.
pub fn metrics(actual: &[[f32; OUTPUTS]], predicted: &[[f32; OUTPUTS]]) -> Metrics {
    let pairs = |l: usize| {
        actual
            .iter()
            .zip(predicted)
            .map(move |(a, p)| (f64::from(a[l]), f64::from(p[l])))
    };
    Metrics {
        lines: std::array::from_fn(|l| scores(pairs(l))),
        overall: scores((0..OUTPUTS).flat_map(pairs)),
        detection: Some(DETECTION_LEVELS_PERCENT.map(|level| {
            let (intact_records, platform_false_alarm_rate) =
                intact_platforms(actual, predicted, level);
            Detection {
                intact_records,
                platform_false_alarm_rate,
                ..detection((0..OUTPUTS).flat_map(pairs), level)
            }
        })),
        uncertainty: None,
    }
}

/// Errors by sea state: `(hs_m, tp_s, actual, predicted)` per case grouped into
/// [`SEA_BIN_HS_M`] × [`SEA_BIN_TP_S`] bins, ordered by Hs then Tp; empty bins are left
/// out.
pub fn by_sea_state(cases: &[(f64, f64, [f32; OUTPUTS], [f32; OUTPUTS])]) -> Vec<SeaBin> {
    let mut bins: std::collections::BTreeMap<(i64, i64), (usize, f64, f64)> =
        std::collections::BTreeMap::new();
    for (hs, tp, actual, predicted) in cases {
        let key = (
            (hs / SEA_BIN_HS_M).floor() as i64,
            (tp / SEA_BIN_TP_S).floor() as i64,
        );
        let entry = bins.entry(key).or_insert((0, 0.0, 0.0));
        entry.0 += 1;
        for (a, p) in actual.iter().zip(predicted) {
            let e = f64::from((a - p).abs());
            entry.1 += e;
            entry.2 = entry.2.max(e);
        }
    }
    bins.into_iter()
        .map(|((h, t), (n, sum, max))| SeaBin {
            hs_m: [h as f64 * SEA_BIN_HS_M, (h + 1) as f64 * SEA_BIN_HS_M],
            tp_s: [t as f64 * SEA_BIN_TP_S, (t + 1) as f64 * SEA_BIN_TP_S],
            cases: n,
            mae: sum / (n * OUTPUTS) as f64,
            max_error: max,
        })
        .collect()
}

/// The records whose every line is intact (true reduction below
/// [`INTACT_BELOW_PERCENT`]), and the share of them with any line flagged at
/// `level_percent` (predicted at least half of it): how often an intact platform is
/// called damaged. NaN without intact records.
pub fn intact_platforms(
    actual: &[[f32; OUTPUTS]],
    predicted: &[[f32; OUTPUTS]],
    level_percent: f64,
) -> (usize, f64) {
    let decision = level_percent / 2.0;
    let (mut intact, mut flagged) = (0_usize, 0_usize);
    for (a, p) in actual.iter().zip(predicted) {
        if a.iter().all(|&r| f64::from(r) < INTACT_BELOW_PERCENT) {
            intact += 1;
            if p.iter().any(|&r| f64::from(r) >= decision) {
                flagged += 1;
            }
        }
    }
    (intact, share(flagged, intact))
}

/// `part / of`; NaN when `of` is 0 (a rate over nothing is undefined, serialised as
/// `null`).
pub(crate) fn share(part: usize, of: usize) -> f64 {
    if of == 0 {
        f64::NAN
    } else {
        part as f64 / of as f64
    }
}

/// Detection at `level_percent` of `(actual, predicted)` reductions [%] (see
/// [`Detection`]); the ROC AUC is the Mann–Whitney probability that a damaged line
/// scores above an intact one (ties count half).
pub fn detection(pairs: impl Iterator<Item = (f64, f64)>, level_percent: f64) -> Detection {
    let decision = level_percent / 2.0;
    let (mut damaged, mut intact) = (Vec::new(), Vec::new());
    for (actual, predicted) in pairs {
        if actual >= level_percent {
            damaged.push(predicted);
        } else if actual < INTACT_BELOW_PERCENT {
            intact.push(predicted);
        }
    }
    let flagged = |v: &[f64]| share(v.iter().filter(|&&p| p >= decision).count(), v.len());
    let roc_auc = if damaged.is_empty() || intact.is_empty() {
        f64::NAN
    } else {
        let mut sorted = intact.clone();
        sorted.sort_by(f64::total_cmp);
        let wins: f64 = damaged
            .iter()
            .map(|&d| {
                let below = sorted.partition_point(|&x| x < d);
                let ties = sorted.partition_point(|&x| x <= d) - below;
                below as f64 + 0.5 * ties as f64
            })
            .sum();
        wins / (damaged.len() as f64 * intact.len() as f64)
    };
    Detection {
        level_percent,
        decision_percent: decision,
        damaged: damaged.len(),
        intact: intact.len(),
        recall: flagged(&damaged),
        false_alarm_rate: flagged(&intact),
        roc_auc,
        intact_records: 0,
        platform_false_alarm_rate: f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_undefined_r2_survives_json() {
        let s = scores([(2.0, 1.0), (2.0, 3.0)].into_iter());
        assert!(s.r2.is_nan());
        let text = serde_json::to_string(&s).unwrap();
        assert!(text.contains("\"r2\":null"), "{text}");
        let back: Scores = serde_json::from_str(&text).unwrap();
        assert!(back.r2.is_nan());
        assert_eq!((back.mse, back.mae), (1.0, 1.0));
    }

    #[test]
    fn detection_counts_flags_and_ranks() {
        // Damaged at 10 %: 30, 12, 9 → only 30 and 12 (9 is neither damaged nor intact).
        // Intact (< 5 %): 0, 2, 4.
        let pairs = [
            (30.0, 28.0),
            (12.0, 4.0),
            (9.0, 50.0),
            (0.0, 1.0),
            (2.0, 6.0),
            (4.0, 3.0),
        ];
        let d = detection(pairs.into_iter(), 10.0);
        assert_eq!((d.damaged, d.intact, d.decision_percent), (2, 3, 5.0));
        assert_eq!(d.recall, 0.5, "12 % predicted at 4 % is missed");
        assert!(
            (d.false_alarm_rate - 1.0 / 3.0).abs() < 1e-12,
            "2 % predicted at 6 %"
        );
        // Ranks: 28 beats all three intact scores (1, 6, 3); 4 beats 1 and 3: 5 of 6.
        assert!((d.roc_auc - 5.0 / 6.0).abs() < 1e-12);
        let perfect = detection([(20.0, 20.0), (0.0, 0.0)].into_iter(), 20.0);
        assert_eq!(
            (perfect.recall, perfect.false_alarm_rate, perfect.roc_auc),
            (1.0, 0.0, 1.0)
        );
        let none = detection([(20.0, 20.0)].into_iter(), 20.0);
        assert!(none.false_alarm_rate.is_nan() && none.roc_auc.is_nan());
        // Without intact lines the undefined figures survive JSON as null.
        let text = serde_json::to_string(&none).unwrap();
        let back: Detection = serde_json::from_str(&text).unwrap();
        assert!(back.roc_auc.is_nan() && back.recall == 1.0);
    }

    #[test]
    fn an_intact_platform_is_flagged_when_any_line_is() {
        let actual = [
            [0.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [0.0, 30.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let predicted = [
            [1.0, 0.0, 6.0],
            [0.0, 4.0, 0.0],
            [0.0, 28.0, 0.0],
            [2.0, 3.0, 4.9],
        ];
        // Three intact platforms (the third record has a damaged line); the first has
        // a line predicted at 6 % ≥ 5 %, the other two none.
        let (n, share) = intact_platforms(&actual, &predicted, 10.0);
        assert_eq!(n, 3);
        assert!((share - 1.0 / 3.0).abs() < 1e-12);
        let m = metrics(&actual, &predicted);
        let d = m.detection.unwrap();
        assert_eq!((d[0].intact_records, d[1].intact_records), (3, 3));
        assert_eq!(d[1].platform_false_alarm_rate, 0.0, "none reaches 10 %");
        let text = serde_json::to_string(&d[0]).unwrap();
        let back: Detection = serde_json::from_str(&text).unwrap();
        assert_eq!(back.intact_records, 3);
        let (none, undefined) = intact_platforms(&actual[2..3], &predicted[2..3], 10.0);
        assert!(none == 0 && undefined.is_nan());
    }

    #[test]
    fn sea_bins_group_and_average() {
        let a = [10.0, 20.0, 30.0];
        let bins = by_sea_state(&[
            (2.5, 7.0, a, [11.0, 20.0, 30.0]),
            (3.9, 6.1, a, [10.0, 17.0, 30.0]),
            (6.0, 13.0, a, [10.0, 20.0, 36.0]),
        ]);
        assert_eq!(bins.len(), 2);
        assert_eq!(
            (bins[0].hs_m, bins[0].tp_s, bins[0].cases),
            ([2.0, 4.0], [6.0, 8.0], 2)
        );
        assert!((bins[0].mae - 4.0 / 6.0).abs() < 1e-12);
        assert_eq!(bins[0].max_error, 3.0);
        assert_eq!(
            (bins[1].hs_m, bins[1].tp_s, bins[1].max_error),
            ([6.0, 8.0], [12.0, 14.0], 6.0)
        );
    }

    #[test]
    fn hand_computed_values() {
        // y = [10, 20, 30], ŷ = [12, 18, 33]: errors 2, −2, 3.
        // MSE = (4 + 4 + 9)/3 = 17/3, MAE = 7/3, ȳ = 20, SS_tot = 200, R² = 1 − 17/200.
        let s = scores([(10.0, 12.0), (20.0, 18.0), (30.0, 33.0)].into_iter());
        assert!((s.mse - 17.0 / 3.0).abs() < 1e-12);
        assert!((s.mae - 7.0 / 3.0).abs() < 1e-12);
        assert!((s.r2 - (1.0 - 17.0 / 200.0)).abs() < 1e-12);
    }

    #[test]
    fn perfect_and_mean_predictions() {
        let actual = [[0.0, 10.0, 50.0], [30.0, 20.0, 70.0], [60.0, 90.0, 10.0]];
        let m = metrics(&actual, &actual);
        assert_eq!(m.overall.mse, 0.0);
        assert!(m.lines.iter().all(|s| s.r2 == 1.0));
        // Predicting each line's mean gives R² = 0 for that line.
        let means = [[30.0, 40.0, 130.0 / 3.0]; 3];
        let m = metrics(&actual, &means);
        assert!(m.lines.iter().all(|s| s.r2.abs() < 1e-6), "{m:?}");
        // Overall pools the nine pairs: hand check of the MAE.
        let mae: f64 = actual
            .iter()
            .zip(&means)
            .flat_map(|(a, p)| a.iter().zip(p).map(|(x, y)| f64::from((x - y).abs())))
            .sum::<f64>()
            / 9.0;
        assert!((m.overall.mae - mae).abs() < 1e-9);
    }
}
