//! A conic program with a fixed sparsity pattern: the row writer ([`super::rows`]) marks the
//! pattern once, then writes each tick's values into dense scratch that is gathered into CSC value
//! arrays and handed to clarabel with `update_P/q/A/b` (presolve off, structural zeros kept), so
//! the symbolic factorisation is reused.

use super::rows::{write_program, ProgramSink};
use super::{ConicInfo, Deadline, SolverOptions};
use crate::formulation::StackedProblem;
use crate::solvers::SolveError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use dynamics::Model;
use nalgebra::DMatrix;

/// One structural pattern: `(row, col)` of every entry in CSC order.
#[derive(Clone, Debug)]
struct Pattern {
    rows: usize,
    cols: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
}

impl Pattern {
    /// From a boolean mask (`mask[(r, c)]` marks a structural entry).
    fn from_mask(mask: &DMatrix<bool>) -> Pattern {
        let (rows, cols) = mask.shape();
        let mut colptr = Vec::with_capacity(cols + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for c in 0..cols {
            rowval.extend((0..rows).filter(|&r| mask[(r, c)]));
            colptr.push(rowval.len());
        }
        Pattern {
            rows,
            cols,
            colptr,
            rowval,
        }
    }

    /// Gathers the pattern's values from a dense matrix into `out` (no allocation).
    fn gather(&self, dense: &DMatrix<f64>, out: &mut [f64]) {
        for c in 0..self.cols {
            for k in self.colptr[c]..self.colptr[c + 1] {
                out[k] = dense[(self.rowval[k], c)];
            }
        }
    }

    /// A CSC matrix with this pattern and the given values.
    fn to_csc(&self, values: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(
            self.rows,
            self.cols,
            self.colptr.clone(),
            self.rowval.clone(),
            values.to_vec(),
        )
    }
}

/// A dense matrix as CSC, its nonzero entries the pattern (for one-off programs built outside the
/// controller's fixed-pattern writer, such as [`crate::lab::actuated_reach`]).
#[cfg(feature = "lab")]
pub(crate) fn dense_to_csc(dense: &DMatrix<f64>) -> CscMatrix<f64> {
    let pattern = Pattern::from_mask(&dense.map(|v| v != 0.0));
    let mut values = vec![0.0; pattern.rowval.len()];
    pattern.gather(dense, &mut values);
    pattern.to_csc(&values)
}

/// Marks the positions the writer touches.
struct PatternSink {
    a: DMatrix<bool>,
    p: DMatrix<bool>,
}

impl ProgramSink for PatternSink {
    fn a(&mut self, r: usize, c: usize, _: f64) {
        self.a[(r, c)] = true;
    }
    fn b(&mut self, _: usize, _: f64) {}
    fn p(&mut self, r: usize, c: usize, _: f64) {
        self.p[(r, c)] = true;
    }
    fn q(&mut self, _: usize, _: f64) {}
}

/// Stores the values the writer produces into dense scratch.
struct ValueSink<'a> {
    a: &'a mut DMatrix<f64>,
    b: &'a mut [f64],
    p: &'a mut DMatrix<f64>,
    q: &'a mut [f64],
}

impl ProgramSink for ValueSink<'_> {
    fn a(&mut self, r: usize, c: usize, v: f64) {
        self.a[(r, c)] = v;
    }
    fn b(&mut self, r: usize, v: f64) {
        self.b[r] = v;
    }
    fn p(&mut self, r: usize, c: usize, v: f64) {
        self.p[(r, c)] = v;
    }
    fn q(&mut self, c: usize, v: f64) {
        self.q[c] = v;
    }
}

/// A cached program: patterns, dense scratch, value arrays and the clarabel solver built on them.
pub struct ConicProgram {
    p: DMatrix<f64>,
    q: Vec<f64>,
    a: DMatrix<f64>,
    b: Vec<f64>,
    p_pattern: Pattern,
    a_pattern: Pattern,
    p_vals: Vec<f64>,
    a_vals: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
    options: SolverOptions,
    relaxed: bool,
}

impl ConicProgram {
    /// The program of `st`'s shape (contact set, joint limits, level): its pattern from the row
    /// writer and its cones in row order.
    pub fn new(model: &Model, st: &StackedProblem, options: SolverOptions) -> ConicProgram {
        let l = st.layout;
        let levels: usize = st.earlier_levels().iter().map(|j| j.a.nrows()).sum();
        let (m, n) = (l.hierarchy_start() + levels, l.n());
        let mut marks = PatternSink {
            a: DMatrix::from_element(m, n, false),
            p: DMatrix::from_element(n, n, false),
        };
        write_program(model, st, &mut marks);
        let mut cones = vec![
            SupportedConeT::ZeroConeT(l.n_equality()),
            SupportedConeT::NonnegativeConeT(l.n_inequality()),
        ];
        cones.extend((0..l.np).map(|_| SupportedConeT::SecondOrderConeT(3)));
        if levels > 0 {
            cones.push(SupportedConeT::ZeroConeT(levels));
        }
        let (p_pattern, a_pattern) = (Pattern::from_mask(&marks.p), Pattern::from_mask(&marks.a));
        ConicProgram {
            p: DMatrix::zeros(n, n),
            q: vec![0.0; n],
            a: DMatrix::zeros(m, n),
            b: vec![0.0; m],
            p_vals: vec![0.0; p_pattern.rowval.len()],
            a_vals: vec![0.0; a_pattern.rowval.len()],
            p_pattern,
            a_pattern,
            cones,
            solver: None,
            options,
            relaxed: l.relaxed,
        }
    }

