//! Joint posture task (TSID's `TaskJointPosture`).

use crate::reference::VectorReference;
use crate::task::{default_kd, Task, TaskContext, TaskRows};
use dynamics::Model;
use nalgebra::{DMatrix, DVector};

/// Joint posture task on the actuated joints: `q̈_j = q̈_ref + K_p (q_ref − q) + K_d (v_ref − v_j)`.
pub struct PostureTask {
    /// Reference joint positions, velocities and accelerations (actuated joints, v order).
    pub reference: VectorReference,
    /// Stiffness.
    pub kp: f64,
    /// Damping.
    pub kd: f64,
    qidx: Vec<usize>,
    offset: usize,
    rows: TaskRows,
}

impl PostureTask {
    /// A posture task holding the actuated joints of `q_ref`.
    pub fn new(model: &Model, q_ref: &[f64], kp: f64) -> Self {
        let off = model.actuated_offset();
        let na = model.n_actuated();
        let qidx: Vec<usize> = (0..na).map(|i| model.actuated_joint(i).idx_q).collect();
        let mut rows = TaskRows::zeros(na, model.nv);
        for i in 0..na {
            rows.a[(i, off + i)] = 1.0;
        }
        PostureTask {
            reference: VectorReference::constant(DVector::from_fn(na, |i, _| q_ref[qidx[i]])),
            kp,
            kd: default_kd(kp),
            qidx,
            offset: off,
            rows,
        }
    }
}

impl Task for PostureTask {
    fn name(&self) -> &str {
        "posture"
    }
    fn dim(&self) -> usize {
        self.qidx.len()
    }
    fn update(&mut self, ctx: &TaskContext) {
        for (i, &iq) in self.qidx.iter().enumerate() {
            let r = &self.reference;
            let e = r.position[i] - ctx.q[iq];
            self.rows.error[i] = e;
            self.rows.b[i] = r.acceleration[i]
                + self.kp * e
                + self.kd * (r.velocity[i] - ctx.v[self.offset + i]);
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        self.reference.assign(reference)
    }
    /// `A` selects the actuated joints, so `A q̈ − b` is `q̈_a − b`.
    fn residual_squared(&self, qdd: &[f64]) -> f64 {
        let q = &qdd[self.offset..];
        self.rows
            .b
            .iter()
            .zip(q)
            .map(|(b, q)| (q - b) * (q - b))
            .sum()
    }
    /// `A` selects the actuated joints, so `w AᵀA` is `w` on their diagonal entries.
    fn add_to_cost(&self, weight: f64, h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        for (i, b) in self.rows.b.iter().enumerate() {
            let k = self.offset + i;
            h[(k, k)] += weight;
            g[k] -= weight * b;
        }
    }
}
