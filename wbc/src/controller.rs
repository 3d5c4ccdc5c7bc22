//! The whole-body controller (TSID's inverse-dynamics formulation, solved as a conic program).
//!
//! Decision vector `x = [q̈ (nv) | F (3 per contact point, world) | τ (n_actuated)]`. Each tick:
//!
//! ```text
//! minimise   ½ Σ_t w_t ‖A_t q̈ − b_t‖² + ½ w_F ‖F − F_ref‖² + ½ ε ‖q̈‖²
//! subject to M q̈ − J_cᵀ F − Sᵀ τ = −nle                      (zero cone)
//!            J_frame q̈ = −J̇ v − k_d J v   for every contact    (zero cone)
//!            n·f_p ≤ s f_max,  −n·f_p ≤ −s f_min              (nonnegative cone; s the ramp)
//!            −τ_max ≤ τ ≤ τ_max,  q̈_lo ≤ q̈_j ≤ q̈_hi           (nonnegative cone)
//!            (μ n·f_p, t₁·f_p, t₂·f_p) ∈ SOC(3)                (exact friction cone per point)
//! ```
//!
//! One sparsity pattern per contact set is built once and cached; values are updated in place.
//! A single-level problem is first solved exactly by the warm-started active-set method of
//! [`crate::active_set`] (it returns only a point that satisfies every KKT condition of this conic
//! program, i.e. its optimum); clarabel solves whatever that does not settle, and every
//! multi-level problem.

use crate::active_set::ActiveSet;
use crate::qp::FixedQp;
use crate::stack::StackedProblem;
use clarabel::solver::{SolverStatus, SupportedConeT};
use dynamics::{compute_all_terms, Data, Model};
use nalgebra::{DMatrix, DVector, Vector3};
use std::time::Instant;
use tasks::{Contact, Task, TaskContext};
use thiserror::Error;

/// Most priority levels a controller accepts.
pub const MAX_LEVELS: usize = 8;

/// Errors of the controller API (bad input, unknown names). A failed solve is not an error: it is
/// a [`Status`].
#[derive(Debug, Error)]
pub enum ControlError {
    /// Invalid state (wrong length, non-finite, zero quaternion) or unknown frame, from `dynamics`.
    #[error("{0}")]
    Dynamics(#[from] dynamics::Error),
    /// No task or contact of that name.
    #[error("no task or contact named '{0}'")]
    UnknownName(String),
    /// A task or contact name used twice.
    #[error("name '{0}' is already used")]
    DuplicateName(String),
    /// The QP could not be set up.
    #[error("QP setup failed: {0}")]
    Setup(String),
}

/// How the command was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The problem was solved to the requested tolerance (exactly by the active-set method, or by
    /// clarabel; see [`Stats::path`]).
    Solved,
    /// Clarabel solved it to reduced accuracy (still within the cones to ~1e-5).
    AlmostSolved,
    /// The solve failed (infeasible, iteration limit, numerical error): the last good command is
    /// repeated, torques clamped to their limits.
    FallbackLastCommand,
    /// The solve failed and no good command exists yet: zero torques.
    FallbackZero,
}

impl Status {
    /// Whether the command comes from a solved QP.
    pub fn is_solved(&self) -> bool {
        matches!(self, Status::Solved | Status::AlmostSolved)
    }
}

/// Which solver produced the command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolvePath {
    /// The exact active-set solve ([`crate::active_set`]).
    ActiveSet,
    /// Clarabel's interior-point solve.
    Clarabel,
    /// No solve succeeded (a fallback command).
    #[default]
    None,
}

/// Solver statistics of a tick.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    /// Time to fill data, tasks and the QP (µs).
    pub assemble_us: f64,
    /// Time inside the solvers (µs).
    pub solve_us: f64,
    /// Which solver produced the command.
    pub path: SolvePath,
    /// Active-set rounds (KKT solves) tried this tick, 0 when the active set was not tried.
    pub active_set_rounds: u32,
    /// Inequality rows active at the active-set solution (bounds, apex and boundary cone rows).
    pub active_rows: u32,
    /// Interior-point iterations (0 when the active set settled the tick).
    pub iterations: u32,
    /// Primal residual: clarabel's, or the active set's largest equality-row residual relative
    /// to max(1, ‖b‖∞).
    pub r_prim: f64,
    /// Dual residual: clarabel's, or the active set's largest stationarity residual relative to
    /// max(1, ‖c‖∞).
    pub r_dual: f64,
    /// Objective value `½ xᵀPx + qᵀx` (without the constant of the task residuals), the same
    /// function for both solvers.
    pub objective: f64,
    /// The status of the solve that decided the tick, as text ("active set" or clarabel's).
    pub solver_status: &'static str,
}