    /// Writes this problem's values, and builds the solver (clarabel's symbolic analysis and
    /// workspaces) if it is not built yet: the setup a later [`ConicProgram::solve`] of the same
    /// shape then does not repeat.
    pub fn prepare(
        &mut self,
        model: &Model,
        st: &StackedProblem,
        deadline: &Deadline,
    ) -> Result<(), SolveError> {
        let mut values = ValueSink {
            a: &mut self.a,
            b: &mut self.b,
            p: &mut self.p,
            q: &mut self.q,
        };
        write_program(model, st, &mut values);
        self.p_pattern.gather(&self.p, &mut self.p_vals);
        self.a_pattern.gather(&self.a, &mut self.a_vals);
        let update = |stage: &'static str| {
            move |e: clarabel::solver::DataUpdateError| SolveError::Clarabel {
                stage,
                reason: format!("{e:?}"),
            }
        };
        match &mut self.solver {
            Some(s) => {
                s.update_P(&self.p_vals).map_err(update("update P"))?;
                s.update_q(&self.q).map_err(update("update q"))?;
                s.update_A(&self.a_vals).map_err(update("update A"))?;
                s.update_b(&self.b).map_err(update("update b"))?;
            }
            None => {
                let mut s = DefaultSolver::new(
                    &self.p_pattern.to_csc(&self.p_vals),
                    &self.q,
                    &self.a_pattern.to_csc(&self.a_vals),
                    &self.b,
                    &self.cones,
                    self.settings(),
                )
                .map_err(|e| SolveError::Clarabel {
                    stage: "setup",
                    reason: format!("{e:?}"),
                })?;
                s.set_termination_callback(deadline.callback());
                self.solver = Some(s);
            }
        }
        Ok(())
    }

    /// Writes this tick's values and solves; the first call (unless [`ConicProgram::prepare`]
    /// came first) builds the solver (symbolic analysis), later calls only update values.
    pub fn solve(
        &mut self,
        model: &Model,
        st: &StackedProblem,
        deadline: &Deadline,
    ) -> Result<ConicInfo, SolveError> {
        self.prepare(model, st, deadline)?;
        let s = self.solver.as_mut().expect("built above");
        s.solve();
        let sol = &s.solution;
        let info = ConicInfo {
            status: status_name(sol.status),
            exact: sol.status == SolverStatus::Solved,
            iterations: sol.iterations,
            r_prim: sol.r_prim,
            r_dual: sol.r_dual,
            objective: sol.obj_val,
        };
        if sol.status == SolverStatus::CallbackTerminated {
            return Err(SolveError::OverBudget {
                iterations: sol.iterations,
            });
        }
        let usable = matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) && sol.x.iter().all(|x| x.is_finite());
        if usable {
            Ok(info)
        } else {
            Err(SolveError::Unsolved { info })
        }
    }

    /// Clarabel's settings for this program ([`super::clarabel_settings`]). The relaxed problem
    /// is feasible and bounded by construction ([`crate::formulation::Relaxation`]): a
    /// certificate of infeasibility for it is an artefact of its scaling (slack penalties 10⁴
    /// beside force weights 10⁻⁷; Romeo's rolled foot drew "primal infeasible" on tick after
    /// tick), so its infeasibility tests are off (relative tolerances 0: the test
    /// `‖Aᵀz‖ < −ε bᵀz` never holds) and it runs to a solution or its iteration limit.
    fn settings(&self) -> clarabel::solver::DefaultSettings<f64> {
        let mut s = super::clarabel_settings(&self.options);
        if self.relaxed {
            s.tol_infeas_rel = 0.0;
            s.reduced_tol_infeas_rel = 0.0;
        }
        s
    }

    /// Projects the last solution onto the bounds that an interior point meets only to its
    /// tolerance: the torques onto their box `|τ_i| ≤ τ_max,i`, and the force of a point that may
    /// carry nothing (`f_max = 0`: lifted, or at the end of a break ramp) to exactly zero. An
    /// interior-point solution meets its rows to clarabel's tolerance relative to the whole
    /// problem's scale, so a torque can sit a few 10⁻⁶ of its limit outside it and an unloaded
    /// point carry a micronewton (measured: 1.08·10⁻⁶ N on Romeo's lifted heel, over the check's
    /// 10⁻⁶ N for a point of force below 1 N). The controller clamps every command it accepts,
    /// and this makes the constraint check judge the command that will be sent (the dynamics
    /// rows then carry the projection, checked in their own scale).
    pub fn project_onto_bounds(&mut self, st: &StackedProblem) {
        let Some(s) = self.solver.as_mut() else {
            return;
        };
        let l = st.layout;
        if let Some(tau) = s.solution.x.get_mut(l.tau()) {
            for (t, m) in tau.iter_mut().zip(st.tau_max.iter()) {
                *t = t.clamp(-m, *m);
            }
        }
        for p in 0..l.np {
            if st.fmax[p] <= 0.0 {
                if let Some(f) = s.solution.x.get_mut(l.force(p)) {
                    f.fill(0.0);
                }
            }
        }
    }

    /// The primal solution of the last solve (empty before the first).
    pub fn solution(&self) -> &[f64] {
        self.solver
            .as_ref()
            .map_or(&[], |s| s.solution.x.as_slice())
    }
}

/// Clarabel's status as text.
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
        SolverStatus::CallbackTerminated => "over budget",
        _ => "unsolved",
    }
}
