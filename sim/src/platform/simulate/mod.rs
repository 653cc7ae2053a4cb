//! One case in the time domain: the Cummins equation (paper eq. 7) of the rigid
//! platform coupled to the three lumped-mass lines, in an irregular long-crested sea.
//!
//! ```text
//! (M + A∞) ẍ + ∫₀^{T_K} K(τ) ẋ(t−τ) dτ + C x = F₀ + F_exc(t) + F_moor(t) + F_drag(t)
//! ```
//! `C` is the BEM buoyancy/waterplane restoring plus the body's gravity term (and the
//! buoyancy of the Morison members the BEM mesh omits), `F₀` the still-water
//! buoyancy-minus-weight, `K` the radiation kernel of [`crate::radiation`],
//! `F_exc = Σ a_i |X(ω_i)| cos(ω_i t + ε_i − arg X)` (first order, `e^{−iωt}` data),
//! `F_drag` the Morison drag of [`super::members`]. Start: the static equilibrium of
//! the platform on the damaged lines (Newton on the 6 DOFs with the lines' own discrete
//! static force), then a cosine ramp of the waves over [`RAMP_PERIODS`] peak periods.
//!
//! Integration: classic RK4 for the platform at the output step with the mooring force
//! held over the step, then the lines advance over the same step (their own stable
//! substeps) with the fairleads following a cubic Hermite interpolation of the platform
//! motion; the memory convolution runs at the output step. Every step checks the state
//! for finiteness and a diverging case stops with [`SimError::NonFinite`].
//!
//! Second order: mean and slowly varying drift in surge and sway by Newman's
//! approximation, from mean drift coefficients computed with the far-field formula and
//! the frequency-domain RAOs ([`mean_drift_coefficients`]).
//!
//! Current: uniform over depth, added to the water velocity of every Morison strip and
//! plate and seen by the lines' drag; the hull's drag in the current is part of the
//! static equilibrium. The wave heading must be one of the database's headings
//! ([`heading_index`]).
//!
//! Approximations (documented in ARCHITECTURE.md): no drift yaw moment; angular
//! velocity approximated by Euler-angle rates (small angles); wave kinematics at the
//! members' mean positions, none above z = 0 (no stretching); no wave–current
//! interaction (Doppler shift).

use num_complex::Complex64;
use thiserror::Error;

use crate::bem::database::HydroDatabase;
use crate::bem::green::finite::wavenumber;
use crate::environment::Environment;
use crate::math::{Mat6, Vec3, Vec6};
use crate::mooring::{DynamicMooring, LumpedLineParams, MooringError, MooringSystem};
use crate::platform::mass::MassProperties;
use crate::platform::members::{AxialPlate, Strip};
use crate::platform::trace::Trace;
use crate::pose::{BodyMotion, Pose};
use crate::radiation::{RadiationKernel, RadiationMemory};
use crate::waves::{Jonswap, WaveComponents, WaveError};

/// Wave ramp length in peak periods.
pub const RAMP_PERIODS: f64 = 2.0;
/// Radiation memory length [s] (docs/bem.md §5.1: the OC4 kernels fall below 1 % of K(0)
/// within 46 s).
pub const MEMORY_S: f64 = 60.0;
/// Wave components of the synthesis (one per bin over the energetic band).
pub const WAVE_COMPONENTS: usize = 200;
/// The synthesis band starts at this fraction of the peak frequency (JONSWAP holds
/// < 1e-4 of its energy below 0.6 ω_p) and ends at the database's last frequency.
const BAND_START_PEAK_FRACTION: f64 = 0.6;
/// Static-equilibrium Newton iterations.
const EQUILIBRIUM_ITERATIONS: usize = 30;
/// Equilibrium accepted when the largest residual force is below this [N] (moments:
/// N·m) — 1e-7 of the platform weight.
const EQUILIBRIUM_TOL_N: f64 = 10.0;

/// Errors of a case simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The mooring model failed.
    #[error("mooring: {0}")]
    Mooring(#[from] MooringError),
    /// The sea state is invalid.
    #[error("waves: {0}")]
    Waves(#[from] WaveError),
    /// Invalid case input.
    #[error("invalid input: {0}")]
    Invalid(String),
    /// The static equilibrium was not found.
    #[error("static equilibrium not found: residual {residual:.3e} after {iterations} iterations")]
    Equilibrium {
        /// Largest residual [N or N·m].
        residual: f64,
        /// Iterations made.
        iterations: usize,
    },
    /// The platform state diverged.
    #[error("simulation diverged at t = {t_s:.3} s in DOF {dof}")]
    NonFinite {
        /// Time [s].
        t_s: f64,
        /// DOF index (0 = surge … 5 = yaw, 6+ = line tension).
        dof: usize,
    },
}

/// Everything that defines the floating system of a campaign.
#[derive(Debug, Clone)]
pub struct CaseModel {
    /// Environment.
    pub env: Environment,
    /// Water depth [m] (for the wave kinematics).
    pub depth_m: f64,
    /// Frequency-domain hydrodynamics of the hull.
    pub hydro: HydroDatabase,
    /// Displaced volume of the BEM hull [m³].
    pub hull_volume_m3: f64,
    /// Rigid-body mass properties.
    pub mass: MassProperties,
    /// Buoyant volume of Morison members not in the BEM mesh [m³] and its centroid height.
    pub member_volume_m3: f64,
    /// Height of that volume's centroid [m].
    pub member_volume_z_m: f64,
    /// Drag strips.
    pub strips: Vec<Strip>,
    /// Heave plates.
    pub plates: Vec<AxialPlate>,
    /// Mooring system (intact: reductions are applied per case).
    pub mooring: MooringSystem,
    /// Line discretisation.
    pub line_params: LumpedLineParams,
    /// Include the mean and slowly varying second-order drift in surge and sway
    /// (Newman's approximation) when the database has Kochin functions.
    pub include_drift: bool,
}

/// The wave input of one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaInput {
    /// Significant height [m].
    pub hs_m: f64,
    /// Peak period [s].
    pub tp_s: f64,
    /// JONSWAP γ.
    pub gamma: f64,
    /// Heading [rad].
    pub heading_rad: f64,
    /// Phase seed.
    pub seed: u64,
    /// Uniform current speed [m/s] (0: none).
    pub current_m_s: f64,
    /// Direction the current flows towards [rad], 0 = +x.
    pub current_heading_rad: f64,
}

