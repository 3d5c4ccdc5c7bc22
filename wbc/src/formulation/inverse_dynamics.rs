//! [`InverseDynamics`]: the tasks, contacts and bounds of a controller, filled into the stacked
//! problem once per tick and once per priority level.

use super::{LevelRows, StackedProblem};
use crate::error::ControlError;
use dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use tasks::{ActuationBounds, Contact, JointBounds, Task, TaskContext};

/// Most priority levels a formulation accepts.
pub const MAX_LEVELS: usize = 8;
/// Most contacts a formulation accepts.
pub const MAX_CONTACTS: usize = 64;
/// Most removed tasks and broken contacts kept for [`InverseDynamics::restore_task`] and
/// [`InverseDynamics::restore_contact`] (each; the oldest goes beyond it).
pub const MAX_PARKED: usize = 8;

/// A weighted task at a priority level.
pub struct TaskEntry {
    /// The task.
    pub task: Box<dyn Task>,
    /// Weight in the cost of its level.
    pub weight: f64,
    /// Priority level (0 highest).
    pub level: usize,
}

/// The formulation: tasks by level, contacts, torque and joint bounds, and the stacked problem.
pub struct InverseDynamics {
    tasks: Vec<TaskEntry>,
    contacts: Vec<Contact>,
    /// Removed tasks and broken contacts, kept so that restoring one allocates nothing.
    parked_tasks: Vec<TaskEntry>,
    /// Contacts broken, each with the place it had in `contacts` (a restored contact takes it
    /// back: the contact set, and so the problem's shape, is the one it was before the break).
    parked_contacts: Vec<(Contact, usize)>,
    actuation: ActuationBounds,
    level_optimum: [f64; MAX_LEVELS],
    /// Each level's solution q̈* (filled by [`InverseDynamics::record_optimum`]).
    level_qdd: Vec<DVector<f64>>,
    external: DVector<f64>,
    stack: StackedProblem,
}

impl InverseDynamics {
    /// An empty formulation for `model`, with its URDF torque limits.
    pub fn new(model: &Model) -> Self {
        InverseDynamics {
            tasks: Vec::new(),
            contacts: Vec::new(),
            parked_tasks: Vec::with_capacity(MAX_PARKED),
            parked_contacts: Vec::with_capacity(MAX_PARKED),
            actuation: ActuationBounds::from_model(model),
            level_optimum: [0.0; MAX_LEVELS],
            level_qdd: vec![DVector::zeros(model.nv); MAX_LEVELS],
            external: DVector::zeros(model.nv),
            stack: StackedProblem::new(model.nv, model.n_actuated()),
        }
    }

    /// Adds a weighted task at a priority level (0 is the highest; at most [`MAX_LEVELS`]).
    pub fn add_task(
        &mut self,
        task: Box<dyn Task>,
        weight: f64,
        level: usize,
    ) -> Result<(), ControlError> {
        let name = task.name();
        if self.tasks.iter().any(|t| t.task.name() == name) {
            return Err(ControlError::DuplicateName(name.to_string()));
        }
        if level >= MAX_LEVELS {
            return Err(ControlError::TooManyLevels {
                task: name.to_string(),
                level,
            });
        }
        if !(weight.is_finite() && weight > 0.0) {
            return Err(ControlError::BadWeight {
                task: name.to_string(),
                weight,
            });
        }
        let (a, b, nv) = (task.matrix(), task.vector(), self.stack.layout.nv);
        if a.ncols() != nv || a.nrows() != b.len() {
            return Err(ControlError::TaskDimension {
                task: name.to_string(),
                rows: a.nrows(),
                cols: a.ncols(),
                b: b.len(),
                nv,
            });
        }
        self.tasks.push(TaskEntry {
            task,
            weight,
            level,
        });
        Ok(())
    }

