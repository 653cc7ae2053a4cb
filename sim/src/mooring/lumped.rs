//! One lumped-mass dynamic mooring line (MoorDyn's formulation, Hall & Goupee 2015).
//!
//! The line of unstretched length `L` is cut into `N` equal segments joining `N+1`
//! nodes; node 0 is the anchor (fixed), node `N` the fairlead (kinematics prescribed
//! by the platform). Each segment is an axial spring-damper acting in tension only:
//! `T = EA·(ℓ − l₀)/l₀` for `ℓ > l₀`, plus internal damping `BA·ℓ̇/l₀` with
//! `BA = ζ·l₀·√(EA·m)` (MoorDyn's "fraction of critical" rule: ζ is the damping ratio
//! of the highest axial mode). Loads act on the nodes: half the adjacent segments'
//! submerged weight, Morison drag on the relative velocity split along and across the
//! node tangent `q` (transverse `½ρC_dn d ℓ |v⊥|v⊥`, axial `½ρC_dt π d ℓ |v∥|v∥`),
//! added mass `ρ A l (C_an (I − qqᵀ) + C_at qqᵀ)`, and a seabed spring-damper
//! `(k_b δ − c_b ż)·d·l` when the node penetrates the seabed (never pulling).
//!
//! **Integration.** Leapfrog (kick–drift, i.e. semi-implicit Euler with velocities at
//! half steps): `v_{n+½} = v_{n−½} + h·M⁻¹F(x_n, v̂_n)`, `x_{n+1} = x_n + h·v_{n+½}`.
//! Velocity-dependent loads (internal damping, drag, seabed damping) use the
//! second-order estimate `v̂_n = v_{n−½} + (h/2)·a_{n−1}`, which makes the scheme
//! second-order accurate for them too (plain semi-implicit Euler is first order in
//! the damping: measured 0.45 % tension error at the default step, against < 0.05 %
//! with the estimate). The fixed internal step comes from the exact stability limit
//! of the scheme for `ẍ = −Ω²x − γẋ` (spectral radius of its 3×3 amplification
//! matrix ≤ 1, found by bisection) applied to the stiffest modes: the highest axial
//! mode of the chain, `Ω = (2/l₀)√(EA/m)` at damping ratio ζ, and the seabed contact
//! mode `Ω = √(k_b d/m)`. The step is [`LumpedLineParams::dt_safety`] times the
//! smaller limit, so no segment count can make the line blow up.

use crate::environment::Environment;
use crate::math::{Mat3, Vec3};
use crate::mooring::catenary::{CatenaryProblem, CatenarySolution};
use crate::mooring::equilibrium::settle_static;
use crate::mooring::{LineProperties, MooringError};
use crate::pose::PointKinematics;

/// Default fraction of the explicit stability limit used as the internal step.
pub const DEFAULT_DT_SAFETY: f64 = 0.8;
/// Extra damping rate of the dynamic relaxation [1/s]: critical for a 6 s mode, so the
/// slow pendulum modes of a line (tens of seconds) decay within a few minutes.
const RELAX_DAMPING_PER_S: f64 = 1.0;
/// Longest dynamic relaxation before giving up [s of simulated time].
const RELAX_MAX_TIME_S: f64 = 3000.0;
/// How often the relaxation checks the static residual [s].
const RELAX_CHECK_INTERVAL_S: f64 = 1.0;
/// Relaxation hands over to Newton below this residual, relative to a node's weight.
const RELAX_TOL_REL: f64 = 1e-3;

/// Discretisation and integration parameters of a lumped-mass line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedLineParams {
    /// Number of segments `N` ≥ 1.
    pub segments: usize,
    /// Internal step as a fraction of the stability limit, in (0, 1].
    pub dt_safety: f64,
}

impl Default for LumpedLineParams {
    fn default() -> Self {
        Self {
            segments: proto::settings::DEFAULT_SEGMENTS as usize,
            dt_safety: DEFAULT_DT_SAFETY,
        }
    }
}