/// The output of a tick.
#[derive(Clone, Debug)]
pub struct Command {
    /// Joint torques (n_actuated), finite and within limits.
    pub tau: DVector<f64>,
    /// Predicted accelerations (nv).
    pub qdd: DVector<f64>,
    /// Predicted contact forces per point (world), in contact order then point order.
    pub forces: Vec<Vector3<f64>>,
    /// How the command was obtained.
    pub status: Status,
    /// Statistics.
    pub stats: Stats,
}

/// A weighted task.
pub struct TaskEntry {
    /// The task.
    pub task: Box<dyn Task>,
    /// Weight in the cost of its level.
    pub weight: f64,
    /// Priority level (0 highest).
    pub level: usize,
}

/// Controller settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Control period (s), for ramps and acceleration bounds.
    pub dt: f64,
    /// Weight of the force regulariser.
    pub force_weight: f64,
    /// Regularisation of q̈ (keeps the Hessian positive definite).
    pub qdd_regularization: f64,
    /// Horizon (s) over which joint position limits are made viable as acceleration bounds.
    pub limit_horizon: f64,
    /// Whether joint position/velocity limits enter the QP as acceleration bounds.
    pub joint_limits: bool,
    /// Clarabel options.
    pub solver: crate::qp::SolverOptions,
    /// Try the exact active-set solve first on single-level problems (clarabel remains the
    /// fallback and decides every tick the active set does not settle).
    pub active_set: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            dt: 1e-3,
            force_weight: 1e-5,
            qdd_regularization: 1e-6,
            limit_horizon: 0.05,
            joint_limits: true,
            solver: Default::default(),
            active_set: true,
        }
    }
}

/// The whole-body controller.
pub struct Controller {
    model: Model,
    data: Data,
    /// Settings.
    pub settings: Settings,
    tasks: Vec<TaskEntry>,
    contacts: Vec<Contact>,
    cache: Vec<(u64, usize, Option<FixedQp>)>,
    level_optimum: [f64; MAX_LEVELS],
    x_buf: Vec<f64>,
    torque_limit: DVector<f64>,
    time: f64,
    command: Command,
    has_good: bool,
    stack: StackedProblem,
    active_set: ActiveSet,
    active_key: u64,
}