impl SeaInput {
    /// The engine's view of a campaign's sea state (degrees to radians).
    pub fn from_state(state: &proto::SeaState) -> Self {
        Self {
            hs_m: state.hs_m,
            tp_s: state.tp_s,
            gamma: state.gamma,
            heading_rad: state.heading_deg.to_radians(),
            seed: state.seed,
            current_m_s: state.current_m_s,
            current_heading_rad: state.current_heading_deg.to_radians(),
        }
    }

    /// The current velocity [m/s], earth frame.
    pub fn current_velocity(&self) -> Vec3 {
        let (s, c) = self.current_heading_rad.sin_cos();
        Vec3::new(c, s, 0.0) * self.current_m_s
    }
}

impl Default for SeaInput {
    /// The default campaign sea state (docs/oc4.md).
    fn default() -> Self {
        Self::from_state(&proto::SeaState::default())
    }
}

/// What drives the platform: wave components (one for regular waves), the time over
/// which they are ramped in, and a uniform current.
#[derive(Debug, Clone)]
pub struct Forcing {
    /// The wave components.
    pub waves: WaveComponents,
    /// Cosine ramp length of the waves [s].
    pub ramp_s: f64,
    /// Uniform current [m/s], earth frame, constant over depth.
    pub current_m_s: Vec3,
}

impl Forcing {
    /// Waves without current.
    pub fn waves(waves: WaveComponents, ramp_s: f64) -> Self {
        Self {
            waves,
            ramp_s,
            current_m_s: Vec3::zeros(),
        }
    }
}

impl CaseModel {
    /// Linear hydrostatic-plus-gravity restoring about the origin and the still-water
    /// force at zero displacement.
    fn restoring(&self) -> (Mat6, Vec6) {
        let rg = self.env.water_density_kg_m3 * self.env.gravity_m_s2;
        let mut c = self.hydro.restoring;
        let mg = self.mass.mass_kg * self.env.gravity_m_s2;
        let g = self.mass.cog_m;
        c[(3, 3)] -= mg * g.z;
        c[(4, 4)] -= mg * g.z;
        c[(3, 5)] += mg * g.x;
        c[(4, 5)] += mg * g.y;
        // Buoyancy of the members outside the mesh: a point buoyancy at its centroid.
        let b = rg * self.member_volume_m3;
        c[(3, 3)] += b * self.member_volume_z_m;
        c[(4, 4)] += b * self.member_volume_z_m;
        let volume = self.hull_volume_m3 + self.member_volume_m3;
        let mut f0 = Vec6::zeros();
        f0[2] = rg * volume - mg;
        // Moments of weight about the origin (buoyancy centre on the axis for OC4).
        f0[3] = -mg * g.y;
        f0[4] = mg * g.x;
        (c, f0)
    }
}

/// Headings closer than this [rad] are the same heading (database files round them).
const HEADING_TOL_RAD: f64 = 1e-4;

/// Index of the database heading equal to `heading_rad` (modulo 2π).
///
/// # Errors
/// [`SimError::Invalid`] naming the database's headings when none matches: the
/// database must be solved for the sea's direction.
pub fn heading_index(db: &HydroDatabase, heading_rad: f64) -> Result<usize, SimError> {
    let tau = std::f64::consts::TAU;
    db.headings_rad
        .iter()
        .position(|h| {
            let d = (h - heading_rad).rem_euclid(tau);
            d.min(tau - d) < HEADING_TOL_RAD
        })
        .ok_or_else(|| {
            SimError::Invalid(format!(
                "wave heading {:.3} deg is not in the hydrodynamic database (headings {:?} deg)",
                heading_rad.to_degrees(),
                db.headings_rad
                    .iter()
                    .map(|h| (h.to_degrees() * 1e3).round() / 1e3)
                    .collect::<Vec<_>>()
            ))
        })
}