/// Per-node constants computed once.
#[derive(Debug, Clone, Copy)]
struct NodeConstants {
    /// Structural mass of an interior node `m·l₀` [kg].
    mass_kg: f64,
    /// Displaced volume of an interior node `A·l₀` [m³].
    volume_m3: f64,
    /// Submerged weight of an interior node `w·l₀` [N].
    weight_n: f64,
    /// `½ρ C_dn d` [kg/m²]: transverse drag per stretched length and |v|v.
    drag_normal: f64,
    /// `½ρ C_dt π d` [kg/m²]: axial drag per stretched length and |v|v.
    drag_axial: f64,
    /// Seabed stiffness per node length `k_b d` [N/m²].
    seabed_k: f64,
    /// Seabed damping per node length `c_b d` [N·s/m²].
    seabed_c: f64,
    /// `ρ C_an` and `ρ C_at` [kg/m³].
    rho_ca_normal: f64,
    rho_ca_axial: f64,
    /// `1/a` of an interior node's mass `a I + b qqᵀ` [1/kg].
    inv_mass: f64,
    /// `b/(a+b)` of an interior node's mass [-].
    mass_ratio: f64,
}

/// A lumped-mass mooring line and its state.
#[derive(Debug, Clone)]
pub struct LumpedLine {
    n: usize,
    /// Unstretched segment length l₀ [m].
    l0: f64,
    /// Axial stiffness of this line (damage applied) [N].
    ea: f64,
    /// Internal damping coefficient BA [N·s].
    ba: f64,
    consts: NodeConstants,
    seabed_z: f64,
    current: Vec3,
    /// Internal time step [s].
    dt_max: f64,
    t: f64,
    /// Node positions [m], earth frame; 0 = anchor, n = fairlead.
    pos: Vec<Vec3>,
    /// Node velocities [m/s] (free nodes: at the last half step).
    vel: Vec<Vec3>,
    /// Velocity estimate at the current time used by velocity-dependent loads [m/s].
    vel_est: Vec<Vec3>,
    /// Node accelerations of the last substep [m/s²].
    acc_prev: Vec<Vec3>,
    /// Fairlead acceleration [m/s²] last prescribed (its inertia loads the body).
    fairlead_acc: Vec3,
    /// Scratch: segment unit vectors, stretched lengths, axial forces.
    seg_u: Vec<Vec3>,
    seg_len: Vec<f64>,
    seg_force: Vec<f64>,
}

