//! The hydrodynamic database of one hull: everything the time domain needs from the
//! frequency domain, from the built-in solver or from WAMIT files.

use serde::Serialize;

use crate::bem::hydrostatics::Hydrostatics;
use crate::bem::mesh::Mesh;
use crate::bem::solver::{BemError, Prepared};
use crate::environment::Environment;
use crate::math::Vec3;

pub use proto::hydro::HydroDatabase;

/// Solves the hull (with optional interior lid) at every frequency and heading in
/// water of depth `depth_m` (`f64::INFINITY` for deep water).
///
/// The ω → 0 and ω → ∞ limits are solved without the seabed (its static image
/// changes them by ~(size/2h)³, 1e-3 for the OC4 in 200 m).
///
/// # Errors
/// Invalid mesh or frequency, or a singular system.
pub fn compute(
    hull: &Mesh,
    lid: Option<&Mesh>,
    env: &Environment,
    depth_m: f64,
    omegas: &[f64],
    headings_rad: &[f64],
) -> Result<HydroDatabase, BemError> {
    compute_reporting(hull, lid, env, depth_m, omegas, headings_rad, &|| true)
}

/// As [`compute`], calling `on_solved` as each frequency is done (for a progress
/// display; from the solving threads).
///
/// # Errors
/// Invalid mesh or frequency, or a singular system.
pub fn compute_reporting(
    hull: &Mesh,
    lid: Option<&Mesh>,
    env: &Environment,
    depth_m: f64,
    omegas: &[f64],
    headings_rad: &[f64],
    on_solved: &(dyn Fn() -> bool + Sync),
) -> Result<HydroDatabase, BemError> {
    let reference = Vec3::zeros();
    let prep = Prepared::with_depth(hull, lid, env, reference, depth_m)?;
    let (results, [added_mass_inf, added_mass_zero]) =
        prep.solve_with_limits_reporting(omegas, headings_rad, on_solved)?;
    let hydrostatics = Hydrostatics::of(hull, env, reference);
    Ok(HydroDatabase {
        water_density_kg_m3: env.water_density_kg_m3,
        gravity_m_s2: env.gravity_m_s2,
        water_depth_m: depth_m,
        omegas: omegas.to_vec(),
        headings_rad: headings_rad.to_vec(),
        added_mass: results.iter().map(|r| r.added_mass).collect(),
        damping: results.iter().map(|r| r.damping).collect(),
        excitation: results.iter().map(|r| r.excitation.clone()).collect(),
        added_mass_inf,
        added_mass_zero,
        restoring: hydrostatics.restoring_buoyancy,
        kochin_radiation: results.iter().map(|r| r.kochin_radiation.clone()).collect(),
        kochin_diffraction: results
            .iter()
            .map(|r| r.kochin_diffraction.clone())
            .collect(),
        mean_drift: Vec::new(),
    })
}

/// Inputs that define a built-in OC4 database; their hash names its cache file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Oc4HydroKey {
    /// Panel size [m].
    pub panel_size_m: f64,
    /// Water depth [m].
    pub depth_m: f64,
    /// Frequencies [rad/s].
    pub omegas: Vec<f64>,
    /// Headings [rad].
    pub headings_rad: Vec<f64>,
    /// Solver version: bump when the numerics change so stale caches are not reused.
    pub solver_version: u32,
}

/// Version of the BEM numerics stored in cache keys (2: the OC4 mesh exactly
/// three-fold symmetric and solved with its whole `D_3` group).
pub const SOLVER_VERSION: u32 = 2;

/// FNV-1a 64-bit hash (stable across platforms and Rust versions, unlike `DefaultHasher`).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

pub use proto::model::{DEFAULT_OMEGA_COUNT, DEFAULT_OMEGA_STEP_RAD_S};

/// `i·step` for `i = 1..=count` [rad/s].
pub fn uniform_omegas(step: f64, count: usize) -> Vec<f64> {
    (1..=count).map(|i| step * i as f64).collect()
}

/// The default frequency grid of the OC4 database [rad/s]: 0.05 to 2.0 in 0.05 steps.
pub fn default_omegas() -> Vec<f64> {
    uniform_omegas(DEFAULT_OMEGA_STEP_RAD_S, DEFAULT_OMEGA_COUNT)
}

impl Oc4HydroKey {
    /// The key of the standard database: default frequencies, one heading, the
    /// current solver version.
    pub fn standard(panel_size_m: f64, depth_m: f64, heading_rad: f64) -> Self {
        Self {
            panel_size_m,
            depth_m,
            omegas: default_omegas(),
            headings_rad: vec![heading_rad],
            solver_version: SOLVER_VERSION,
        }
    }

    /// Cache file name for this key.
    pub fn file_name(&self) -> String {
        let json = serde_json::to_vec(self).unwrap_or_default();
        format!("oc4-hydro-{:016x}.json", fnv1a(&json))
    }
}

/// The OC4 database for `key`, from `cache_dir` if present there, else solved (with the
/// interior lids) and stored. Returns the database and the hull volume [m³].
///
/// # Errors
/// A failed solve; cache read/write problems are not errors (the database is then
/// recomputed or simply not stored).
pub fn oc4_database_cached(
    key: &Oc4HydroKey,
    cache_dir: Option<&std::path::Path>,
) -> Result<(HydroDatabase, f64), BemError> {
    oc4_database_cached_reporting(key, cache_dir, &|| true)
}

/// As [`oc4_database_cached`], calling `on_solved` as each frequency is solved (not
/// at all on a cache hit).
///
/// # Errors
/// A failed solve.
pub fn oc4_database_cached_reporting(
    key: &Oc4HydroKey,
    cache_dir: Option<&std::path::Path>,
    on_solved: &(dyn Fn() -> bool + Sync),
) -> Result<(HydroDatabase, f64), BemError> {
    use crate::bem::oc4::{oc4_hull, oc4_lid};
    let env = Environment::default();
    let hull = oc4_hull(key.panel_size_m);
    let volume = Hydrostatics::of(&hull, &env, Vec3::zeros()).volume_m3;
    let path = cache_dir.map(|d| d.join(key.file_name()));
    if let Some(db) = path.as_deref().and_then(read_cache) {
        return Ok((db, volume));
    }
    let lid = oc4_lid(key.panel_size_m);
    let db = compute_reporting(
        &hull,
        Some(&lid),
        &env,
        key.depth_m,
        &key.omegas,
        &key.headings_rad,
        on_solved,
    )?;
    if let Some(p) = &path {
        write_cache(p, &db);
    }
    Ok((db, volume))
}

/// A cached database at `path`, if there is a readable one.
pub fn read_cache(path: &std::path::Path) -> Option<HydroDatabase> {
    let bytes = std::fs::read(path).ok()?;
    serde_json::from_slice(&bytes).ok()
}

/// Stores `db` at `path` (best effort: a cache that cannot be written only costs a
/// recomputation). Written to a temporary name unique to this process and thread, then
/// renamed, so concurrent readers and writers never see a partial file.
pub fn write_cache(path: &std::path::Path, db: &HydroDatabase) {
    let Ok(json) = serde_json::to_vec(db) else {
        return;
    };
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let unique = format!(
        "tmp-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    )
    .replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "");
    let tmp = path.with_extension(unique);
    if std::fs::write(&tmp, json).is_ok() && std::fs::rename(&tmp, path).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}
