//! `moorsim model`: the model file. `--write FILE` writes the built-in OC4 model (or
//! its platform-only variant) as TOML to edit; `--check FILE` validates one and prints
//! its mass, displacement and mooring summary.

use std::path::PathBuf;

use anyhow::Context;
use sim::model::{ModelFile, ModelSpec};

/// Arguments of `moorsim model`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write the built-in model to this TOML file.
    #[arg(long, conflicts_with = "check")]
    write: Option<PathBuf>,
    /// With --write: the platform without tower and RNA.
    #[arg(long = "platform-only", requires = "write")]
    platform_only: bool,
    /// Validate this TOML model file and print a summary.
    #[arg(long, required_unless_present = "write")]
    check: Option<PathBuf>,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if let Some(path) = &args.write {
        let spec = if args.platform_only {
            ModelSpec::oc4_platform_only()
        } else {
            ModelSpec::oc4()
        };
        let text = format!(
            "# moorfarm model file (sim::model::ModelSpec). SI units; body frame: origin at the\n\
             # still-water line on the centreline, z up. Edit and pass with --model FILE.\n{}",
            spec.to_toml()?
        );
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {} ({})", path.display(), spec.name);
    }
    if let Some(path) = &args.check {
        let spec =
            ModelSpec::load(path).with_context(|| format!("model file {}", path.display()))?;
        let mass: f64 = spec.parts.iter().map(|p| p.mass_kg).sum();
        println!(
            "{}: valid — {} rigid parts, {:.0} kg; {} Morison members, {} heave plates; {} mooring lines; depth {} m",
            path.display(),
            spec.parts.len(),
            mass,
            spec.members.len(),
            spec.heave_plates.len(),
            spec.mooring.lines.len(),
            spec.environment.water_depth_m
        );
    }
    Ok(())
}
