//! SE(3) frame task (TSID's `TaskSE3Equality`).

use crate::task::{default_kd, Task, TaskContext, TaskRows};
use dynamics::{frame_drift, frame_jacobian, Model, ReferenceFrame};
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// The error of placement `m` from a reference `(position, rotation)`, LOCAL_WORLD_ALIGNED
/// `[p* − p; −log₃(R R*ᵀ)]`: what a frame task (and a contact's Baumgarte term) drives to zero.
pub fn placement_error(
    m: &dynamics::spatial::Se3,
    position: &Vector3<f64>,
    rotation: &Matrix3<f64>,
) -> [f64; 6] {
    let ep = position - m.translation;
    let er = -dynamics::spatial::log3(&(m.rotation * rotation.transpose()));
    [ep.x, ep.y, ep.z, er.x, er.y, er.z]
}

/// SE(3) frame task in LOCAL_WORLD_ALIGNED rows `[p̈; ω̇] = J q̈ + J̇ v` with an axis mask
/// (`mask[k]` keeps row k: 0–2 position, 3–5 orientation). Desired:
/// `p̈* = K_p (p_ref − p) − K_d ṗ`, `ω̇* = −K_p log(R R_refᵀ) − K_d ω` (world axes).
pub struct FrameTask {
    name: String,
    frame: usize,
    /// Reference position (world).
    pub position: Vector3<f64>,
    /// Reference orientation (world).
    pub rotation: Matrix3<f64>,
    /// Stiffness.
    pub kp: f64,
    /// Damping.
    pub kd: f64,
    mask: [bool; 6],
    axes: Vec<usize>,
    jac: Matrix6xX<f64>,
    rows: TaskRows,
}

impl FrameTask {
    /// A task on `frame` with axis `mask`, holding the given placement.
    pub fn new(
        name: &str,
        model: &Model,
        frame: usize,
        mask: [bool; 6],
        position: Vector3<f64>,
        rotation: Matrix3<f64>,
        kp: f64,
    ) -> Self {
        let rows: Vec<usize> = (0..6).filter(|&k| mask[k]).collect();
        let m = rows.len();
        FrameTask {
            name: name.to_string(),
            frame,
            position,
            rotation,
            kp,
            kd: default_kd(kp),
            mask,
            axes: rows,
            jac: Matrix6xX::zeros(model.nv),
            rows: TaskRows::zeros(m, model.nv),
        }
    }

    /// The axis mask.
    pub fn mask(&self) -> [bool; 6] {
        self.mask
    }
}

impl Task for FrameTask {
    fn name(&self) -> &str {
        &self.name
    }
    fn dim(&self) -> usize {
        self.axes.len()
    }
    fn update(&mut self, ctx: &TaskContext) {
        let (model, data) = (ctx.model, ctx.data);
        frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jac,
        );
        let drift =
            frame_drift(model, data, self.frame, ReferenceFrame::LocalWorldAligned).to_vector();
        let vel =
            dynamics::frame_velocity(model, data, self.frame, ReferenceFrame::LocalWorldAligned)
                .to_vector();
        let m = dynamics::kinematics::frame_placement_of(model, data, self.frame);
        let err6 = placement_error(&m, &self.position, &self.rotation);
        for (r, &k) in self.axes.iter().enumerate() {
            self.rows.a.row_mut(r).copy_from(&self.jac.row(k));
            self.rows.error[r] = err6[k];
            self.rows.b[r] = self.kp * err6[k] - self.kd * vel[k] - drift[k];
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
}
