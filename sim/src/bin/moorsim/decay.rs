//! `moorsim decay`: free decay of the moored OC4 platform in still water.

use std::path::PathBuf;

use anyhow::{Context, bail};
use serde::Serialize;
use sim::math::Vec6;
use sim::motion::Dof;
use sim::platform::simulate::{IntegrationParameters, SeaInput, decay_period_and_damping};

/// Arguments of `moorsim decay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The displaced DOF: surge, sway, heave, roll, pitch or yaw.
    #[arg(long)]
    dof: Dof,
    /// Initial offset [m] or [deg].
    #[arg(long)]
    offset: f64,
    /// Simulated duration [s].
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Output step [s].
    #[arg(long, default_value_t = 0.05)]
    dt: f64,
    /// Stiffness reductions of lines 1, 2, 3.
    #[arg(long, value_delimiter = ',', default_value = "0,0,0")]
    reductions: Vec<f64>,
    /// Lumped-mass segments per line.
    #[arg(long, default_value_t = 20)]
    segments: usize,
    #[command(flatten)]
    model: crate::common::ModelArgs,
    /// Output CSV of the 9-channel trace.
    #[arg(long)]
    out: PathBuf,
    /// Print the estimate as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Estimate {
    dof: &'static str,
    period_s: f64,
    damping_ratio: f64,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if !args.offset.is_finite() || args.offset == 0.0 {
        bail!("--offset must be a non-zero number");
    }
    let reductions =
        proto::Reductions::from_slice(&args.reductions).context("invalid --reductions")?;
    let model = args.model.case_model(&[0.0], args.segments)?;
    let mut offset = Vec6::zeros();
    offset[args.dof.index()] = if args.dof.is_rotation() {
        args.offset.to_radians()
    } else {
        args.offset
    };
    let calm = SeaInput {
        hs_m: 0.0,
        tp_s: 10.0,
        gamma: 1.0,
        heading_rad: 0.0,
        seed: 0,
        ..SeaInput::default()
    };
    let trace = super::common::simulate_with_progress(
        "decay",
        &model,
        &reductions,
        &calm,
        &IntegrationParameters::new(args.duration, args.dt),
        &offset,
    )
    .context("decay simulation failed")?;
    std::fs::write(&args.out, trace.to_csv())
        .with_context(|| format!("writing {}", args.out.display()))?;
    let (period, zeta) = decay_period_and_damping(&trace.channels[args.dof.index()], args.dt)
        .context("fewer than two oscillation cycles: lengthen --duration")?;
    let estimate = Estimate {
        dof: args.dof.name(),
        period_s: period,
        damping_ratio: zeta,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&estimate)?);
    } else {
        println!(
            "{} free decay: natural period {:.2} s, damping ratio {:.3} (first cycle); wrote {}",
            estimate.dof,
            period,
            zeta,
            args.out.display()
        );
    }
    Ok(())
}