/// Linear interpolation of the excitation `X_j(ω)` (Re/Im) for database heading
/// `heading`; zero outside the band.
fn excitation_at(db: &HydroDatabase, omega: f64, heading: usize) -> [Complex64; 6] {
    let w = &db.omegas;
    let zero = [Complex64::new(0.0, 0.0); 6];
    if w.is_empty() || omega < w[0] || omega > w[w.len() - 1] {
        return zero;
    }
    let i = w.partition_point(|&x| x <= omega).clamp(1, w.len() - 1);
    let f = if w[i] > w[i - 1] {
        (omega - w[i - 1]) / (w[i] - w[i - 1])
    } else {
        0.0
    };
    let (a, b) = (&db.excitation[i - 1][heading], &db.excitation[i][heading]);
    std::array::from_fn(|j| a[j] * (1.0 - f) + b[j] * f)
}

/// `cosh k(z+h)/sinh kh` and `sinh k(z+h)/sinh kh`, stable for large kh.
fn velocity_profiles(k: f64, z: f64, h: f64) -> (f64, f64) {
    if !h.is_finite() || k * h > 30.0 {
        let e = (k * z).exp();
        return (e, e);
    }
    let s = (k * h).sinh();
    ((k * (z + h)).cosh() / s, (k * (z + h)).sinh() / s)
}

/// Water velocity at every strip and plate (mean positions), sampled every
/// [`KINEMATICS_STRIDE`] output steps and interpolated linearly in between (the
/// shortest significant wave period, ~3 s, spans 30 samples at 0.1 s: < 0.6 % error).
struct Kinematics {
    /// `[point][sample]` velocity [m/s], earth frame.
    velocity: Vec<Vec<Vec3>>,
}

/// Output steps between wave-kinematics samples.
const KINEMATICS_STRIDE: usize = 2;

impl Kinematics {
    fn new(
        points: &[Vec3],
        waves: &WaveComponents,
        depth: f64,
        g: f64,
        dt_out: f64,
        steps_out: usize,
        ramp_s: f64,
    ) -> Self {
        let dt = dt_out * KINEMATICS_STRIDE as f64;
        let steps = steps_out.div_ceil(KINEMATICS_STRIDE);
        let dir = Vec3::new(waves.heading_rad.cos(), waves.heading_rad.sin(), 0.0);
        let nc = waves.omega.len();
        // Per point and component: u_h and w as Re{c · p(t)} with the shared phasor
        // p_i(t) = e^{−i(ω_i t + ε_i)}, stored as split real/imaginary parts.
        let mut cu = vec![(0.0, 0.0); points.len() * nc];
        let mut cw = vec![(0.0, 0.0); points.len() * nc];
        for (ip, p) in points.iter().enumerate() {
            for (ic, (&w, &a)) in waves.omega.iter().zip(&waves.amplitude).enumerate() {
                let k = wavenumber(w, g, depth);
                let (ch, sh) = velocity_profiles(k, p.z.min(0.0), depth);
                let kx = k * p.dot(&dir);
                let space = Complex64::new(kx.cos(), kx.sin());
                let u = space * (a * w * ch);
                let v = space * Complex64::new(0.0, a * w * sh);
                cu[ip * nc + ic] = (u.re, u.im);
                cw[ip * nc + ic] = (v.re, v.im);
            }
        }
        let mut phasors: Vec<Complex64> = waves
            .phase
            .iter()
            .map(|e| Complex64::new(e.cos(), -e.sin()))
            .collect();
        let rotation: Vec<Complex64> = waves
            .omega
            .iter()
            .map(|w| Complex64::new((w * dt).cos(), -(w * dt).sin()))
            .collect();
        let mut velocity = vec![Vec::with_capacity(steps + 1); points.len()];
        for n in 0..=steps {
            let r = ramp(n as f64 * dt, ramp_s);
            for (ip, out) in velocity.iter_mut().enumerate() {
                let (mut uh, mut wz) = (0.0, 0.0);
                let row_u = &cu[ip * nc..(ip + 1) * nc];
                let row_w = &cw[ip * nc..(ip + 1) * nc];
                for ((pu, pw), ph) in row_u.iter().zip(row_w).zip(&phasors) {
                    uh += pu.0 * ph.re - pu.1 * ph.im;
                    wz += pw.0 * ph.re - pw.1 * ph.im;
                }
                out.push((dir * uh + Vec3::z() * wz) * r);
            }
            for (ph, rot) in phasors.iter_mut().zip(&rotation) {
                *ph *= rot;
            }
        }
        Self { velocity }
    }

    /// Velocity of point `ip` at output step `n` (linear between samples).
    fn at(&self, ip: usize, n: usize) -> Vec3 {
        let (i, r) = (n / KINEMATICS_STRIDE, n % KINEMATICS_STRIDE);
        let v = &self.velocity[ip];
        if r == 0 || i + 1 >= v.len() {
            return v[i.min(v.len() - 1)];
        }
        let f = r as f64 / KINEMATICS_STRIDE as f64;
        v[i] * (1.0 - f) + v[i + 1] * f
    }
}

/// Cosine ramp from 0 to 1 over `ramp_s`.
fn ramp(t: f64, ramp_s: f64) -> f64 {
    if t >= ramp_s || ramp_s <= 0.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / ramp_s).cos())
    }
}

