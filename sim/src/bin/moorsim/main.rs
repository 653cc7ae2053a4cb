//! `moorsim`: the physics engine from the command line.
//!
//! Subcommands:
//! - `statics`: quasi-static line tensions and the 6×6 mooring stiffness at zero offset;
//! - `mooring`: the dynamic lines driven by a prescribed sinusoidal platform motion;
//! - `hydro`: the BEM database as WAMIT files; `mesh`: the hull mesh as `.gdf`;
//! - `case`: one time-domain case, the 9-channel trace as CSV;
//! - `decay`: free decay in still water, natural period and damping;
//! - `rao`: regular-wave response, time domain next to frequency domain;
//! - `convergence`: the paper's Fig. 4 study (dt, segments, panel size).

use clap::{Parser, Subcommand};

mod case;
mod common;
mod convergence;
mod decay;
mod hydro;
mod model;
mod mooring;
mod rao;
mod statics;

/// moorfarm physics engine.
#[derive(Debug, Parser)]
#[command(name = "moorsim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Quasi-static line loads and the mooring stiffness matrix at zero offset.
    Statics(statics::Args),
    /// Writes the built-in model as an editable TOML file, or checks one.
    Model(model::Args),
    /// Dynamic lines under a prescribed sinusoidal platform motion; writes t,T1,T2,T3.
    Mooring(mooring::Args),
    /// BEM hydrodynamic database of the OC4 hull, written as WAMIT .1/.3/.hst files.
    Hydro(hydro::HydroArgs),
    /// The OC4 hull mesh as a WAMIT .gdf file.
    Mesh(hydro::MeshArgs),
    /// One time-domain case (irregular waves, damaged lines); writes the 9-channel trace.
    Case(case::Args),
    /// Free decay in still water from an initial offset; prints period and damping.
    Decay(decay::Args),
    /// Regular-wave response from the time domain next to the frequency-domain RAO.
    Rao(rao::Args),
    /// The paper's Fig. 4: line-2 tension change between neighbouring dt, segment
    /// counts or panel sizes, with the cost of each.
    Convergence(convergence::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Statics(args) => statics::run(&args),
        Command::Model(args) => model::run(&args),
        Command::Mooring(args) => mooring::run(&args),
        Command::Hydro(args) => hydro::run_hydro(&args),
        Command::Mesh(args) => hydro::run_mesh(&args),
        Command::Case(args) => case::run(&args),
        Command::Decay(args) => decay::run(&args),
        Command::Rao(args) => rao::run(&args),
        Command::Convergence(args) => convergence::run(&args),
    }
}
