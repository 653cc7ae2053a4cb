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

/// One cell of a heat map: its x and y ranges, its value and the text written in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// x range `[from, to)`.
    pub x: [f64; 2],
    /// y range `[from, to)`.
    pub y: [f64; 2],
    /// The value that sets its colour.
    pub value: f64,
    /// Written at its centre.
    pub label: String,
}

/// Pale yellow (the smallest value) to dark red (the largest): ColorBrewer's YlOrRd
/// end points.
const HEAT_LOW: (u8, u8, u8) = (255, 255, 204);
const HEAT_HIGH: (u8, u8, u8) = (189, 0, 38);
/// Font size of the cell labels [px].
const CELL_LABEL_PX: u32 = 14;

fn heat_colour(share: f64) -> RGBColor {
    let t = if share.is_finite() {
        share.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mix = |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))).round() as u8;
    RGBColor(
        mix(HEAT_LOW.0, HEAT_HIGH.0),
        mix(HEAT_LOW.1, HEAT_HIGH.1),
        mix(HEAT_LOW.2, HEAT_HIGH.2),
    )
}

/// A heat map as SVG text: each cell a rectangle coloured by its value from the
/// smallest (pale) to the largest (dark red), its label at its centre; `title` should
/// say what the colour means.
///
/// # Errors
/// No cells, or plotters cannot lay the figure out.
pub fn heat_map_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    cells: &[Cell],
    width: u32,
    height: u32,
) -> Result<String, PlotError> {
    if cells.is_empty() {
        return Err(PlotError("a heat map needs at least one cell".into()));
    }
    let fold = |f: fn(&Cell) -> f64, min: bool| {
        cells.iter().map(f).fold(
            if min {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            |a, b| {
                if min { a.min(b) } else { a.max(b) }
            },
        )
    };
    let (x0, x1) = (fold(|c| c.x[0], true), fold(|c| c.x[1], false));
    let (y0, y1) = (fold(|c| c.y[0], true), fold(|c| c.y[1], false));
    let finite: Vec<f64> = cells
        .iter()
        .map(|c| c.value)
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", TITLE_PX))
            .margin(10)
            .x_label_area_size(38)
            .y_label_area_size(62)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(plot_err)?;
        chart
            .draw_series(cells.iter().map(|c| {
                Rectangle::new(
                    [(c.x[0], c.y[0]), (c.x[1], c.y[1])],
                    heat_colour((c.value - lo) / span).filled(),
                )
            }))
            .map_err(plot_err)?;
        chart
            .draw_series(cells.iter().map(|c| {
                Rectangle::new([(c.x[0], c.y[0]), (c.x[1], c.y[1])], WHITE.stroke_width(2))
            }))
            .map_err(plot_err)?;
        let font = ("sans-serif", CELL_LABEL_PX).into_font().color(&BLACK).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        chart
            .draw_series(cells.iter().map(|c| {
                Text::new(
                    c.label.clone(),
                    (0.5 * (c.x[0] + c.x[1]), 0.5 * (c.y[0] + c.y[1])),
                    font.clone(),
                )
            }))
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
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
    fn a_heat_map_colours_its_cells_from_pale_to_dark_and_labels_them() {
        let cells = vec![
            Cell {
                x: [6.0, 8.0],
                y: [2.0, 4.0],
                value: 0.5,
                label: "0.50 (3)".into(),
            },
            Cell {
                x: [8.0, 10.0],
                y: [2.0, 4.0],
                value: 2.5,
                label: "2.50 (7)".into(),
            },
            Cell {
                x: [8.0, 10.0],
                y: [4.0, 6.0],
                value: 1.5,
                label: "1.50 (1)".into(),
            },
        ];
        let svg = heat_map_svg("MAE [%]", "Tp [s]", "Hs [m]", &cells, 600, 400).unwrap();
        assert!(svg.starts_with("<svg"));
        for c in &cells {
            assert!(svg.contains(&c.label), "{}", c.label);
        }
        // The smallest value gets the pale end, the largest the dark end, the middle
        // one halfway.
        let hex = |c: RGBColor| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        assert!(svg.contains(&hex(RGBColor(HEAT_LOW.0, HEAT_LOW.1, HEAT_LOW.2))));
        assert!(svg.contains(&hex(RGBColor(HEAT_HIGH.0, HEAT_HIGH.1, HEAT_HIGH.2))));
        assert!(svg.contains(&hex(heat_colour(0.5))));
        assert!(heat_map_svg("t", "x", "y", &[], 600, 400).is_err());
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
