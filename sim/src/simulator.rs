//! The simulator: the plant's state, one control period (actuators, contact and push wrenches,
//! integration), the contact law's stability caps, energy and momentum.

use crate::contact::{contact_force, ContactParams, ContactState, Ground, StabilityLimits};
use crate::integrator::Workspace;
use crate::{Actuators, Integrator, Push, Sensors, SimError};
use dynamics::spatial::Force;
use dynamics::{Data, Model};
use nalgebra::{DVector, Vector3};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// A point of the robot that can touch the ground (a sole corner, a point foot).
#[derive(Clone, Debug)]
pub struct ContactPoint {
    /// Name (for logs).
    pub name: String,
    /// The body (joint index) it is fixed to.
    pub body: usize,
    /// Position in the body frame.
    pub point: Vector3<f64>,
    /// Friction coefficient for this point (`None`: the ground's); a low-friction patch under one foot.
    pub friction: Option<f64>,
}

impl ContactPoint {
    /// A contact point at `offset` in frame `frame` of the model.
    pub fn at_frame(
        model: &Model,
        name: &str,
        frame: &str,
        offset: Vector3<f64>,
    ) -> Result<ContactPoint, SimError> {
        let id = model
            .frame_id(frame)
            .map_err(|_| SimError::UnknownFrame(frame.to_string()))?;
        let f = &model.frames[id];
        let body = f
            .parent
            .ok_or_else(|| SimError::UnknownFrame(format!("{frame} (fixed to the world)")))?;
        Ok(ContactPoint {
            name: name.to_string(),
            body,
            point: f.placement.act_point(&offset),
            friction: None,
        })
    }

    /// The point's world position and velocity, from the placements and body twists of
    /// forward kinematics in `data`: `p = oMᵢ p_i`, `ṗ = R (vᵢ + ωᵢ × p_i)`.
    fn world_state(&self, data: &Data) -> (Vector3<f64>, Vector3<f64>) {
        let o = &data.o_m_i[self.body];
        let vb = &data.v[self.body];
        (
            o.act_point(&self.point),
            o.rotation * (vb.linear + vb.angular.cross(&self.point)),
        )
    }
}

/// The contact law at point `p` of a plant configured by `config` ([`contact_force`] with the
/// point's friction, else the ground's), from forward kinematics in `data`; updates `state` and
/// returns the force on the robot (world) and the point's world position.
fn point_law(
    config: &SimConfig,
    p: &ContactPoint,
    limits: &StabilityLimits,
    data: &Data,
    state: &mut ContactState,
) -> (Vector3<f64>, Vector3<f64>) {
    let (pw, vw) = p.world_state(data);
    let mu = p.friction.unwrap_or(config.ground.friction);
    let f = contact_force(&config.ground, &config.contact, limits, mu, &pw, &vw, state);
    (f, pw)
}