/// Morison drag load on the body (force and moment about the body origin).
fn drag_load(model: &CaseModel, pose: &Pose, vel: &Vec6, water: &[Vec3]) -> Vec6 {
    let rot = pose.rotation();
    let v0 = Vec3::new(vel[0], vel[1], vel[2]);
    let w = Vec3::new(vel[3], vel[4], vel[5]);
    let mut load = Vec6::zeros();
    let mut add = |r: Vec3, f: Vec3| {
        let m = r.cross(&f);
        for a in 0..3 {
            load[a] += f[a];
            load[a + 3] += m[a];
        }
    };
    for (s, u) in model.strips.iter().zip(water) {
        let r = rot * s.point_m;
        let axis = rot * s.axis;
        let rel = u - (v0 + w.cross(&r));
        let normal = rel - axis * rel.dot(&axis);
        add(r, normal * (s.drag_factor * normal.norm()));
    }
    for (p, u) in model.plates.iter().zip(&water[model.strips.len()..]) {
        let r = rot * p.point_m;
        let axis = rot * p.axis;
        let along = (u - (v0 + w.cross(&r))).dot(&axis);
        add(r, axis * (p.drag_factor * along.abs() * along));
    }
    load
}

/// The model's mooring with line i's axial stiffness multiplied by `1 − r_i` (a model
/// with fewer lines — or none — uses the first reductions only).
fn damaged_mooring(model: &CaseModel, reductions: &proto::Reductions) -> MooringSystem {
    let mut mooring = model.mooring.clone();
    let factors = reductions.stiffness_factors();
    mooring.stiffness_factors = (0..mooring.lines.len())
        .map(|i| factors.get(i).copied().unwrap_or(1.0))
        .collect();
    mooring
}

/// Static equilibrium pose of the platform on `mooring` in still water.
pub fn static_equilibrium(model: &CaseModel, mooring: &MooringSystem) -> Result<Pose, SimError> {
    static_equilibrium_in(model, mooring, &Vec3::zeros())
}

/// Simulated time [s] over which the lines settle in a current with the body held
/// still (their drag-dominated transverse response decays within ~30 s).
pub const CURRENT_SETTLE_S: f64 = 90.0;
/// Outer iterations of the equilibrium in a current (the lines' current-drag
/// correction depends only weakly on the pose: two refinements suffice).
const CURRENT_ITERATIONS: usize = 3;

/// The dynamic lines at `pose`, in their still-water static shape, then — in a
/// current — settled for [`CURRENT_SETTLE_S`] with the body held still.
fn lines_at(
    model: &CaseModel,
    mooring: &MooringSystem,
    pose: &Pose,
    current: &Vec3,
) -> Result<DynamicMooring, SimError> {
    let mut lines = DynamicMooring::at_rest(mooring, pose, model.line_params)?;
    if current.norm() > 0.0 {
        lines.set_current(*current);
        let still = BodyMotion {
            pose: *pose,
            velocity: Vec6::zeros(),
            acceleration: Vec6::zeros(),
        };
        lines.step_to(CURRENT_SETTLE_S, &|_| still)?;
        lines.reset_time(0.0);
    }
    Ok(lines)
}

/// Static equilibrium pose of the platform on `mooring` in a uniform `current` [m/s]:
/// the hull's Morison drag in the current and the lines' current drag are part of the
/// mean load. The lines' drag enters as the difference between their settled load in
/// the current and their still-water static load, refreshed at each outer iteration.
pub fn static_equilibrium_in(
    model: &CaseModel,
    mooring: &MooringSystem,
    current: &Vec3,
) -> Result<Pose, SimError> {
    let mut correction = Vec6::zeros();
    let mut pose = equilibrium_with(model, mooring, current, &correction)?;
    if current.norm() == 0.0 || mooring.lines.is_empty() {
        return Ok(pose);
    }
    for _ in 0..CURRENT_ITERATIONS {
        let settled = lines_at(model, mooring, &pose, current)?.body_load(&pose);
        let quiet = DynamicMooring::at_rest(mooring, &pose, model.line_params)?.body_load(&pose);
        correction = settled - quiet;
        pose = equilibrium_with(model, mooring, current, &correction)?;
    }
    Ok(pose)
}

/// Newton on the 6 DOFs with a constant extra load `extra` [N, N·m].
fn equilibrium_with(
    model: &CaseModel,
    mooring: &MooringSystem,
    current: &Vec3,
    extra: &Vec6,
) -> Result<Pose, SimError> {
    let (c, f0) = model.restoring();
    let water = vec![*current; model.strips.len() + model.plates.len()];
    let mut x = Vec6::zeros();
    let mut worst = f64::INFINITY;
    for _ in 0..EQUILIBRIUM_ITERATIONS {
        let pose = Pose::from_dofs(&x);
        let lines = DynamicMooring::at_rest(mooring, &pose, model.line_params)?;
        let residual = f0 - c * x
            + lines.body_load(&pose)
            + drag_load(model, &pose, &Vec6::zeros(), &water)
            + extra;
        worst = residual.amax();
        if worst < EQUILIBRIUM_TOL_N {
            return Ok(pose);
        }
        let mut k = c + mooring.stiffness_matrix(&pose)?;
        // Free DOFs (no restoring, e.g. surge of an unmoored body) carry no residual:
        // a tiny diagonal keeps the Newton matrix invertible without moving them.
        let scale = k.amax();
        for i in 0..6 {
            if k[(i, i)].abs() < 1e-12 * scale {
                k[(i, i)] = 1e-12 * scale;
            }
        }
        let dx = k.try_inverse().ok_or(SimError::Equilibrium {
            residual: worst,
            iterations: 0,
        })? * residual;
        x += dx;
    }
    Err(SimError::Equilibrium {
        residual: worst,
        iterations: EQUILIBRIUM_ITERATIONS,
    })
}

