//! The report's comparison of the two identifiers trained on one campaign: the
//! paper's CNN and the physics-guided identifier, scored under the same protocol
//! (same records, instruments, sensor seed and test sets), beside the published
//! numbers; then the physics identifier's intervals — their coverage against the
//! nominal one (a reliability diagram) and their widths.

use proto::training::{CasePrediction, Metrics, TestSetScores, TrainingRun};
use train::cv::{PAPER_TABLE_3, PUBLISHED_UNSEEN_WAVE_R2};

use super::doc::Block;
use super::figures;

/// Name of the LHS test set in the tables.
const LHS_NAME: &str = "LHS (in the envelope, unseen seas)";

fn fmt_r2(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "—".into()
    }
}

fn percent(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1} %", 100.0 * v)
    } else {
        "—".into()
    }
}

/// The test sets of a run: the LHS cases first, then the named sets.
fn sets(run: &TrainingRun) -> Vec<(String, usize, Metrics)> {
    let Some(m) = run.metrics.as_ref().map(|m| &m.run) else {
        return Vec::new();
    };
    let lhs_cases = m.test_lhs_by_sea.iter().map(|b| b.cases).sum::<usize>();
    let mut out: Vec<(String, usize, Metrics)> = m
        .test_lhs
        .iter()
        .map(|t| (LHS_NAME.to_owned(), lhs_cases, *t))
        .collect();
    out.extend(
        m.test_sets
            .iter()
            .map(|t: &TestSetScores| (t.name.clone(), t.cases, t.metrics)),
    );
    out
}

/// One row of the comparison: identifier, set, cases, R² per line, MAE, coverage,
/// width, detection at 10 %, out-of-distribution share.
fn row(identifier: &str, set: &str, cases: usize, m: &Metrics) -> Vec<String> {
    let u = m.uncertainty.as_ref();
    let d10 = m.detection.map(|d| d[0]);
    let per_line =
        |v: [f64; 3], f: fn(f64) -> String| v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(" / ");
    vec![
        identifier.to_owned(),
        set.to_owned(),
        if cases > 0 {
            cases.to_string()
        } else {
            "—".into()
        },
        fmt_r2(m.lines[0].r2),
        fmt_r2(m.lines[1].r2),
        fmt_r2(m.lines[2].r2),
        format!("{:.2}", m.overall.mae),
        u.map_or_else(
            || "—".into(),
            |u| per_line(u.coverage, |x| format!("{x:.2}")),
        ),
        u.map_or_else(
            || "—".into(),
            |u| per_line(u.mean_width, |x| format!("{x:.1}")),
        ),
        d10.map_or_else(|| "—".into(), |d| percent(d.recall)),
        d10.map_or_else(|| "—".into(), |d| percent(d.false_alarm_rate)),
        d10.map_or_else(|| "—".into(), |d| percent(d.platform_false_alarm_rate)),
        u.and_then(|u| u.verdict).map_or_else(
            || "—".into(),
            |v| {
                [v.recall, v.false_alarm_rate, v.platform_false_alarm_rate]
                    .map(percent)
                    .join(" / ")
            },
        ),
        u.map_or_else(|| "—".into(), |u| percent(u.out_of_distribution_share)),
    ]
}

/// The CNN's scores on the LHS cases the physics identifier was tested on (from the
/// two runs' `predictions.json`), where the two sets differ.
fn on_the_same_cases(
    cnn_dir: &std::path::Path,
    physics_dir: &std::path::Path,
) -> Option<(usize, Metrics)> {
    let read = |dir: &std::path::Path| -> Vec<CasePrediction> {
        train::artifacts::read_json(&dir.join("predictions.json")).unwrap_or_default()
    };
    let (cnn, physics) = (read(cnn_dir), read(physics_dir));
    let tested: std::collections::HashSet<i64> = physics.iter().map(|p| p.id).collect();
    let same: Vec<&CasePrediction> = cnn.iter().filter(|p| tested.contains(&p.id)).collect();
    if same.is_empty() || same.len() == cnn.len() {
        return None;
    }
    let actual: Vec<[f32; 3]> = same.iter().map(|p| p.actual_percent).collect();
    let predicted: Vec<[f32; 3]> = same.iter().map(|p| p.predicted_percent).collect();
    Some((same.len(), train::metrics::metrics(&actual, &predicted)))
}

/// Mean R² per line of the paper's Table 3 (five folds of one wave train).
fn paper_table_3_r2() -> [f64; 3] {
    std::array::from_fn(|l| {
        PAPER_TABLE_3.iter().map(|f| f[6 + l]).sum::<f64>() / PAPER_TABLE_3.len() as f64
    })
}