impl Controller {
    /// A controller for `model` (torque limits from the URDF effort limits).
    pub fn new(model: Model, settings: Settings) -> Controller {
        let off = model.actuated_offset();
        let na = model.n_actuated();
        let torque_limit = DVector::from_fn(na, |i, _| {
            model.joints[model.dof_joint[off + i]].effort_limit
        });
        let data = Data::new(&model);
        let nv = model.nv;
        Controller {
            data,
            settings,
            tasks: Vec::new(),
            contacts: Vec::new(),
            cache: Vec::new(),
            level_optimum: [0.0; MAX_LEVELS],
            x_buf: Vec::new(),
            torque_limit,
            time: 0.0,
            command: Command {
                tau: DVector::zeros(na),
                qdd: DVector::zeros(nv),
                forces: Vec::new(),
                status: Status::FallbackZero,
                stats: Stats::default(),
            },
            has_good: false,
            stack: StackedProblem::new(nv, na),
            active_set: ActiveSet::default(),
            active_key: 0,
            model,
        }
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The dynamics data of the last tick.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// Controller time (s), advanced by `dt` each tick.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Overrides the torque limits (n_actuated).
    pub fn set_torque_limits(&mut self, limits: &[f64]) {
        self.torque_limit.copy_from_slice(limits);
    }

    /// Torque limits.
    pub fn torque_limits(&self) -> &DVector<f64> {
        &self.torque_limit
    }

    /// Adds a weighted task at priority level 0.
    pub fn add_task(&mut self, task: Box<dyn Task>, weight: f64) -> Result<(), ControlError> {
        self.add_task_at_level(task, weight, 0)
    }

    /// Adds a weighted task at a priority level (0 is the highest; at most 8 levels).
    pub fn add_task_at_level(
        &mut self,
        task: Box<dyn Task>,
        weight: f64,
        level: usize,
    ) -> Result<(), ControlError> {
        if self.tasks.iter().any(|t| t.task.name() == task.name()) {
            return Err(ControlError::DuplicateName(task.name().to_string()));
        }
        if level >= MAX_LEVELS {
            return Err(ControlError::Setup(format!(
                "level {level}: at most {MAX_LEVELS} levels"
            )));
        }
        if !(weight.is_finite() && weight > 0.0) {
            return Err(ControlError::Setup(format!(
                "task '{}': weight must be > 0",
                task.name()
            )));
        }
        self.tasks.push(TaskEntry {
            task,
            weight,
            level,
        });
        Ok(())
    }

    /// Removes a task by name.
    pub fn remove_task(&mut self, name: &str) -> Result<(), ControlError> {
        let i = self
            .tasks
            .iter()
            .position(|t| t.task.name() == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        self.tasks.remove(i);
        Ok(())
    }

    /// A task by name, for changing its reference or gains.
    pub fn task_mut(&mut self, name: &str) -> Option<&mut TaskEntry> {
        self.tasks.iter_mut().find(|t| t.task.name() == name)
    }

    /// Sets the reference of a task by name (see [`tasks::Task::set_reference`]): call it every tick
    /// with a trajectory's sample for a time-parametrised reference.
    pub fn set_reference(
        &mut self,
        name: &str,
        reference: &tasks::VectorReference,
    ) -> Result<(), ControlError> {
        let entry = self
            .task_mut(name)
            .ok_or_else(|| ControlError::UnknownName(name.to_string()))?;
        if entry.task.set_reference(reference) {
            Ok(())
        } else {
            Err(ControlError::Setup(format!(
                "task '{name}' does not take a reference of dimension {}",
                reference.position.len()
            )))
        }
    }

    /// The tasks.
    pub fn tasks(&self) -> &[TaskEntry] {
        &self.tasks
    }

    /// Adds a contact; `ramp_time > 0` ramps its force bounds up from zero over that time.
    pub fn add_contact(
        &mut self,
        mut contact: Contact,
        ramp_time: f64,
    ) -> Result<(), ControlError> {
        if self.contacts.iter().any(|c| c.name == contact.name) {
            return Err(ControlError::DuplicateName(contact.name.clone()));
        }
        if self.contacts.len() >= 64 {
            return Err(ControlError::Setup("at most 64 contacts".into()));
        }
        if ramp_time > 0.0 {
            contact.ramp = tasks::Ramp {
                scale: 0.0,
                rate: 1.0 / ramp_time,
            };
        }
        self.contacts.push(contact);
        Ok(())
    }

    /// Breaks a contact: its normal-force bound ramps to zero over `ramp_time`, then it is removed.
    /// With `ramp_time = 0` it is removed at once.
    pub fn remove_contact(&mut self, name: &str, ramp_time: f64) -> Result<(), ControlError> {
        let i = self
            .contacts
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        if ramp_time <= 0.0 {
            self.contacts.remove(i);
        } else {
            // Ramp the bound down from the largest normal force its points carry now, so that the
            // force starts decreasing at once and reaches zero at the end of the ramp.
            let first: usize = self.contacts[..i].iter().map(|c| c.n_points()).sum();
            let c = &self.contacts[i];
            let (normal, _, _) = c.normal_and_tangents(&self.model, &self.data);
            let from: Vec<f64> = self
                .command
                .forces
                .iter()
                .skip(first)
                .take(c.n_points())
                .map(|f| f.dot(&normal).clamp(0.0, c.fmax))
                .collect();
            let c = &mut self.contacts[i];
            c.ramp_from = if from.len() == c.n_points() {
                from
            } else {
                Vec::new()
            };
            c.ramp.rate = -c.ramp.scale.max(1e-9) / ramp_time;
        }
        Ok(())
    }

    /// Active contacts.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The last command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    fn key(&self) -> u64 {
        // The contact set by name hash and shape: the same names in the same order share a pattern.
        let mut h: u64 = 1469598103934665603;
        for c in &self.contacts {
            for b in c.name.bytes() {
                h = (h ^ b as u64).wrapping_mul(1099511628211);
            }
            h = (h ^ c.n_points() as u64).wrapping_mul(1099511628211);
        }
        h
    }

    fn n_points(&self) -> usize {
        self.contacts.iter().map(|c| c.n_points()).sum()
    }

    fn build_qp(&self, level: usize) -> FixedQp {
        let m = &self.model;
        let (nv, na, np) = (m.nv, m.n_actuated(), self.n_points());
        let n = nv + 3 * np + na;
        let (f0, t0, off) = (nv, nv + 3 * np, m.actuated_offset());
        let n_motion: usize = self.contacts.iter().map(|c| c.n_motion_rows()).sum();
        let n_zero = nv + n_motion;
        let per_joint = if self.settings.joint_limits { 4 } else { 2 };
        let n_nonneg = 2 * np + per_joint * na;
        let hier: Vec<usize> = (0..level).map(|j| 1 + self.level_dim(j)).collect();
        let rows = n_zero + n_nonneg + 3 * np + hier.iter().sum::<usize>();
        let mut a = DMatrix::from_element(rows, n, false);
        for i in 0..nv {
            for j in 0..nv {
                let (bi, bj) = (m.dof_joint[i], m.dof_joint[j]);
                if m.is_ancestor(bi, bj) || m.is_ancestor(bj, bi) {
                    a[(i, j)] = true;
                }
            }
        }
        let mut p_idx = 0;
        let mut r = nv;
        for c in &self.contacts {
            let body = m.frames[c.frame].parent.expect("contact on a moving body");
            for _ in 0..c.n_points() {
                for &d in &m.supports[body] {
                    for k in 0..3 {
                        a[(d, f0 + 3 * p_idx + k)] = true;
                    }
                }
                p_idx += 1;
            }
            for k in 0..c.n_motion_rows() {
                for &d in &m.supports[body] {
                    a[(r + k, d)] = true;
                }
            }
            r += c.n_motion_rows();
        }
        for i in 0..na {
            a[(off + i, t0 + i)] = true;
        }
        // fmax/fmin rows
        for p in 0..np {
            for k in 0..3 {
                a[(r, f0 + 3 * p + k)] = true;
                a[(r + 1, f0 + 3 * p + k)] = true;
            }
            r += 2;
        }
        for i in 0..na {
            a[(r, t0 + i)] = true;
            a[(r + 1, t0 + i)] = true;
            if self.settings.joint_limits {
                a[(r + 2, off + i)] = true;
                a[(r + 3, off + i)] = true;
            }
            r += per_joint;
        }
        for p in 0..np {
            for k in 0..3 {
                for l in 0..3 {
                    a[(r + k, f0 + 3 * p + l)] = true;
                }
            }
            r += 3;
        }
        for &hd in &hier {
            for k in 1..hd {
                for c in 0..nv {
                    a[(r + k, c)] = true;
                }
            }
            r += hd;
        }
        debug_assert_eq!(r, rows);
        let mut pm = DMatrix::from_element(n, n, false);
        for i in 0..nv {
            for j in i..nv {
                pm[(i, j)] = true;
            }
        }
        for i in nv..n {
            pm[(i, i)] = true;
        }
        let mut cones = vec![
            SupportedConeT::ZeroConeT(n_zero),
            SupportedConeT::NonnegativeConeT(n_nonneg),
        ];
        cones.extend((0..np).map(|_| SupportedConeT::SecondOrderConeT(3)));
        cones.extend(hier.iter().map(|&d| SupportedConeT::SecondOrderConeT(d)));
        FixedQp::new(&pm, &a, cones, self.settings.solver)
    }

    fn level_dim(&self, level: usize) -> usize {
        self.tasks
            .iter()
            .filter(|t| t.level == level)
            .map(|t| t.task.dim())
            .sum()
    }

    /// One control tick: state in, command out. Never panics; a failed solve falls back (see
    /// [`Status`]); invalid input is an error and leaves the last command untouched.
    ///
    /// With tasks on several priority levels, the levels are solved in order; level k is
    /// constrained to keep every earlier level j at its optimum through the second-order-cone
    /// epigraph `‖W_j^{1/2} (A_j q̈ − b_j)‖ ≤ r_j* + ε`, `ε = 1e-6 max(1, r_j*)`.
    pub fn step(&mut self, q: &[f64], v: &[f64]) -> Result<&Command, ControlError> {
        let t_start = Instant::now();
        dynamics::kinematics::check_state(&self.model, q, Some(v), None)?;
        compute_all_terms(&self.model, &mut self.data, q, v)?;
        // Ramps: remove contacts whose break ramp has finished.
        let dt = self.settings.dt;
        self.contacts.retain_mut(|c| !c.advance_ramp(dt));
        let np = self.n_points();
        if self.command.forces.len() != np {
            self.command.forces.resize(np, Vector3::zeros());
        }
        let n = self.model.nv + 3 * np + self.model.n_actuated();
        if self.x_buf.len() != n {
            self.x_buf.resize(n, 0.0);
        }
        {
            let ctx = TaskContext {
                model: &self.model,
                data: &self.data,
                q,
                v,
                time: self.time,
            };
            for entry in &mut self.tasks {
                entry.task.update(&ctx);
            }
        }
        self.stack
            .fill_contacts(&self.model, &self.data, &mut self.contacts);
        self.stack
            .fill_joint_bounds(&self.model, q, v, self.settings.limit_horizon);
        self.stack
            .set_force_regulariser(&self.model, self.settings.force_weight);
        let key = self.key();
        if key != self.active_key {
            self.active_set.reset();
            self.active_key = key;
        }
        let levels = self.n_levels();
        let mut stats = Stats::default();
        if levels == 1 && self.settings.active_set {
            self.fill_cost(0);
            let t_solve = Instant::now();
            let settled = self.active_set.solve(
                &self.model,
                &self.data,
                &self.stack,
                self.torque_limit.as_slice(),
                self.settings.joint_limits,
            );
            stats.solve_us = t_solve.elapsed().as_secs_f64() * 1e6;
            stats.active_set_rounds = self.active_set.rounds();
            if let Some(info) = settled {
                let nv = self.model.nv;
                let y = self.active_set.y();
                self.x_buf[..nv + 3 * np].copy_from_slice(&y[..nv + 3 * np]);
                self.x_buf[nv + 3 * np..].copy_from_slice(self.active_set.tau());
                self.level_optimum[0] = self.level_residual(0, &self.x_buf[..nv]);
                stats.active_rows = info.active_rows as u32;
                stats.path = SolvePath::ActiveSet;
                stats.r_prim = info.r_prim;
                stats.r_dual = info.r_dual;
                stats.objective = self.stack.objective(&y[..nv], &y[nv..nv + 3 * np]);
                stats.solver_status = "active set";
                let status = self.accept(Status::Solved);
                return Ok(self.finish(status, stats, t_start));
            }
        }
        let mut info = None;
        let mut ok = true;
        for level in 0..levels {
            let idx = match self
                .cache
                .iter()
                .position(|(k, l, _)| *k == key && *l == level)
            {
                Some(i) => i,
                None => {
                    let qp = self.build_qp(level);
                    self.cache.push((key, level, Some(qp)));
                    self.cache.len() - 1
                }
            };
            let mut qp = self.cache[idx].2.take().expect("cached problem present");
            self.fill_cost(level);
            self.assemble(&mut qp, level);
            let t_solve = Instant::now();
            let result = qp.solve();
            stats.solve_us += t_solve.elapsed().as_secs_f64() * 1e6;
            let solved = matches!(&result, Ok(i) if matches!(i.status, SolverStatus::Solved | SolverStatus::AlmostSolved))
                && qp.solution().iter().all(|x| x.is_finite());
            info = result.as_ref().ok().copied();
            if solved {
                let x = qp.solution();
                self.level_optimum[level] = self.level_residual(level, &x[..self.model.nv]);
                self.x_buf.copy_from_slice(x);
            }
            self.cache[idx].2 = Some(qp);
            if !solved {
                ok = false;
                break;
            }
        }
        stats.iterations = info.map_or(0, |i| i.iterations);
        stats.r_prim = info.map_or(f64::NAN, |i| i.r_prim);
        stats.r_dual = info.map_or(f64::NAN, |i| i.r_dual);
        stats.objective = info.map_or(f64::NAN, |i| i.objective);
        stats.solver_status = info.map_or("setup error", |i| status_name(i.status));
        let status = if ok {
            if levels == 1 {
                // The next tick's active-set guess: this solution's active constraints.
                self.active_set.guess_from(
                    &self.model,
                    &self.stack,
                    self.torque_limit.as_slice(),
                    self.settings.joint_limits,
                    &self.x_buf,
                );
            }
            stats.path = SolvePath::Clarabel;
            self.accept(if info.is_some_and(|i| i.status == SolverStatus::Solved) {
                Status::Solved
            } else {
                Status::AlmostSolved
            })
        } else {
            self.fallback()
        };
        Ok(self.finish(status, stats, t_start))
    }

    /// Copies the solution `x_buf = [q̈ | F | τ]` into the command (τ clamped to its limits).
    fn accept(&mut self, status: Status) -> Status {
        let (nv, na, np) = (self.model.nv, self.model.n_actuated(), self.n_points());
        let t0 = nv + 3 * np;
        let x = &self.x_buf;
        self.command.qdd.copy_from_slice(&x[..nv]);
        for p in 0..np {
            self.command.forces[p] =
                Vector3::new(x[nv + 3 * p], x[nv + 3 * p + 1], x[nv + 3 * p + 2]);
        }
        for i in 0..na {
            let lim = self.torque_limit[i];
            self.command.tau[i] = x[t0 + i].clamp(-lim, lim);
        }
        self.has_good = true;
        status
    }

    fn finish(&mut self, status: Status, mut stats: Stats, t_start: Instant) -> &Command {
        stats.assemble_us = t_start.elapsed().as_secs_f64() * 1e6 - stats.solve_us;
        self.command.status = status;
        self.command.stats = stats;
        self.time += self.settings.dt;
        &self.command
    }

    /// The stacked problem of the last tick (what the solvers saw).
    pub fn stacked_problem(&self) -> &StackedProblem {
        &self.stack
    }

    /// Writes the cost of `level` into the stacked problem: `H = Σ w_t A_tᵀA_t + ε I`,
    /// `g = −Σ w_t A_tᵀ b_t` over that level's tasks.
    fn fill_cost(&mut self, level: usize) {
        let nv = self.model.nv;
        let h = &mut self.stack.hessian;
        let g = &mut self.stack.gradient;
        h.as_mut_slice().fill(0.0);
        g.as_mut_slice().fill(0.0);
        for entry in self.tasks.iter().filter(|t| t.level == level) {
            entry.task.add_to_cost(entry.weight, h, g);
        }
        for i in 0..nv {
            h[(i, i)] += self.settings.qdd_regularization;
        }
    }

    /// Number of priority levels (1 + the highest level of any task).
    pub fn n_levels(&self) -> usize {
        self.tasks.iter().map(|t| t.level + 1).max().unwrap_or(1)
    }

    /// `‖W^{1/2} (A q̈ − b)‖` of the tasks of one level at q̈.
    pub fn level_residual(&self, level: usize, qdd: &[f64]) -> f64 {
        let mut s = 0.0;
        for t in self.tasks.iter().filter(|t| t.level == level) {
            let (a, b) = (t.task.matrix(), t.task.vector());
            for r in 0..a.nrows() {
                let mut e = -b[r];
                for c in 0..a.ncols() {
                    e += a[(r, c)] * qdd[c];
                }
                s += t.weight * e * e;
            }
        }
        s.sqrt()
    }

    /// The optimal residual of each level in the last tick.
    pub fn level_optima(&self) -> &[f64] {
        &self.level_optimum[..self.n_levels()]
    }

    fn fallback(&mut self) -> Status {
        if self.has_good {
            for i in 0..self.command.tau.len() {
                let lim = self.torque_limit[i];
                let t = self.command.tau[i];
                self.command.tau[i] = if t.is_finite() {
                    t.clamp(-lim, lim)
                } else {
                    0.0
                };
            }
            Status::FallbackLastCommand
        } else {
            self.command.tau.as_mut_slice().fill(0.0);
            self.command.qdd.as_mut_slice().fill(0.0);
            self.command
                .forces
                .iter_mut()
                .for_each(|f| *f = Vector3::zeros());
            Status::FallbackZero
        }
    }

    /// Writes the conic program of `level` from the stacked problem into the cached dense scratch.
    fn assemble(&self, qp: &mut FixedQp, level: usize) {
        let m = &self.model;
        let d = &self.data;
        let st = &self.stack;
        let (nv, na, np) = (m.nv, m.n_actuated(), st.n_points());
        let (f0, t0, off) = (nv, nv + 3 * np, m.actuated_offset());
        let a = &mut qp.a;
        let b = &mut qp.b;
        a.as_mut_slice().fill(0.0);
        b.as_mut_slice().fill(0.0);
        // Dynamics rows: M q̈ − J_cᵀ F − Sᵀ τ = −h.
        a.view_mut((0, 0), (nv, nv)).copy_from(&d.mass_matrix);
        for i in 0..nv {
            b[i] = -d.nle[i];
        }
        for i in 0..na {
            a[(off + i, t0 + i)] = -1.0;
        }
        for (p, jp) in st.point_jacobians.iter().enumerate() {
            for col in 0..nv {
                for l in 0..3 {
                    a[(col, f0 + 3 * p + l)] = -jp[(l, col)];
                }
            }
        }
        // Contact motion rows.
        let mut r = nv;
        let n_motion = st.motion_jacobian.nrows();
        a.view_mut((r, 0), (n_motion, nv))
            .copy_from(&st.motion_jacobian);
        b.rows_mut(r, n_motion).copy_from(&st.motion_rhs);
        r += n_motion;
        // Force bounds.
        for p in 0..np {
            let normal = st.point_frames[p][0];
            for l in 0..3 {
                a[(r, f0 + 3 * p + l)] = normal[l];
                a[(r + 1, f0 + 3 * p + l)] = -normal[l];
            }
            b[r] = st.fmax[p];
            b[r + 1] = -st.fmin[p];
            r += 2;
        }
        // Torque and acceleration bounds.
        for i in 0..na {
            a[(r, t0 + i)] = 1.0;
            b[r] = self.torque_limit[i];
            a[(r + 1, t0 + i)] = -1.0;
            b[r + 1] = self.torque_limit[i];
            if self.settings.joint_limits {
                a[(r + 2, off + i)] = 1.0;
                b[r + 2] = st.qdd_hi[i];
                a[(r + 3, off + i)] = -1.0;
                b[r + 3] = -st.qdd_lo[i];
                r += 4;
            } else {
                r += 2;
            }
        }
        // Friction cones: (μ n·f, t₁·f, t₂·f) ∈ SOC, i.e. A rows = −[μ nᵀ; t₁ᵀ; t₂ᵀ], b = 0.
        for p in 0..np {
            let [n, t1, t2] = st.point_frames[p];
            for l in 0..3 {
                a[(r, f0 + 3 * p + l)] = -st.mu[p] * n[l];
                a[(r + 1, f0 + 3 * p + l)] = -t1[l];
                a[(r + 2, f0 + 3 * p + l)] = -t2[l];
            }
            r += 3;
        }
        // Earlier levels: (r_j* + ε, √w (b − A q̈)) ∈ SOC, i.e. A rows = √w A_t, b = √w b_t.
        for j in 0..level {
            let r_star = self.level_optimum[j];
            b[r] = r_star + 1e-6 * r_star.max(1.0);
            let mut k = r + 1;
            for t in self.tasks.iter().filter(|t| t.level == j) {
                let sw = t.weight.sqrt();
                let (at, bt) = (t.task.matrix(), t.task.vector());
                for row in 0..at.nrows() {
                    for c in 0..nv {
                        a[(k, c)] = sw * at[(row, c)];
                    }
                    b[k] = sw * bt[row];
                    k += 1;
                }
            }
            r = k;
        }
        debug_assert_eq!(r, a.nrows());
        // Cost: H and g of this level (see `fill_cost`), the force regulariser; τ has no cost.
        let p = &mut qp.p;
        let qv = &mut qp.q;
        p.as_mut_slice().fill(0.0);
        qv.as_mut_slice().fill(0.0);
        p.view_mut((0, 0), (nv, nv)).copy_from(&st.hessian);
        qv.rows_mut(0, nv).copy_from(&st.gradient);
        for k in 0..np {
            for l in 0..3 {
                p[(f0 + 3 * k + l, f0 + 3 * k + l)] += st.force_weight;
            }
            qv[f0 + 3 * k + 2] -= st.force_weight * st.force_share;
        }
    }
}

fn status_name(s: SolverStatus) -> &'static str {
    match s {
        SolverStatus::Solved => "solved",
        SolverStatus::AlmostSolved => "almost solved",
        SolverStatus::PrimalInfeasible => "primal infeasible",
        SolverStatus::DualInfeasible => "dual infeasible",
        SolverStatus::AlmostPrimalInfeasible => "almost primal infeasible",
        SolverStatus::AlmostDualInfeasible => "almost dual infeasible",
        SolverStatus::MaxIterations => "max iterations",
        SolverStatus::MaxTime => "max time",
        SolverStatus::NumericalError => "numerical error",
        SolverStatus::InsufficientProgress => "insufficient progress",
        _ => "unsolved",
    }
}