/// Simulates one case: `reductions` of lines 1–3 (fractions), the sea, `duration_s`
/// sampled every `dt_s`.
pub fn simulate(
    model: &CaseModel,
    reductions: &proto::Reductions,
    sea: &SeaInput,
    duration_s: f64,
    dt_s: f64,
) -> Result<Trace, SimError> {
    simulate_from(model, reductions, sea, duration_s, dt_s, &Vec6::zeros())
}

/// As [`simulate`], released at rest from the static equilibrium displaced by
/// `initial_offset` (surge, sway, heave [m], roll, pitch, yaw [rad]) — a free-decay
/// test when the sea is calm. The lines start in their static shape at the displaced
/// pose.
pub fn simulate_from(
    model: &CaseModel,
    reductions: &proto::Reductions,
    sea: &SeaInput,
    duration_s: f64,
    dt_s: f64,
    initial_offset: &Vec6,
) -> Result<Trace, SimError> {
    // Waves over the energetic part of the database band.
    let spectrum = Jonswap::new(sea.hs_m, sea.tp_s, sea.gamma)?;
    let (db_lo, db_hi) = (
        model.hydro.omegas.first().copied().unwrap_or(0.1),
        model.hydro.omegas.last().copied().unwrap_or(2.0),
    );
    let w_lo = db_lo
        .max(BAND_START_PEAK_FRACTION * spectrum.peak_omega())
        .min(0.5 * db_hi);
    let waves = WaveComponents::synthesise(
        &spectrum,
        w_lo,
        db_hi,
        WAVE_COMPONENTS,
        sea.heading_rad,
        sea.seed,
    )?;
    let forcing = Forcing {
        waves,
        ramp_s: RAMP_PERIODS * sea.tp_s,
        current_m_s: sea.current_velocity(),
    };
    simulate_waves(
        model,
        reductions,
        &forcing,
        duration_s,
        dt_s,
        initial_offset,
    )
}

