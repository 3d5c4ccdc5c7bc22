//! The simulator: state, actuators, pushes, contacts, integration, sensing, fall detection, energy.

use crate::contact::{contact_force, ContactParams, ContactState, Ground, StabilityLimits};
use dynamics::spatial::Force;
use dynamics::{Data, Model};
use nalgebra::{DVector, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use thiserror::Error;

/// Errors of the simulator.
#[derive(Debug, Error)]
pub enum SimError {
    /// A dynamics call failed (bad state or input).
    #[error("dynamics: {0}")]
    Dynamics(#[from] dynamics::Error),
    /// A vector of the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A contact point or push names a frame the model does not have.
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
}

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
}

/// A force applied to a body at a point over a time window (several may overlap).
#[derive(Clone, Debug)]
pub struct Push {
    /// The body (joint index).
    pub body: usize,
    /// Application point in the body frame.
    pub point: Vector3<f64>,
    /// Force in world axes (N).
    pub force: Vector3<f64>,
    /// Start time (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
}

impl Push {
    /// Whether the push acts at time t.
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && t < self.start + self.duration
    }

    /// Impulse `F Δt` (N·s).
    pub fn impulse(&self) -> Vector3<f64> {
        self.force * self.duration
    }
}

/// Actuator model: saturation, delay and noise of the joint torques.
#[derive(Clone, Debug, Default)]
pub struct Actuators {
    /// Per actuated joint effort limit (N·m or N); `None`: the URDF's.
    pub effort_limits: Option<Vec<f64>>,
    /// Delay in whole control periods.
    pub delay_periods: usize,
    /// Gaussian torque noise, standard deviation (N·m).
    pub torque_noise_std: f64,
}

/// Measurement noise of the state the controller sees (Gaussian standard deviations).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sensors {
    /// Joint encoder position noise (rad or m).
    pub q_std: f64,
    /// Joint velocity noise (rad/s or m/s).
    pub v_std: f64,
    /// IMU orientation noise per axis (rad).
    pub orientation_std: f64,
    /// IMU gyro noise (rad/s).
    pub gyro_std: f64,
}

/// Simulator configuration.
#[derive(Clone, Debug)]
pub struct SimConfig {
    /// Control period (s); torques are held over it.
    pub control_period: f64,
    /// Integration substeps per control period.
    pub substeps: usize,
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
    /// A non-foot body origin closer than this to the ground (m) counts as a fall.
    pub body_clearance: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_period: 1e-3,
            substeps: 1,
            integrator: Integrator::RungeKutta4,
            stability_update_every: 20,
            ground: Ground::default(),
            contact: ContactParams::default(),
            actuators: Actuators::default(),
            sensors: Sensors::default(),
            seed: 0,
            min_base_height: f64::NEG_INFINITY,
            body_clearance: 0.02,
        }
    }
}

/// Why a trial counts as a fall.
#[derive(Clone, Debug, PartialEq)]
pub enum FallReason {
    /// The base fell below the configured height.
    BaseTooLow(f64),
    /// A body other than the feet touched the ground.
    BodyOnGround(String),
    /// The state stopped being finite.
    NonFinite,
}

impl std::fmt::Display for FallReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::BaseTooLow(z) => write!(f, "base height {z:.3} m below the limit"),
            FallReason::BodyOnGround(b) => write!(f, "body '{b}' touched the ground"),
            FallReason::NonFinite => write!(f, "state became non-finite"),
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

/// The plant.
pub struct Simulator {
    model: Model,
    data: Data,
    /// Configuration.
    pub config: SimConfig,
    q: DVector<f64>,
    v: DVector<f64>,
    t: f64,
    points: Vec<ContactPoint>,
    states: Vec<ContactState>,
    /// Mean contact force per point over the last control period (world).
    mean_forces: Vec<Vector3<f64>>,
    pushes: Vec<Push>,
    effort: DVector<f64>,
    delay: nalgebra::DMatrix<f64>,
    delay_head: usize,
    rng: StdRng,
    fext: Vec<Force>,
    tau_full: DVector<f64>,
    q_next: DVector<f64>,
    dv: DVector<f64>,
    v_start: DVector<f64>,
    foot_bodies: Vec<bool>,
    report: StepReport,
    stage_states: Vec<ContactState>,
    limits: Vec<StabilityLimits>,
    ws: Workspace,
    steps: u64,
    periods: u64,
}

