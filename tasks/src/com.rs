//! Centre-of-mass task (TSID's `TaskComEquality`).

use crate::reference::VectorReference;
use crate::task::{default_kd, Task, TaskContext, TaskRows};
use nalgebra::{DVector, Vector3};

/// Centre-of-mass task: `J_c q̈ = c̈_ref + K_p (c_ref − c) + K_d (ċ_ref − ċ) − J̇_c v`.
pub struct ComTask {
    /// Reference.
    pub reference: VectorReference,
    /// Stiffness (1/s²).
    pub kp: f64,
    /// Damping (1/s).
    pub kd: f64,
    rows: TaskRows,
}

impl ComTask {
    /// A CoM task holding `target` with stiffness `kp` and critical damping.
    pub fn new(nv: usize, target: Vector3<f64>, kp: f64) -> Self {
        ComTask {
            reference: VectorReference::constant(DVector::from_column_slice(target.as_slice())),
            kp,
            kd: default_kd(kp),
            rows: TaskRows::zeros(3, nv),
        }
    }
}

impl Task for ComTask {
    fn name(&self) -> &str {
        "com"
    }
    fn dim(&self) -> usize {
        3
    }
    fn update(&mut self, ctx: &TaskContext) {
        let d = ctx.data;
        self.rows.a.copy_from(&d.jcom);
        for i in 0..3 {
            let e = self.reference.position[i] - d.com[i];
            self.rows.error[i] = e;
            self.rows.b[i] = self.reference.acceleration[i]
                + self.kp * e
                + self.kd * (self.reference.velocity[i] - d.vcom[i])
                - d.acom[i];
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        self.reference.assign(reference)
    }
}
