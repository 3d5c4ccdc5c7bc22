//! A conic program with a fixed sparsity pattern: dense scratch matrices are written every tick and
//! gathered into CSC value arrays through index lists computed once, then handed to clarabel with
//! `update_P/q/A/b` (presolve off, structural zeros kept), so the symbolic factorisation is reused.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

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

/// The default control settings (see [`SolverOptions::default`]).
pub fn control_settings() -> DefaultSettings<f64> {
    clarabel_settings(&SolverOptions::default())
}

/// One structural pattern: `(row, col)` of every entry in CSC order.
#[derive(Clone, Debug)]
pub struct Pattern {
    rows: usize,
    cols: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
}

impl Pattern {
    /// From a boolean mask (`mask[(r, c)]` marks a structural entry); `upper` keeps r ≤ c only.
    pub fn from_mask(mask: &DMatrix<bool>, upper: bool) -> Pattern {
        let (rows, cols) = mask.shape();
        let mut colptr = Vec::with_capacity(cols + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for c in 0..cols {
            for r in 0..rows {
                if mask[(r, c)] && (!upper || r <= c) {
                    rowval.push(r);
                }
            }
            colptr.push(rowval.len());
        }
        Pattern {
            rows,
            cols,
            colptr,
            rowval,
        }
    }

    /// Number of structural entries.
    pub fn nnz(&self) -> usize {
        self.rowval.len()
    }

    /// Gathers the pattern's values from a dense matrix into `out` (no allocation).
    pub fn gather(&self, dense: &DMatrix<f64>, out: &mut [f64]) {
        for c in 0..self.cols {
            for k in self.colptr[c]..self.colptr[c + 1] {
                out[k] = dense[(self.rowval[k], c)];
            }
        }
    }

    /// A CSC matrix with this pattern and the given values.
    pub fn to_csc(&self, values: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(
            self.rows,
            self.cols,
            self.colptr.clone(),
            self.rowval.clone(),
            values.to_vec(),
        )
    }
}

/// A cached problem: patterns, dense scratch, value arrays and the clarabel solver built on them.
pub struct FixedQp {
    /// Dense P (upper triangle used), n × n.
    pub p: DMatrix<f64>,
    /// Linear cost, n.
    pub q: DVector<f64>,
    /// Dense A, m × n.
    pub a: DMatrix<f64>,
    /// Right-hand side, m.
    pub b: DVector<f64>,
    p_pattern: Pattern,
    a_pattern: Pattern,
    p_vals: Vec<f64>,
    a_vals: Vec<f64>,
    q_vals: Vec<f64>,
    b_vals: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
    options: SolverOptions,
}

/// The outcome of one solve.
#[derive(Clone, Copy, Debug)]
pub struct SolveInfo {
    /// Clarabel's status.
    pub status: clarabel::solver::SolverStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Primal residual.
    pub r_prim: f64,
    /// Dual residual.
    pub r_dual: f64,
    /// Objective value.
    pub objective: f64,
}

impl FixedQp {
    /// A problem with the given structural masks and cones (in row order).
    pub fn new(
        p_mask: &DMatrix<bool>,
        a_mask: &DMatrix<bool>,
        cones: Vec<SupportedConeT<f64>>,
        options: SolverOptions,
    ) -> FixedQp {
        let (m, n) = a_mask.shape();
        let p_pattern = Pattern::from_mask(p_mask, true);
        let a_pattern = Pattern::from_mask(a_mask, false);
        FixedQp {
            p: DMatrix::zeros(n, n),
            q: DVector::zeros(n),
            a: DMatrix::zeros(m, n),
            b: DVector::zeros(m),
            p_vals: vec![0.0; p_pattern.nnz()],
            a_vals: vec![0.0; a_pattern.nnz()],
            q_vals: vec![0.0; n],
            b_vals: vec![0.0; m],
            p_pattern,
            a_pattern,
            cones,
            solver: None,
            options,
        }
    }

    /// Solves with the current dense values; the first call builds the solver (symbolic analysis),
    /// later calls only update values. The solution is then in [`FixedQp::solution`].
    pub fn solve(&mut self) -> Result<SolveInfo, String> {
        self.p_pattern.gather(&self.p, &mut self.p_vals);
        self.a_pattern.gather(&self.a, &mut self.a_vals);
        self.q_vals.copy_from_slice(self.q.as_slice());
        self.b_vals.copy_from_slice(self.b.as_slice());
        match &mut self.solver {
            Some(s) => {
                s.update_P(&self.p_vals)
                    .map_err(|e| format!("update P: {e:?}"))?;
                s.update_q(&self.q_vals)
                    .map_err(|e| format!("update q: {e:?}"))?;
                s.update_A(&self.a_vals)
                    .map_err(|e| format!("update A: {e:?}"))?;
                s.update_b(&self.b_vals)
                    .map_err(|e| format!("update b: {e:?}"))?;
            }
            None => {
                let p = self.p_pattern.to_csc(&self.p_vals);
                let a = self.a_pattern.to_csc(&self.a_vals);
                let s = DefaultSolver::new(
                    &p,
                    self.q.as_slice(),
                    &a,
                    self.b.as_slice(),
                    &self.cones,
                    clarabel_settings(&self.options),
                )
                .map_err(|e| format!("clarabel setup: {e:?}"))?;
                self.solver = Some(s);
            }
        }
        let s = self.solver.as_mut().expect("built above");
        s.solve();
        let sol = &s.solution;
        Ok(SolveInfo {
            status: sol.status,
            iterations: sol.iterations,
            r_prim: sol.r_prim,
            r_dual: sol.r_dual,
            objective: sol.obj_val,
        })
    }

    /// The primal solution of the last solve (empty before the first).
    pub fn solution(&self) -> &[f64] {
        self.solver
            .as_ref()
            .map_or(&[], |s| s.solution.x.as_slice())
    }

    /// Number of constraint rows.
    pub fn rows(&self) -> usize {
        self.a.nrows()
    }

    /// Number of variables.
    pub fn cols(&self) -> usize {
        self.a.ncols()
    }
}
