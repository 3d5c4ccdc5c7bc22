//! Joint posture task (TSID's `TaskJointPosture`).

use crate::reference::VectorReference;
use crate::task::{default_kd, Task, TaskContext, TaskRows};
use dynamics::Model;
use nalgebra::{DMatrix, DVector};

/// Joint posture task on the actuated joints: `q̈_j = q̈_ref + K_p (q_ref − q) + K_d (v_ref − v_j)`,
/// row j weighted by its mask `m_j` ([`Task::set_mask`]; TSID's `setMask`): the row is
/// `√m_j (q̈_j − q̈_j*)`, so a joint another task moves (a swinging leg's) can be left to it.
pub struct PostureTask {
    /// Reference joint positions, velocities and accelerations (actuated joints, v order).
    pub reference: VectorReference,
    /// Stiffness.
    pub kp: f64,
    /// Damping.
    pub kd: f64,
    qidx: Vec<usize>,
    offset: usize,
    /// `√m_j`, each row's factor (1 unless masked).
    mask_sqrt: Vec<f64>,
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
            mask_sqrt: vec![1.0; na],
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
            self.rows.b[i] = self.mask_sqrt[i]
                * (r.acceleration[i]
                    + self.kp * e
                    + self.kd * (r.velocity[i] - ctx.v[self.offset + i]));
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        self.reference.assign(reference)
    }
    fn set_mask(&mut self, mask: &[f64]) -> bool {
        if mask.len() != self.mask_sqrt.len() || !mask.iter().all(|m| (0.0..=1.0).contains(m)) {
            return false;
        }
        for (i, m) in mask.iter().enumerate() {
            self.mask_sqrt[i] = m.sqrt();
            self.rows.a[(i, self.offset + i)] = self.mask_sqrt[i];
        }
        true
    }
    /// `A` selects the actuated joints (row j scaled by `√m_j`), so `A q̈ − b` is
    /// `√m_j q̈_j − b_j`.
    fn residual_squared(&self, qdd: &[f64]) -> f64 {
        let q = &qdd[self.offset..];
        self.rows
            .b
            .iter()
            .zip(q)
            .zip(&self.mask_sqrt)
            .map(|((b, q), s)| (s * q - b) * (s * q - b))
            .sum()
    }
    /// `A` selects the actuated joints (row j scaled by `√m_j`), so `w AᵀA` is `w m_j` on their
    /// diagonal entries and `−w Aᵀb` is `−w √m_j b_j`.
    fn add_to_cost(&self, weight: f64, h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        for (i, b) in self.rows.b.iter().enumerate() {
            let (k, s) = (self.offset + i, self.mask_sqrt[i]);
            h[(k, k)] += weight * s * s;
            g[k] -= weight * s * b;
        }
    }
}