impl LumpedLine {
    /// Builds a line from its anchor to a fairlead at rest, starting from the discrete
    /// static equilibrium (catenary shape refined by Newton's method on the nodes).
    ///
    /// `stiffness_factor` is `1 − r` for a damaged line.
    ///
    /// # Errors
    /// Invalid properties or geometry (see [`CatenaryProblem::solve`]), or a static
    /// equilibrium that does not converge.
    pub fn at_rest(
        props: &LineProperties,
        env: &Environment,
        anchor: Vec3,
        fairlead: Vec3,
        length_m: f64,
        stiffness_factor: f64,
        params: LumpedLineParams,
    ) -> Result<Self, MooringError> {
        crate::mooring::properties::validate(props, env)?;
        if params.segments == 0 {
            return Err(MooringError::invalid("segments", 0.0, "must be >= 1"));
        }
        if !(params.dt_safety > 0.0 && params.dt_safety <= 1.0) {
            return Err(MooringError::invalid(
                "dt_safety",
                params.dt_safety,
                "must be in (0, 1]",
            ));
        }
        if !(stiffness_factor.is_finite() && stiffness_factor > 0.0 && stiffness_factor <= 1.0) {
            return Err(MooringError::invalid(
                "stiffness_factor",
                stiffness_factor,
                "must be in (0, 1]",
            ));
        }
        let ea = props.ea_n * stiffness_factor;
        // The dynamic model has no seabed friction: start from the frictionless shape.
        let catenary = catenary_between(props, env, anchor, fairlead, length_m, ea, 0.0)?;
        let n = params.segments;
        let l0 = length_m / n as f64;
        let m = props.mass_per_length_kg_m;
        let rho = env.water_density_kg_m3;
        let d = props.diameter_m;
        let a = m * l0 + rho * props.ca_normal * props.area_m2() * l0;
        let b = rho * (props.ca_axial - props.ca_normal) * props.area_m2() * l0;
        let consts = NodeConstants {
            inv_mass: 1.0 / a,
            mass_ratio: b / (a + b),
            mass_kg: m * l0,
            volume_m3: props.area_m2() * l0,
            weight_n: props.submerged_weight_n_m(env) * l0,
            drag_normal: 0.5 * rho * props.cd_normal * d,
            drag_axial: 0.5 * rho * props.cd_axial * std::f64::consts::PI * d,
            seabed_k: props.seabed_stiffness_pa_m * d,
            seabed_c: props.seabed_damping_pa_s_m * d,
            rho_ca_normal: rho * props.ca_normal,
            rho_ca_axial: rho * props.ca_axial,
        };
        let ba = props.internal_damping_ratio * l0 * (ea * m).sqrt();
        let dt_max = params.dt_safety * stable_step(ea, m, l0, props, ba);

        let horizontal = Vec3::new(fairlead.x - anchor.x, fairlead.y - anchor.y, 0.0);
        let e_h = if horizontal.norm() > 0.0 {
            horizontal / horizontal.norm()
        } else {
            Vec3::x()
        };
        let pos: Vec<Vec3> = (0..=n)
            .map(|i| {
                if i == n {
                    return fairlead;
                }
                let (x, z) = catenary.point_at(i as f64 * l0);
                anchor + e_h * x + Vec3::z() * z
            })
            .collect();
        let mut line = Self {
            n,
            l0,
            ea,
            ba,
            consts,
            seabed_z: env.seabed_z_m(),
            current: Vec3::zeros(),
            dt_max,
            t: 0.0,
            vel: vec![Vec3::zeros(); n + 1],
            vel_est: vec![Vec3::zeros(); n + 1],
            acc_prev: vec![Vec3::zeros(); n + 1],
            pos,
            fairlead_acc: Vec3::zeros(),
            seg_u: vec![Vec3::zeros(); n],
            seg_len: vec![0.0; n],
            seg_force: vec![0.0; n],
        };
        let statics = line.consts_static();
        if settle_static(&mut line.pos, line.l0, line.ea, &statics).is_err() {
            // Newton's method can fail from the catenary shape of a very coarse chain
            // (slack segments, nodes on the seabed): relax the line dynamically with
            // extra damping first, then polish with Newton.
            line.relax(RELAX_MAX_TIME_S, &statics)?;
            settle_static(&mut line.pos, line.l0, line.ea, &statics)?;
        }
        line.vel.iter_mut().for_each(|v| *v = Vec3::zeros());
        line.vel_est.iter_mut().for_each(|v| *v = Vec3::zeros());
        line.acc_prev.iter_mut().for_each(|a| *a = Vec3::zeros());
        line.segment_pass();
        Ok(line)
    }