/// Runge–Kutta–Munthe-Kaas correction of the free-flyer's stage velocity: with `M(t) = M₀ exp(Θ(t))`
/// and body twist V, `Θ̇ = dexp⁻¹_{−Θ}(V) = V + ½ [Θ, V] + 1/12 [Θ, [Θ, V]] + O(Θ³)` (the bracket of
/// twists is the motion cross product). Applied to the first six entries (the root free-flyer).
fn dexp_inv_correction(theta: &DVector<f64>, v: &DVector<f64>, out: &mut DVector<f64>) {
    use dynamics::spatial::Motion;
    let th = Motion::new(
        Vector3::new(theta[0], theta[1], theta[2]),
        Vector3::new(theta[3], theta[4], theta[5]),
    );
    let vv = Motion::new(
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    );
    let b1 = th.cross(&vv);
    let b2 = th.cross(&b1);
    let k = vv + b1 * 0.5 + b2 * (1.0 / 12.0);
    out.as_mut_slice()[0..6].copy_from_slice(k.to_vector().as_slice());
}

/// Preallocated integrator stages.
#[derive(Default)]
struct Workspace {
    a: [DVector<f64>; 4],
    v: [DVector<f64>; 4],
    k: [DVector<f64>; 4],
    f: [Vec<Vector3<f64>>; 4],
    q_stage: DVector<f64>,
    dv: DVector<f64>,
}

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: `v⁺ = v + h q̈(q, v)`, `q⁺ = q ⊕ h v⁺`. First order.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta on the configuration manifold (stages by `q ⊕ c v`).
    RungeKutta4,
}

