//! `moorsim rao`: steady-state response to a regular wave from the time domain, next to
//! the frequency-domain RAO from A, B, C, X and the linearised mooring stiffness.

use anyhow::{Context, bail};
use serde::Serialize;
use sim::math::Vec6;
use sim::motion::Dof;
use sim::platform::simulate::{
    Forcing, IntegrationParameters, frequency_domain_rao, harmonic_amplitude, simulate_waves,
};
use sim::waves::WaveComponents;

/// Arguments of `moorsim rao`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The DOF to report: surge, sway, heave, roll, pitch or yaw.
    #[arg(long)]
    dof: Dof,
    /// Wave frequencies [rad/s], comma separated.
    #[arg(long, value_delimiter = ',')]
    omega: Vec<f64>,
    /// Regular-wave amplitude [m] (small, so that drag stays negligible).
    #[arg(long, default_value_t = 0.1)]
    amplitude: f64,
    /// Simulated duration per frequency [s]; the fit uses its second half.
    #[arg(long, default_value_t = 400.0)]
    duration: f64,
    #[command(flatten)]
    model: crate::common::ModelArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    omega_rad_s: f64,
    time_domain: f64,
    frequency_domain: f64,
    unit: &'static str,
}

/// Ramp of the regular wave [s].
const RAMP_S: f64 = 60.0;
/// Output step [s].
const DT_S: f64 = 0.05;

pub fn run(args: &Args) -> anyhow::Result<()> {
    if args.omega.is_empty() || args.omega.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        bail!("--omega needs positive frequencies");
    }
    if !(args.amplitude.is_finite() && args.amplitude > 0.0) || args.duration < 2.0 * RAMP_S {
        bail!(
            "--amplitude must be > 0 and --duration at least {} s",
            2.0 * RAMP_S
        );
    }
    let model = args
        .model
        .case_model(&[0.0], proto::settings::DEFAULT_SEGMENTS as usize)?;
    let intact = proto::Reductions::INTACT;
    let (scale, unit) = if args.dof.is_rotation() {
        (180.0 / std::f64::consts::PI, "deg/m")
    } else {
        (1.0, "m/m")
    };
    let mut rows = Vec::new();
    let progress = sim::progress::Progress::new("rao", "frequencies", args.omega.len() as u64);
    for &omega in &args.omega {
        let waves = WaveComponents::regular(args.amplitude, omega, 0.0);
        let trace = simulate_waves(
            &model,
            &intact,
            &Forcing::waves(waves, RAMP_S),
            &IntegrationParameters::new(args.duration, DT_S),
            &Vec6::zeros(),
        )
        .context("simulation failed")?;
        let from = trace.len() / 2;
        let td = harmonic_amplitude(&trace.channels[args.dof.index()], DT_S, omega, from)
            / args.amplitude;
        let fd = frequency_domain_rao(&model, &intact, omega).context("frequency-domain RAO")?
            [args.dof.index()]
        .norm()
            * scale;
        rows.push(Row {
            omega_rad_s: omega,
            time_domain: td,
            frequency_domain: fd,
            unit,
        });
        progress.inc(&format!("ω {omega:.3} rad/s"));
    }
    progress.finish();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{} RAO ({unit}): ω [rad/s], time domain, frequency domain, difference",
            args.dof.name()
        );
        for r in &rows {
            println!(
                "{:8.3} {:12.5} {:12.5} {:+8.2} %",
                r.omega_rad_s,
                r.time_domain,
                r.frequency_domain,
                100.0 * (r.time_domain / r.frequency_domain - 1.0)
            );
        }
    }
    Ok(())
}
