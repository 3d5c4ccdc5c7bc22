//! The controller's public API (`Controller::step`: state in, command out) and its fallback
//! policy. The formulation ([`crate::formulation`]) builds each tick's stacked problem; the
//! solvers ([`crate::solvers`]) solve it: the exact active set first, level by level, clarabel
//! from the first level it does not settle on, and for the relaxed problem.

use crate::error::ControlError;
use crate::formulation::{
    InverseDynamics, Relaxation, Relaxed, StackedProblem, TaskEntry, TickInput,
};
use crate::solvers::active_set::{ActiveSet, MAX_ROUNDS};
use crate::solvers::conic::{ConicSolver, SolverOptions};
use crate::solvers::{HqpSolver, SolveError, SolvePath, SolveReport};
use dynamics::{compute_all_terms, Data, Model};
use nalgebra::{DVector, Matrix3, Vector3};
use std::time::{Duration, Instant};
use tasks::{Contact, JointBounds, Task};

/// The factor a fallback applies to the last command's torques on each consecutive failed
/// tick: halved every 14 ticks (14 ms at 1 kHz), so a transient failure barely changes them and a
/// lasting one fades them out.
pub const FALLBACK_DECAY: f64 = 0.95;

/// How the command was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The problem was solved to the requested tolerance (exactly by the active-set method, or by
    /// clarabel; see [`Stats::path`]).
    Solved,
    /// Clarabel solved it to reduced accuracy, and the constraint check at the solution passed
    /// (every row within [`crate::formulation::FEASIBILITY_TOL`]).
    AlmostSolved,
    /// A strict hierarchy's level `level` (≥ 1) failed: the command is the solution of the
    /// levels before it, this tick (every constraint holds; the lower-priority tasks are not
    /// served).
    LevelFailed {
        /// The first level that failed.
        level: usize,
    },
    /// The hard problem had no solution (its constraints contradict each other): the command is
    /// the relaxed problem's ([`crate::formulation::Relaxation`]), solved this tick, with the
    /// dynamics, torque limits, force bounds and friction cones held and the named soft rows
    /// relaxed (the amounts are in [`Stats::relaxed`]). Lower priority levels are not served.
    Relaxed {
        /// A contact's motion constraint was relaxed (a foot may accelerate).
        contact_motion: bool,
        /// A joint's acceleration bound (joint limits) was relaxed.
        joint_limits: bool,
    },
    /// The tick's real-time budget ([`Settings::tick_budget`]) ran out before a solve finished:
    /// the last good command, damped as [`Status::FallbackLastCommand`] (zero torques when there
    /// is none).
    OverBudget,
    /// The solve failed (infeasible, iteration limit, numerical error): the last good command is
    /// repeated, damped (its torques × [`FALLBACK_DECAY`] per consecutive failed tick) and
    /// clamped to their limits.
    FallbackLastCommand,
    /// The solve failed and no good command exists yet: zero torques.
    FallbackZero,
}

impl Status {
    /// Whether the command comes from a QP solved this tick (all levels, the levels before a
    /// failed one, or the relaxed problem): its hard constraints hold and its prediction is this
    /// tick's.
    pub fn is_solved(&self) -> bool {
        matches!(
            self,
            Status::Solved
                | Status::AlmostSolved
                | Status::LevelFailed { .. }
                | Status::Relaxed { .. }
        )
    }

    /// Whether it is a fallback (a failed solve: the last good command or zero torques).
    pub fn is_fallback(&self) -> bool {
        !self.is_solved()
    }

