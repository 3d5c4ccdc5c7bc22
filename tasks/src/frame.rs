//! SE(3) frame task (TSID's `TaskSE3Equality`).

use crate::reference::VectorReference;
use crate::task::{default_kd, Task, TaskContext, TaskRows};
use dynamics::{frame_drift, frame_jacobian, Model, ReferenceFrame};
use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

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
/// (`mask[k]` keeps row k: 0–2 position, 3–5 orientation). Desired, with the reference's
/// feed-forward twist `[ṗ_ref; ω_ref]` and its rate `[p̈_ref; ω̇_ref]` (world axes, zero for a
/// constant reference; TSID's `TaskSE3Equality` with a `TrajectorySample`):
/// `p̈* = p̈_ref + K_p (p_ref − p) + K_d (ṗ_ref − ṗ)`,
/// `ω̇* = ω̇_ref − K_p log(R R_refᵀ) + K_d (ω_ref − ω)`.
pub struct FrameTask {
    name: String,
    frame: usize,
    /// Reference position (world).
    pub position: Vector3<f64>,
    /// Reference orientation (world).
    pub rotation: Matrix3<f64>,
    /// Reference twist `[ṗ_ref; ω_ref]` (world axes): the velocity feed-forward.
    pub velocity: Vector6<f64>,
    /// Reference acceleration `[p̈_ref; ω̇_ref]` (world axes): the acceleration feed-forward.
    pub acceleration: Vector6<f64>,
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
            velocity: Vector6::zeros(),
            acceleration: Vector6::zeros(),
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

    /// Sets the whole reference of one tick: placement, twist and its rate (world axes), without
    /// allocating (a swing foot's trajectory sample).
    pub fn set_motion(
        &mut self,
        position: Vector3<f64>,
        rotation: Matrix3<f64>,
        velocity: Vector6<f64>,
        acceleration: Vector6<f64>,
    ) {
        self.position = position;
        self.rotation = rotation;
        self.velocity = velocity;
        self.acceleration = acceleration;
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
            self.rows.b[r] =
                self.acceleration[k] + self.kp * err6[k] + self.kd * (self.velocity[k] - vel[k])
                    - drift[k];
        }
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
    /// A 3-vector reference sets the position, its velocity and acceleration (the orientation's
    /// reference is kept, its feed-forward zeroed); a 6-vector `[p; θ]` sets the orientation too, `R_ref = exp₃(θ)`, with
    /// `[ṗ; ω]` and `[p̈; ω̇]` (world axes).
    fn set_reference(&mut self, reference: &VectorReference) -> bool {
        let (p, v, a) = (
            &reference.position,
            &reference.velocity,
            &reference.acceleration,
        );
        let n = p.len();
        if !(n == 3 || n == 6) || v.len() != n || a.len() != n {
            return false;
        }
        for k in 0..3 {
            self.position[k] = p[k];
        }
        for k in 0..n {
            self.velocity[k] = v[k];
            self.acceleration[k] = a[k];
        }
        if n == 6 {
            self.rotation = dynamics::spatial::exp3(&Vector3::new(p[3], p[4], p[5]));
        } else {
            self.velocity.fixed_rows_mut::<3>(3).fill(0.0);
            self.acceleration.fixed_rows_mut::<3>(3).fill(0.0);
        }
        true
    }
}