/// The simulation core for any set of wave components (a single one gives regular
/// waves), ramped in over `forcing.ramp_s`, and a uniform current.
pub fn simulate_waves(
    model: &CaseModel,
    reductions: &proto::Reductions,
    forcing: &Forcing,
    duration_s: f64,
    dt_s: f64,
    initial_offset: &Vec6,
) -> Result<Trace, SimError> {
    if !(dt_s > 0.0 && duration_s >= dt_s && duration_s.is_finite()) {
        return Err(SimError::Invalid(format!(
            "duration {duration_s} s / dt {dt_s} s"
        )));
    }
    let (waves, ramp_s, current) = (&forcing.waves, forcing.ramp_s, forcing.current_m_s);
    if !(current.iter().all(|c| c.is_finite()) && ramp_s.is_finite()) {
        return Err(SimError::Invalid("current and ramp must be finite".into()));
    }
    let g = model.env.gravity_m_s2;
    let heading = heading_index(&model.hydro, waves.heading_rad)?;
    let mooring = damaged_mooring(model, reductions);
    let pose0 = static_equilibrium_in(model, &mooring, &current)?;
    let steps = (duration_s / dt_s).round() as usize;
    // Excitation at half steps.
    let xs: Vec<[Complex64; 6]> = waves
        .omega
        .iter()
        .map(|&w| excitation_at(&model.hydro, w, heading))
        .collect();
    let half_rotation: Vec<Complex64> = waves
        .omega
        .iter()
        .map(|w| Complex64::new((0.5 * w * dt_s).cos(), -(0.5 * w * dt_s).sin()))
        .collect();
    let mut phasors: Vec<Complex64> = waves
        .phase
        .iter()
        .map(|e| Complex64::new(e.cos(), -e.sin()))
        .collect();
    let coeffs: Vec<[Complex64; 6]> = xs
        .iter()
        .zip(&waves.amplitude)
        .map(|(x, a)| x.map(|v| v * *a))
        .collect();
    let excitation: Vec<Vec6> = (0..=2 * steps)
        .map(|n| {
            let mut f = Vec6::zeros();
            for (c, p) in coeffs.iter().zip(&phasors) {
                for j in 0..6 {
                    f[j] += (c[j] * p).re;
                }
            }
            for (p, r) in phasors.iter_mut().zip(&half_rotation) {
                *p *= r;
            }
            f * ramp(n as f64 * 0.5 * dt_s, ramp_s)
        })
        .collect();
    // Second-order drift, Newman's approximation per load component d (surge, sway,
    // yaw):
    // F_d(t) = 2 [Σ a_i s_i √|D_i| cos(ω_i t + ε_i)] [Σ a_j √|D_j| cos(ω_j t + ε_j)],
    // s_i = sign D_i, whose mean is Σ a_i² D_i.
    let drift_coeffs = if model.include_drift {
        drift_coefficients_for(model, reductions, heading)?
    } else {
        Vec::new()
    };
    let drift: Vec<[f64; 3]> = if drift_coeffs.is_empty() {
        Vec::new()
    } else {
        let interp = |w: f64, d: usize| {
            let om = &model.hydro.omegas;
            let i = om.partition_point(|&x| x <= w).clamp(1, om.len() - 1);
            let f = ((w - om[i - 1]) / (om[i] - om[i - 1])).clamp(0.0, 1.0);
            drift_coeffs[i - 1][d] * (1.0 - f) + drift_coeffs[i][d] * f
        };
        let roots: Vec<[(f64, f64); 3]> = waves
            .omega
            .iter()
            .zip(&waves.amplitude)
            .map(|(&w, &a)| {
                [0, 1, 2].map(|d| {
                    let c = interp(w, d);
                    (a * c.signum() * c.abs().sqrt(), a * c.abs().sqrt())
                })
            })
            .collect();
        (0..=2 * steps)
            .map(|n| {
                let t = n as f64 * 0.5 * dt_s;
                let mut sums = [(0.0, 0.0); 3];
                for ((w, e), r) in waves.omega.iter().zip(&waves.phase).zip(&roots) {
                    let c = (w * t + e).cos();
                    for d in 0..3 {
                        sums[d].0 += r[d].0 * c;
                        sums[d].1 += r[d].1 * c;
                    }
                }
                let ramped = ramp(t, ramp_s);
                [0, 1, 2].map(|d| 2.0 * sums[d].0 * sums[d].1 * ramped)
            })
            .collect()
    };
    let points: Vec<Vec3> = model
        .strips
        .iter()
        .map(|s| s.point_m)
        .chain(model.plates.iter().map(|p| p.point_m))
        .map(|p| pose0.transform_point(&p))
        .collect();
    let kin = Kinematics::new(&points, waves, model.depth_m, g, dt_s, steps, ramp_s);
    let water_at = |n: usize| -> Vec<Vec3> {
        (0..points.len())
            .map(|ip| kin.at(ip, n) + current)
            .collect()
    };
    let kernel =
        RadiationKernel::from_damping(&model.hydro.omegas, &model.hydro.damping, dt_s, MEMORY_S);
    let mut memory = RadiationMemory::new(kernel);
    let (c, f0) = model.restoring();
    let inertia = model.mass.matrix + model.hydro.added_mass_inf;
    let inv = inertia
        .try_inverse()
        .ok_or_else(|| SimError::Invalid("singular mass matrix".into()))?;
    let start = Pose::from_dofs(&(pose0.to_dofs() + initial_offset));
    let mut lines = lines_at(model, &mooring, &start, &current)?;
    let mut x = start.to_dofs();
    let mut v = Vec6::zeros();
    let mut trace = Trace::with_capacity(dt_s, steps + 1);
    let record = |trace: &mut Trace, x: &Vec6, lines: &DynamicMooring| {
        let mut t = lines.fairlead_tensions_n();
        t.resize(3, 0.0); // an unmoored model records zero tensions
        trace.push([
            x[0],
            x[1],
            x[2],
            x[3].to_degrees(),
            x[4].to_degrees(),
            x[5].to_degrees(),
            t[0],
            t[1],
            t[2],
        ]);
    };
    record(&mut trace, &x, &lines);
    for n in 0..steps {
        let t0 = n as f64 * dt_s;
        let f_moor = lines.body_load(&Pose::from_dofs(&x));
        let mu_history = memory.history_force();
        let (w0, w1) = (water_at(n), water_at(n + 1));
        let w_mid: Vec<Vec3> = w0.iter().zip(&w1).map(|(a, b)| (a + b) * 0.5).collect();
        let accel = |xs: &Vec6, vs: &Vec6, half: usize, water: &[Vec3]| -> Vec6 {
            let pose = Pose::from_dofs(xs);
            let mut second_order = Vec6::zeros();
            if let Some(d) = drift.get(2 * n + half) {
                second_order[0] = d[0];
                second_order[1] = d[1];
                second_order[5] = d[2];
            }
            let f = f0 - c * xs + f_moor + excitation[2 * n + half] + second_order
                - mu_history
                - memory.instantaneous_force(vs)
                + drag_load(model, &pose, vs, water);
            inv * f
        };
        let k1v = accel(&x, &v, 0, &w0);
        let k1x = v;
        let k2v = accel(
            &(x + k1x * (0.5 * dt_s)),
            &(v + k1v * (0.5 * dt_s)),
            1,
            &w_mid,
        );
        let k2x = v + k1v * (0.5 * dt_s);
        let k3v = accel(
            &(x + k2x * (0.5 * dt_s)),
            &(v + k2v * (0.5 * dt_s)),
            1,
            &w_mid,
        );
        let k3x = v + k2v * (0.5 * dt_s);
        let k4v = accel(&(x + k3x * dt_s), &(v + k3v * dt_s), 2, &w1);
        let k4x = v + k3v * dt_s;
        let x1 = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (dt_s / 6.0);
        let v1 = v + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt_s / 6.0);
        if let Some(dof) = (0..6).find(|&j| !x1[j].is_finite() || !v1[j].is_finite()) {
            return Err(SimError::NonFinite {
                t_s: t0 + dt_s,
                dof,
            });
        }
        // Fairleads follow the cubic Hermite interpolant of the platform motion.
        let (xa, va, xb, vb) = (x, v, x1, v1);
        let motion = move |t: f64| {
            let s = ((t - t0) / dt_s).clamp(0.0, 1.0);
            let (s2, s3) = (s * s, s * s * s);
            let (h00, h10, h01, h11) = (
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                -2.0 * s3 + 3.0 * s2,
                s3 - s2,
            );
            let (d00, d10, d01, d11) = (
                6.0 * s2 - 6.0 * s,
                3.0 * s2 - 4.0 * s + 1.0,
                -6.0 * s2 + 6.0 * s,
                3.0 * s2 - 2.0 * s,
            );
            let (a00, a10, a01, a11) = (
                12.0 * s - 6.0,
                6.0 * s - 4.0,
                -12.0 * s + 6.0,
                6.0 * s - 2.0,
            );
            let pos = xa * h00 + va * (h10 * dt_s) + xb * h01 + vb * (h11 * dt_s);
            let vel = (xa * d00 + xb * d01) / dt_s + va * d10 + vb * d11;
            let acc = (xa * a00 + xb * a01) / (dt_s * dt_s) + (va * a10 + vb * a11) / dt_s;
            BodyMotion {
                pose: Pose::from_dofs(&pos),
                velocity: vel,
                acceleration: acc,
            }
        };
        lines.step_to(t0 + dt_s, &motion)?;
        x = x1;
        v = v1;
        memory.push(&v);
        record(&mut trace, &x, &lines);
    }
    Ok(trace)
}