    /// Dynamic relaxation: integrate with the fairlead fixed and an extra
    /// mass-proportional damping until the static residual is small.
    fn relax(
        &mut self,
        max_time_s: f64,
        statics: &crate::mooring::equilibrium::StaticConstants,
    ) -> Result<(), MooringError> {
        let fairlead = PointKinematics {
            position: self.pos[self.n],
            ..PointKinematics::default()
        };
        let h = self.dt_max;
        let decay = 1.0 - RELAX_DAMPING_PER_S * h;
        let mut scratch = vec![Vec3::zeros(); self.n.saturating_sub(1)];
        let checks = (max_time_s / RELAX_CHECK_INTERVAL_S).ceil() as usize;
        let per_check = (RELAX_CHECK_INTERVAL_S / h).ceil() as usize;
        for _ in 0..checks {
            for _ in 0..per_check {
                self.substep(h, &fairlead);
                self.vel.iter_mut().for_each(|v| *v *= decay);
            }
            self.check_finite()?;
            let worst = crate::mooring::equilibrium::residual_norm(
                &self.pos,
                self.l0,
                self.ea,
                statics,
                &mut scratch,
            );
            if worst < RELAX_TOL_REL * statics.node_weight_n {
                return Ok(());
            }
        }
        Err(MooringError::NotConverged {
            what: "lumped-line dynamic relaxation",
            iterations: checks * per_check,
            residual: crate::mooring::equilibrium::residual_norm(
                &self.pos,
                self.l0,
                self.ea,
                statics,
                &mut scratch,
            ),
        })
    }

    pub(crate) fn consts_static(&self) -> crate::mooring::equilibrium::StaticConstants {
        crate::mooring::equilibrium::StaticConstants {
            node_weight_n: self.consts.weight_n,
            seabed_k: self.consts.seabed_k * self.l0,
            seabed_z: self.seabed_z,
        }
    }

    /// Sets a uniform current [m/s] (earth frame) seen by the line's drag.
    pub fn set_current(&mut self, current: Vec3) {
        self.current = current;
    }

    /// Multiplies the axial stiffness by `ratio` (in (0, 1]: the line loses
    /// stiffness now, as a damage event part-way through a record). The internal
    /// damping, `BA ∝ √EA`, follows it; the internal step stays: the axial stability
    /// limit `∝ 1/√EA` only grows as EA falls. A ratio outside (0, 1] changes nothing.
    pub fn weaken(&mut self, ratio: f64) {
        if ratio > 0.0 && ratio <= 1.0 {
            self.ea *= ratio;
            self.ba *= ratio.sqrt();
        }
    }

    /// The internal integration step [s].
    pub fn internal_dt_s(&self) -> f64 {
        self.dt_max
    }

    /// Simulated time of the line state [s].
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// Sets the line's clock (e.g. to 0 after a settling run) without changing its state.
    pub fn set_time_s(&mut self, t: f64) {
        self.t = t;
    }

    /// Node positions [m], earth frame (0 = anchor).
    pub fn node_positions(&self) -> &[Vec3] {
        &self.pos
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.n
    }

    /// Computes segment unit vectors, stretched lengths and axial forces (spring plus
    /// internal damping) from the current state.
    fn segment_pass(&mut self) {
        for j in 0..self.n {
            let d = self.pos[j + 1] - self.pos[j];
            let len = d.norm();
            let u = d / len;
            let strain_rate = (self.vel_est[j + 1] - self.vel_est[j]).dot(&u) / self.l0;
            let spring = if len > self.l0 {
                self.ea * (len - self.l0) / self.l0
            } else {
                0.0
            };
            self.seg_u[j] = u;
            self.seg_len[j] = len;
            self.seg_force[j] = spring + self.ba * strain_rate;
        }
    }

    /// Hydrodynamic drag on a node of stretched length `len` with tangent `q`.
    #[inline]
    fn drag(&self, q: &Vec3, vel: &Vec3, len: f64) -> Vec3 {
        let v_rel = self.current - vel;
        let vq = v_rel.dot(q);
        let v_axial = q * vq;
        let v_normal = v_rel - v_axial;
        v_normal * (self.consts.drag_normal * len * v_normal.norm())
            + v_axial * (self.consts.drag_axial * len * vq.abs())
    }

    /// Added-mass-including node mass applied as an inverse:
    /// `M = a I + b qqᵀ` ⇒ `M⁻¹F = (F − b/(a+b) (q·F) q)/a` (Sherman–Morrison).
    #[inline]
    fn apply_inverse_mass(&self, q: &Vec3, force: &Vec3) -> Vec3 {
        (force - q * (self.consts.mass_ratio * q.dot(force))) * self.consts.inv_mass
    }