    /// A short name (for logs and JSON).
    pub fn name(&self) -> String {
        match self {
            Status::Solved => "solved".into(),
            Status::AlmostSolved => "almost solved".into(),
            Status::LevelFailed { level } => format!("level {level} failed"),
            Status::Relaxed {
                contact_motion,
                joint_limits,
            } => format!(
                "relaxed: {}",
                crate::formulation::relaxed_rows(*contact_motion, *joint_limits)
            ),
            Status::OverBudget => "fallback: over budget".into(),
            Status::FallbackLastCommand => "fallback: last command".into(),
            Status::FallbackZero => "fallback: zero torque".into(),
        }
    }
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
    /// Active-set rounds (KKT solves) tried this tick over its levels, 0 when the active set was
    /// not tried.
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
    /// Joints whose velocity bound was dropped this tick because it conflicted with the
    /// position bound (the position bound wins; see [`tasks::JointBounds`]).
    pub joint_bound_conflicts: u32,
    /// The slacks of a relaxed solve (zero unless [`Status::Relaxed`]).
    pub relaxed: Relaxed,
    /// Each priority level's share of the tick (µs): its problem prepared from the computed
    /// tasks (`InverseDynamics::prepare_level`: H, g and its rows) and solved, by its active set
    /// and, when that did not settle, by clarabel (level 0's includes the relaxed problem's
    /// solve when the hard one was infeasible). Entry k is level k; the levels from
    /// [`TIMED_LEVELS`] − 1 on add into the last entry. Zero for a level the tick did not reach.
    pub level_us: [f64; TIMED_LEVELS],
}

/// Levels timed one by one in [`Stats::level_us`].
pub const TIMED_LEVELS: usize = 4;

impl Stats {
    fn record(&mut self, r: &SolveReport) {
        self.path = r.path;
        self.active_rows = r.active_rows;
        self.iterations = r.iterations;
        self.r_prim = r.r_prim;
        self.r_dual = r.r_dual;
        self.objective = r.objective;
        self.solver_status = r.status;
    }

    fn record_failure(&mut self, e: &SolveError) {
        let info = match e {
            SolveError::Unsolved { info } => Some(info),
            _ => None,
        };
        self.iterations = info.map_or(0, |i| i.iterations);
        self.r_prim = info.map_or(f64::NAN, |i| i.r_prim);
        self.r_dual = info.map_or(f64::NAN, |i| i.r_dual);
        self.objective = info.map_or(f64::NAN, |i| i.objective);
        self.solver_status = match e {
            SolveError::Unsolved { info } => info.status,
            SolveError::OverBudget { .. } => "over budget",
            SolveError::Violated { .. } => "constraint check failed",
            _ => "setup error",
        };
        if let SolveError::OverBudget { iterations } = e {
            self.iterations = *iterations;
        }
    }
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

/// Controller settings. Every field may change between ticks: a change that alters the conic
/// program's sparsity (joint limits, solver options) builds a new program.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Control period (s), for ramps and acceleration bounds.
    pub dt: f64,
    /// Weight of the force regulariser.
    pub force_weight: f64,
    /// Regularisation of q̈ (keeps the Hessian positive definite).
    pub qdd_regularization: f64,
    /// The deceleration (rad/s² or m/s²) each joint is assumed able to produce when braking
    /// before a position limit (the viability bound of [`tasks::JointBounds`]).
    pub joint_max_acceleration: f64,
    /// Whether joint position/velocity limits enter the QP as acceleration bounds.
    pub joint_limits: bool,
    /// Clarabel options.
    pub solver: SolverOptions,
    /// Try the exact active-set solve first, level by level (clarabel remains the fallback and
    /// decides every level from the first one the active set does not settle on).
    pub active_set: bool,
    /// The penalties of the relaxed problem, solved when the hard one has no solution.
    pub relaxation: Relaxation,
    /// Whether an infeasible tick solves the relaxed problem (else it falls back at once).
    pub relax_infeasible: bool,
    /// The real-time budget of a tick (s, wall clock, from the start of [`Controller::step`]):
    /// clarabel stops when it runs out and the tick returns [`Status::OverBudget`]. `None` (the
    /// default): no budget, so that a tick's result never depends on the machine or its load;
    /// a real control loop sets it to its period ([`Settings::real_time`]).
    pub tick_budget: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            dt: 1e-3,
            force_weight: 1e-5,
            qdd_regularization: 1e-6,
            joint_max_acceleration: 20.0,
            joint_limits: true,
            solver: Default::default(),
            active_set: true,
            relaxation: Relaxation::default(),
            relax_infeasible: true,
            tick_budget: None,
        }
    }
}