/// Simulator configuration.
#[derive(Clone, Debug)]
pub struct SimConfig {
    /// Control period (s); torques are held over it.
    pub control_period: f64,
    /// Integration substeps per control period (the least; see [`Simulator::substeps_now`]).
    pub substeps: usize,
    /// Split each period into as many substeps as the contact law needs to integrate its
    /// tangential stiffness on the lightest contact body without capping it (default on): a
    /// light foot on a capped, softened contact rolls and lifts its partner (G1, 47 g of
    /// effective mass under its four sole points, needs 2 at 1 ms; Solo-12's 21 g feet need 3).
    pub contact_substeps: bool,
    /// The time integrator.
    pub integrator: Integrator,
    /// Recompute the contact points' effective masses (the contact law's stability caps) every
    /// this many control periods; they change with the configuration only slowly.
    pub stability_update_every: usize,
    /// The ground.
    pub ground: Ground,
    /// Contact law parameters.
    pub contact: ContactParams,
    /// Actuator model.
    pub actuators: Actuators,
    /// Sensor noise.
    pub sensors: Sensors,
    /// Seed of every random draw.
    pub seed: u64,
    /// The base below this height (m) counts as a fall.
    pub min_base_height: f64,
    /// A non-foot body without geometry probes whose origin comes closer than this to the ground
    /// (m) counts as a fall.
    pub body_clearance: f64,
    /// A non-foot body whose geometry probes (see [`Simulator::set_body_probes`]) come closer
    /// than this to the ground (m) counts as a fall: its geometry touches.
    pub geometry_clearance: f64,
    /// Hard joint stops at the URDF position limits: beyond a limit the joint meets a stiff
    /// spring–damper that only pushes back, `τ = −max(0, k δ + b δ̇)` with `k = M_ii ω_s²`,
    /// `b = 2 M_ii ω_s` (critically damped), `ω_s = 300 rad/s` (resolved by the 1 ms step).
    pub joint_stops: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_period: 1e-3,
            substeps: 1,
            contact_substeps: true,
            integrator: Integrator::RungeKutta4,
            stability_update_every: 20,
            ground: Ground::default(),
            contact: ContactParams::default(),
            actuators: Actuators::default(),
            sensors: Sensors::default(),
            seed: 0,
            min_base_height: f64::NEG_INFINITY,
            body_clearance: 0.02,
            geometry_clearance: 0.002,
            joint_stops: false,
        }
    }
}

/// What one control period did.
#[derive(Clone, Debug, Default)]
pub struct StepReport {
    /// Applied joint torques (actuated dofs) after delay, saturation and noise.
    pub tau_applied: DVector<f64>,
    /// Number of joints whose command was clipped at the effort limit.
    pub saturated: usize,
    /// Mean acceleration over the period, `(v_end ⊖ v_start)/T` (nv).
    pub qdd_mean: DVector<f64>,
}

/// Largest rotation (rad) of any joint or of the base within one integration step: a period in
/// which a joint spins faster than `MAX_STEP_ANGLE / h` is split into more substeps (see
/// [`Simulator::substeps_now`]).
pub const MAX_STEP_ANGLE: f64 = 0.05;

/// Most substeps one control period is split into when joints spin fast.
pub const MAX_ADAPTIVE_SUBSTEPS: usize = 64;

/// Most substeps the contact rule asks for ([`SimConfig::contact_substeps`]); past it the contact
/// law's stability caps soften the springs instead.
pub const MAX_CONTACT_SUBSTEPS: usize = 8;

/// Stiffness frequency of the hard joint stops (rad/s).
const STOP_OMEGA: f64 = 300.0;

/// Adds the hard joint stops' torques at `(q, v)` to `tau` (see [`SimConfig::joint_stops`]).
fn joint_stop_torques(
    model: &Model,
    inertia: &DVector<f64>,
    q: &[f64],
    v: &[f64],
    tau: &mut DVector<f64>,
) {
    let off = model.actuated_offset();
    for i in 0..model.n_actuated() {
        let j = model.actuated_joint(i);
        let (qi, vi, m) = (q[j.idx_q], v[off + i], inertia[off + i]);
        let (k, b) = (m * STOP_OMEGA * STOP_OMEGA, 2.0 * m * STOP_OMEGA);
        if qi > j.upper {
            tau[off + i] -= (k * (qi - j.upper) + b * vi).max(0.0);
        } else if qi < j.lower {
            tau[off + i] += (k * (j.lower - qi) - b * vi).max(0.0);
        }
    }
}

