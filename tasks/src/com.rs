//! Centre-of-mass task (TSID's `TaskComEquality`).

use crate::reference::VectorReference;
use crate::task::{default_kd, Task, TaskContext, TaskRows};
use nalgebra::{DVector, Vector3};

/// Centre-of-mass task: `J_c q̈ = c̈_ref + K_p (c_ref − c) + K_d (ċ_ref − ċ) − J̇_c v`, axis i's
/// row weighted by its mask `m_i` ([`Task::set_mask`], TSID's `setMask`): the row is
/// `√m_i (J_c,i q̈ − c̈_i*)` (e.g. `[1, 1, 0]` leaves the CoM height free).
pub struct ComTask {
    /// Reference.
    pub reference: VectorReference,
    /// Stiffness (1/s²).
    pub kp: f64,
    /// Damping (1/s).
    pub kd: f64,
    /// `√m_i`, each row's factor (1 unless masked).
    mask_sqrt: [f64; 3],
    rows: TaskRows,
}

impl ComTask {
    /// A CoM task holding `target` with stiffness `kp` and critical damping.
    pub fn new(nv: usize, target: Vector3<f64>, kp: f64) -> Self {
        ComTask {
            reference: VectorReference::constant(DVector::from_column_slice(target.as_slice())),
            kp,
            kd: default_kd(kp),
            mask_sqrt: [1.0; 3],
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
            let s = self.mask_sqrt[i];
            if s != 1.0 {
                self.rows.b[i] *= s;
                for j in 0..self.rows.a.ncols() {
                    self.rows.a[(i, j)] *= s;
                }
            }
        }
    }
    fn set_mask(&mut self, mask: &[f64]) -> bool {
        if mask.len() != 3 || !mask.iter().all(|m| (0.0..=1.0).contains(m)) {
            return false;
        }
        for (s, m) in self.mask_sqrt.iter_mut().zip(mask) {
            *s = m.sqrt();
        }
        true
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        self.reference.assign(reference)
    }
}