/// Builds the OC4 case model of docs/oc4.md ([`crate::model::ModelSpec::oc4`], or
/// its platform-only variant) from a hydrodynamic database of the
/// `oc4_hull(panel_size)` mesh in depth `depth_m`.
pub fn oc4_model(
    hydro: HydroDatabase,
    hull_volume_m3: f64,
    depth_m: f64,
    segments: usize,
    with_turbine: bool,
) -> CaseModel {
    let spec = if with_turbine {
        crate::model::ModelSpec::oc4()
    } else {
        crate::model::ModelSpec::oc4_platform_only()
    };
    let mut model = spec.assemble(hydro, hull_volume_m3, segments);
    model.depth_m = depth_m;
    model
}

/// Natural period and damping ratio of a free-decay record `y(t)` sampled every `dt`:
/// the mean spacing of successive upward mean-crossings (after the first) and the
/// logarithmic decrement of successive peaks. `None` if fewer than two cycles.
pub fn decay_period_and_damping(y: &[f32], dt: f64) -> Option<(f64, f64)> {
    let n = y.len();
    if n < 4 {
        return None;
    }
    let tail = &y[n * 3 / 4..];
    let mean = tail.iter().map(|v| f64::from(*v)).sum::<f64>() / tail.len() as f64;
    let d: Vec<f64> = y.iter().map(|v| f64::from(*v) - mean).collect();
    let mut ups = Vec::new();
    for k in 1..n {
        if d[k - 1] < 0.0 && d[k] >= 0.0 {
            // Linear interpolation of the crossing time.
            ups.push((k as f64 - d[k] / (d[k] - d[k - 1])) * dt);
        }
    }
    if ups.len() < 3 {
        return None;
    }
    let period = (ups[ups.len() - 1] - ups[1]) / (ups.len() - 2) as f64;
    // Peaks between successive up-crossings.
    let peaks: Vec<f64> = ups
        .windows(2)
        .map(|w| {
            let (a, b) = ((w[0] / dt) as usize, ((w[1] / dt) as usize).min(n - 1));
            d[a..=b].iter().copied().fold(f64::MIN, f64::max)
        })
        .collect();
    let decrement = if peaks.len() >= 2 && peaks[0] > 0.0 && peaks[1] > 0.0 {
        (peaks[0] / peaks[1]).ln()
    } else {
        0.0
    };
    let zeta = decrement
        / (4.0 * std::f64::consts::PI * std::f64::consts::PI + decrement * decrement).sqrt();
    Some((period, zeta))
}

/// Frequency-domain response amplitude operator at `omega` for heading index 0:
/// `ξ = [−ω²(M + A(ω)) − iωB(ω) + C + K_moor]⁻¹ X(ω)` (potential flow, linearised
/// mooring stiffness at the static equilibrium, no viscous damping), `e^{−iωt}`.
///
/// # Errors
/// The static equilibrium or the mooring stiffness fails; `None`-like singular system
/// is reported as [`SimError::Invalid`].
pub fn frequency_domain_rao(
    model: &CaseModel,
    reductions: &proto::Reductions,
    omega: f64,
) -> Result<[Complex64; 6], SimError> {
    rao_with_stiffness(model, &linear_stiffness(model, reductions)?, omega, 0)
}

