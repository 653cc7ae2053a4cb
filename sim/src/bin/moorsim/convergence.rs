//! `moorsim convergence`: the paper's Fig. 4 — how much the line-2 tension response
//! changes between neighbouring values of the output step, the line segment count or
//! the hull panel size, and what each costs.
//!
//! The relative change between values i and i+1 is
//! `RMS(T2ᵢ − T2ᵢ₊₁) / RMS(T2ᵢ₊₁ − mean T2ᵢ₊₁)` over the record after the wave ramp,
//! on the samples the two runs share (the coarser step's grid for the step study).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;
use sim::platform::simulate::{IntegrationParameters, SeaInput, simulate};

/// Which parameter the study varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Study {
    /// Output (coupling) step [s].
    Dt,
    /// Lumped-mass segments per line.
    Segments,
    /// BEM panel size [m].
    PanelSize,
}

/// Arguments of `moorsim convergence`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The parameter to vary.
    #[arg(long)]
    study: Study,
    /// Values to test (default per study: dt 0.2,0.1,0.05,0.025; segments 10,20,40,80;
    /// panel size 6,4,3,2).
    #[arg(long, value_delimiter = ',')]
    values: Vec<f64>,
    /// Simulated duration per run [s].
    #[arg(long, default_value_t = 300.0)]
    duration: f64,
    /// Hydrodynamic database cache.
    #[arg(long = "cache-dir", default_value = ".moorfarm-cache")]
    cache_dir: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also draw the study as an SVG figure (change and cost against the value).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
struct Row {
    value: f64,
    wall_s: f64,
    /// Relative change of the T2 response to the next (finer) value.
    relative_change_to_next: Option<f64>,
}

/// Defaults held fixed while one parameter varies (the farm's defaults).
const BASE_DT_S: f64 = 0.05;
const BASE_SEGMENTS: usize = 20;
const BASE_PANEL_M: f64 = 2.0;
/// The first seconds (ramp and start-up) are left out of the comparison.
const SKIP_S: f64 = 60.0;

pub fn run(args: &Args) -> anyhow::Result<()> {
    let values = if args.values.is_empty() {
        match args.study {
            Study::Dt => vec![0.2, 0.1, 0.05, 0.025],
            Study::Segments => vec![10.0, 20.0, 40.0, 80.0],
            Study::PanelSize => vec![6.0, 4.0, 3.0, 2.0],
        }
    } else {
        args.values.clone()
    };
    if values.len() < 2 || values.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        bail!("--values needs at least two positive numbers");
    }
    if args.duration <= 2.0 * SKIP_S {
        bail!("--duration must exceed {} s", 2.0 * SKIP_S);
    }
    let sea = SeaInput::default();
    let mut runs = Vec::new();
    let progress = sim::progress::Progress::new(
        match args.study {
            Study::Dt => "convergence dt",
            Study::Segments => "convergence segments",
            Study::PanelSize => "convergence panel-size",
        },
        "runs",
        values.len() as u64,
    );
    for &value in &values {
        let (dt, segments, panel) = match args.study {
            Study::Dt => (value, BASE_SEGMENTS, BASE_PANEL_M),
            Study::Segments => (BASE_DT_S, value.round() as usize, BASE_PANEL_M),
            Study::PanelSize => (BASE_DT_S, BASE_SEGMENTS, value),
        };
        let model = crate::common::oc4_case_model(
            panel,
            sim::environment::OC4_WATER_DEPTH_M,
            0.0,
            segments,
            &args.cache_dir,
        )?;
        let start = Instant::now();
        let trace = simulate(
            &model,
            &proto::Reductions::INTACT,
            &sea,
            &IntegrationParameters::new(args.duration, dt),
        )
        .with_context(|| format!("run with {value}"))?;
        let wall = start.elapsed().as_secs_f64();
        progress.inc(&format!("{value} took {wall:.1} s"));
        runs.push((value, dt, wall, trace.channels[7].clone()));
    }
    progress.finish();
    let mut rows = Vec::new();
    for (i, (value, dt, wall, t2)) in runs.iter().enumerate() {
        let change = runs.get(i + 1).map(|(_, dt_next, _, next)| {
            // Compare on the coarser of the two sample grids.
            let coarse = dt.max(*dt_next);
            let (sa, sb) = (
                (coarse / dt).round() as usize,
                (coarse / dt_next).round() as usize,
            );
            let skip = (SKIP_S / coarse) as usize;
            let n = (t2.len() / sa).min(next.len() / sb);
            let pairs: Vec<(f64, f64)> = (skip..n)
                .map(|k| (f64::from(t2[k * sa]), f64::from(next[k * sb])))
                .collect();
            let mean = pairs.iter().map(|p| p.1).sum::<f64>() / pairs.len() as f64;
            let diff = pairs.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>();
            let var = pairs.iter().map(|(_, b)| (b - mean).powi(2)).sum::<f64>();
            (diff / var).sqrt()
        });
        rows.push(Row {
            value: *value,
            wall_s: *wall,
            relative_change_to_next: change,
        });
    }
    if let Some(path) = &args.plot {
        let label = match args.study {
            Study::Dt => "output step [s]",
            Study::Segments => "segments per line",
            Study::PanelSize => "panel size [m]",
        };
        let change: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| r.relative_change_to_next.map(|c| (r.value, 100.0 * c)))
            .collect();
        let cost: Vec<(f64, f64)> = rows.iter().map(|r| (r.value, r.wall_s)).collect();
        use sim::plot::{Panel, Series, Style, write_svg};
        write_svg(
            path,
            &[
                Panel::new(
                    "line-2 tension: change to the next value",
                    label,
                    "relative RMS change [%]",
                )
                .with(Series::new("T2", change, Style::LineMarkers)),
                Panel::new("cost of one run", label, "wall time [s]").with(Series::new(
                    "wall",
                    cost,
                    Style::LineMarkers,
                )),
            ],
            2,
            1100,
            420,
        )?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "convergence of the line-2 tension response ({:?}, {} s runs)",
            args.study, args.duration
        );
        println!("   value   wall [s]   relative change to next");
        for r in &rows {
            match r.relative_change_to_next {
                Some(c) => println!("{:8.3} {:10.2} {:14.3} %", r.value, r.wall_s, 100.0 * c),
                None => println!("{:8.3} {:10.2}              —", r.value, r.wall_s),
            }
        }
    }
    Ok(())
}
