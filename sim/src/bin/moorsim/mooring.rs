//! `moorsim mooring`: the dynamic lines under a prescribed sinusoidal platform motion.

use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use sim::mooring::{DynamicMooring, LumpedLineParams};
use sim::motion::{Dof, SinusoidalMotion};
use sim::pose::Pose;

use crate::common::MooringModelArgs;

/// Arguments of `moorsim mooring`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: MooringModelArgs,
    /// The platform DOF that moves: surge, sway, heave, roll, pitch or yaw.
    #[arg(long, default_value = "surge")]
    motion: Dof,
    /// Motion amplitude [m] for translations, [deg] for rotations.
    #[arg(long, default_value_t = 5.0)]
    amplitude: f64,
    /// Motion period [s].
    #[arg(long, default_value_t = 10.0)]
    period: f64,
    /// Simulated duration [s].
    #[arg(long, default_value_t = 200.0)]
    duration: f64,
    /// Output step [s].
    #[arg(long, default_value_t = 0.05)]
    dt: f64,
    /// Segments per line.
    #[arg(long, default_value_t = 20)]
    segments: usize,
    /// Multiplier of the automatic internal step, in (0, 1] (0.1 = a 10× finer step, to
    /// check time-step convergence).
    #[arg(long, default_value_t = 1.0)]
    internal_step_scale: f64,
    /// Output CSV `t,T1,T2,T3` (fairlead tensions, N).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    for (name, value) in [
        ("--period", args.period),
        ("--duration", args.duration),
        ("--dt", args.dt),
    ] {
        if !(value.is_finite() && value > 0.0) {
            bail!("{name} must be a positive number, got {value}");
        }
    }
    if !args.amplitude.is_finite() {
        bail!("--amplitude must be finite");
    }
    let system = args.model.system()?;
    let amplitude = if args.motion.is_rotation() {
        args.amplitude.to_radians()
    } else {
        args.amplitude
    };
    let motion = SinusoidalMotion {
        dof: args.motion,
        amplitude,
        period_s: args.period,
        base: Pose::default(),
    };
    if !(args.internal_step_scale > 0.0 && args.internal_step_scale <= 1.0) {
        bail!(
            "--internal-step-scale must be in (0, 1], got {}",
            args.internal_step_scale
        );
    }
    let params = LumpedLineParams {
        segments: args.segments,
        dt_safety: sim::mooring::lumped::DEFAULT_DT_SAFETY * args.internal_step_scale,
    };
    let start = Instant::now();
    let mut lines = DynamicMooring::at_rest(&system, &Pose::default(), params)
        .context("could not build the dynamic lines")?;
    let steps = (args.duration / args.dt).round() as usize;
    let mut rows = Vec::with_capacity(steps + 1);
    rows.push((0.0, lines.fairlead_tensions_n()));
    for k in 1..=steps {
        let t = k as f64 * args.dt;
        lines
            .step_to(t, &|t| motion.at(t))
            .context("mooring simulation diverged")?;
        rows.push((t, lines.fairlead_tensions_n()));
    }
    let wall = start.elapsed();
    let file = std::fs::File::create(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut out = BufWriter::new(file);
    writeln!(out, "t,T1,T2,T3")?;
    for (t, tensions) in &rows {
        writeln!(
            out,
            "{t:.4},{:.3},{:.3},{:.3}",
            tensions[0], tensions[1], tensions[2]
        )?;
    }
    out.flush()?;
    println!(
        "simulated {:.1} s of {} motion with {} segments per line in {:.3} s wall time ({:.0}x real time); internal step {:.3e} s; wrote {}",
        args.duration,
        args.motion.name(),
        args.segments,
        wall.as_secs_f64(),
        args.duration / wall.as_secs_f64(),
        lines.internal_dt_s(),
        args.out.display()
    );
    Ok(())
}
