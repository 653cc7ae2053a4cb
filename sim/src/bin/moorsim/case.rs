//! `moorsim case`: one time-domain case of the OC4 system; writes the 9-channel trace.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use sim::bem::oc4::DEFAULT_PANEL_SIZE_M;
use sim::platform::simulate::{SeaInput, simulate};

/// Arguments of `moorsim case`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Stiffness reductions of lines 1, 2, 3 (fractions in [0, 0.9]).
    #[arg(long, value_delimiter = ',', default_value = "0,0,0")]
    reductions: Vec<f64>,
    /// Simulated duration [s].
    #[arg(long, default_value_t = proto::settings::DEFAULT_DURATION_S)]
    duration: f64,
    /// Output step [s].
    #[arg(long, default_value_t = proto::settings::DEFAULT_OUTPUT_DT_S)]
    dt: f64,
    /// Wave phase seed.
    #[arg(long, default_value_t = proto::sea_state::DEFAULT_WAVE_SEED)]
    seed: u64,
    /// Significant wave height [m].
    #[arg(long, default_value_t = proto::sea_state::DEFAULT_HS_M)]
    hs: f64,
    /// Peak period [s].
    #[arg(long, default_value_t = proto::sea_state::DEFAULT_TP_S)]
    tp: f64,
    /// JONSWAP peak enhancement γ.
    #[arg(long, default_value_t = proto::sea_state::DEFAULT_GAMMA)]
    gamma: f64,
    /// Wave heading [deg] (0 = towards +x).
    #[arg(long, default_value_t = 0.0)]
    heading: f64,
    /// Lumped-mass segments per line.
    #[arg(long, default_value_t = proto::settings::DEFAULT_SEGMENTS as usize)]
    segments: usize,
    /// BEM panel size [m] of the hydrodynamic database.
    #[arg(long = "panel-size", default_value_t = DEFAULT_PANEL_SIZE_M)]
    panel_size_m: f64,
    /// Water depth [m].
    #[arg(long, default_value_t = sim::environment::OC4_WATER_DEPTH_M)]
    depth: f64,
    /// Where the hydrodynamic database is cached (by a hash of its inputs).
    #[arg(long = "cache-dir", default_value = ".moorfarm-cache")]
    cache_dir: PathBuf,
    /// Output CSV `t,surge,sway,heave,roll,pitch,yaw,T1,T2,T3`.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let reductions =
        proto::Reductions::from_slice(&args.reductions).context("invalid --reductions")?;
    let settings = proto::SimSettings {
        duration_s: args.duration,
        dt_s: args.dt,
        segments: u32::try_from(args.segments).unwrap_or(u32::MAX),
    };
    settings.validate().context("invalid simulation settings")?;
    let sea_state = proto::SeaState {
        hs_m: args.hs,
        tp_s: args.tp,
        gamma: args.gamma,
        heading_deg: args.heading,
        seed: args.seed,
        ..proto::SeaState::default()
    };
    sea_state.validate().context("invalid sea state")?;
    if !(args.panel_size_m.is_finite() && (1.0..=20.0).contains(&args.panel_size_m)) {
        bail!("--panel-size must be between 1 and 20 m");
    }
    if !(args.depth.is_finite() && args.depth > 20.0) {
        bail!("--depth must exceed the 20 m draft");
    }
    let start = Instant::now();
    let model = crate::common::oc4_case_model(
        args.panel_size_m,
        args.depth,
        args.heading.to_radians(),
        args.segments,
        &args.cache_dir,
    )?;
    let hydro_s = start.elapsed().as_secs_f64();
    let sea = SeaInput {
        hs_m: args.hs,
        tp_s: args.tp,
        gamma: args.gamma,
        heading_rad: args.heading.to_radians(), // the database is solved for this heading
        seed: args.seed,
    };
    let start = Instant::now();
    let trace =
        simulate(&model, &reductions, &sea, args.duration, args.dt).context("simulation failed")?;
    let sim_s = start.elapsed().as_secs_f64();
    std::fs::write(&args.out, trace.to_csv())
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "simulated {:.0} s ({} samples) in {:.2} s wall time (hydrodynamic database {:.2} s); wrote {}",
        args.duration,
        trace.len(),
        sim_s,
        hydro_s,
        args.out.display()
    );
    Ok(())
}