/// The plant.
pub struct Simulator {
    pub(crate) model: Model,
    pub(crate) data: Data,
    /// Configuration.
    pub config: SimConfig,
    pub(crate) q: DVector<f64>,
    pub(crate) v: DVector<f64>,
    pub(crate) t: f64,
    pub(crate) points: Vec<ContactPoint>,
    pub(crate) states: Vec<ContactState>,
    /// Mean contact force per point over the last control period (world).
    pub(crate) mean_forces: Vec<Vector3<f64>>,
    pub(crate) pushes: Vec<Push>,
    pub(crate) effort: DVector<f64>,
    pub(crate) commands: crate::actuators::CommandQueue,
    pub(crate) tau_arrived: DVector<f64>,
    pub(crate) tau_motor: DVector<f64>,
    /// Diagonal of M at the last stability update (friction cap, joint-stop stiffness).
    pub(crate) joint_inertia: DVector<f64>,
    pub(crate) tau_stage: DVector<f64>,
    pub(crate) rng: StdRng,
    pub(crate) fext: Vec<Force>,
    pub(crate) tau_full: DVector<f64>,
    pub(crate) q_next: DVector<f64>,
    pub(crate) dv: DVector<f64>,
    pub(crate) v_start: DVector<f64>,
    pub(crate) foot_bodies: Vec<bool>,
    /// Per body, points of its geometry (body frame) the fall detector checks; empty: the origin.
    pub(crate) body_probes: Vec<Vec<Vector3<f64>>>,
    pub(crate) report: StepReport,
    pub(crate) stage_states: Vec<ContactState>,
    pub(crate) limits: Vec<StabilityLimits>,
    /// The contact rule's substeps (see [`SimConfig::contact_substeps`]).
    pub(crate) contact_substeps: usize,
    /// The contact points grouped by the body they sit on (point indices, in order).
    pub(crate) contact_bodies: Vec<Vec<usize>>,
    /// Each such body's effective mass at the last stability update (kg).
    pub(crate) contact_body_mass: Vec<f64>,
    pub(crate) ws: Workspace,
    /// Control periods run (the clock: t = steps × T at the end of each).
    pub(crate) steps: u64,
    pub(crate) periods: u64,
}

