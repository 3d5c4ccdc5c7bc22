//! The clarabel conic program of a stacked problem: zero cone (dynamics, contact motion),
//! nonnegative cone (force, torque and acceleration bounds), one exact SOC(3) friction cone per
//! force point, and a zero cone holding the earlier priority levels' task values. One [`ConicProgram`] per
//! problem shape, cached; its pattern and values come from one writer ([`rows`]).

mod program;
#[cfg(feature = "lab")]
pub(crate) use program::dense_to_csc;
pub mod rows;

pub use program::ConicProgram;

use super::{HqpSolver, SolveError, SolvePath, SolveReport};
use crate::formulation::{DecisionLayout, StackedProblem};
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder};
use dynamics::Model;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Most program shapes kept (contact sets × levels); the oldest is dropped beyond it.
pub const MAX_CACHED_PROGRAMS: usize = 16;

/// The solver options the controller exposes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Gap and feasibility tolerance (absolute and relative).
    pub tolerance: f64,
    /// Ruiz equilibration of the problem data.
    pub equilibrate: bool,
    /// Iterative refinement of the KKT solves.
    pub iterative_refinement: bool,
    /// Interior-point iteration limit.
    pub max_iter: u32,
}

impl Default for SolverOptions {
    /// Tuned for control (each choice measured, see the README): tolerances 1e-6 (an accuracy the
    /// plant cannot tell from exact), equilibration on, iterative refinement off.
    fn default() -> Self {
        SolverOptions {
            tolerance: 1e-6,
            equilibrate: true,
            iterative_refinement: false,
            max_iter: 60,
        }
    }
}

/// Clarabel settings from the options: no presolve and no zero dropping, so that values can be
/// updated in place.
pub fn clarabel_settings(o: &SolverOptions) -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(o.tolerance)
        .tol_gap_rel(o.tolerance)
        .tol_feas(o.tolerance)
        .tol_ktratio(o.tolerance.sqrt() * 0.1)
        .iterative_refinement_enable(o.iterative_refinement)
        .equilibrate_enable(o.equilibrate)
        .max_iter(o.max_iter)
        .build()
        .expect("valid settings")
}

/// The wall-clock deadline of a tick's solves, shared with every program's clarabel termination
/// callback (checked once per interior-point iteration): the solve stops with
/// [`SolveError::OverBudget`] once `Instant::now()` passes it. Setting it is allocation-free (an
/// atomic store of nanoseconds since the solver's creation).
#[derive(Clone, Debug)]
pub struct Deadline {
    epoch: Instant,
    at_ns: Arc<AtomicU64>,
}

impl Default for Deadline {
    fn default() -> Self {
        Deadline {
            epoch: Instant::now(),
            at_ns: Arc::new(AtomicU64::new(u64::MAX)),
        }
    }
}

impl Deadline {
    /// Sets the deadline (`None`: no deadline).
    pub fn set(&self, at: Option<Instant>) {
        let ns = at.map_or(u64::MAX, |t| {
            t.saturating_duration_since(self.epoch)
                .as_nanos()
                .min(u64::MAX as u128 - 1) as u64
        });
        self.at_ns.store(ns, Ordering::Relaxed);
    }

    /// Whether the deadline has passed.
    pub fn passed(&self) -> bool {
        let at = self.at_ns.load(Ordering::Relaxed);
        at != u64::MAX && self.epoch.elapsed().as_nanos() >= at as u128
    }

    /// Clarabel's termination callback for this deadline.
    fn callback<I>(&self) -> impl FnMut(&I) -> bool + Send + Sync + 'static {
        let d = self.clone();
        move |_| d.passed()
    }
}

/// What clarabel reported for one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConicInfo {
    /// Clarabel's status as text.
    pub status: &'static str,
    /// `Solved` (not `AlmostSolved`).
    pub exact: bool,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Primal residual.
    pub r_prim: f64,
    /// Dual residual.
    pub r_dual: f64,
    /// Objective value.
    pub objective: f64,
}

