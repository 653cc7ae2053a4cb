//! The paper's figures regenerated from a campaign's data (SVG, plotters):
//! Fig. 5 (responses for several stiffness combinations), Fig. 6 (training history),
//! Fig. 7 (predicted vs actual on the LHS cases), Fig. 8 (cross-validation per fold),
//! the test error by sea state as a heat map over Hs × Tp, and the reliability diagram
//! of a model's intervals.

use proto::Trace;
use proto::identification::MonitoredRecord;
use proto::trace::CHANNEL_NAMES;
use proto::training::{CasePrediction, Reliability, SeaBin};
use sim::plot::{Cell, Panel, PlotError, Series, Style, heat_map_svg, svg_string};
use train::cv::CrossValidation;
use train::fit::EpochRecord;

/// Most points drawn per time series (the SVG stays small; 900 s at 0.05 s is 18,001).
const MAX_POINTS: usize = 1_500;
/// N → kN for the tension channels.
const KILO: f64 = 1e-3;
/// Index of the first tension channel.
const FIRST_TENSION: usize = 6;

/// Axis label of channel `c`.
fn channel_label(c: usize) -> String {
    let unit = match c {
        0..=2 => "m",
        3..=5 => "deg",
        _ => "kN",
    };
    format!("{} [{unit}]", CHANNEL_NAMES[c])
}

/// Fig. 5: the nine channels (3 × 3 panels) of each `(label, trace)`.
///
/// # Errors
/// Layout failure.
pub fn responses(cases: &[(String, &Trace)]) -> Result<String, PlotError> {
    let panels: Vec<Panel> = (0..CHANNEL_NAMES.len())
        .map(|c| {
            let mut p = Panel::new(CHANNEL_NAMES[c], "t [s]", channel_label(c));
            for (label, t) in cases {
                let stride = t.len().div_ceil(MAX_POINTS).max(1);
                let scale = if c >= FIRST_TENSION { KILO } else { 1.0 };
                let points = t.channels[c]
                    .iter()
                    .enumerate()
                    .step_by(stride)
                    .map(|(i, v)| (i as f64 * t.dt_s, f64::from(*v) * scale))
                    .collect();
                p = p.with(Series::new(label.clone(), points, Style::Line));
            }
            p
        })
        .collect();
    svg_string(&panels, 3, 1200, 900)
}

/// The test error by sea state: one cell per Hs × Tp bin, coloured by the MAE over
/// the lines, labelled `MAE (cases)`.
///
/// # Errors
/// No bins, or a layout failure.
pub fn sea_heat_map(bins: &[SeaBin], title: &str) -> Result<String, PlotError> {
    let cells: Vec<Cell> = bins
        .iter()
        .map(|b| Cell {
            x: b.tp_s,
            y: b.hs_m,
            value: b.mae,
            label: format!("{:.2} ({})", b.mae, b.cases),
        })
        .collect();
    heat_map_svg(title, "Tp [s]", "Hs [m]", &cells, 720, 480)
}

/// Fig. 6: training and validation loss per epoch (log10 of the MSE in %²).
///
/// # Errors
/// Layout failure.
pub fn history(history: &[EpochRecord]) -> Result<String, PlotError> {
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let train = history
        .iter()
        .map(|r| (r.epoch as f64, log(r.train_loss)))
        .collect();
    let val = history
        .iter()
        .map(|r| (r.epoch as f64, log(r.validation_loss)))
        .collect();
    let panel = Panel::new("training history", "epoch", "log10 MSE [%²]")
        .with(Series::new("training", train, Style::Line))
        .with(Series::new("validation", val, Style::Line));
    svg_string(&[panel], 1, 800, 420)
}

/// Fig. 7: predicted vs actual reduction per line on the LHS cases, R² in the titles.
///
/// # Errors
/// Layout failure.
pub fn predictions(predictions: &[CasePrediction], r2: [f64; 3]) -> Result<String, PlotError> {
    let panels: Vec<Panel> = (0..3)
        .map(|l| {
            let points: Vec<(f64, f64)> = predictions
                .iter()
                .map(|p| {
                    (
                        f64::from(p.actual_percent[l]),
                        f64::from(p.predicted_percent[l]),
                    )
                })
                .collect();
            let hi = points
                .iter()
                .flat_map(|p| [p.0, p.1])
                .fold(0.0_f64, f64::max);
            Panel::new(
                format!("line {} (R² = {:.4})", l + 1, r2[l]),
                "actual reduction [%]",
                "predicted reduction [%]",
            )
            .with(Series::new("LHS cases", points, Style::Markers))
            .with(Series::new(
                "ideal",
                vec![(0.0, 0.0), (hi, hi)],
                Style::Reference,
            ))
        })
        .collect();
    svg_string(&panels, 3, 1200, 420)
}