impl Settings {
    /// The defaults for a real-time loop of period `dt`: the tick's budget is the period, so a
    /// tick that cannot finish in time returns [`Status::OverBudget`] instead of overrunning.
    /// (The first tick of each new problem shape builds clarabel's symbolic factorisation and
    /// may need more: run one tick before the loop starts.)
    pub fn real_time(dt: f64) -> Settings {
        Settings {
            dt,
            tick_budget: Some(dt),
            ..Settings::default()
        }
    }
}

/// The whole-body controller.
pub struct Controller {
    model: Model,
    data: Data,
    /// Settings.
    pub settings: Settings,
    formulation: InverseDynamics,
    /// One active set per priority level (its guess is that level's last active set).
    active_sets: Vec<ActiveSet>,
    /// Levels whose clarabel program of the shape they had at their first tick is built (the
    /// setup of `solvers::conic`'s cache: a fallback to clarabel on that shape later, e.g. the
    /// standing contact set given back at a step's touchdown, builds nothing).
    conic_prepared: usize,
    /// The relaxed problem's active set (its guess kept from the last relaxed tick).
    relaxed_set: ActiveSet,
    conic: ConicSolver,
    time: f64,
    command: Command,
    has_good: bool,
    /// Consecutive fallback ticks (0 after a solved one).
    fallbacks: u32,
    /// Whether the last tick's hard problem had no solution (clarabel's verdict): this tick's
    /// first level then gets only [`ROUNDS_AFTER_INFEASIBLE`] active-set rounds.
    infeasible_last: bool,
}

/// Active-set rounds of a level started from the solution of the level before it (see
/// `Controller::solve_level_by_active_set`) before it goes back to its own last active set.
/// Measured on Talos's push recovery (`wbc bench-tick --robot talos --push 100 --ticks 1500`),
/// rounds per tick: three levels 4.15 without adoption, 3.43 with it (3, 4 or 6 rounds alike);
/// four levels 5.17 without, 4.75 / 4.85 / 4.99 with 3 / 4 / 6 rounds. Adopted, the later
/// levels settle in one round where the first takes 3–5; a level whose own set differs (the
/// angular-momentum level lifting points its CoM level loads, on four levels) does not settle
/// from the adopted one at all, and the fewer rounds it spends finding that out the better.
pub const ADOPTED_ROUNDS: usize = 3;

/// Active-set rounds of level 0 on a tick after one whose hard problem had no solution. Such a
/// tick is most likely infeasible too, and its rounds cannot settle it; clarabel's verdict
/// decides (and the relaxed problem follows). Measured on the biped's starved stance
/// (`tests/tests/allocations.rs`): the full budget spent 20 futile rounds there.
pub const ROUNDS_AFTER_INFEASIBLE: usize = 4;