/// Everything a program's sparsity pattern depends on: the layout (contact points, motion rows,
/// joint limits), the body behind every force point and motion row, the earlier levels' row
/// counts, and the solver options. Two problems with equal shapes share a program.
#[derive(Clone, Debug, PartialEq)]
struct Shape {
    layout: DecisionLayout,
    point_body: Vec<usize>,
    motion_body: Vec<usize>,
    level_rows: Vec<usize>,
    options: SolverOptions,
}

impl Shape {
    fn of(st: &StackedProblem, options: SolverOptions) -> Shape {
        Shape {
            layout: st.layout,
            point_body: st.point_body.clone(),
            motion_body: st.motion_body.clone(),
            level_rows: st.earlier_levels().iter().map(|j| j.a.nrows()).collect(),
            options,
        }
    }

    /// Equality with `Shape::of(st, options)`, without building it (no allocation).
    fn matches(&self, st: &StackedProblem, options: &SolverOptions) -> bool {
        let levels = st.earlier_levels();
        self.layout == st.layout
            && self.options == *options
            && self.point_body == st.point_body
            && self.motion_body == st.motion_body
            && self.level_rows.len() == levels.len()
            && self
                .level_rows
                .iter()
                .zip(levels)
                .all(|(&d, j)| d == j.a.nrows())
    }
}

/// The clarabel solver with its cache of programs, one per problem shape.
#[derive(Default)]
pub struct ConicSolver {
    /// Clarabel's options; a change builds new programs.
    pub options: SolverOptions,
    /// The deadline of the current tick's solves.
    pub deadline: Deadline,
    cache: Vec<(Shape, ConicProgram)>,
    last: Option<usize>,
}

impl ConicSolver {
    /// A solver with these options.
    pub fn new(options: SolverOptions) -> Self {
        ConicSolver {
            options,
            deadline: Deadline::default(),
            cache: Vec::new(),
            last: None,
        }
    }

    /// The cached program of this problem's shape, built on first use.
    fn program(&mut self, model: &Model, st: &StackedProblem) -> usize {
        if let Some(i) = self
            .cache
            .iter()
            .position(|(s, _)| s.matches(st, &self.options))
        {
            return i;
        }
        if self.cache.len() >= MAX_CACHED_PROGRAMS {
            self.cache.remove(0);
        }
        let program = ConicProgram::new(model, st, self.options);
        self.cache.push((Shape::of(st, self.options), program));
        self.cache.len() - 1
    }

    /// Builds the program of this problem's shape and its clarabel solver unless they are cached
    /// (setup: a later solve of the shape then allocates only clarabel's own per-solve
    /// allocation). An error is clarabel's setup's, which the first solve would meet again.
    pub fn prepare(&mut self, model: &Model, st: &StackedProblem) -> Result<(), SolveError> {
        let i = self.program(model, st);
        self.cache[i].1.prepare(model, st, &self.deadline)
    }

    /// Number of programs built and kept.
    pub fn cached_programs(&self) -> usize {
        self.cache.len()
    }
}

impl HqpSolver for ConicSolver {
    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn accepts(&self, _problem: &StackedProblem) -> bool {
        true
    }

    fn solve(
        &mut self,
        model: &Model,
        problem: &StackedProblem,
    ) -> Result<SolveReport, SolveError> {
        let i = self.program(model, problem);
        self.last = None;
        let info = self.cache[i].1.solve(model, problem, &self.deadline)?;
        // Solved or AlmostSolved: accepted only when every row holds at the solution, projected
        // onto its torque limits and unloaded points as the command will be.
        self.cache[i].1.project_onto_bounds(problem);
        let violation = problem.violation(self.cache[i].1.solution());
        if !violation.acceptable() {
            return Err(SolveError::Violated {
                violation,
                rounds: 0,
            });
        }
        self.last = Some(i);
        Ok(SolveReport {
            path: SolvePath::Clarabel,
            exact: info.exact,
            rounds: 0,
            active_rows: 0,
            iterations: info.iterations,
            r_prim: info.r_prim,
            r_dual: info.r_dual,
            objective: info.objective,
            status: info.status,
        })
    }

    fn solution(&self) -> &[f64] {
        self.last.map_or(&[], |i| self.cache[i].1.solution())
    }
}