    /// Advances the line to `t_end` with the fairlead following `fairlead(t)`.
    ///
    /// The interval is cut into the fewest equal substeps not longer than the internal
    /// step. The fairlead kinematics are sampled at each substep.
    ///
    /// # Errors
    /// [`MooringError::NonFinite`] if the state diverges.
    pub fn step_to(
        &mut self,
        t_end: f64,
        fairlead: &impl Fn(f64) -> PointKinematics,
    ) -> Result<(), MooringError> {
        let span = t_end - self.t;
        if span <= 0.0 {
            return Ok(());
        }
        let substeps = (span / self.dt_max).ceil().max(1.0) as usize;
        let h = span / substeps as f64;
        let t0 = self.t;
        for k in 0..substeps {
            self.substep(h, &fairlead(t0 + k as f64 * h));
        }
        self.finish_step(t_end, h, &fairlead(t_end))
    }

    /// One internal step of length `h` from the fairlead state `f` at its start (for
    /// callers that advance several lines in lockstep; see [`Self::step_to`]).
    pub(crate) fn substep(&mut self, h: f64, f: &PointKinematics) {
        self.set_fairlead(f);
        self.leapfrog(h);
    }

    /// Ends a sequence of substeps of length `h` at time `t_end` with the fairlead in
    /// state `f`: updates the derived state and checks it.
    pub(crate) fn finish_step(
        &mut self,
        t_end: f64,
        h: f64,
        f: &PointKinematics,
    ) -> Result<(), MooringError> {
        self.t = t_end;
        self.set_fairlead(f);
        self.estimate_velocities(h);
        self.segment_pass();
        self.check_finite()
    }

    fn set_fairlead(&mut self, f: &PointKinematics) {
        let n = self.n;
        self.pos[n] = f.position;
        self.vel[n] = f.velocity;
        self.vel_est[n] = f.velocity;
        self.fairlead_acc = f.acceleration;
    }

    /// `v̂_n = v_{n−½} + (h/2)·a_{n−1}` for the free nodes.
    fn estimate_velocities(&mut self, h: f64) {
        for i in 1..self.n {
            self.vel_est[i] = self.vel[i] + self.acc_prev[i] * (0.5 * h);
        }
    }

    /// One leapfrog step: all forces from the current state, then `v += h·M⁻¹F`, then
    /// `x += h·v` for the free (interior) nodes.
    fn leapfrog(&mut self, h: f64) {
        self.estimate_velocities(h);
        self.segment_pass();
        let c = self.consts;
        for i in 1..self.n {
            let mut force =
                self.seg_u[i] * self.seg_force[i] - self.seg_u[i - 1] * self.seg_force[i - 1];
            let q = (self.pos[i + 1] - self.pos[i - 1]).normalize();
            let len = 0.5 * (self.seg_len[i - 1] + self.seg_len[i]);
            let v = self.vel_est[i];
            force += self.drag(&q, &v, len);
            force.z -= c.weight_n;
            let depth = self.seabed_z - self.pos[i].z;
            if depth > 0.0 {
                let fz = (c.seabed_k * depth - c.seabed_c * v.z) * self.l0;
                force.z += fz.max(0.0);
            }
            let acc = self.apply_inverse_mass(&q, &force);
            self.acc_prev[i] = acc;
            self.vel[i] += acc * h;
        }
        for i in 1..self.n {
            let v = self.vel[i];
            self.pos[i] += v * h;
        }
    }

    fn check_finite(&self) -> Result<(), MooringError> {
        for (node, (p, v)) in self.pos.iter().zip(&self.vel).enumerate() {
            if !(p.iter().all(|x| x.is_finite()) && v.iter().all(|x| x.is_finite())) {
                return Err(MooringError::NonFinite { t_s: self.t, node });
            }
        }
        Ok(())
    }