impl Controller {
    /// A controller for `model` (torque limits from the URDF effort limits).
    pub fn new(model: Model, settings: Settings) -> Controller {
        let (nv, na) = (model.nv, model.n_actuated());
        Controller {
            data: Data::new(&model),
            formulation: InverseDynamics::new(&model),
            active_sets: vec![ActiveSet::default()],
            conic_prepared: 0,
            relaxed_set: ActiveSet::default(),
            conic: ConicSolver::new(settings.solver),
            settings,
            time: 0.0,
            command: Command {
                tau: DVector::zeros(na),
                qdd: DVector::zeros(nv),
                forces: Vec::new(),
                status: Status::FallbackZero,
                stats: Stats::default(),
            },
            has_good: false,
            fallbacks: 0,
            infeasible_last: false,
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

    /// Overrides the torque limits (n_actuated, each finite and > 0).
    pub fn set_torque_limits(&mut self, limits: &[f64]) -> Result<(), ControlError> {
        self.formulation.set_torque_limits(&self.model, limits)
    }

    /// The external generalised force `τ_ext` (nv) the next ticks' dynamics rows account for,
    /// `M q̈ + h − τ_ext = Sᵀτ + J_cᵀF` (see [`crate::estimation::MomentumObserver`]); an error
    /// for the wrong length or a non-finite entry, the last value kept.
    pub fn set_external_force(&mut self, tau_ext: &[f64]) -> Result<(), ControlError> {
        self.formulation.set_external_force(tau_ext)
    }

    /// `out = Sᵀτ + Σ_p J_pᵀ f_p`: the generalised force of the torques `tau` (n_actuated) and of
    /// the point forces `forces` (world, on the robot, one per contact point in the order of
    /// [`Command::forces`]), with the point Jacobians of the last tick. The known force of a
    /// [`crate::estimation::MomentumObserver`]; points beyond `forces` count as unloaded.
    pub fn known_generalized_force(
        &self,
        tau: &[f64],
        forces: &[Vector3<f64>],
        out: &mut DVector<f64>,
    ) {
        out.fill(0.0);
        let off = self.model.actuated_offset();
        for (i, t) in tau.iter().enumerate().take(self.model.nv - off) {
            out[off + i] = *t;
        }
        for (jp, f) in self
            .formulation
            .problem()
            .point_jacobians
            .iter()
            .zip(forces)
        {
            out.gemv_tr(1.0, jp, f, 1.0);
        }
    }

    /// The external generalised force the dynamics rows account for (see
    /// [`Controller::set_external_force`]; zero unless set).
    pub fn external_force(&self) -> &DVector<f64> {
        self.formulation.external_force()
    }

    /// Torque limits, one per actuated joint.
    pub fn torque_limits(&self) -> &[f64] {
        self.formulation.actuation_bounds().limits()
    }

    /// Adds a weighted task at priority level 0.
    pub fn add_task(&mut self, task: Box<dyn Task>, weight: f64) -> Result<(), ControlError> {
        self.formulation.add_task(task, weight, 0)
    }

    /// Adds a weighted task at a priority level (0 is the highest; at most
    /// [`crate::formulation::MAX_LEVELS`] levels).
    pub fn add_task_at_level(
        &mut self,
        task: Box<dyn Task>,
        weight: f64,
        level: usize,
    ) -> Result<(), ControlError> {
        self.formulation.add_task(task, weight, level)
    }

    /// Removes a task by name.
    pub fn remove_task(&mut self, name: &str) -> Result<(), ControlError> {
        self.formulation.remove_task(name)
    }

    /// A task by name, for changing its reference, gains or weight.
    pub fn task_mut(&mut self, name: &str) -> Option<&mut TaskEntry> {
        self.formulation.task_mut(name)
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
            Err(ControlError::ReferenceDimension {
                task: name.to_string(),
                dim: reference.position.len(),
            })
        }
    }

    /// Weights the rows of a task by name ([`tasks::Task::set_mask`], TSID's `setMask`): row r
    /// costs `mask[r] (a_r q̈ − b_r)²`. The posture task takes one entry per actuated joint, so
    /// a joint another task moves (a swinging leg's) can be left to that task. Allocates nothing.
    pub fn set_task_mask(&mut self, name: &str, mask: &[f64]) -> Result<(), ControlError> {
        let entry = self
            .task_mut(name)
            .ok_or_else(|| ControlError::UnknownName(name.to_string()))?;
        if entry.task.set_mask(mask) {
            Ok(())
        } else {
            Err(ControlError::TaskMask {
                task: name.to_string(),
                len: mask.len(),
            })
        }
    }

    /// The tasks.
    pub fn tasks(&self) -> &[TaskEntry] {
        self.formulation.tasks()
    }

    /// Adds a contact; `ramp_time > 0` ramps its force bounds up from zero over that time.
    pub fn add_contact(&mut self, contact: Contact, ramp_time: f64) -> Result<(), ControlError> {
        self.formulation
            .add_contact(&self.model, contact, ramp_time)
    }

    /// Makes a broken contact again by name, without allocating: holding `reference` (world
    /// position and rotation of its frame; `None`: where the frame is at the next tick), its
    /// force bounds ramping up from zero over `ramp_time` (at once when `ramp_time ≤ 0`), at the
    /// place among [`Controller::contacts`] it had when broken.
    /// A contact broken with [`Controller::remove_contact`] is kept for this (the last
    /// [`crate::formulation::MAX_PARKED`]).
    pub fn restore_contact(
        &mut self,
        name: &str,
        reference: Option<(Vector3<f64>, Matrix3<f64>)>,
        ramp_time: f64,
    ) -> Result<(), ControlError> {
        self.formulation.restore_contact(name, reference, ramp_time)
    }

    /// Brings back a task removed with [`Controller::remove_task`], with its weight and level,
    /// without allocating.
    pub fn restore_task(&mut self, name: &str) -> Result<(), ControlError> {
        self.formulation.restore_task(name)
    }

    /// Breaks a contact: its normal-force bound ramps to zero over `ramp_time`, from the force
    /// each point carried in the last command, then it is removed (and kept for
    /// [`Controller::restore_contact`]). With `ramp_time = 0` it is removed at once.
    pub fn remove_contact(&mut self, name: &str, ramp_time: f64) -> Result<(), ControlError> {
        let (model, data) = (&self.model, &self.data);
        self.formulation
            .remove_contact(model, data, name, ramp_time, &self.command.forces)
    }

    /// Active contacts.
    pub fn contacts(&self) -> &[Contact] {
        self.formulation.contacts()
    }

    /// The last command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// The stacked problem of the last tick (what the solvers saw).
    pub fn stacked_problem(&self) -> &StackedProblem {
        self.formulation.problem()
    }

    /// Number of priority levels (1 + the highest level of any task).
    pub fn n_levels(&self) -> usize {
        self.formulation.n_levels()
    }

    /// `‖W^{1/2} (A q̈ − b)‖` of the tasks of one level at q̈.
    pub fn level_residual(&self, level: usize, qdd: &[f64]) -> f64 {
        self.formulation.level_residual(level, qdd)
    }

    /// The optimal residual of each level in the last tick.
    pub fn level_optima(&self) -> &[f64] {
        self.formulation.level_optima()
    }

    /// One control tick: state in, command out. Never panics; a failed solve falls back (see
    /// [`Status`]); invalid input is an error and leaves the last command untouched.
    ///
    /// With tasks on several priority levels, the levels are solved in order; level k keeps
    /// every earlier level j at its optimum, as the linear rows `W_j^{1/2} A_j q̈ = z_j*` (its
    /// optimal task value; see [`crate::formulation::StackedProblem`]), for the active set and
    /// clarabel alike.
    pub fn step(&mut self, q: &[f64], v: &[f64]) -> Result<&Command, ControlError> {
        let t_start = Instant::now();
        let budget = self
            .settings
            .tick_budget
            .filter(|b| b.is_finite() && *b > 0.0);
        self.conic
            .deadline
            .set(budget.map(|b| t_start + Duration::from_secs_f64(b)));
        dynamics::kinematics::check_state(&self.model, q, Some(v), None)?;
        compute_all_terms(&self.model, &mut self.data, q, v)?;
        let tick = TickInput {
            q,
            v,
            time: self.time,
            dt: self.settings.dt,
            joint_bounds: self.settings.joint_limits.then_some(JointBounds {
                dt: self.settings.dt,
                max_acceleration: self.settings.joint_max_acceleration,
            }),
            force_weight: self.settings.force_weight,
        };
        self.formulation.compute(&self.model, &self.data, &tick);
        let np = self.formulation.problem().n_points();
        if self.command.forces.len() != np {
            self.command.forces.resize(np, Vector3::zeros());
        }
        let mut stats = Stats {
            joint_bound_conflicts: self.formulation.problem().joint_bound_conflicts,
            ..Stats::default()
        };
        let outcome = self.solve(&mut stats);
        self.infeasible_last = matches!(outcome, Outcome::Failed { over_budget: false });
        let status = match outcome {
            Outcome::Solved { exact: true } => self.accept(Status::Solved),
            Outcome::Solved { exact: false } => self.accept(Status::AlmostSolved),
            Outcome::LevelFailed { level } => self.accept(Status::LevelFailed { level }),
            Outcome::Failed { over_budget: false } if self.settings.relax_infeasible => {
                let started = Instant::now();
                let relaxed = self.solve_relaxed(&mut stats);
                stats.level_us[0] += started.elapsed().as_secs_f64() * 1e6;
                match relaxed {
                    Ok(relaxed) => self.accept(Status::Relaxed {
                        contact_motion: relaxed.contact_motion_relaxed(),
                        joint_limits: relaxed.joint_limits_relaxed(),
                    }),
                    Err(over_budget) => self.fallback(&mut stats, over_budget),
                }
            }
            Outcome::Failed { over_budget } => self.fallback(&mut stats, over_budget),
        };
        stats.assemble_us = t_start.elapsed().as_secs_f64() * 1e6 - stats.solve_us;
        self.command.status = status;
        self.command.stats = stats;
        self.time += self.settings.dt;
        Ok(&self.command)
    }

    /// The solver policy: level after level, each by its own active set (warm-started from the
    /// same level's last tick), and from the first level it does not settle on, clarabel (each
    /// clarabel level's solution the guess of that level's active set next tick). Every solved
    /// level's solution is copied into the command's buffers, so when level k ≥ 1 fails they hold
    /// levels 0..k's solution.
    fn solve(&mut self, stats: &mut Stats) -> Outcome {
        let levels = self.formulation.n_levels();
        if self.active_sets.len() < levels {
            // Setup: a new priority level (not a real-time tick's work).
            self.active_sets.resize_with(levels, ActiveSet::default);
        }
        self.conic.options = self.settings.solver;
        self.active_sets[0].set_round_limit(if self.infeasible_last {
            ROUNDS_AFTER_INFEASIBLE
        } else {
            MAX_ROUNDS
        });
        let mut by_active_set = self.settings.active_set;
        let mut exact = true;
        // Whether the level before this one was settled by its active set, whose check against
        // every row waits until its solution becomes the command (`ActiveSet::solve`).
        let mut unchecked = false;
        for level in 0..levels {
            let started = Instant::now();
            let solved = self.solve_one_level(level, by_active_set, stats);
            stats.level_us[level.min(TIMED_LEVELS - 1)] += started.elapsed().as_secs_f64() * 1e6;
            match solved {
                LevelOutcome::ActiveSet => unchecked = true,
                LevelOutcome::Clarabel(level_exact) => {
                    by_active_set = false;
                    exact &= level_exact;
                    unchecked = false;
                }
                LevelOutcome::Failed(e) => {
                    // The command holds level − 1's solution; this level's rows include all of
                    // that level's (its own task rows at their value).
                    let kept_violates = unchecked
                        && self.active_sets[level - 1]
                            .check_violation(self.formulation.problem())
                            .is_err();
                    return if level == 0 || kept_violates {
                        Outcome::Failed {
                            over_budget: matches!(e, SolveError::OverBudget { .. }),
                        }
                    } else {
                        Outcome::LevelFailed { level }
                    };
                }
            }
        }
        Outcome::Solved { exact }
    }

    /// Level `level` prepared and solved: by its active set when `by_active_set` and it
    /// settles, else by clarabel.
    fn solve_one_level(
        &mut self,
        level: usize,
        by_active_set: bool,
        stats: &mut Stats,
    ) -> LevelOutcome {
        let eps = self.settings.qdd_regularization;
        self.formulation.prepare_level(level, eps);
        if self.conic_prepared <= level {
            // Setup (a level's first tick): its program of this shape. A setup error is
            // met again, and reported, by the solve that needs the program.
            let _ = self.conic.prepare(&self.model, self.formulation.problem());
            self.conic_prepared = level + 1;
        }
        if by_active_set && self.solve_level_by_active_set(level, stats) {
            return LevelOutcome::ActiveSet;
        }
        match self.solve_level_by_clarabel(level, stats) {
            Ok(level_exact) => LevelOutcome::Clarabel(level_exact),
            Err(e) => LevelOutcome::Failed(e),
        }
    }

    /// The prepared level by its active set; whether it settled (its solution then kept). A
    /// level after the first starts from this tick's solution of the level before it
    /// ([`ActiveSet::adopt_guess`]) for [`ADOPTED_ROUNDS`] rounds, and from its own last active
    /// set when that does not settle; after such a failure it keeps to its own set until that
    /// goes stale (takes more than one round).
    fn solve_level_by_active_set(&mut self, level: usize, stats: &mut Stats) -> bool {
        if level > 0 {
            // The level before settled by its active set this tick (else this level would
            // go to clarabel): its fixed rows are this level's first.
            let (done, rest) = self.active_sets.split_at_mut(level);
            rest[0].adopt_fixed_rows(&done[level - 1], self.formulation.problem());
        }
        let adopted = level > 0 && !self.active_sets[level].adoption_failed && {
            let (done, rest) = self.active_sets.split_at_mut(level);
            rest[0].adopt_guess(&done[level - 1])
        };
        if adopted {
            self.active_sets[level].set_round_limit(ADOPTED_ROUNDS);
            let settled = self.solve_level_once(level, stats);
            self.active_sets[level].set_round_limit(MAX_ROUNDS);
            if settled {
                return true;
            }
            self.active_sets[level].adoption_failed = true;
            // The guess adopt_guess replaced, of this set's shape (it checked): restored.
            self.active_sets[level].restore_guess();
        }
        let settled = self.solve_level_once(level, stats);
        if !adopted && self.active_sets[level].rounds() > 1 {
            self.active_sets[level].adoption_failed = false;
        }
        settled
    }

    /// One active-set solve of the prepared level from its guess; whether it settled.
    fn solve_level_once(&mut self, level: usize, stats: &mut Stats) -> bool {
        let t = Instant::now();
        let result = self.active_sets[level].solve(&self.model, self.formulation.problem());
        stats.solve_us += t.elapsed().as_secs_f64() * 1e6;
        match result {
            Ok(report) => {
                stats.record(&report);
                stats.active_set_rounds += report.rounds;
                self.keep_level(level, SolverChoice::ActiveSet);
                true
            }
            Err(e) => {
                stats.active_set_rounds += e.rounds();
                false
            }
        }
    }

    /// The prepared level by clarabel; whether it solved exactly (its solution then kept, and
    /// the guess of the level's active set next tick), or its error.
    fn solve_level_by_clarabel(
        &mut self,
        level: usize,
        stats: &mut Stats,
    ) -> Result<bool, SolveError> {
        let t = Instant::now();
        let result = self.conic.solve(&self.model, self.formulation.problem());
        stats.solve_us += t.elapsed().as_secs_f64() * 1e6;
        match result {
            Ok(report) => {
                stats.record(&report);
                self.keep_level(level, SolverChoice::Conic);
                if self.settings.active_set {
                    let x = self.conic.solution();
                    self.active_sets[level].warm_start(self.formulation.problem(), x);
                }
                Ok(report.exact)
            }
            Err(e) => {
                stats.record_failure(&e);
                Err(e)
            }
        }
    }

    /// The relaxed problem of level 0 (see [`crate::formulation::Relaxation`]), by its own
    /// active set (warm-started from the last relaxed tick) and else by clarabel (whose solution
    /// is then that active set's next guess): its slacks when it solved within
    /// [`Relaxation::max_slack`], else whether the tick's budget ran out during it.
    fn solve_relaxed(&mut self, stats: &mut Stats) -> Result<Relaxed, bool> {
        let eps = self.settings.qdd_regularization;
        self.formulation.set_relaxed(true, self.settings.relaxation);
        self.formulation.prepare_level(0, eps);
        let choice = if self.solve_relaxed_by_active_set(stats) {
            SolverChoice::RelaxedActiveSet
        } else {
            let t = Instant::now();
            let result = self.conic.solve(&self.model, self.formulation.problem());
            stats.solve_us += t.elapsed().as_secs_f64() * 1e6;
            match result {
                Ok(report) => stats.record(&report),
                Err(e) => {
                    stats.record_failure(&e);
                    self.formulation
                        .set_relaxed(false, self.settings.relaxation);
                    return Err(matches!(e, SolveError::OverBudget { .. }));
                }
            }
            if self.settings.active_set {
                let x = self.conic.solution();
                self.relaxed_set.warm_start(self.formulation.problem(), x);
            }
            SolverChoice::Conic
        };
        let st = self.formulation.problem();
        let r = st.relaxed_amounts(solution_of(
            &self.active_sets,
            &self.relaxed_set,
            &self.conic,
            0,
            choice,
        ));
        stats.relaxed = r;
        let relaxed = if r.largest() <= self.settings.relaxation.max_slack {
            self.keep_level(0, choice);
            Ok(r)
        } else {
            stats.solver_status = "relaxation too large";
            Err(false)
        };
        self.formulation
            .set_relaxed(false, self.settings.relaxation);
        relaxed
    }

    /// The prepared relaxed problem by its active set; whether it settled.
    fn solve_relaxed_by_active_set(&mut self, stats: &mut Stats) -> bool {
        if !self.settings.active_set {
            return false;
        }
        let t = Instant::now();
        let result = self
            .relaxed_set
            .solve(&self.model, self.formulation.problem());
        stats.solve_us += t.elapsed().as_secs_f64() * 1e6;
        match result {
            Ok(report) => {
                stats.record(&report);
                stats.active_set_rounds += report.rounds;
                true
            }
            Err(e) => {
                stats.active_set_rounds += e.rounds();
                false
            }
        }
    }

    /// Records a solved level's optimum and copies its solution into the command.
    fn keep_level(&mut self, level: usize, solver: SolverChoice) {
        let x = solution_of(
            &self.active_sets,
            &self.relaxed_set,
            &self.conic,
            level,
            solver,
        );
        let l = self.formulation.problem().layout;
        self.formulation.record_optimum(level, &x[l.qdd()]);
        self.command.qdd.copy_from_slice(&x[l.qdd()]);
        for p in 0..l.np {
            self.command.forces[p] = Vector3::from_column_slice(&x[l.force(p)]);
        }
        self.command.tau.copy_from_slice(&x[l.tau()]);
    }

    /// Accepts the solution in the command's buffers (τ clamped to its limits).
    fn accept(&mut self, status: Status) -> Status {
        let limits = self.formulation.actuation_bounds();
        limits.clamp(self.command.tau.as_mut_slice());
        self.has_good = true;
        self.fallbacks = 0;
        status
    }

    /// The fallback policy: the last good command, its torques clamped to the limits, or zero
    /// torques when there is none yet. (The buffers hold the last good command: a level's
    /// solution is copied in only when it solved.)
    fn fallback(&mut self, stats: &mut Stats, over_budget: bool) -> Status {
        stats.path = SolvePath::None;
        self.fallbacks = self.fallbacks.saturating_add(1);
        let status = if self.has_good {
            // Damped: each consecutive failed tick scales the torques by FALLBACK_DECAY, so a
            // run of failures (a robot already falling, its contacts gone) does not keep driving
            // light links with a stale torque until they spin up without bound.
            self.command.tau *= FALLBACK_DECAY;
            let limits = self.formulation.actuation_bounds();
            limits.clamp(self.command.tau.as_mut_slice());
            Status::FallbackLastCommand
        } else {
            self.command.tau.as_mut_slice().fill(0.0);
            self.command.qdd.as_mut_slice().fill(0.0);
            self.command
                .forces
                .iter_mut()
                .for_each(|f| *f = Vector3::zeros());
            Status::FallbackZero
        };
        if over_budget {
            Status::OverBudget
        } else {
            status
        }
    }
}

/// What the solver policy achieved this tick.
enum Outcome {
    /// Every level solved (`exact`: no `AlmostSolved` among them).
    Solved { exact: bool },
    /// Level `level` ≥ 1 failed; the levels before it solved.
    LevelFailed { level: usize },
    /// Level 0 failed (`over_budget`: stopped by the tick's deadline).
    Failed { over_budget: bool },
}

/// How one level of a tick was solved.
enum LevelOutcome {
    /// By its active set.
    ActiveSet,
    /// By clarabel (`true`: exactly, not `AlmostSolved`).
    Clarabel(bool),
    /// Not at all.
    Failed(SolveError),
}

/// Which solver's solution to take.
#[derive(Clone, Copy)]
enum SolverChoice {
    ActiveSet,
    RelaxedActiveSet,
    Conic,
}

/// The decision vector `solver` returned for `level` (the relaxed problem's is level 0's).
fn solution_of<'a>(
    active_sets: &'a [ActiveSet],
    relaxed_set: &'a ActiveSet,
    conic: &'a ConicSolver,
    level: usize,
    solver: SolverChoice,
) -> &'a [f64] {
    match solver {
        SolverChoice::ActiveSet => active_sets[level].solution(),
        SolverChoice::RelaxedActiveSet => relaxed_set.solution(),
        SolverChoice::Conic => conic.solution(),
    }
}