    /// Removes a task by name (kept for [`InverseDynamics::restore_task`]).
    pub fn remove_task(&mut self, name: &str) -> Result<(), ControlError> {
        let i = self
            .tasks
            .iter()
            .position(|t| t.task.name() == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        let kept = self.parked_tasks.iter().position(|t| t.task.name() == name);
        let entry = self.tasks.remove(i);
        park(&mut self.parked_tasks, entry, kept);
        Ok(())
    }

    /// Brings back a removed task by name, with the weight and level it had, without
    /// allocating (a task added and removed once can come and go in a real-time loop, like a
    /// swing foot's).
    pub fn restore_task(&mut self, name: &str) -> Result<(), ControlError> {
        if self.tasks.iter().any(|t| t.task.name() == name) {
            return Err(ControlError::DuplicateName(name.into()));
        }
        let i = self
            .parked_tasks
            .iter()
            .position(|t| t.task.name() == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        let entry = self.parked_tasks.swap_remove(i);
        self.tasks.push(entry);
        Ok(())
    }

    /// A task by name, for changing its reference, gains or weight.
    pub fn task_mut(&mut self, name: &str) -> Option<&mut TaskEntry> {
        self.tasks.iter_mut().find(|t| t.task.name() == name)
    }

    /// The tasks.
    pub fn tasks(&self) -> &[TaskEntry] {
        &self.tasks
    }

    /// Adds a contact; `ramp_time > 0` ramps its force bounds up from zero over that time.
    pub fn add_contact(
        &mut self,
        model: &Model,
        mut contact: Contact,
        ramp_time: f64,
    ) -> Result<(), ControlError> {
        if self.contacts.iter().any(|c| c.name == contact.name) {
            return Err(ControlError::DuplicateName(contact.name.clone()));
        }
        if self.contacts.len() >= MAX_CONTACTS {
            return Err(ControlError::TooManyContacts(contact.name.clone()));
        }
        let frame = model.frames.get(contact.frame);
        if frame.and_then(|f| f.parent).is_none() {
            return Err(ControlError::ContactOnWorld {
                frame: frame.map_or_else(|| format!("#{}", contact.frame), |f| f.name.clone()),
                contact: contact.name,
            });
        }
        if ramp_time > 0.0 {
            contact.ramp = tasks::Ramp {
                scale: 0.0,
                rate: 1.0 / ramp_time,
            };
        }
        // Room for its break ramp's per-point forces (`remove_contact` then allocates nothing).
        let n = contact.n_points();
        contact
            .ramp_from
            .reserve(n.saturating_sub(contact.ramp_from.len()));
        self.contacts.push(contact);
        Ok(())
    }

    /// Breaks a contact: its normal-force bound ramps from the force each point carries now
    /// (`forces`, the last command's, in point order) to zero over `ramp_time`, then the contact
    /// is removed. With `ramp_time = 0` it is removed at once.
    pub fn remove_contact(
        &mut self,
        model: &Model,
        data: &Data,
        name: &str,
        ramp_time: f64,
        forces: &[Vector3<f64>],
    ) -> Result<(), ControlError> {
        let i = self
            .contacts
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        if ramp_time <= 0.0 {
            self.break_contact(i);
            return Ok(());
        }
        let first: usize = self.contacts[..i].iter().map(|c| c.n_points()).sum();
        let (normal, _, _) = self.contacts[i].normal_and_tangents(model, data);
        let c = &mut self.contacts[i];
        let n = c.n_points();
        c.ramp_from.clear();
        if forces.len() >= first + n {
            let fmax = c.fmax;
            c.ramp_from.extend(
                forces[first..first + n]
                    .iter()
                    .map(|f| f.dot(&normal).clamp(0.0, fmax)),
            );
        }
        c.ramp.rate = -c.ramp.scale.max(1e-9) / ramp_time;
        Ok(())
    }

    /// Makes a broken contact again by name ([`Contact::remake`]: holding `reference`, or the
    /// frame's placement at the next tick when `None`; its force bounds ramping up over
    /// `ramp_time`), without allocating, at the place among the contacts it had when broken: a
    /// step's touchdown gives back the contact set of before its lift-off, in the same order,
    /// so that the problem has the shape it had (and clarabel's program of that shape, if one
    /// was built, serves it: `solvers::conic`'s cache is by shape).
    pub fn restore_contact(
        &mut self,
        name: &str,
        reference: Option<(Vector3<f64>, Matrix3<f64>)>,
        ramp_time: f64,
    ) -> Result<(), ControlError> {
        if self.contacts.iter().any(|c| c.name == name) {
            return Err(ControlError::DuplicateName(name.into()));
        }
        if self.contacts.len() >= MAX_CONTACTS {
            return Err(ControlError::TooManyContacts(name.into()));
        }
        let i = self
            .parked_contacts
            .iter()
            .position(|(c, _)| c.name == name)
            .ok_or_else(|| ControlError::UnknownName(name.into()))?;
        let (mut contact, at) = self.parked_contacts.swap_remove(i);
        contact.remake(reference, ramp_time);
        self.contacts.insert(at.min(self.contacts.len()), contact);
        Ok(())
    }

    /// Removes contact i and keeps it for [`InverseDynamics::restore_contact`].
    fn break_contact(&mut self, i: usize) {
        let name = &self.contacts[i].name;
        let kept = self
            .parked_contacts
            .iter()
            .position(|(c, _)| &c.name == name);
        let contact = self.contacts.remove(i);
        park(&mut self.parked_contacts, (contact, i), kept);
    }

    /// The external generalised force `τ_ext` (nv) the dynamics rows account for from the next
    /// [`InverseDynamics::compute`] on: `M q̈ + h − τ_ext = Sᵀτ + J_cᵀF` (an estimate of the
    /// wrenches on the robot other than its contacts', e.g. from a
    /// [`crate::estimation::MomentumObserver`]). Zero by default.
    pub fn set_external_force(&mut self, tau_ext: &[f64]) -> Result<(), ControlError> {
        if tau_ext.len() != self.external.len() {
            return Err(dynamics::Error::Dimension {
                what: "external generalised force",
                expected: self.external.len(),
                got: tau_ext.len(),
            }
            .into());
        }
        if let Some(index) = tau_ext.iter().position(|x| !x.is_finite()) {
            return Err(dynamics::Error::NonFinite {
                what: "external generalised force",
                index,
            }
            .into());
        }
        self.external.as_mut_slice().copy_from_slice(tau_ext);
        Ok(())
    }

    /// The external generalised force the dynamics rows account for.
    pub fn external_force(&self) -> &DVector<f64> {
        &self.external
    }

    /// Active contacts.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The torque bounds.
    pub fn actuation_bounds(&self) -> &ActuationBounds {
        &self.actuation
    }

    /// Replaces the torque limits (one per actuated joint, finite and > 0).
    pub fn set_torque_limits(&mut self, model: &Model, limits: &[f64]) -> Result<(), ControlError> {
        Ok(self.actuation.set_limits(model, limits)?)
    }

    /// Number of priority levels (1 + the highest level of any task).
    pub fn n_levels(&self) -> usize {
        n_levels(&self.tasks)
    }

    /// The stacked problem (what the solvers see).
    pub fn problem(&self) -> &StackedProblem {
        &self.stack
    }

    /// Fills the level-independent part of the stacked problem for this tick: advances the
    /// contact ramps (a finished break ramp removes its contact), updates every task, and writes
    /// the dynamics, the contacts, the torque and joint bounds and the force regulariser.
    pub fn compute(&mut self, model: &Model, data: &Data, tick: &TickInput) {
        let mut i = 0;
        while i < self.contacts.len() {
            if self.contacts[i].advance_ramp(tick.dt) {
                self.break_contact(i);
            } else {
                i += 1;
            }
        }
        let ctx = TaskContext {
            model,
            data,
            q: tick.q,
            v: tick.v,
            time: tick.time,
        };
        for entry in &mut self.tasks {
            entry.task.update(&ctx);
        }
        let st = &mut self.stack;
        st.mass_matrix.copy_from(&data.mass_matrix);
        st.nle.copy_from(&data.nle);
        st.nle -= &self.external;
        fill_contacts(st, model, data, &mut self.contacts);
        st.layout.joint_limits = tick.joint_bounds.is_some();
        st.layout.relaxed = false;
        st.tau_max
            .as_mut_slice()
            .copy_from_slice(self.actuation.limits());
        st.joint_bound_conflicts = 0;
        if let Some(bounds) = tick.joint_bounds {
            let (lo, hi) = (st.qdd_lo.as_mut_slice(), st.qdd_hi.as_mut_slice());
            st.joint_bound_conflicts = bounds.fill(model, tick.q, tick.v, lo, hi).conflicts;
        }
        let np = st.n_points();
        st.force_weight = tick.force_weight;
        st.force_share = if np > 0 {
            model.total_mass() * (-model.gravity.z) / np as f64
        } else {
            0.0
        };
    }

    /// Writes the cost of `level` into the stacked problem, `H = Σ w_t A_tᵀA_t + ε I`,
    /// `g = −Σ w_t A_tᵀ b_t` over that level's tasks, and the rows of every earlier level with
    /// its optimal task value (see [`InverseDynamics::record_optimum`], [`super::LevelRows`]).
    pub fn prepare_level(&mut self, level: usize, qdd_regularization: f64) {
        let st = &mut self.stack;
        st.hessian.as_mut_slice().fill(0.0);
        st.gradient.as_mut_slice().fill(0.0);
        for entry in self.tasks.iter().filter(|t| t.level == level) {
            entry
                .task
                .add_to_cost(entry.weight, &mut st.hessian, &mut st.gradient);
        }
        if level == 0 {
            for c in &self.contacts {
                c.add_roll_cost(&mut st.hessian, &mut st.gradient);
            }
        }
        for i in 0..st.layout.nv {
            st.hessian[(i, i)] += qdd_regularization;
        }
        // The terms wrote H's lower triangle (`Task::add_to_cost`): the upper one by symmetry.
        st.hessian.fill_upper_triangle_with_lower_triangle();
        st.level = level;
        // The relaxed problem is level 0's alone, and its solution the command.
        st.last_level = st.layout.relaxed || level + 1 >= n_levels(&self.tasks);
        for j in 0..level {
            let dim = level_dim(&self.tasks, j);
            let rows = level_rows(&mut st.hierarchy, j, dim, st.layout.nv);
            let mut k = 0;
            for t in self.tasks.iter().filter(|t| t.level == j) {
                let sw = t.weight.sqrt();
                let (a, b) = (t.task.matrix(), t.task.vector());
                for r in 0..a.nrows() {
                    for c in 0..a.ncols() {
                        rows.a[(k, c)] = sw * a[(r, c)];
                    }
                    rows.b[k] = sw * b[r];
                    k += 1;
                }
            }
            let qdd = &self.level_qdd[j];
            for k in 0..dim {
                rows.value[k] = (0..st.layout.nv).map(|c| rows.a[(k, c)] * qdd[c]).sum();
            }
        }
    }

    /// Switches the stacked problem to the relaxed problem (slacks on the contact motion and
    /// joint-limit rows, penalised by `relaxation`; see [`super::Relaxation`]) or back.
    pub fn set_relaxed(&mut self, relaxed: bool, relaxation: super::Relaxation) {
        self.stack.layout.relaxed = relaxed;
        self.stack.relaxation = relaxation;
    }

    /// Records level `level`'s optimal residual and its solution's `q̈` (for its task value), for
    /// the levels after it.
    pub fn record_optimum(&mut self, level: usize, qdd: &[f64]) {
        self.level_optimum[level] = self.level_residual(level, qdd);
        self.level_qdd[level].as_mut_slice().copy_from_slice(qdd);
    }

    /// `‖W^{1/2} (A q̈ − b)‖` of the tasks of one level at q̈.
    pub fn level_residual(&self, level: usize, qdd: &[f64]) -> f64 {
        let mut s = 0.0;
        for t in self.tasks.iter().filter(|t| t.level == level) {
            s += t.weight * t.task.residual_squared(qdd);
        }
        s.sqrt()
    }

    /// The optimal residual of each level in the last tick.
    pub fn level_optima(&self) -> &[f64] {
        &self.level_optimum[..self.n_levels()]
    }
}

/// What one tick brings to the formulation.
#[derive(Clone, Copy, Debug)]
pub struct TickInput<'a> {
    /// Configuration.
    pub q: &'a [f64],
    /// Velocity.
    pub v: &'a [f64],
    /// Controller time (s).
    pub time: f64,
    /// Control period (s), for the contact ramps.
    pub dt: f64,
    /// The joint-limit bounds, if they are rows of the problem.
    pub joint_bounds: Option<JointBounds>,
    /// Weight of the force regulariser `w_F`.
    pub force_weight: f64,
}

/// The number of priority levels of `tasks` (at least one).
fn n_levels(tasks: &[TaskEntry]) -> usize {
    tasks.iter().map(|t| t.level + 1).max().unwrap_or(1)
}

/// Number of task rows at `level`.
fn level_dim(tasks: &[TaskEntry], level: usize) -> usize {
    tasks
        .iter()
        .filter(|t| t.level == level)
        .map(|t| t.task.dim())
        .sum()
}

/// Level j's rows in `hierarchy`, sized `dim × nv` (allocates only when the size changes).
fn level_rows(hierarchy: &mut Vec<LevelRows>, j: usize, dim: usize, nv: usize) -> &mut LevelRows {
    while hierarchy.len() <= j {
        hierarchy.push(LevelRows {
            a: DMatrix::zeros(0, nv),
            b: DVector::zeros(0),
            value: DVector::zeros(0),
        });
    }
    let rows = &mut hierarchy[j];
    if rows.a.nrows() != dim {
        rows.a = DMatrix::zeros(dim, nv);
        rows.b = DVector::zeros(dim);
        rows.value = DVector::zeros(dim);
    }
    rows
}

/// Fills the contact part: each contact's motion rows (after [`Contact::update`]), each point's
/// Jacobian `J_p = J_lin − [R p_local]× J_ang`, body, frame, μ and force bounds. Resizes only
/// when the contact set's shape changes.
fn fill_contacts(st: &mut StackedProblem, model: &Model, data: &Data, contacts: &mut [Contact]) {
    let nv = model.nv;
    let n_motion: usize = contacts.iter().map(|c| c.n_motion_rows()).sum();
    let np: usize = contacts.iter().map(|c| c.n_points()).sum();
    st.resize_contacts(np, n_motion);
    let (mut r, mut p) = (0, 0);
    for c in contacts.iter_mut() {
        let rhs = c.update(model, data);
        let body = model.frames[c.frame].parent.unwrap_or(0);
        let jm = c.motion_jacobian();
        for k in 0..c.n_motion_rows() {
            for col in 0..nv {
                st.motion_jacobian[(r + k, col)] = jm[(k, col)];
            }
            st.motion_rhs[r + k] = rhs[k];
            st.motion_body[r + k] = body;
        }
        r += c.n_motion_rows();
        // The frame's placement once per contact: each point's lever arm is R p_local.
        let rotation = dynamics::kinematics::frame_placement_of(model, data, c.frame).rotation;
        let (n, t1, t2) = c.normal_and_tangents(model, data);
        let jf = c.frame_jacobian();
        for (k, local) in c.local_points().iter().enumerate() {
            let arm = rotation * local;
            dynamics::jacobian::point_jacobian_from_frame(jf, &arm, &mut st.point_jacobians[p]);
            st.point_body[p] = body;
            st.point_frames[p] = [n, t1, t2];
            st.mu[p] = c.mu;
            // A lifted point carries nothing ([`tasks::support`]).
            let bears = if c.is_lifted(k) { 0.0 } else { 1.0 };
            st.fmin[p] = bears * c.fmin * c.ramp.scale;
            st.fmax[p] = bears * c.max_normal_force(k);
            p += 1;
        }
    }
}

/// Keeps `item` in `pool` (at most [`MAX_PARKED`]: the oldest goes first), replacing the kept
/// one of the same name at `kept`. No allocation once the pool has its capacity.
fn park<T>(pool: &mut Vec<T>, item: T, kept: Option<usize>) {
    if let Some(i) = kept {
        pool.remove(i);
    } else if pool.len() >= MAX_PARKED {
        pool.remove(0);
    }
    pool.push(item);
}
