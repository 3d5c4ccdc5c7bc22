//! Centroidal angular-momentum task (TSID's `TaskAMEquality`).

use crate::task::{Task, TaskContext, TaskRows};

/// Centroidal angular momentum damping: `A_g,ang q̈ = −K_d k_g − (Ȧ_g v)_ang`.
pub struct AngularMomentumTask {
    /// Damping (1/s).
    pub kd: f64,
    rows: TaskRows,
}

impl AngularMomentumTask {
    /// A task driving the centroidal angular momentum to zero at rate `kd`.
    pub fn new(nv: usize, kd: f64) -> Self {
        AngularMomentumTask {
            kd,
            rows: TaskRows::zeros(3, nv),
        }
    }
}

impl Task for AngularMomentumTask {
    fn name(&self) -> &str {
        "angular_momentum"
    }
    fn dim(&self) -> usize {
        3
    }
    fn update(&mut self, ctx: &TaskContext) {
        let d = ctx.data;
        for r in 0..3 {
            self.rows.a.row_mut(r).copy_from(&d.ag.row(3 + r));
            self.rows.error[r] = -d.hg.angular[r];
            self.rows.b[r] = -self.kd * d.hg.angular[r] - d.dhg.angular[r];
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
}
