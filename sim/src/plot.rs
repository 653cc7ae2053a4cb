//! SVG figures (plotters' SVG backend: no system fonts or libraries needed), shared
//! by `moorsim convergence --plot` and the coordinator's report.
//!
//! A figure is a grid of [`Panel`]s; each panel is an x–y chart of [`Series`] drawn as
//! lines, markers or both. Ranges are padded automatically; non-finite points are
//! skipped.

use std::path::Path;

use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line through the points, with a marker at each.
    LineMarkers,
    /// A line only (long time series).
    Line,
    /// Markers only (scatter plots).
    Markers,
    /// A thin dashed-looking grey line (reference curves such as y = x).
    Reference,
}

/// One named series of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A series of `points` named `name`.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
        }
    }
}

/// One figure panel: a titled x–y chart of one or more series.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
}

impl Panel {
    /// A panel without series yet.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
        }
    }

    /// Adds a series.
    #[must_use]
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
}

/// A figure that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(String);

fn plot_err(e: impl std::fmt::Display) -> PlotError {
    PlotError(e.to_string())
}

/// Colours of successive series (matplotlib's first ones, for familiarity).
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];
/// Reference-curve colour.
const GREY: RGBColor = RGBColor(130, 130, 130);
/// Panel title font size [px].
const TITLE_PX: u32 = 17;
/// Series beyond this many points are drawn without markers.
const MARKER_LIMIT: usize = 400;

/// Padded range of `values` (never empty).
pub fn padded_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    panels: &[Panel],
    columns: usize,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(plot_err)?;
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let areas = root.split_evenly((rows, columns));
    for (panel, area) in panels.iter().zip(areas) {
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let xs = padded_range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        let ys = padded_range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1)),
        );
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", TITLE_PX))
            .margin(10)
            .x_label_area_size(38)
            .y_label_area_size(62)
            .build_cartesian_2d(xs, ys)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .draw()
            .map_err(plot_err)?;
        let mut coloured = 0usize;
        for s in &panel.series {
            let colour = if s.style == Style::Reference {
                GREY
            } else {
                coloured += 1;
                COLOURS[(coloured - 1) % COLOURS.len()]
            };
            let points: Vec<(f64, f64)> = s.points.iter().filter(finite).copied().collect();
            let line = matches!(s.style, Style::Line | Style::LineMarkers | Style::Reference);
            let markers = matches!(s.style, Style::Markers)
                || (s.style == Style::LineMarkers && points.len() <= MARKER_LIMIT);
            let width = if s.style == Style::Reference { 1 } else { 2 };
            if line {
                chart
                    .draw_series(LineSeries::new(
                        points.iter().copied(),
                        colour.stroke_width(width),
                    ))
                    .map_err(plot_err)?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour));
            }
            if markers {
                let drawn = chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, 3, colour.filled())))
                    .map_err(plot_err)?;
                if !line {
                    drawn
                        .label(s.name.clone())
                        .legend(move |(x, y)| Circle::new((x + 8, y), 3, colour.filled()));
                }
            }
        }
        if panel.series.len() > 1 {
            chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.85))
                .draw()
                .map_err(plot_err)?;
        }
    }
    root.present().map_err(plot_err)
}

/// The figure as SVG text: `panels` in a grid of `columns`, `width × height` pixels.
///
/// # Errors
/// plotters cannot lay the figure out (e.g. a zero size).
pub fn svg_string(
    panels: &[Panel],
    columns: usize,
    width: u32,
    height: u32,
) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        draw(&root, panels, columns)?;
    }
    Ok(out)
}

/// Writes the figure of [`svg_string`] to `path`.
///
/// # Errors
/// Layout failure or an unwritable path.
pub fn write_svg(
    path: &Path,
    panels: &[Panel],
    columns: usize,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let svg = svg_string(panels, columns, width, height)?;
    std::fs::write(path, svg).map_err(|e| PlotError(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_has_one_caption_per_panel_and_skips_non_finite_points() {
        let panels = vec![
            Panel::new("first", "x", "y").with(Series::new(
                "a",
                vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)],
                Style::LineMarkers,
            )),
            Panel::new("second", "x", "y")
                .with(Series::new(
                    "b",
                    vec![(0.0, 0.0), (1.0, 1.0)],
                    Style::Markers,
                ))
                .with(Series::new(
                    "ideal",
                    vec![(0.0, 0.0), (1.0, 1.0)],
                    Style::Reference,
                )),
        ];
        let svg = svg_string(&panels, 2, 800, 300).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("first") && svg.contains("second"));
        assert!(!svg.contains("NaN"));
        assert!(svg.contains("ideal"), "legend of the second panel");
        assert!(svg.matches("<polyline").count() >= 2, "two lines drawn");
    }

    #[test]
    fn ranges_are_padded_and_never_empty() {
        let r = padded_range([1.0, 3.0].into_iter());
        assert!(r.start < 1.0 && r.end > 3.0);
        let e = padded_range(std::iter::empty());
        assert_eq!(e, 0.0..1.0);
        let one = padded_range([5.0].into_iter());
        assert!(one.start < 5.0 && one.end > 5.0);
    }
}
