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
//! half steps): `v_{n+½} = v_{n−½} + h·M⁻¹F`, `x_{n+1} = x_n + h·v_{n+½}`. The
//! spring, weight and seabed-spring loads are taken at `x_n`; the drag at the
//! second-order velocity estimate `v̂_n = v_{n−½} + (h/2)·a_{n−1}`. The internal and
//! seabed damping — linear in the velocity, and heavy (MoorDyn's rule makes the
//! highest axial mode critically damped) — are trapezoidal in the velocity,
//! `−C (v_{n−½} + v_{n+½})/2`, which is second order and removes them from the
//! stability limit: each step solves one block-tridiagonal 3×3 system along the line
//! (the damping couples neighbouring nodes through their segment), `O(N)`. The fixed
//! internal step is [`LumpedLineParams::dt_safety`] times the scheme's exact limit
//! `h = 2/Ω` (mooring::stability) for the stiffest modes: the highest axial mode of
//! the chain, `Ω = (2/l₀)√(EA/m)`, and the seabed contact mode `Ω = √(k_b d/m)`, so no
//! segment count can make the line blow up. For the OC4 chain at 20 segments this is
//! 13 ms, against 3 ms for the same leapfrog with the damping explicit.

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
    /// `a` of an interior node's mass `a I + b qqᵀ` [kg] (structural plus transverse
    /// added mass).
    mass_isotropic: f64,
    /// `b` of an interior node's mass: axial minus transverse added mass [kg].
    mass_axial: f64,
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
    /// Scratch: segment unit vectors, stretched lengths, axial forces (spring plus
    /// internal damping at the velocity estimate) and spring forces alone.
    seg_u: Vec<Vec3>,
    seg_len: Vec<f64>,
    seg_force: Vec<f64>,
    seg_spring: Vec<f64>,
    /// Scratch of the implicit damping solve, one entry per free node `i`: the
    /// eliminated block's inverse applied to the segment on its right, `Â⁻¹uᵢ`, and to
    /// the eliminated right-hand side, `Â⁻¹r̂`.
    solve_w: Vec<Vec3>,
    solve_q: Vec<Vec3>,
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
            mass_isotropic: a,
            mass_axial: b,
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
        let dt_max = params.dt_safety * stable_step(ea, m, l0, props);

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
            seg_spring: vec![0.0; n],
            solve_w: vec![Vec3::zeros(); n.saturating_sub(1)],
            solve_q: vec![Vec3::zeros(); n.saturating_sub(1)],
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

    /// Computes segment unit vectors, stretched lengths and spring forces (tension
    /// only) from the node positions.
    fn geometry_pass(&mut self) {
        for j in 0..self.n {
            let d = self.pos[j + 1] - self.pos[j];
            let len = d.norm();
            self.seg_u[j] = d / len;
            self.seg_len[j] = len;
            self.seg_spring[j] = if len > self.l0 {
                self.ea * (len - self.l0) / self.l0
            } else {
                0.0
            };
        }
    }

    /// [`Self::geometry_pass`] plus each segment's axial force: spring and internal
    /// damping at the velocity estimate (the loads the line reports).
    fn segment_pass(&mut self) {
        self.geometry_pass();
        for j in 0..self.n {
            let strain_rate = (self.vel_est[j + 1] - self.vel_est[j]).dot(&self.seg_u[j]) / self.l0;
            self.seg_force[j] = self.seg_spring[j] + self.ba * strain_rate;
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

    /// Added-mass-including mass of an interior node with tangent `q`: `a I + b qqᵀ`.
    #[inline]
    fn node_mass(&self, q: &Vec3) -> Mat3 {
        Mat3::from_diagonal_element(self.consts.mass_isotropic)
            + q * q.transpose() * self.consts.mass_axial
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

    /// One step: the spring, weight, seabed-spring and drag loads explicit from the
    /// current state; the internal and seabed damping implicit (trapezoidal in the
    /// velocity), solved as one block-tridiagonal system along the line; then
    /// `x += h·v` for the free (interior) nodes.
    ///
    /// With `Δ = v_{n+½} − v_{n−½}` and the damping matrix `C` (segment `j` adds
    /// `c uⱼuⱼᵀ`, `c = BA/l₀`, between its two nodes; a grounded node adds `c_b d l₀`
    /// vertically), `M Δ/h = F − C (v_{n−½} + v_{n+½})/2` gives
    /// `(M + (h/2) C) Δ = h (F − C v_{n−½})`. The fairlead's velocity enters at the
    /// middle of the step, `v_f + (h/2) a_f`. The couplings `−(h/2) c uⱼuⱼᵀ` are rank
    /// one, so the block-Thomas elimination changes each diagonal block `A` by a
    /// rank-one term `−β u uᵀ`, whose inverse follows from `A⁻¹` by Sherman–Morrison:
    /// `Â⁻¹ = A⁻¹ + γ y yᵀ`, `y = A⁻¹u`, `γ = β/(1 − β u·y)`. `A⁻¹` depends on the node
    /// alone, so only scalars and 3-vectors pass from node to node (a short dependency
    /// chain along the line).
    fn leapfrog(&mut self, h: f64) {
        self.estimate_velocities(h);
        self.geometry_pass();
        let c = self.consts;
        let n = self.n;
        let seg_c = self.ba / self.l0;
        let coupling = 0.5 * h * seg_c;
        let fairlead_mid = self.vel[n] + self.fairlead_acc * (0.5 * h);
        // The previous node's u·Â⁻¹u, Â⁻¹u and eliminated right-hand side.
        let (mut s_prev, mut w_prev, mut r_prev) = (0.0, Vec3::zeros(), Vec3::zeros());
        for i in 1..n {
            let (u_left, u_right) = (self.seg_u[i - 1], self.seg_u[i]);
            let mut force = u_right * self.seg_spring[i] - u_left * self.seg_spring[i - 1];
            let q = (self.pos[i + 1] - self.pos[i - 1]).normalize();
            let len = 0.5 * (self.seg_len[i - 1] + self.seg_len[i]);
            force += self.drag(&q, &self.vel_est[i], len);
            force.z -= c.weight_n;
            // The damping's explicit part −C v at v_{n−½} (the anchor is at rest).
            let v = self.vel[i];
            let right = if i + 1 == n {
                fairlead_mid
            } else {
                self.vel[i + 1]
            };
            force += u_left * (seg_c * u_left.dot(&(self.vel[i - 1] - v)))
                + u_right * (seg_c * u_right.dot(&(right - v)));
            let mut block = self.node_mass(&q)
                + (u_left * u_left.transpose() + u_right * u_right.transpose()) * coupling;
            let depth = self.seabed_z - self.pos[i].z;
            // Contact (never pulling) is decided at the velocity estimate.
            if depth > 0.0 && c.seabed_k * depth - c.seabed_c * self.vel_est[i].z > 0.0 {
                let damping = c.seabed_c * self.l0;
                force.z += c.seabed_k * depth * self.l0 - damping * v.z;
                block[(2, 2)] += 0.5 * h * damping;
            }
            let rhs = force * h;
            // M is positive definite and C positive semi-definite: the block inverts.
            let inverse = block.try_inverse().unwrap_or_else(Mat3::zeros);
            // Eliminate the coupling to node i − 1 (none to the anchor).
            let (y, gamma, rhs) = if i >= 2 {
                let y = inverse * u_left;
                let beta = coupling * coupling * s_prev;
                let gamma = beta / (1.0 - beta * u_left.dot(&y));
                (y, gamma, rhs + u_left * (coupling * w_prev.dot(&r_prev)))
            } else {
                (Vec3::zeros(), 0.0, rhs)
            };
            let w = inverse * u_right + y * (gamma * y.dot(&u_right));
            self.solve_w[i - 1] = w;
            self.solve_q[i - 1] = inverse * rhs + y * (gamma * y.dot(&rhs));
            (s_prev, w_prev, r_prev) = (u_right.dot(&w), w, rhs);
        }
        // Back substitution; the fairlead's side of node n − 1 is prescribed.
        let mut next = Vec3::zeros();
        for i in (1..n).rev() {
            let delta = if i + 1 < n {
                self.solve_q[i - 1] + self.solve_w[i - 1] * (coupling * self.seg_u[i].dot(&next))
            } else {
                self.solve_q[i - 1]
            };
            self.acc_prev[i] = delta / h;
            self.vel[i] += delta;
            next = delta;
        }
        for i in 1..n {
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
fn stable_step(ea: f64, m: f64, l0: f64, props: &LineProperties) -> f64 {
    // Highest axial mode of the chain: node mass m·l₀, effective stiffness 4EA/l₀
    // (MoorDyn documentation, "Model stability and segment damping"). Its damping
    // 4BA/l₀ is integrated implicitly and does not limit the step.
    let axial_omega2 = 4.0 * ea / (m * l0 * l0);
    // Seabed contact of one node: stiffness k_b d l₀, mass m l₀ (its damping is
    // implicit too).
    let seabed_omega2 = props.seabed_stiffness_pa_m * props.diameter_m / m;
    super::stability::limit(axial_omega2).min(super::stability::limit(seabed_omega2))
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