/// Hydrostatic-plus-gravity restoring and the linearised mooring stiffness at the
/// static equilibrium on the damaged lines.
fn linear_stiffness(model: &CaseModel, reductions: &proto::Reductions) -> Result<Mat6, SimError> {
    let mooring = damaged_mooring(model, reductions);
    let pose = static_equilibrium(model, &mooring)?;
    let (c, _) = model.restoring();
    Ok(c + mooring.stiffness_matrix(&pose)?)
}

/// The RAO at `omega` for a given total linear stiffness and database heading index.
fn rao_with_stiffness(
    model: &CaseModel,
    stiffness: &Mat6,
    omega: f64,
    heading: usize,
) -> Result<[Complex64; 6], SimError> {
    let w = &model.hydro.omegas;
    let i = w.partition_point(|&x| x <= omega).clamp(1, w.len() - 1);
    let f = ((omega - w[i - 1]) / (w[i] - w[i - 1])).clamp(0.0, 1.0);
    let a = model.hydro.added_mass[i - 1] * (1.0 - f) + model.hydro.added_mass[i] * f;
    let b = model.hydro.damping[i - 1] * (1.0 - f) + model.hydro.damping[i] * f;
    let x = excitation_at(&model.hydro, omega, heading);
    let mut z = nalgebra::Matrix6::<Complex64>::zeros();
    for r in 0..6 {
        for col in 0..6 {
            let real =
                -omega * omega * (model.mass.matrix[(r, col)] + a[(r, col)]) + stiffness[(r, col)];
            z[(r, col)] = Complex64::new(real, -omega * b[(r, col)]);
        }
    }
    let rhs = nalgebra::Vector6::<Complex64>::from_iterator(x);
    let xi = z
        .lu()
        .solve(&rhs)
        .ok_or_else(|| SimError::Invalid("singular frequency-domain impedance".into()))?;
    Ok(std::array::from_fn(|j| xi[j]))
}

/// Mean drift coefficients `D(ω) = (F̄_x, F̄_y, M̄_z)/a²` [N/m², N·m/m²] at the database
/// frequencies for heading index 0: from the database's own mean drift when it has one
/// (WAMIT `.8`/`.9`), else with the body moving with its frequency-domain RAO on the
/// damaged lines (far-field formula of [`crate::bem::drift`]; no yaw moment); empty when
/// the database has neither.
///
/// # Errors
/// As [`frequency_domain_rao`].
pub fn mean_drift_coefficients(
    model: &CaseModel,
    reductions: &proto::Reductions,
) -> Result<Vec<[f64; 3]>, SimError> {
    drift_coefficients_for(model, reductions, 0)
}

/// [`mean_drift_coefficients`] for database heading index `ih`.
fn drift_coefficients_for(
    model: &CaseModel,
    reductions: &proto::Reductions,
    ih: usize,
) -> Result<Vec<[f64; 3]>, SimError> {
    use crate::bem::drift::{mean_drift_force, total_kochin};
    let db = &model.hydro;
    if db.mean_drift.len() == db.omegas.len() && !db.omegas.is_empty() {
        return Ok(db
            .mean_drift
            .iter()
            .map(|d| d.get(ih).map_or([0.0; 3], |d| [d[0], d[1], d[5]]))
            .collect());
    }
    if db.kochin_radiation.len() != db.omegas.len() || db.kochin_diffraction.is_empty() {
        return Ok(Vec::new());
    }
    let heading = db.headings_rad.get(ih).copied().unwrap_or(0.0);
    let stiffness = linear_stiffness(model, reductions)?;
    db.omegas
        .iter()
        .enumerate()
        .map(|(i, &omega)| {
            let motion = rao_with_stiffness(model, &stiffness, omega, ih)?;
            let result = crate::bem::solver::FrequencyResult {
                omega,
                added_mass: db.added_mass[i],
                damping: db.damping[i],
                excitation: db.excitation[i].clone(),
                excitation_haskind: Vec::new(),
                froude_krylov: Vec::new(),
                kochin_radiation: db.kochin_radiation[i].clone(),
                kochin_diffraction: db.kochin_diffraction[i].clone(),
            };
            let kochin = total_kochin(&result, ih, &motion);
            let k = wavenumber(omega, model.env.gravity_m_s2, db.water_depth_m);
            let [fx, fy] = mean_drift_force(
                omega,
                k,
                db.water_depth_m,
                model.env.water_density_kg_m3,
                heading,
                &kochin,
            );
            Ok([fx, fy, 0.0])
        })
        .collect()
}

/// Amplitude of the component at `omega` in `y` (least-squares fit of
/// `a cos ωt + b sin ωt + c` over samples `from..`), sampled every `dt`.
pub fn harmonic_amplitude(y: &[f32], dt: f64, omega: f64, from: usize) -> f64 {
    // Normal equations of the 3-parameter fit.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (k, v) in y.iter().enumerate().skip(from) {
        let t = k as f64 * dt;
        let row = nalgebra::Vector3::new((omega * t).cos(), (omega * t).sin(), 1.0);
        ata += row * row.transpose();
        atb += row * f64::from(*v);
    }
    match ata.lu().solve(&atb) {
        Some(p) => p[0].hypot(p[1]),
        None => 0.0,
    }
}
