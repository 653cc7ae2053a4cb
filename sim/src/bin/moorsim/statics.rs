//! `moorsim statics`: per-line quasi-static loads and the 6×6 stiffness at zero offset.

use anyhow::Context;
use serde::Serialize;
use sim::pose::Pose;

use crate::common::MooringModelArgs;

/// Arguments of `moorsim statics`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: MooringModelArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct LineReport {
    line: usize,
    fairlead_tension_n: f64,
    horizontal_force_n: f64,
    vertical_force_n: f64,
    grounded_length_m: f64,
    anchor_tension_n: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    line_length_m: f64,
    reductions: [f64; 3],
    lines: Vec<LineReport>,
    /// Rows/columns surge, sway, heave [m], roll, pitch, yaw [rad]; N/m, N/rad, N·m/m, N·m/rad.
    stiffness_matrix: [[f64; 6]; 6],
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let system = args.model.system()?;
    let pose = Pose::default();
    let statics = system
        .line_statics(&pose)
        .context("quasi-static line solve failed")?;
    let k = system
        .stiffness_matrix(&pose)
        .context("stiffness matrix failed")?;
    let report = Report {
        line_length_m: args.model.line_length_m,
        reductions: args.model.reductions()?.as_fractions(),
        lines: statics
            .iter()
            .enumerate()
            .map(|(i, s)| LineReport {
                line: i + 1,
                fairlead_tension_n: s.fairlead_tension_n,
                horizontal_force_n: s.horizontal_force_n,
                vertical_force_n: s.vertical_force_n,
                grounded_length_m: s.grounded_length_m,
                anchor_tension_n: s.anchor_tension_n,
            })
            .collect(),
        stiffness_matrix: std::array::from_fn(|r| std::array::from_fn(|c| k[(r, c)])),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "OC4 mooring statics at zero offset (line length {} m, reductions {:?})",
        report.line_length_m, report.reductions
    );
    println!("line  tension [N]   horizontal [N]  vertical [N]  grounded [m]  anchor [N]");
    for l in &report.lines {
        println!(
            "{:>4}  {:>12.1}  {:>14.1}  {:>12.1}  {:>12.3}  {:>10.1}",
            l.line,
            l.fairlead_tension_n,
            l.horizontal_force_n,
            l.vertical_force_n,
            l.grounded_length_m,
            l.anchor_tension_n
        );
    }
    println!("stiffness matrix about the SWL origin (surge, sway, heave, roll, pitch, yaw):");
    for row in &report.stiffness_matrix {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>12.4e}")).collect();
        println!("  {}", cells.join(" "));
    }
    Ok(())
}