/// Appends the comparison of `cnn` and `physics` (both done runs of one campaign).
///
/// # Errors
/// A figure's layout failure.
pub fn section(
    blocks: &mut Vec<Block>,
    (cnn, cnn_dir): (&TrainingRun, &std::path::Path),
    (physics, physics_dir): (&TrainingRun, &std::path::Path),
) -> anyhow::Result<()> {
    blocks.push(Block::Heading(2, "Both identifiers, one protocol".into()));
    blocks.push(Block::Para(format!(
        "The paper's CNN (training run {}) and the physics-guided identifier (training run {}: per-line motion-to-tension transfer functions, mean tensions and offsets, the tension deficit below the intact line's catenary and the catenary stiffness that fits the tensions — the Gaussian process's prior mean, one per line —, split-conformal 90 % intervals; docs/identification.md) on the same records read through the same instruments, scored on the same test sets. Coverage: share of truths inside the 90 % interval, lines 1/2/3; width: its mean, in points of reduction; detection: a line at or above 10 % reduction against lines below 5 %, flagged from a predicted 5 %; intact platforms called damaged: records whose every line is below 5 % with any line flagged; verdict: the same three figures for the lines the identifier's verdict names damaged (at a probability of damage calibrated for 99 % recall on the calibration set); flagged: records the identifier calls out of distribution.",
        cnn.id, physics.id
    )));
    if let Some(c) = physics.request.commissioning {
        blocks.push(Block::Para(format!(
            "The physics identifier's platforms are commissioned: each record is a platform whose instruments' constant offsets it shares with {} intact records of campaign {} (other seas of the envelope; those of tested platforms never commission a trained one), and its tensions are taken less each load cell's offset as those records show it — the mean deficit below the intact line's catenary. The CNN reads each record through instruments of its own, uncorrected.",
            c.records_per_platform, c.campaign_id
        )));
    }
    let mut rows = Vec::new();
    for (name, run) in [("CNN", cnn), ("physics", physics)] {
        for (set, cases, m) in sets(run) {
            rows.push(row(name, &set, cases, &m));
        }
    }
    // The physics identifier calibrates on part of the LHS cases and tests on the
    // rest: the CNN on exactly those, for a comparison on the same records.
    if let Some((n, m)) = on_the_same_cases(cnn_dir, physics_dir) {
        rows.insert(
            1,
            row("CNN", "LHS, the physics identifier's test cases", n, &m),
        );
    }
    blocks.push(Block::Table(
        [
            "identifier",
            "test set",
            "cases",
            "R² line 1",
            "R² line 2",
            "R² line 3",
            "MAE [%]",
            "90 % coverage",
            "width [points]",
            "recall ≥ 10 %",
            "false alarms",
            "intact platforms called damaged",
            "verdict: recall / false alarms / intact platforms",
            "flagged",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows,
    ));
    let mut published = vec![{
        let mut r = vec!["the paper's CNN, Table 3 (mean of 5 folds, one wave train)".to_owned()];
        r.extend(paper_table_3_r2().iter().map(|v| fmt_r2(*v)));
        r
    }];
    for (name, r2) in PUBLISHED_UNSEEN_WAVE_R2 {
        let mut r = vec![format!("{name}, unseen wave conditions")];
        r.extend(r2.iter().map(|v| fmt_r2(*v)));
        published.push(r);
    }
    blocks.push(Block::Para(
        "Published, for scale (other data sets: the paper's in the one wave train it trained on; the follow-up on another platform; docs/identification.md):".into(),
    ));
    blocks.push(Block::Table(
        ["R²", "line 1", "line 2", "line 3"]
            .map(str::to_owned)
            .to_vec(),
        published,
    ));
    let physics_sets: Vec<(String, Vec<proto::training::Reliability>)> = sets(physics)
        .into_iter()
        .filter_map(|(name, _, m)| {
            m.uncertainty
                .and_then(|u| u.reliability)
                .map(|r| (name, r.to_vec()))
        })
        .collect();
    if let Some((lhs_name, lhs)) = physics_sets.first() {
        blocks.push(Block::Heading(
            3,
            "The physics identifier's intervals".into(),
        ));
        blocks.push(Block::Para(
            "Observed against nominal coverage of the central intervals of its calibrated predictive distribution (the 90 % one is the split-conformal interval; the others scale it as a normal distribution would), and their mean widths. On the diagonal the intervals mean what they say; below it they are too narrow.".into(),
        ));
        let refs: Vec<(String, &[proto::training::Reliability])> = physics_sets
            .iter()
            .map(|(n, r)| (n.clone(), r.as_slice()))
            .collect();
        blocks.push(Block::Figure(
            "reliability.svg".into(),
            "Reliability diagram and interval widths of the physics identifier, per test set and line.".into(),
            figures::reliability(&refs)?,
        ));
        blocks.push(Block::Para(format!("{lhs_name}:")));
        blocks.push(Block::Table(
            [
                "nominal",
                "observed line 1",
                "observed line 2",
                "observed line 3",
                "width line 1",
                "width line 2",
                "width line 3",
            ]
            .map(str::to_owned)
            .to_vec(),
            lhs.iter()
                .map(|p| {
                    let mut r = vec![format!("{:.2}", p.nominal)];
                    r.extend(p.observed.iter().map(|v| format!("{v:.3}")));
                    r.extend(p.mean_width.iter().map(|v| format!("{v:.2}")));
                    r
                })
                .collect(),
        ));
    }
    Ok(())
}

/// The onset the truth gives a line [s]: 0 when it starts at or above the damage
/// level, the damage event's time when the event takes it there, `None` otherwise.
fn true_onset(record: &proto::identification::MonitoredRecord, line: usize) -> Option<f64> {
    let level = proto::identification::DAMAGE_LEVEL_PERCENT / 100.0;
    let before = record.reductions.as_fractions()[line];
    if before >= level {
        return Some(0.0);
    }
    record
        .damage_step
        .filter(|d| d.after(&record.reductions).as_fractions()[line] >= level)
        .map(|d| d.at_s)
}

fn onset_cell(s: Option<f64>) -> String {
    s.map_or_else(|| "—".into(), |s| format!("{s:.0} s"))
}

/// Appends the monitoring of long records: the first record whose damage event
/// weakens a line drawn window by window, and every record's onsets against the
/// truth's.
///
/// # Errors
/// A figure's layout failure.
pub fn monitoring(
    blocks: &mut Vec<Block>,
    records: &[proto::identification::MonitoredRecord],
) -> anyhow::Result<()> {
    let Some(first) = records
        .iter()
        .find(|r| {
            r.damage_step
                .is_some_and(|d| d.after(&r.reductions) != r.reductions)
        })
        .or_else(|| records.first())
    else {
        return Ok(());
    };
    blocks.push(Block::Heading(2, "Monitoring a platform's life".into()));
    let window = first.monitoring.window_s;
    blocks.push(Block::Para(format!(
        "Long records the physics identifier followed window by window ({window:.0} s windows, {:.0} s apart; `train monitor`, `POST /v1/models/{{id}}/monitor`). A line's onset is the start of the first window from which it is judged damaged (P ≥ ½ at ≥ {:.0} % reduction) in every later window; windows flagged out of distribution — those a damage event cuts in two are no stationary record — do not count.",
        first.monitoring.step_s,
        proto::identification::DAMAGE_LEVEL_PERCENT
    )));
    let step = first.damage_step.map_or_else(
        || "no damage event".to_owned(),
        |d| {
            format!(
                "lines {} from {:.0} s",
                super::label(d.after(&first.reductions).as_fractions()),
                d.at_s
            )
        },
    );
    blocks.push(Block::Figure(
        "monitoring.svg".into(),
        format!(
            "Case {} ({}): lines {} at the start, {step}; the identified reduction at each window's end, its 90 % interval, and the truth.",
            first.case_id,
            first.name,
            super::label(first.reductions.as_fractions())
        ),
        figures::monitoring(first)?,
    ));
    let rows = records
        .iter()
        .map(|r| {
            let mut row = vec![
                r.case_id.to_string(),
                super::label(r.reductions.as_fractions()),
                r.damage_step.map_or_else(
                    || "—".into(),
                    |d| {
                        format!(
                            "{} at {:.0} s",
                            super::label(d.after(&r.reductions).as_fractions()),
                            d.at_s
                        )
                    },
                ),
            ];
            for l in 0..3 {
                row.push(format!(
                    "{} / {}",
                    onset_cell(true_onset(r, l)),
                    onset_cell(r.monitoring.onset_s[l])
                ));
            }
            row
        })
        .collect();
    blocks.push(Block::Table(
        [
            "case",
            "start",
            "damage event",
            "line 1 onset: true / found",
            "line 2",
            "line 3",
        ]
        .map(str::to_owned)
        .to_vec(),
        rows,
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_mean_r2_is_the_mean_of_its_folds() {
        // Table 3's R² columns are all ≥ 0.999 (the paper: one wave train).
        let r2 = paper_table_3_r2();
        assert!(r2.iter().all(|v| (0.999..=1.0).contains(v)), "{r2:?}");
        assert!(
            (r2[0]
                - (0.9992
                    + PAPER_TABLE_3[1][6]
                    + PAPER_TABLE_3[2][6]
                    + PAPER_TABLE_3[3][6]
                    + PAPER_TABLE_3[4][6])
                    / 5.0)
                .abs()
                < 1e-12
        );
    }
}
