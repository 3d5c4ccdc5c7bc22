//! The task interface (TSID's `TaskBase`/`TaskMotion`): rows `A q̈ = b` over the joint
//! accelerations (nv columns), rewritten every tick, with their weighted least-squares cost.

use crate::reference::VectorReference;
use dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector};

/// What a task sees each tick: the model, the filled [`Data`] (from `compute_all_terms`) and the
/// state.
pub struct TaskContext<'a> {
    /// The model.
    pub model: &'a Model,
    /// Data after `dynamics::compute_all_terms(q, v)`.
    pub data: &'a Data,
    /// Configuration.
    pub q: &'a [f64],
    /// Velocity.
    pub v: &'a [f64],
    /// Controller time (s).
    pub time: f64,
}

/// A task: `dim()` rows `A q̈ = b` rewritten every tick into preallocated buffers.
pub trait Task: Send {
    /// Name, unique within a controller.
    fn name(&self) -> &str;
    /// Number of rows.
    fn dim(&self) -> usize;
    /// Recomputes `A` and `b` for this tick.
    fn update(&mut self, ctx: &TaskContext);
    /// The rows written by the last [`Task::update`].
    fn rows(&self) -> &TaskRows;
    /// Sets the task's reference (position, velocity, acceleration; for example one sample of a
    /// [`crate::MinJerk`] per tick). Returns `false` when the task has no vector reference of that
    /// dimension (the reference is then unchanged).
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        let _ = reference;
        false
    }
    /// `A` (dim × nv).
    fn matrix(&self) -> &DMatrix<f64> {
        &self.rows().a
    }
    /// `b` (dim): the desired acceleration minus the drift.
    fn vector(&self) -> &DVector<f64> {
        &self.rows().b
    }
    /// Tracking error of the last update (position-level; the norm is logged).
    fn error(&self) -> &DVector<f64> {
        &self.rows().error
    }
    /// `‖A q̈ − b‖²`, the task's unweighted squared residual at `qdd` (nv entries). The default
    /// takes A's rows (every `dim`-th entry of its column-major storage); a task with more
    /// structure (a selection matrix) computes it directly.
    fn residual_squared(&self, qdd: &[f64]) -> f64 {
        let (a, b) = (self.matrix(), self.vector());
        let dim = a.nrows();
        let mut s = 0.0;
        for (r, br) in b.iter().enumerate() {
            let row = a.as_slice()[r..].iter().step_by(dim);
            let e = row.zip(qdd).map(|(x, q)| x * q).sum::<f64>() - br;
            s += e * e;
        }
        s
    }
    /// Adds the task's weighted least-squares terms to a cost over q̈,
    /// `½ w ‖A q̈ − b‖² = ½ q̈ᵀ(w AᵀA)q̈ − (w Aᵀb)ᵀq̈ + const`: `g −= w Aᵀb`, and `H += w AᵀA` on
    /// H's **lower triangle** (entries `(i, j)` with `i ≥ j`). The upper triangle is left to the
    /// caller, which fills it by symmetry once every term is in (the formulation does): a task
    /// need not write it, and one that does is overwritten.
    ///
    /// The default adds row r's term `w a_{rj} a_{ri}` to the entries `(i, j)`, `i ≥ j`, of each
    /// column j whose `a_{rj}` is nonzero (a frame or CoM Jacobian row is zero outside the joints
    /// that move it): the lower part of a column, contiguous in H's column-major storage. A task
    /// with more structure (a selection matrix) adds its terms directly.
    fn add_to_cost(&self, weight: f64, h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        let (a, b) = (self.matrix(), self.vector());
        let (dim, n) = (a.nrows(), a.ncols());
        let a = a.as_slice();
        let h = h.as_mut_slice();
        for r in 0..dim {
            let row = |i: usize| a[i * dim + r];
            for j in 0..n {
                let wj = weight * row(j);
                if wj == 0.0 {
                    continue;
                }
                g[j] -= wj * b[r];
                for (i, hij) in h[j * n + j..(j + 1) * n].iter_mut().enumerate() {
                    *hij += wj * row(j + i);
                }
            }
        }
    }
}

/// A task's rows `A q̈ = b` and its tracking error, preallocated.
#[derive(Clone, Debug)]
pub struct TaskRows {
    /// `A` (dim × nv).
    pub a: DMatrix<f64>,
    /// `b` (dim).
    pub b: DVector<f64>,
    /// Position-level tracking error (dim).
    pub error: DVector<f64>,
}

impl TaskRows {
    /// Zeroed rows of dimension `dim` over `nv` columns.
    pub fn zeros(dim: usize, nv: usize) -> Self {
        TaskRows {
            a: DMatrix::zeros(dim, nv),
            b: DVector::zeros(dim),
            error: DVector::zeros(dim),
        }
    }
}

/// Critical damping for a stiffness: `K_d = 2 √K_p`.
pub(crate) fn default_kd(kp: f64) -> f64 {
    2.0 * kp.sqrt()
}