impl Simulator {
    /// A simulator for `model` with the given contact points, at the neutral configuration.
    pub fn new(
        model: Model,
        config: SimConfig,
        points: Vec<ContactPoint>,
    ) -> Result<Simulator, SimError> {
        let na = model.n_actuated();
        let effort = match &config.actuators.effort_limits {
            Some(l) if l.len() != na => {
                return Err(SimError::Dimension {
                    what: "effort limits",
                    expected: na,
                    got: l.len(),
                })
            }
            Some(l) => DVector::from_vec(l.clone()),
            None => DVector::from_fn(na, |i, _| model.actuated_joint(i).effort_limit),
        };
        let mut foot_bodies = vec![false; model.njoints()];
        for p in &points {
            if p.body >= model.njoints() {
                return Err(SimError::UnknownFrame(format!(
                    "body {} of contact '{}'",
                    p.body, p.name
                )));
            }
            foot_bodies[p.body] = true;
        }
        let mut contact_bodies: Vec<Vec<usize>> = Vec::new();
        for (k, p) in points.iter().enumerate() {
            match contact_bodies
                .iter_mut()
                .find(|g| points[g[0]].body == p.body)
            {
                Some(g) => g.push(k),
                None => contact_bodies.push(vec![k]),
            }
        }
        let data = Data::new(&model);
        let q = dynamics::neutral(&model);
        let nv = model.nv;
        let n = points.len();
        let nj = model.njoints();
        let rng = StdRng::seed_from_u64(config.seed);
        Ok(Simulator {
            data,
            q,
            v: DVector::zeros(nv),
            t: 0.0,
            states: vec![ContactState::default(); n],
            mean_forces: vec![Vector3::zeros(); n],
            points,
            pushes: Vec::new(),
            effort,
            commands: Default::default(),
            tau_arrived: DVector::zeros(na),
            tau_motor: DVector::zeros(na),
            joint_inertia: DVector::zeros(nv),
            tau_stage: DVector::zeros(nv),
            rng,
            fext: vec![Force::zero(); nj],
            tau_full: DVector::zeros(nv),
            q_next: DVector::zeros(model.nq),
            dv: DVector::zeros(nv),
            v_start: DVector::zeros(nv),
            body_probes: vec![Vec::new(); nj],
            foot_bodies,
            report: StepReport {
                tau_applied: DVector::zeros(na),
                saturated: 0,
                qdd_mean: DVector::zeros(nv),
            },
            stage_states: vec![ContactState::default(); n],
            limits: vec![StabilityLimits::none(); n],
            contact_substeps: 1,
            contact_body_mass: vec![f64::INFINITY; contact_bodies.len()],
            contact_bodies,
            ws: Workspace {
                a: std::array::from_fn(|_| DVector::zeros(nv)),
                v: std::array::from_fn(|_| DVector::zeros(nv)),
                k: std::array::from_fn(|_| DVector::zeros(nv)),
                f: std::array::from_fn(|_| vec![Vector3::zeros(); n]),
                q_stage: DVector::zeros(model.nq),
                dv: DVector::zeros(nv),
            },
            steps: 0,
            periods: 0,
            model,
            config,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Sets the state (q is normalised) and resets contacts to re-anchor where they touch.
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), SimError> {
        dynamics::kinematics::check_state(&self.model, q, Some(v), None)?;
        self.q.copy_from_slice(q);
        dynamics::normalize(&self.model, self.q.as_mut_slice())?;
        self.v.copy_from_slice(v);
        for s in &mut self.states {
            *s = ContactState::default();
        }
        self.periods = 0;
        Ok(())
    }

    /// True configuration.
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// True velocity.
    pub fn v(&self) -> &DVector<f64> {
        &self.v
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Contact points.
    pub fn contact_points(&self) -> &[ContactPoint] {
        &self.points
    }

    /// Per-point contact state after the last substep.
    pub fn contact_states(&self) -> &[ContactState] {
        &self.states
    }

    /// Mean contact force per point over the last control period (world, N): the ground truth the
    /// controller's predicted forces are compared with.
    pub fn mean_contact_forces(&self) -> &[Vector3<f64>] {
        &self.mean_forces
    }

    /// Changes the friction coefficient under one contact point (a low-friction patch).
    pub fn set_point_friction(&mut self, index: usize, mu: Option<f64>) {
        if let Some(p) = self.points.get_mut(index) {
            p.friction = mu;
        }
    }

    /// Sets the geometry the fall detector judges each body by: per body (joint index), points
    /// of its collision geometry in the body frame (a body with none is judged by its origin).
    /// Extra or missing entries are ignored.
    pub fn set_body_probes(&mut self, probes: Vec<Vec<Vector3<f64>>>) {
        for (slot, p) in self.body_probes.iter_mut().zip(probes) {
            *slot = p;
        }
    }

    /// Schedules a push.
    pub fn add_push(&mut self, push: Push) {
        self.pushes.push(push);
    }

    /// Scheduled pushes.
    pub fn pushes(&self) -> &[Push] {
        &self.pushes
    }

    /// The report of the last control period.
    pub fn last_report(&self) -> &StepReport {
        &self.report
    }

    /// Advances one control period with commanded joint torques (actuated dofs): the command
    /// joins the actuators' queue (latency), then `substeps` integration steps, each with the
    /// actuator model of [`crate::Actuators`].
    pub fn step(&mut self, tau_cmd: &[f64]) -> Result<&StepReport, SimError> {
        self.step_with_latency(tau_cmd, 0.0)
    }

    /// [`Self::step`] with a command that arrives `extra_latency` seconds later than the
    /// configured latency (a controller tick that overran its period).
    pub fn step_with_latency(
        &mut self,
        tau_cmd: &[f64],
        extra_latency: f64,
    ) -> Result<&StepReport, SimError> {
        let na = self.model.n_actuated();
        if tau_cmd.len() != na {
            return Err(SimError::Dimension {
                what: "torque command",
                expected: na,
                got: tau_cmd.len(),
            });
        }
        self.queue_command(tau_cmd, extra_latency);
        self.v_start.copy_from(&self.v);
        for f in &mut self.mean_forces {
            *f = Vector3::zeros();
        }
        if self
            .periods
            .is_multiple_of(self.config.stability_update_every.max(1) as u64)
        {
            self.update_stability_limits()?;
        }
        self.periods += 1;
        let substeps = self.substeps_now();
        let h = self.config.control_period / substeps as f64;
        for _ in 0..substeps {
            self.actuate(h);
            match self.substep(h) {
                Ok(()) => {}
                // A state (or an integration stage) that blew up is a fall, not an error: the
                // state is marked non-finite, [`Self::fallen`] reports it and the trial ends.
                Err(SimError::Dynamics(dynamics::Error::NonFinite { .. })) => {
                    self.q[0] = f64::NAN;
                    break;
                }
                Err(e) => return Err(e),
            }
            for (m, s) in self.mean_forces.iter_mut().zip(&self.states) {
                *m += s.force / substeps as f64;
            }
        }
        self.steps += 1;
        if self.q[0].is_finite() {
            self.t = self.steps as f64 * self.config.control_period;
        }
        self.report.qdd_mean.copy_from(&self.v);
        self.report.qdd_mean -= &self.v_start;
        self.report.qdd_mean /= self.config.control_period;
        Ok(&self.report)
    }

    /// The effective mass of the lightest contact body (kg), `min_b 1/λ_max(J_b M⁻¹ J_bᵀ)` over
    /// the bodies that carry contact points, at the last stability update (infinite before the
    /// first step).
    pub fn lightest_contact_mass(&self) -> f64 {
        self.contact_body_mass
            .iter()
            .fold(f64::INFINITY, |a, &m| a.min(m))
    }

    /// The substeps of the coming period: the largest of the configured ones, the contact
    /// substeps (the fewest that integrate the lightest contact body's tangential spring uncapped;
    /// see [`SimConfig::contact_substeps`]) and, when a joint (or the base's rotation) moves faster
    /// than [`MAX_STEP_ANGLE`] per step, `n = ⌈T ‖ω‖∞ / Δθ⌉` (at most [`MAX_ADAPTIVE_SUBSTEPS`]). RK4 on the configuration manifold is accurate for rotations well
    /// under a radian per step; a light link spun up by a falling robot's stale torques at
    /// 10³ rad/s would otherwise turn ~1 rad per 1 ms step, where the integration creates energy
    /// and blows up. Standing and balancing (a few rad/s) never trigger it.
    pub fn substeps_now(&self) -> usize {
        let skip = if self.model.has_free_flyer() { 3 } else { 0 };
        let fastest = self
            .v
            .iter()
            .skip(skip)
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        let floor = self.config.substeps.max(self.contact_substeps).max(1);
        let n = (self.config.control_period * fastest / MAX_STEP_ANGLE).ceil();
        if n.is_finite() {
            (n as usize).clamp(floor, MAX_ADAPTIVE_SUBSTEPS.max(floor))
        } else {
            floor
        }
    }

    /// The effective mass of every contact body and the contact law's stability caps it implies;
    /// once every [`SimConfig::stability_update_every`] periods.
    ///
    /// The points on one body act in parallel (n springs of stiffness k on one foot are n k on its
    /// modes), so a body's effective mass is that of its lightest mode under all its points,
    /// `m_b = 1/λ_max(J_b M⁻¹ J_bᵀ)`, `J_b` the stacked 3-row Jacobians of its points. The
    /// contact substeps ([`SimConfig::contact_substeps`]) are the fewest that integrate the
    /// tangential spring of the lightest body uncapped, `n = ⌈T √(k_t/m_b) / 1.5⌉`
    /// (|ω h| ≤ 1.5), at most [`MAX_CONTACT_SUBSTEPS`]; the caps ([`StabilityLimits::for_mass`])
    /// are then taken at the step `h = T/n` that will run, and bind only on what is stiffer than
    /// that (the dampers, a deep penetration).
    fn update_stability_limits(&mut self) -> Result<(), SimError> {
        dynamics::crba(&self.model, &mut self.data, self.q.as_slice())?;
        for k in 0..self.model.nv {
            self.joint_inertia[k] = self.data.mass_matrix[(k, k)];
        }
        if self.points.is_empty() {
            return Ok(());
        }
        let Some(chol) = self.data.mass_matrix.clone().cholesky() else {
            return Ok(());
        };
        // The caps are taken at the step that will run, known only once the lightest body is:
        // first the masses, then the caps.
        for g in 0..self.contact_bodies.len() {
            self.contact_body_mass[g] = self.body_effective_mass(&chol, &self.contact_bodies[g]);
        }
        let lightest = self.lightest_contact_mass();
        let t = self.config.control_period;
        self.contact_substeps = if self.config.contact_substeps {
            let n = (t * (self.config.contact.tangential_stiffness / lightest).sqrt() / 1.5).ceil();
            if n.is_finite() {
                (n as usize).clamp(1, MAX_CONTACT_SUBSTEPS)
            } else {
                1
            }
        } else {
            1
        };
        let h = t / self.contact_substeps.max(self.config.substeps.max(1)) as f64;
        for (members, &m) in self.contact_bodies.iter().zip(&self.contact_body_mass) {
            let lim = if m < f64::MAX {
                StabilityLimits::for_mass(m, h, self.config.contact.stiffness)
            } else {
                StabilityLimits::none()
            };
            for &k in members {
                self.limits[k] = lim;
            }
        }
        Ok(())
    }

    /// A body's effective mass under the points `members` (all on that body),
    /// `1/λ_max(J_b M⁻¹ J_bᵀ)` with `J_b` their stacked linear Jacobians (`f64::MAX` when the
    /// points cannot move).
    fn body_effective_mass(
        &self,
        chol: &nalgebra::Cholesky<f64, nalgebra::Dyn>,
        members: &[usize],
    ) -> f64 {
        let body = self.points[members[0]].body;
        let mut jt = nalgebra::DMatrix::zeros(self.model.nv, 3 * members.len());
        for (c, &k) in members.iter().enumerate() {
            let pw = self.data.o_m_i[body].act_point(&self.points[k].point);
            for &d in &self.model.supports[body] {
                let col = self.data.j.column(d);
                let lin = Vector3::new(col[0], col[1], col[2])
                    - pw.cross(&Vector3::new(col[3], col[4], col[5]));
                for r in 0..3 {
                    jt[(d, 3 * c + r)] = lin[r];
                }
            }
        }
        let lmax = (jt.transpose() * chol.solve(&jt))
            .symmetric_eigenvalues()
            .max();
        if lmax > 0.0 {
            1.0 / lmax
        } else {
            f64::MAX
        }
    }

    /// Accelerations at time `t` and state `state` (None: the current one), with contact and push
    /// forces. `commit`: update the persistent contact states, else a scratch copy.
    pub(crate) fn dynamics_at(
        &mut self,
        t: f64,
        state: Option<(&DVector<f64>, &DVector<f64>)>,
        accel: &mut DVector<f64>,
        forces: &mut [Vector3<f64>],
        commit: bool,
    ) -> Result<(), SimError> {
        let model = &self.model;
        let data = &mut self.data;
        let (q, v) = match state {
            Some((q, v)) => (q.as_slice(), v.as_slice()),
            None => (self.q.as_slice(), self.v.as_slice()),
        };
        dynamics::kinematics::forward_kinematics(model, data, q, v, self.dv.as_slice())?;
        for f in &mut self.fext {
            *f = Force::zero();
        }
        let states = if commit {
            &mut self.states
        } else {
            &mut self.stage_states
        };
        for (((p, s), out), lim) in self
            .points
            .iter()
            .zip(states.iter_mut())
            .zip(forces.iter_mut())
            .zip(&self.limits)
        {
            let (f, _) = point_law(&self.config, p, lim, data, s);
            *out = f;
            if s.active {
                let fl = data.o_m_i[p.body].rotation.tr_mul(&f);
                self.fext[p.body] += Force::new(fl, p.point.cross(&fl));
            }
        }
        for push in &self.pushes {
            if push.active(t) {
                let o = &data.o_m_i[push.body];
                let fl = o.rotation.tr_mul(&push.force);
                self.fext[push.body] += Force::new(fl, push.point.cross(&fl));
            }
        }
        let tau = if self.config.joint_stops {
            self.tau_stage.copy_from(&self.tau_full);
            joint_stop_torques(model, &self.joint_inertia, q, v, &mut self.tau_stage);
            &self.tau_stage
        } else {
            &self.tau_full
        };
        dynamics::aba(model, data, q, v, tau.as_slice(), Some(&self.fext))?;
        accel.copy_from(&data.ddq);
        Ok(())
    }

    /// The accelerations the integrator uses at the current state for joint torques `tau`
    /// (actuated dofs, applied as given): ABA with the contact and push wrenches of this instant.
    pub fn forward_dynamics(&mut self, tau: &[f64]) -> Result<DVector<f64>, SimError> {
        let na = self.model.n_actuated();
        if tau.len() != na {
            return Err(SimError::Dimension {
                what: "torque",
                expected: na,
                got: tau.len(),
            });
        }
        let off = self.model.actuated_offset();
        self.tau_full.as_mut_slice().fill(0.0);
        self.tau_full.as_mut_slice()[off..].copy_from_slice(tau);
        let mut a = DVector::zeros(self.model.nv);
        let mut f = vec![Vector3::zeros(); self.points.len()];
        self.stage_states.copy_from_slice(&self.states);
        self.dynamics_at(self.t, None, &mut a, &mut f, false)?;
        Ok(a)
    }

    /// Kinetic and potential energy (J) of the robot.
    pub fn energy(&mut self) -> (f64, f64) {
        let zero = DVector::zeros(self.model.nv);
        let _ = dynamics::forward_kinematics(
            &self.model,
            &mut self.data,
            self.q.as_slice(),
            self.v.as_slice(),
            zero.as_slice(),
        );
        (
            dynamics::kinetic_energy(&self.model, &self.data),
            dynamics::potential_energy(&self.model, &self.data),
        )
    }

    /// The elastic energy stored in the contact law at the current state (J,
    /// [`crate::contact::contact_potential`]); with [`Simulator::energy`] the total energy of the
    /// plant.
    ///
    /// The law keeps its anchors lazily: the first evaluation at a state drags a sliding point's
    /// anchor to the stretch the Coulomb cap leaves it, and touches a point down. The potential is
    /// taken after that bookkeeping at this state (on a copy; the plant's states are untouched):
    /// a foot that slid 0.26 mm within the last substep stores `μ f_n / k_t` of stretch, not the
    /// 0.26 mm the next evaluation dissipates.
    pub fn contact_energy(&mut self) -> f64 {
        let zero = DVector::zeros(self.model.nv);
        if dynamics::forward_kinematics(
            &self.model,
            &mut self.data,
            self.q.as_slice(),
            self.v.as_slice(),
            zero.as_slice(),
        )
        .is_err()
        {
            return f64::NAN;
        }
        let mut total = 0.0;
        for ((p, s), lim) in self.points.iter().zip(&self.states).zip(&self.limits) {
            let mut now = *s;
            let (_, pw) = point_law(&self.config, p, lim, &self.data, &mut now);
            total += crate::contact::contact_potential(
                &self.config.ground,
                &self.config.contact,
                lim,
                &pw,
                &now,
            );
        }
        total
    }

    /// Total spatial momentum `Σ oX*_i I_i v_i` (world axes, about the world origin).
    pub fn momentum(&mut self) -> Force {
        let zero = DVector::zeros(self.model.nv);
        let _ = dynamics::forward_kinematics(
            &self.model,
            &mut self.data,
            self.q.as_slice(),
            self.v.as_slice(),
            zero.as_slice(),
        );
        let mut h = Force::zero();
        for (i, j) in self.model.joints.iter().enumerate() {
            h += self.data.o_m_i[i].act_force(&j.inertia.mul_motion(&self.data.v[i]));
        }
        h
    }

    /// The dynamics workspace after the last substep (placements, twists).
    pub fn data(&self) -> &Data {
        &self.data
    }
}
