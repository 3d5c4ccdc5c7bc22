//! Motion tasks: rows `A q̈ = b` over the joint accelerations (nv columns), each with PD gains.

use crate::reference::VectorReference;
use dynamics::{frame_drift, frame_jacobian, Data, Model, ReferenceFrame};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};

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

fn default_kd(kp: f64) -> f64 {
    2.0 * kp.sqrt()
}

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
        let ep = self.position - m.translation;
        let er = -dynamics::spatial::log3(&(m.rotation * self.rotation.transpose()));
        let err6 = [ep.x, ep.y, ep.z, er.x, er.y, er.z];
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
        let qidx: Vec<usize> = (0..na)
            .map(|i| model.joints[model.dof_joint[off + i]].idx_q)
            .collect();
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
    /// `A` selects the actuated joints, so `w AᵀA` is `w` on their diagonal entries.
    fn add_to_cost(&self, weight: f64, h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        for (i, b) in self.rows.b.iter().enumerate() {
            let k = self.offset + i;
            h[(k, k)] += weight;
            g[k] -= weight * b;
        }
    }
}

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