impl Simulator {
    /// A simulator for `model` with the given contact points, at the neutral configuration.
    pub fn new(
        model: Model,
        config: SimConfig,
        points: Vec<ContactPoint>,
    ) -> Result<Simulator, SimError> {
        let na = model.n_actuated();
        let off = model.actuated_offset();
        let effort = match &config.actuators.effort_limits {
            Some(l) if l.len() != na => {
                return Err(SimError::Dimension {
                    what: "effort limits",
                    expected: na,
                    got: l.len(),
                })
            }
            Some(l) => DVector::from_vec(l.clone()),
            None => DVector::from_fn(na, |i, _| {
                model.joints[model.dof_joint[off + i]].effort_limit
            }),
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
            delay: nalgebra::DMatrix::zeros(na, config.actuators.delay_periods + 1),
            delay_head: 0,
            rng,
            fext: vec![Force::zero(); nj],
            tau_full: DVector::zeros(nv),
            q_next: DVector::zeros(model.nq),
            dv: DVector::zeros(nv),
            v_start: DVector::zeros(nv),
            foot_bodies,
            report: StepReport {
                tau_applied: DVector::zeros(na),
                saturated: 0,
                qdd_mean: DVector::zeros(nv),
            },
            stage_states: vec![ContactState::default(); n],
            limits: vec![StabilityLimits::none(); n],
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

    /// Advances one control period with commanded joint torques (actuated dofs): delay, saturation
    /// and noise, then `substeps` integration steps.
    pub fn step(&mut self, tau_cmd: &[f64]) -> Result<&StepReport, SimError> {
        let na = self.model.n_actuated();
        if tau_cmd.len() != na {
            return Err(SimError::Dimension {
                what: "torque command",
                expected: na,
                got: tau_cmd.len(),
            });
        }
        // Delay line of whole periods: a ring of d + 1 columns; zero torque until the first command
        // has travelled through it.
        let d1 = self.delay.ncols();
        self.delay.set_column(
            self.delay_head,
            &nalgebra::DVectorView::from_slice(tau_cmd, na),
        );
        self.delay_head = (self.delay_head + 1) % d1;
        let oldest = self.delay_head;
        let noise =
            Normal::new(0.0, self.config.actuators.torque_noise_std.max(0.0)).expect("finite std");
        let mut saturated = 0;
        for i in 0..na {
            let mut t = self.delay[(i, oldest)];
            if !t.is_finite() {
                t = 0.0;
            }
            if self.config.actuators.torque_noise_std > 0.0 {
                t += noise.sample(&mut self.rng);
            }
            let lim = self.effort[i];
            if t.abs() > lim {
                t = t.clamp(-lim, lim);
                saturated += 1;
            }
            self.report.tau_applied[i] = t;
        }
        self.report.saturated = saturated;
        let off = self.model.actuated_offset();
        self.tau_full.as_mut_slice().fill(0.0);
        for i in 0..na {
            self.tau_full[off + i] = self.report.tau_applied[i];
        }
        self.v_start.copy_from(&self.v);
        for f in &mut self.mean_forces {
            *f = Vector3::zeros();
        }
        let h = self.config.control_period / self.config.substeps as f64;
        if self
            .periods
            .is_multiple_of(self.config.stability_update_every.max(1) as u64)
        {
            self.update_stability_limits(h)?;
        }
        self.periods += 1;
        for _ in 0..self.config.substeps {
            self.substep(h)?;
            for (m, s) in self.mean_forces.iter_mut().zip(&self.states) {
                *m += s.force / self.config.substeps as f64;
            }
        }
        self.report.qdd_mean.copy_from(&self.v);
        self.report.qdd_mean -= &self.v_start;
        self.report.qdd_mean /= self.config.control_period;
        Ok(&self.report)
    }

    /// One integration substep of length h with the torques in `tau_full`.
    fn substep(&mut self, h: f64) -> Result<(), SimError> {
        match self.config.integrator {
            Integrator::SemiImplicitEuler => {
                let mut ws = std::mem::take(&mut self.ws);
                self.dynamics_at(self.t, None, &mut ws.a[0], &mut ws.f[0], true)?;
                for (s, f) in self.states.iter_mut().zip(&ws.f[0]) {
                    s.force = *f;
                }
                self.v.axpy(h, &ws.a[0], 1.0);
                self.dv.copy_from(&self.v);
                self.dv *= h;
                dynamics::integrate(
                    &self.model,
                    self.q.as_slice(),
                    self.dv.as_slice(),
                    self.q_next.as_mut_slice(),
                )?;
                std::mem::swap(&mut self.q, &mut self.q_next);
                self.ws = ws;
            }
            Integrator::RungeKutta4 => {
                let mut ws = std::mem::take(&mut self.ws);
                // Stage 1 at (q, v) commits the contact bookkeeping (anchors, touch-down).
                self.dynamics_at(self.t, None, &mut ws.a[0], &mut ws.f[0], true)?;
                ws.v[0].copy_from(&self.v);
                ws.k[0].copy_from(&self.v);
                for k in 1..4 {
                    let c = if k == 3 { h } else { 0.5 * h };
                    // Stage k: Θ_k = c K_{k−1}, q_k = q ⊕ Θ_k, v_k = v + c a_{k−1}.
                    ws.dv.copy_from(&ws.k[k - 1]);
                    ws.dv *= c;
                    dynamics::integrate(
                        &self.model,
                        self.q.as_slice(),
                        ws.dv.as_slice(),
                        ws.q_stage.as_mut_slice(),
                    )?;
                    ws.v[k].copy_from(&self.v);
                    let (prev, rest) = ws.a.split_at_mut(k);
                    ws.v[k].axpy(c, &prev[k - 1], 1.0);
                    self.stage_states.copy_from_slice(&self.states);
                    self.dynamics_at(
                        self.t + c,
                        Some((&ws.q_stage, &ws.v[k])),
                        &mut rest[0],
                        &mut ws.f[k],
                        false,
                    )?;
                    let (kv, kk) = (&ws.v[k], &mut ws.k[k]);
                    kk.copy_from(kv);
                    if self.model.has_free_flyer() {
                        dexp_inv_correction(&ws.dv, kv, kk);
                    }
                }
                // RKMK4: q⁺ = q ⊕ h/6 (K₁ + 2K₂ + 2K₃ + K₄), v⁺ = v + h/6 (a₁ + 2a₂ + 2a₃ + a₄).
                ws.dv.as_mut_slice().fill(0.0);
                for (k, w) in [1.0, 2.0, 2.0, 1.0].iter().enumerate() {
                    ws.dv.axpy(w * h / 6.0, &ws.k[k], 1.0);
                    self.v.axpy(w * h / 6.0, &ws.a[k], 1.0);
                }
                for (i, s) in self.states.iter_mut().enumerate() {
                    s.force = (ws.f[0][i] + ws.f[1][i] * 2.0 + ws.f[2][i] * 2.0 + ws.f[3][i]) / 6.0;
                }
                dynamics::integrate(
                    &self.model,
                    self.q.as_slice(),
                    ws.dv.as_slice(),
                    self.q_next.as_mut_slice(),
                )?;
                std::mem::swap(&mut self.q, &mut self.q_next);
                self.ws = ws;
            }
        }
        self.dv.as_mut_slice().fill(0.0);
        self.steps += 1;
        self.t = self.steps as f64 * h;
        Ok(())
    }

    /// Effective mass of every contact point, `m = 1/λ_max(J M⁻¹ Jᵀ)` (the lightest direction), and the
    /// contact-law caps it implies at step h. Once per control period.
    fn update_stability_limits(&mut self, h: f64) -> Result<(), SimError> {
        if self.points.is_empty() {
            return Ok(());
        }
        dynamics::crba(&self.model, &mut self.data, self.q.as_slice())?;
        let Some(chol) = self.data.mass_matrix.clone().cholesky() else {
            return Ok(());
        };
        let nv = self.model.nv;
        let mut jt = nalgebra::DMatrix::zeros(nv, 3);
        for (p, lim) in self.points.iter().zip(self.limits.iter_mut()) {
            let pw = self.data.o_m_i[p.body].act_point(&p.point);
            jt.as_mut_slice().fill(0.0);
            for &d in &self.model.supports[p.body] {
                let c = self.data.j.column(d);
                let lin =
                    Vector3::new(c[0], c[1], c[2]) - pw.cross(&Vector3::new(c[3], c[4], c[5]));
                for r in 0..3 {
                    jt[(d, r)] = lin[r];
                }
            }
            let minv_jt = chol.solve(&jt);
            let lambda_inv = jt.transpose() * minv_jt;
            let lmax = lambda_inv.symmetric_eigenvalues().max();
            *lim = if lmax > 0.0 {
                StabilityLimits::for_mass(1.0 / lmax, h, self.config.contact.stiffness)
            } else {
                StabilityLimits::none()
            };
        }
        Ok(())
    }

    /// Accelerations at time `t` and state `state` (None: the current one), with contact and push
    /// forces. `commit`: update the persistent contact states, else a scratch copy.
    fn dynamics_at(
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
            let o = &data.o_m_i[p.body];
            let vb = &data.v[p.body];
            let pw = o.act_point(&p.point);
            let vw = o.rotation * (vb.linear + vb.angular.cross(&p.point));
            let mu = p.friction.unwrap_or(self.config.ground.friction);
            let f = contact_force(
                &self.config.ground,
                &self.config.contact,
                lim,
                mu,
                &pw,
                &vw,
                s,
            );
            *out = f;
            if s.active {
                let fl = o.rotation.tr_mul(&f);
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
        dynamics::aba(
            model,
            data,
            q,
            v,
            self.tau_full.as_slice(),
            Some(&self.fext),
        )?;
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

    /// The state the controller sees: the true state plus seeded Gaussian noise on encoders, joint
    /// velocities, IMU orientation and gyro.
    pub fn sense(&mut self) -> (DVector<f64>, DVector<f64>) {
        let mut q = self.q.clone();
        let mut v = self.v.clone();
        let s = self.config.sensors;
        let off = self.model.actuated_offset();
        let ff = self.model.has_free_flyer();
        let draw = |rng: &mut StdRng, std: f64| {
            if std > 0.0 {
                Normal::new(0.0, std).expect("finite std").sample(rng)
            } else {
                0.0
            }
        };
        for i in 0..self.model.n_actuated() {
            let j = &self.model.joints[self.model.dof_joint[off + i]];
            q[j.idx_q] += draw(&mut self.rng, s.q_std);
            v[off + i] += draw(&mut self.rng, s.v_std);
        }
        if ff {
            let e = Vector3::new(
                draw(&mut self.rng, s.orientation_std),
                draw(&mut self.rng, s.orientation_std),
                draw(&mut self.rng, s.orientation_std),
            );
            let quat = dynamics::configuration::base_quaternion(q.as_slice())
                * UnitQuaternion::from_scaled_axis(e);
            q[3] = quat.i;
            q[4] = quat.j;
            q[5] = quat.k;
            q[6] = quat.w;
            for k in 3..6 {
                v[k] += draw(&mut self.rng, s.gyro_std);
            }
        }
        (q, v)
    }

    /// A fall, if any: non-finite state, base too low, or a non-foot body at the ground.
    pub fn fallen(&mut self) -> Option<FallReason> {
        if !self.q.iter().chain(self.v.iter()).all(|x| x.is_finite()) {
            return Some(FallReason::NonFinite);
        }
        if dynamics::update_placements(&self.model, &mut self.data, self.q.as_slice()).is_err() {
            return Some(FallReason::NonFinite);
        }
        if self.model.has_free_flyer() && self.q[2] < self.config.min_base_height {
            return Some(FallReason::BaseTooLow(self.q[2]));
        }
        for (i, j) in self.model.joints.iter().enumerate() {
            if self.foot_bodies[i] {
                continue;
            }
            let d = self.config.ground.distance(&self.data.o_m_i[i].translation);
            if d < self.config.body_clearance {
                return Some(FallReason::BodyOnGround(j.link.clone()));
            }
        }
        None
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
