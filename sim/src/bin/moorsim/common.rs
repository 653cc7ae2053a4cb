//! Options shared by several subcommands.

use anyhow::Context;
use clap::Args;
use proto::Reductions;
use sim::mooring::MooringSystem;
use sim::mooring::oc4::OC4_LINE_LENGTH_M;

/// The mooring model: line length and damage.
#[derive(Debug, Clone, Args)]
pub struct MooringModelArgs {
    /// Stiffness reductions of lines 1, 2, 3 as fractions in [0, 0.9], e.g. 0,0.5,0.
    #[arg(long, value_delimiter = ',', default_value = "0,0,0")]
    pub reductions: Vec<f64>,
    /// Unstretched line length [m] (OC4 report: 835.5; OpenFAST input files: 835.35).
    #[arg(long = "line-length", default_value_t = OC4_LINE_LENGTH_M)]
    pub line_length_m: f64,
}

impl MooringModelArgs {
    /// The validated reductions.
    pub fn reductions(&self) -> anyhow::Result<Reductions> {
        Reductions::from_slice(&self.reductions).context("invalid --reductions")
    }

    /// The OC4 mooring system with these settings.
    pub fn system(&self) -> anyhow::Result<MooringSystem> {
        let system = MooringSystem::oc4(self.line_length_m, &self.reductions()?);
        system.validate().context("invalid mooring model")?;
        Ok(system)
    }
}

/// The OC4 case model with the standard hydrodynamic database for `panel_size_m`,
/// `depth_m` and `heading_rad`, from `cache_dir` or solved and cached there.
pub fn oc4_case_model(
    panel_size_m: f64,
    depth_m: f64,
    heading_rad: f64,
    segments: usize,
    cache_dir: &std::path::Path,
) -> anyhow::Result<sim::platform::simulate::CaseModel> {
    let key = sim::bem::database::Oc4HydroKey::standard(panel_size_m, depth_m, heading_rad);
    let (hydro, volume) =
        sim::bem::database::oc4_database_cached(&key, Some(cache_dir)).context("BEM database")?;
    Ok(sim::platform::simulate::oc4_model(
        hydro, volume, depth_m, segments, true,
    ))
}
