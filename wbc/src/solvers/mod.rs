//! Solvers of the stacked problem (TSID's `solvers/`), behind one interface, [`HqpSolver`]:
//!
//! - [`active_set::ActiveSet`]: exact primal–dual active set, warm-started from the last tick,
//!   that accepts a point only when it satisfies every KKT condition of the conic program (so it
//!   is the unique optimum); each level of a strict hierarchy, the earlier levels' task values
//!   held by equality rows; not the relaxed problem.
//! - [`conic::ConicSolver`]: the clarabel conic program, one fixed sparsity pattern per problem
//!   shape with values updated in place; any level, and the relaxed problem.
//!
//! The controller ([`crate::Controller`]) tries the solvers in order and applies the fallback
//! policy when none succeeds.

pub mod active_set;
pub mod conic;
pub mod linalg;

use crate::formulation::StackedProblem;
use dynamics::Model;
use thiserror::Error;

/// Which solver produced a command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolvePath {
    /// The exact active-set solve ([`active_set`]).
    ActiveSet,
    /// Clarabel's interior-point solve ([`conic`]).
    Clarabel,
    /// No solve succeeded (a fallback command).
    #[default]
    None,
}

/// What a successful solve reports.
#[derive(Clone, Copy, Debug)]
pub struct SolveReport {
    /// The solver.
    pub path: SolvePath,
    /// Solved to the requested tolerance (`false`: clarabel's reduced accuracy, `AlmostSolved`).
    pub exact: bool,
    /// Active-set rounds (KKT solves), 0 for clarabel.
    pub rounds: u32,
    /// Inequality rows active at the solution (active set only).
    pub active_rows: u32,
    /// Interior-point iterations, 0 for the active set.
    pub iterations: u32,
    /// Primal residual (relative).
    pub r_prim: f64,
    /// Dual residual (relative).
    pub r_dual: f64,
    /// Objective `½ xᵀPx + qᵀx` without the constant of the task residuals.
    pub objective: f64,
    /// The solver's status as text.
    pub status: &'static str,
}

/// Why a solve did not produce a command.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SolveError {
    /// The solver does not take this problem (the active set and a multi-level problem).
    #[error("the solver does not take this problem")]
    NotApplicable,
    /// The active set found no guess that satisfies every KKT condition.
    #[error("active set not settled after {rounds} rounds")]
    NotSettled {
        /// Rounds tried.
        rounds: u32,
    },
    /// A KKT system or the cost Hessian was numerically singular.
    #[error("singular KKT system after {rounds} rounds")]
    Singular {
        /// Rounds tried.
        rounds: u32,
    },
    /// A KKT solve stayed above the residual tolerance after refinement.
    #[error("inaccurate KKT solve after {rounds} rounds")]
    Inaccurate {
        /// Rounds tried.
        rounds: u32,
    },
    /// Clarabel ended without a solution (infeasible, iteration limit, numerical error) or with
    /// a non-finite one.
    #[error("clarabel: {}", info.status)]
    Unsolved {
        /// What clarabel reported.
        info: conic::ConicInfo,
    },
    /// The tick's real-time budget ran out during the solve (clarabel stopped by its deadline
    /// callback, see [`conic::Deadline`]).
    #[error("over the tick's budget after {iterations} iterations")]
    OverBudget {
        /// Interior-point iterations done.
        iterations: u32,
    },
    /// The solver's answer failed the constraint check ([`StackedProblem::violation`]), e.g. a
    /// clarabel `AlmostSolved` too far outside a cone.
    #[error("solution violates the {} rows by {:.2e}", violation.constraint, violation.amount)]
    Violated {
        /// The worst violation.
        violation: crate::formulation::Violation,
        /// Active-set rounds used (0 for clarabel).
        rounds: u32,
    },
    /// Clarabel rejected the problem data (setup or a value update).
    #[error("clarabel {stage}: {reason}")]
    Clarabel {
        /// `setup` or the update that failed.
        stage: &'static str,
        /// Clarabel's error.
        reason: String,
    },
}

impl SolveError {
    /// Active-set rounds the failed solve used (0 for clarabel).
    pub fn rounds(&self) -> u32 {
        match self {
            SolveError::NotSettled { rounds }
            | SolveError::Singular { rounds }
            | SolveError::Inaccurate { rounds }
            | SolveError::Violated { rounds, .. } => *rounds,
            _ => 0,
        }
    }
}

/// A solver of the stacked problem. The decision vector is `x = [q̈ | F | τ]` in the problem's
/// [`crate::formulation::DecisionLayout`].
pub trait HqpSolver: Send {
    /// The solver's name.
    fn name(&self) -> &'static str;
    /// Whether the solver takes this problem at all (it is not tried otherwise).
    fn accepts(&self, problem: &StackedProblem) -> bool;
    /// Solves the problem's current level; the solution is then in [`HqpSolver::solution`].
    fn solve(&mut self, model: &Model, problem: &StackedProblem)
        -> Result<SolveReport, SolveError>;
    /// `x` of the last successful solve.
    fn solution(&self) -> &[f64];
    /// Takes another solver's solution of the same problem as the next starting point.
    fn warm_start(&mut self, problem: &StackedProblem, x: &[f64]) {
        let _ = (problem, x);
    }
}