    /// Force the line exerts on the body at the fairlead [N], earth frame: the top
    /// segment's pull, the fairlead node's half-segment weight and drag, minus the
    /// inertia (with added mass) of that half segment moving with the fairlead.
    pub fn fairlead_force(&self) -> Vec3 {
        let n = self.n;
        let q = self.seg_u[n - 1];
        let len = 0.5 * self.seg_len[n - 1];
        let mut force = -self.seg_u[n - 1] * self.seg_force[n - 1];
        force += self.drag(&q, &self.vel_est[n], len);
        force.z -= 0.5 * self.consts.weight_n;
        // Inertia of the half segment carried by the body: M·a with M from the node
        // mass formula at half length.
        let c = &self.consts;
        let a_coef = 0.5 * (c.mass_kg + c.rho_ca_normal * c.volume_m3);
        let b_coef = 0.5 * (c.rho_ca_axial - c.rho_ca_normal) * c.volume_m3;
        let acc = self.fairlead_acc;
        force -= acc * a_coef + q * (b_coef * q.dot(&acc));
        force
    }

    /// Tension magnitude at the fairlead [N] (magnitude of [`Self::fairlead_force`]).
    pub fn fairlead_tension_n(&self) -> f64 {
        self.fairlead_force().norm()
    }

    /// Axial force of the bottom segment [N] (the anchor load).
    pub fn anchor_tension_n(&self) -> f64 {
        self.seg_force[0].max(0.0)
    }

    /// Kinetic energy of the free nodes (structural mass only) [J]: a settling measure.
    pub fn kinetic_energy_j(&self) -> f64 {
        self.vel[1..self.n]
            .iter()
            .map(|v| 0.5 * self.consts.mass_kg * v.norm_squared())
            .sum()
    }

    /// Mass matrix (structural + added) of the fairlead's half segment [kg], which a
    /// coupled body model may add to its own inertia instead of using
    /// [`Self::fairlead_force`]'s inertia term.
    pub fn fairlead_mass_matrix(&self) -> Mat3 {
        let q = self.seg_u[self.n - 1];
        let c = &self.consts;
        let a = 0.5 * (c.mass_kg + c.rho_ca_normal * c.volume_m3);
        let b = 0.5 * (c.rho_ca_axial - c.rho_ca_normal) * c.volume_m3;
        Mat3::identity() * a + q * q.transpose() * b
    }
}

/// Stability limit of the semi-implicit Euler step for the line's stiffest modes [s].
fn stable_step(ea: f64, m: f64, l0: f64, props: &LineProperties, ba: f64) -> f64 {
    // Highest axial mode of the chain: node mass m·l₀, effective stiffness 4EA/l₀,
    // damping 4BA/l₀ (MoorDyn documentation, "Model stability and segment damping").
    let axial_omega2 = 4.0 * ea / (m * l0 * l0);
    let axial_gamma = 4.0 * ba / (m * l0 * l0);
    // Seabed contact of one node: stiffness k_b d l₀, damping c_b d l₀, mass m l₀.
    let seabed_omega2 = props.seabed_stiffness_pa_m * props.diameter_m / m;
    let seabed_gamma = props.seabed_damping_pa_s_m * props.diameter_m / m;
    super::stability::limit(axial_omega2, axial_gamma)
        .min(super::stability::limit(seabed_omega2, seabed_gamma))
}

/// The quasi-static catenary between an anchor and a fairlead in earth coordinates.
pub(crate) fn catenary_between(
    props: &LineProperties,
    env: &Environment,
    anchor: Vec3,
    fairlead: Vec3,
    length_m: f64,
    ea: f64,
    friction: f64,
) -> Result<CatenarySolution, MooringError> {
    let horizontal = Vec3::new(fairlead.x - anchor.x, fairlead.y - anchor.y, 0.0).norm();
    CatenaryProblem {
        horizontal_span_m: horizontal,
        vertical_span_m: fairlead.z - anchor.z,
        length_m,
        weight_n_m: props.submerged_weight_n_m(env),
        ea_n: ea,
        seabed_friction: friction,
    }
    .solve()
}