/// Fig. 8: MSE, MAE and R² of each fold per line.
///
/// # Errors
/// Layout failure.
pub fn cross_validation(cv: &CrossValidation) -> Result<String, PlotError> {
    let metric = |title: &str, unit: &str, pick: fn(&train::metrics::Scores) -> f64| {
        let mut p = Panel::new(title, "fold", unit);
        for l in 0..3 {
            let points = cv
                .folds
                .iter()
                .map(|f| (f.fold as f64, pick(&f.metrics.lines[l])))
                .collect();
            p = p.with(Series::new(
                format!("line {}", l + 1),
                points,
                Style::LineMarkers,
            ));
        }
        p
    };
    svg_string(
        &[
            metric("MSE", "MSE [%²]", |s| s.mse),
            metric("MAE", "MAE [%]", |s| s.mae),
            metric("R²", "R² [-]", |s| s.r2),
        ],
        3,
        1200,
        400,
    )
}

/// The reliability diagram of a model's intervals on test sets: observed against
/// nominal coverage per line (one series per `(set, points)`), beside the diagonal
/// of perfect calibration; and the mean interval width per nominal coverage.
///
/// # Errors
/// Layout failure.
pub fn reliability(sets: &[(String, &[Reliability])]) -> Result<String, PlotError> {
    let mut coverage = Panel::new(
        "reliability: observed against nominal coverage",
        "nominal coverage [-]",
        "observed coverage [-]",
    );
    let mut width = Panel::new(
        "interval width",
        "nominal coverage [-]",
        "mean width [points of reduction]",
    );
    for (name, points) in sets {
        for l in 0..3 {
            let label = format!("{name}, line {}", l + 1);
            coverage = coverage.with(Series::new(
                label.clone(),
                points.iter().map(|p| (p.nominal, p.observed[l])).collect(),
                Style::LineMarkers,
            ));
            width = width.with(Series::new(
                label,
                points
                    .iter()
                    .map(|p| (p.nominal, p.mean_width[l]))
                    .collect(),
                Style::LineMarkers,
            ));
        }
    }
    coverage = coverage.with(Series::new(
        "perfect calibration",
        vec![(0.0, 0.0), (1.0, 1.0)],
        Style::Reference,
    ));
    svg_string(&[coverage, width], 2, 1200, 480)
}

/// A long record followed window by window: per line the identified reduction at
/// each window's end with its 90 % interval, windows out of distribution marked
/// apart, and the truth (a step where the record has a damage event).
///
/// # Errors
/// Layout failure.
pub fn monitoring(record: &MonitoredRecord) -> Result<String, PlotError> {
    let windows = &record.monitoring.windows;
    let end = windows.last().map_or(0.0, |w| w.end_s);
    let before = record.reductions.as_fractions().map(|r| 100.0 * r);
    let after = record
        .damage_step
        .map_or(record.reductions, |d| d.after(&record.reductions))
        .as_fractions()
        .map(|r| 100.0 * r);
    let panels: Vec<Panel> = (0..3)
        .map(|l| {
            let pick = |ood: bool, f: fn(&proto::identification::LineIdentification) -> f64| {
                windows
                    .iter()
                    .filter(|w| w.identification.out_of_distribution == ood)
                    .map(|w| (w.end_s, f(&w.identification.lines[l])))
                    .collect::<Vec<_>>()
            };
            let all = |f: fn(&proto::identification::LineIdentification) -> f64| {
                windows
                    .iter()
                    .map(|w| (w.end_s, f(&w.identification.lines[l])))
                    .collect::<Vec<_>>()
            };
            let truth = match record.damage_step {
                Some(d) => vec![
                    (0.0, before[l]),
                    (d.at_s, before[l]),
                    (d.at_s, after[l]),
                    (end, after[l]),
                ],
                None => vec![(0.0, before[l]), (end, before[l])],
            };
            Panel::new(
                format!("line {}", l + 1),
                "end of window [s]",
                "stiffness reduction [%]",
            )
            .with(Series::new(
                "identified",
                pick(false, |x| x.percent),
                Style::LineMarkers,
            ))
            .with(Series::new("90 % lower", all(|x| x.lower), Style::Line))
            .with(Series::new("90 % upper", all(|x| x.upper), Style::Line))
            .with(Series::new(
                "out of distribution",
                pick(true, |x| x.percent),
                Style::Markers,
            ))
            .with(Series::new("truth", truth, Style::Reference))
        })
        .collect();
    svg_string(&panels, 3, 1200, 420)
}
