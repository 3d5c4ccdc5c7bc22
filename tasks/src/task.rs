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
    /// Adds the task's weighted least-squares terms to a cost over q̈,
    /// `½ w ‖A q̈ − b‖² = ½ q̈ᵀ(w AᵀA)q̈ − (w Aᵀb)ᵀq̈ + const`: `H += w AᵀA`, `g −= w Aᵀb`. The
    /// default adds one rank-1 term `w aᵣaᵣᵀ` per row over the row's nonzero columns (a frame or
    /// CoM Jacobian row is zero outside the joints that move it); a task with more structure (a
    /// selection matrix) adds its terms directly.
    fn add_to_cost(&self, weight: f64, h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        let (a, b) = (self.matrix(), self.vector());
        for r in 0..a.nrows() {
            for i in 0..a.ncols() {
                let ai = weight * a[(r, i)];
                if ai == 0.0 {
                    continue;
                }
                g[i] -= ai * b[r];
                for j in 0..a.ncols() {
                    h[(i, j)] += ai * a[(r, j)];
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
