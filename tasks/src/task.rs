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
    /// Weights row r of the task by `mask[r]` ∈ [0, 1] (TSID's `TaskMotion::setMask`, with
    /// weights for booleans): the row becomes `√mask[r] (a_r q̈ − b_r)`, so its cost term is
    /// `mask[r] (a_r q̈ − b_r)²`; 0 takes the row out of the cost, 1 keeps it whole. Returns
    /// `false` when the task has no row mask, `mask.len() != dim()` or an entry is outside
    /// [0, 1] (the mask is then unchanged). Takes effect at the next [`Task::update`].
    fn set_mask(&mut self, mask: &[f64]) -> bool {
        let _ = mask;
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
        // Row r is strided in A's column-major storage: it is gathered into a contiguous block
        // of columns at a time, so that each column's update is a plain axpy over the block.
        // Every entry still takes its rows' terms in the order r = 0, 1, … (the same sums).
        let mut row = [0.0; COST_BLOCK];
        for r in 0..dim {
            let a_r = |i: usize| a[i * dim + r];
            for (j, gj) in g.iter_mut().enumerate() {
                let wj = weight * a_r(j);
                if wj != 0.0 {
                    *gj -= wj * b[r];
                }
            }
            for start in (0..n).step_by(COST_BLOCK) {
                let end = (start + COST_BLOCK).min(n);
                for (i, x) in (start..end).zip(&mut row) {
                    *x = a_r(i);
                }
                for j in 0..end {
                    let wj = weight * a_r(j);
                    if wj == 0.0 {
                        continue;
                    }
                    let lo = j.max(start);
                    let column = &mut h[j * n + lo..j * n + end];
                    for (hij, x) in column.iter_mut().zip(&row[lo - start..end - start]) {
                        *hij += wj * x;
                    }
                }
            }
        }
    }
}

/// Columns of a task row gathered at a time by [`Task::add_to_cost`] (a stack block).
const COST_BLOCK: usize = 64;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Fixed rows, for the trait's default methods.
    struct Rows(TaskRows);

    impl Task for Rows {
        fn name(&self) -> &str {
            "rows"
        }
        fn dim(&self) -> usize {
            self.0.a.nrows()
        }
        fn update(&mut self, _: &TaskContext) {}
        fn rows(&self) -> &TaskRows {
            &self.0
        }
    }

    #[test]
    fn the_default_cost_is_w_a_t_a_to_the_bit_across_column_blocks() {
        // Wider than one gathered block (nv = 150 > COST_BLOCK = 64), with zero columns: every
        // entry of the lower triangle takes its rows' terms in row order, as the plain formula
        // summed row after row does, to the bit.
        let (dim, nv) = (3, 2 * COST_BLOCK + 22);
        let mut rows = TaskRows::zeros(dim, nv);
        for r in 0..dim {
            for j in 0..nv {
                if j % 7 != 3 {
                    rows.a[(r, j)] = ((r * nv + j) as f64 * 0.61).sin() * (1.0 + j as f64 / 9.0);
                }
            }
            rows.b[r] = 1.5 - r as f64;
        }
        let task = Rows(rows);
        let w = 0.7;
        let mut h = DMatrix::from_fn(nv, nv, |i, j| 0.01 * (i + 2 * j) as f64);
        let mut g = DVector::from_fn(nv, |i, _| -0.25 * i as f64);
        let (mut h_ref, mut g_ref) = (h.clone(), g.clone());
        task.add_to_cost(w, &mut h, &mut g);
        let a = &task.0.a;
        for r in 0..dim {
            for j in 0..nv {
                let wj = w * a[(r, j)];
                if wj == 0.0 {
                    continue;
                }
                g_ref[j] -= wj * task.0.b[r];
                for i in j..nv {
                    h_ref[(i, j)] += wj * a[(r, i)];
                }
            }
        }
        for j in 0..nv {
            assert_eq!(g[j].to_bits(), g_ref[j].to_bits(), "g[{j}]");
            for i in 0..nv {
                assert_eq!(h[(i, j)].to_bits(), h_ref[(i, j)].to_bits(), "H[{i}, {j}]");
            }
        }
    }
}
