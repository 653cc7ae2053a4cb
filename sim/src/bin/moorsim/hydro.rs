//! `moorsim hydro` and `moorsim mesh`: the BEM database of the OC4 hull (or a `.gdf`
//! hull) written as WAMIT files, and the mesh itself.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use sim::bem::gdf::{read_gdf, write_gdf};
use sim::bem::hydrostatics::Hydrostatics;
use sim::bem::oc4::{DEFAULT_PANEL_SIZE_M, oc4_hull, oc4_lid};
use sim::bem::wamit;
use sim::environment::Environment;
use sim::math::Vec3;

/// Default frequency range `START:STOP:STEP` [rad/s] (40 frequencies).
const DEFAULT_OMEGA: &str = "0.05:2.0:0.05";

/// Arguments of `moorsim hydro`.
#[derive(Debug, clap::Args)]
pub struct HydroArgs {
    /// Output directory for oc4.1, oc4.3, oc4.hst.
    #[arg(long)]
    out: PathBuf,
    /// Target panel size [m] of the built-in OC4 mesh.
    #[arg(long = "panel-size", default_value_t = DEFAULT_PANEL_SIZE_M)]
    panel_size_m: f64,
    /// Frequencies START:STOP:STEP [rad/s], inclusive.
    #[arg(long, default_value = DEFAULT_OMEGA)]
    omega: String,
    /// Wave headings [deg], comma separated (0 = towards +x).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    headings: Vec<f64>,
    /// Water depth [m] or `inf` (OC4 site: 200 m).
    #[arg(long, default_value = "200")]
    depth: String,
    /// Use this WAMIT .gdf hull instead of the built-in OC4 mesh (no interior lid).
    #[arg(long)]
    mesh: Option<PathBuf>,
}

/// Arguments of `moorsim mesh`.
#[derive(Debug, clap::Args)]
pub struct MeshArgs {
    /// Target panel size [m].
    #[arg(long = "panel-size", default_value_t = DEFAULT_PANEL_SIZE_M)]
    panel_size_m: f64,
    /// Output .gdf file.
    #[arg(long)]
    out: PathBuf,
}

/// Parses `START:STOP:STEP` into an inclusive list of frequencies.
fn parse_omegas(spec: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<f64> = spec
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--omega '{spec}' is not START:STOP:STEP"))?;
    let [start, stop, step] = parts[..] else {
        bail!("--omega '{spec}' must be START:STOP:STEP");
    };
    if !(start > 0.0 && stop >= start && step > 0.0 && start.is_finite() && stop.is_finite()) {
        bail!("--omega needs 0 < START <= STOP and STEP > 0, got {spec}");
    }
    let n = ((stop - start) / step + 1e-9).floor() as usize + 1;
    if n > 2000 {
        bail!("--omega gives {n} frequencies; at most 2000");
    }
    Ok((0..n).map(|i| start + step * i as f64).collect())
}

fn check_panel_size(size: f64) -> anyhow::Result<()> {
    if !(size.is_finite() && (0.25..=20.0).contains(&size)) {
        bail!("--panel-size must be between 0.25 and 20 m, got {size}");
    }
    Ok(())
}

pub fn run_hydro(args: &HydroArgs) -> anyhow::Result<()> {
    let depth_m = if args.depth == "inf" {
        f64::INFINITY
    } else {
        match args.depth.parse::<f64>() {
            Ok(d) if d.is_finite() && d > 0.0 => d,
            _ => bail!(
                "--depth must be a positive number of metres or 'inf', got {}",
                args.depth
            ),
        }
    };
    let omegas = parse_omegas(&args.omega)?;
    if args.headings.iter().any(|h| !h.is_finite()) {
        bail!("--headings must be finite degrees");
    }
    let headings: Vec<f64> = args.headings.iter().map(|h| h.to_radians()).collect();
    let (hull, lid) = match &args.mesh {
        Some(path) => (
            read_gdf(path).with_context(|| format!("reading {}", path.display()))?,
            None,
        ),
        None => {
            check_panel_size(args.panel_size_m)?;
            (
                oc4_hull(args.panel_size_m),
                Some(oc4_lid(args.panel_size_m)),
            )
        }
    };
    let env = Environment::default();
    let hs = Hydrostatics::of(&hull, &env, Vec3::zeros());
    println!(
        "hull: {} panels{}; volume {:.1} m³ (estimates {:.1}/{:.1}/{:.1}), centre of buoyancy z {:.3} m, waterplane {:.2} m², C33 {:.4e} N/m, C44 {:.4e}, C55 {:.4e} N·m/rad (buoyancy only)",
        hull.len(),
        lid.as_ref()
            .map(|l| format!(" + {} lid panels", l.len()))
            .unwrap_or_default(),
        hs.volume_m3,
        hs.volume_estimates_m3[0],
        hs.volume_estimates_m3[1],
        hs.volume_estimates_m3[2],
        hs.centre_of_buoyancy_m.z,
        hs.waterplane_area_m2,
        hs.restoring_buoyancy[(2, 2)],
        hs.restoring_buoyancy[(3, 3)],
        hs.restoring_buoyancy[(4, 4)],
    );
    let start = Instant::now();
    let progress = sim::progress::Progress::new("hydro", "frequencies", omegas.len() as u64);
    let db = sim::bem::database::compute_reporting(
        &hull,
        lid.as_ref(),
        &env,
        depth_m,
        &omegas,
        &headings,
        &|| {
            progress.inc("");
            true
        },
    )
    .context("BEM solve failed")?;
    progress.finish();
    let wall = start.elapsed();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    wamit::write(&db, &args.out, "oc4").context("writing WAMIT files")?;
    println!(
        "solved {} frequencies × {} headings (depth {}) in {:.2} s ({:.2} s per frequency on {} threads); wrote {}/oc4.{{1,3,hst}}",
        omegas.len(),
        headings.len(),
        args.depth,
        wall.as_secs_f64(),
        wall.as_secs_f64() / omegas.len() as f64 * rayon::current_num_threads() as f64,
        rayon::current_num_threads(),
        args.out.display()
    );
    Ok(())
}

pub fn run_mesh(args: &MeshArgs) -> anyhow::Result<()> {
    check_panel_size(args.panel_size_m)?;
    let hull = oc4_hull(args.panel_size_m);
    write_gdf(
        &hull,
        &args.out,
        &format!(
            "OC4 DeepCwind semi-submersible, moorfarm mesh, panel size {} m",
            args.panel_size_m
        ),
        Environment::default().gravity_m_s2,
    )
    .context("writing the mesh")?;
    println!("wrote {} panels to {}", hull.len(), args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omega_ranges_are_inclusive() {
        let w = parse_omegas("0.05:2.0:0.05").unwrap();
        assert_eq!(w.len(), 40);
        assert!((w[39] - 2.0).abs() < 1e-12);
        assert!(parse_omegas("1:0.5:0.1").is_err());
        assert!(parse_omegas("a:b").is_err());
    }
}
