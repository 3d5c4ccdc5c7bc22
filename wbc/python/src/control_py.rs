//! `wbc.Robot` (a URDF and its robot config) and `wbc.Controller` (one QP per tick), with the
//! one-call-per-tick use of a user's own loop: `cmd = ctrl.step(q, v)`.

use crate::convert::{self, Matrix, Vector};
use crate::dynamics_py::{FrameRef, PyModel};
use crate::errors::{self, ControlError};
use nalgebra::{DVector, Matrix3, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use robots::Robot;
use std::path::PathBuf;
use tasks::{ComTask, Contact, ContactShape, FrameTask, PostureTask, VectorReference};
use wbc::{Command, Controller};

/// A robot: its URDF's model and its robot config (contacts, posture, gains, limits).
#[pyclass(name = "Robot", module = "wbc", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    /// The Rust robot.
    pub inner: Robot,
}

#[pymethods]
impl PyRobot {
    /// A built-in robot: "biped", "talos" or "solo12".
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        Robot::builtin(name)
            .map(|inner| PyRobot { inner })
            .map_err(errors::config)
    }

    /// A robot from its config file (TOML; `urdf` relative to the file, or `urdf` given here).
    #[staticmethod]
    #[pyo3(signature = (path, urdf = None))]
    fn from_config(path: PathBuf, urdf: Option<PathBuf>) -> PyResult<Self> {
        Robot::from_files(&path, urdf.as_deref())
            .map(|inner| PyRobot { inner })
            .map_err(errors::config)
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Its rigid-body model (a copy).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            inner: self.inner.model.clone(),
        }
    }

    /// The standing configuration: the config's posture, soles on z = 0.
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.standing_configuration().as_slice())
    }

    /// The frame that pushes act on and the torso task holds upright.
    #[getter]
    fn torso_frame(&self) -> &str {
        &self.inner.config.torso_frame
    }

    /// The contacts' names, in the controller's order.
    #[getter]
    fn contact_names(&self) -> Vec<String> {
        self.inner
            .config
            .contacts
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// Each contact: name, frame, kind ("surface" or "point"), friction and its points in the
    /// contact frame (n × 3).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .config
            .contacts
            .iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("name", &c.name)?;
                d.set_item("frame", &c.frame)?;
                d.set_item(
                    "kind",
                    match c.kind {
                        robots::ContactKind::Surface => "surface",
                        robots::ContactKind::Point => "point",
                    },
                )?;
                d.set_item("friction", c.friction)?;
                d.set_item("points", convert::points(py, &c.points()))?;
                Ok(d)
            })
            .collect()
    }

    /// The URDF text.
    #[getter]
    fn urdf(&self) -> &str {
        &self.inner.urdf_text
    }

    /// The folder of the URDF file (where its meshes are looked for), if it came from a file.
    #[getter]
    fn urdf_dir(&self) -> Option<PathBuf> {
        self.inner.urdf_dir.clone()
    }

    /// Whether the robot has step limits (two feet), i.e. `strategy="step"` works.
    #[getter]
    fn can_step(&self) -> bool {
        self.inner.step_limits().is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot('{}', nv={}, contacts={:?})",
            self.inner.name,
            self.inner.model.nv,
            self.contact_names()
        )
    }
}

/// The command of a tick (`Controller.step`): torques, the predicted accelerations and contact
/// forces, how it was obtained and the solver's statistics.
#[pyclass(name = "Command", module = "wbc", frozen)]
pub struct PyCommand {
    inner: Command,
}

#[pymethods]
impl PyCommand {
    /// Joint torques (n_actuated), finite and within their limits.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.tau.as_slice())
    }

    /// The QP's predicted accelerations q̈ (nv).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.qdd.as_slice())
    }

    /// The predicted contact forces per point (world, n × 3), in contact then point order.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::points(py, &self.inner.forces)
    }

    /// How the command was obtained: "solved", "almost solved", "level N failed",
    /// "relaxed: …", or a fallback ("fallback: last command", "fallback: zero torque",
    /// "fallback: over budget").
    #[getter]
    fn status(&self) -> String {
        self.inner.status.name()
    }

    /// Whether the command comes from a QP solved this tick (not a fallback).
    #[getter]
    fn solved(&self) -> bool {
        self.inner.status.is_solved()
    }

    /// Solver statistics: path ("active_set", "clarabel", or "none" for a fallback), times (µs), rounds, iterations,
    /// residuals, objective.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.stats;
        let d = PyDict::new(py);
        let path = match s.path {
            wbc::SolvePath::ActiveSet => "active_set",
            wbc::SolvePath::Clarabel => "clarabel",
            wbc::SolvePath::None => "none",
        };
        d.set_item("path", path)?;
        d.set_item("assemble_us", s.assemble_us)?;
        d.set_item("solve_us", s.solve_us)?;
        d.set_item("level_us", s.level_us.to_vec())?;
        d.set_item("active_set_rounds", s.active_set_rounds)?;
        d.set_item("active_rows", s.active_rows)?;
        d.set_item("iterations", s.iterations)?;
        d.set_item("r_prim", s.r_prim)?;
        d.set_item("r_dual", s.r_dual)?;
        d.set_item("objective", s.objective)?;
        d.set_item("solver_status", s.solver_status)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Command(status='{}', path={:?}, solve_us={:.1})",
            self.inner.status.name(),
            self.inner.stats.path,
            self.inner.stats.solve_us
        )
    }
}

/// The whole-body controller: one QP over q̈, τ and the contact forces per tick.
///
/// `Controller(robot, dt=1e-3)` holds the robot config's balance tasks (CoM, torso orientation,
/// posture, angular momentum) and contacts, as `wbc balance` runs them; `Controller.empty(model)`
/// has none, for a stack of one's own.
#[pyclass(name = "Controller", module = "wbc", unsendable)]
pub struct PyController {
    /// The Rust controller.
    pub inner: Controller,
    /// The configuration that default task references are taken at (the standing one).
    home: DVector<f64>,
    scratch: (Vec<f64>, Vec<f64>),
}

impl PyController {
    fn placement(&self, frame: usize) -> PyResult<::dynamics::Se3> {
        let m = self.inner.model();
        let mut d = ::dynamics::Data::new(m);
        ::dynamics::update_placements(m, &mut d, self.home.as_slice()).map_err(errors::model)?;
        Ok(::dynamics::kinematics::frame_placement_of(m, &d, frame))
    }
}

fn reference_of(
    pos: &Vector<'_>,
    vel: Option<&Vector<'_>>,
    acc: Option<&Vector<'_>>,
) -> PyResult<VectorReference> {
    let position = DVector::from_vec(convert::to_vec(pos));
    let n = position.len();
    let part = |v: Option<&Vector<'_>>, what: &str| -> PyResult<DVector<f64>> {
        match v {
            None => Ok(DVector::zeros(n)),
            Some(v) => {
                let v = DVector::from_vec(convert::to_vec(v));
                if v.len() != n {
                    return Err(ControlError::new_err(format!(
                        "{what}: expected {n} values (as many as the position), got {}",
                        v.len()
                    )));
                }
                Ok(v)
            }
        }
    };
    Ok(VectorReference {
        velocity: part(vel, "vel")?,
        acceleration: part(acc, "acc")?,
        position,
    })
}

#[pymethods]
impl PyController {
    /// The robot's balance controller (its config's tasks and contacts, standing at `robot.q0`),
    /// control period `dt` (s).
    #[new]
    #[pyo3(signature = (robot, dt = 1e-3))]
    fn new(robot: &PyRobot, dt: f64) -> PyResult<Self> {
        let q0 = robot.inner.standing_configuration();
        let inner = wbc::lab::scenario::balance_controller(&robot.inner, q0.as_slice(), dt)
            .map_err(errors::control)?;
        Ok(PyController {
            inner,
            home: q0,
            scratch: (Vec::new(), Vec::new()),
        })
    }

    /// A controller of `model` without tasks or contacts (default settings, period `dt`).
    #[staticmethod]
    #[pyo3(signature = (model, dt = 1e-3))]
    fn empty(model: &PyModel, dt: f64) -> Self {
        let settings = wbc::Settings {
            dt,
            ..wbc::Settings::default()
        };
        PyController {
            home: ::dynamics::neutral(&model.inner),
            inner: Controller::new(model.inner.clone(), settings),
            scratch: (Vec::new(), Vec::new()),
        }
    }

    /// One tick: the QP at the sensed state (q, v), solved; returns the command. Never raises
    /// for a failed solve (the command is then a flagged fallback, `cmd.solved` False); raises
    /// `ControlError` for a state of the wrong size or not finite.
    fn step(&mut self, q: Vector<'_>, v: Vector<'_>) -> PyResult<PyCommand> {
        let (sq, sv) = &mut self.scratch;
        let (q, v) = (convert::slice(&q, sq), convert::slice(&v, sv));
        let cmd = self.inner.step(q, v).map_err(errors::control)?;
        Ok(PyCommand { inner: cmd.clone() })
    }

    /// Sets a task's reference: position (the task's dimension; a frame task takes 3 values,
    /// or 6 with the rotation as a rotation vector θ), and optionally its velocity and
    /// acceleration feed-forward (zero when omitted).
    #[pyo3(signature = (task, pos, vel = None, acc = None))]
    fn set_reference(
        &mut self,
        task: &str,
        pos: Vector<'_>,
        vel: Option<Vector<'_>>,
        acc: Option<Vector<'_>>,
    ) -> PyResult<()> {
        let r = reference_of(&pos, vel.as_ref(), acc.as_ref())?;
        self.inner.set_reference(task, &r).map_err(errors::control)
    }

    /// Adds a CoM task `c̈* = c̈_ref + kd (ċ_ref − ċ) + kp (c_ref − c)` named "com" (reference:
    /// `target`, default the standing CoM), with its weight and priority level (0 is the
    /// highest; tasks of one level are weighted, levels are strict).
    #[pyo3(signature = (kp, weight = 1.0, level = 0, kd = None, target = None))]
    fn add_com_task(
        &mut self,
        kp: f64,
        weight: f64,
        level: usize,
        kd: Option<f64>,
        target: Option<Vector<'_>>,
    ) -> PyResult<()> {
        let m = self.inner.model();
        let c = match target {
            Some(t) => convert::vector3(&t, "target")?,
            None => {
                let mut d = ::dynamics::Data::new(m);
                ::dynamics::update_placements(m, &mut d, self.home.as_slice())
                    .map_err(errors::model)?;
                ::dynamics::com::center_of_mass_position(m, &mut d);
                d.com
            }
        };
        let mut task = ComTask::new(m.nv, c, kp);
        if let Some(kd) = kd {
            task.kd = kd;
        }
        self.inner
            .add_task_at_level(Box::new(task), weight, level)
            .map_err(errors::control)
    }

    /// Adds an SE(3) task on `frame` named `name`; `mask` selects rows of [x y z rx ry rz] (all
    /// by default); the reference is `position`/`rotation` (default the frame at the standing
    /// configuration).
    #[pyo3(signature = (name, frame, kp, weight = 1.0, level = 0, mask = None, position = None, rotation = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_frame_task(
        &mut self,
        name: &str,
        frame: FrameRef,
        kp: f64,
        weight: f64,
        level: usize,
        mask: Option<[bool; 6]>,
        position: Option<Vector<'_>>,
        rotation: Option<Matrix<'_>>,
    ) -> PyResult<()> {
        let id = frame.id(self.inner.model())?;
        let home = self.placement(id)?;
        let p = match position {
            Some(p) => convert::vector3(&p, "position")?,
            None => home.translation,
        };
        let r = match rotation {
            Some(r) => {
                let r = convert::matrix(&r);
                if r.shape() != (3, 3) {
                    return Err(ControlError::new_err("rotation: expected a 3 × 3 matrix"));
                }
                Matrix3::from_fn(|i, j| r[(i, j)])
            }
            None => home.rotation,
        };
        let task = FrameTask::new(
            name,
            self.inner.model(),
            id,
            mask.unwrap_or([true; 6]),
            p,
            r,
            kp,
        );
        self.inner
            .add_task_at_level(Box::new(task), weight, level)
            .map_err(errors::control)
    }

    /// Adds a joint posture task named "posture" toward `q_ref` (default the standing
    /// configuration).
    #[pyo3(signature = (kp, weight = 1.0, level = 0, q_ref = None))]
    fn add_posture_task(
        &mut self,
        kp: f64,
        weight: f64,
        level: usize,
        q_ref: Option<Vector<'_>>,
    ) -> PyResult<()> {
        let m = self.inner.model();
        let q = q_ref.map_or_else(|| self.home.as_slice().to_vec(), |q| convert::to_vec(&q));
        if q.len() != m.nq {
            return Err(ControlError::new_err(format!(
                "q_ref: expected {} values, got {}",
                m.nq,
                q.len()
            )));
        }
        let task = PostureTask::new(m, &q, kp);
        self.inner
            .add_task_at_level(Box::new(task), weight, level)
            .map_err(errors::control)
    }

    /// Removes a task by name.
    fn remove_task(&mut self, name: &str) -> PyResult<()> {
        self.inner.remove_task(name).map_err(errors::control)
    }

    /// Changes a task's weight.
    fn set_task_weight(&mut self, name: &str, weight: f64) -> PyResult<()> {
        let entry = self
            .inner
            .task_mut(name)
            .ok_or_else(|| ControlError::new_err(format!("no task named '{name}'")))?;
        entry.weight = weight;
        Ok(())
    }

    /// The tasks: (name, weight, level) each.
    #[getter]
    fn tasks(&self) -> Vec<(String, f64, usize)> {
        self.inner
            .tasks()
            .iter()
            .map(|t| (t.task.name().to_string(), t.weight, t.level))
            .collect()
    }

    /// Adds a contact on `frame`: a surface with corner `points` (n × 3 in the frame) or a
    /// point contact (no points), friction μ, normal-force bounds (N); its force bound ramps
    /// up over `ramp_time` seconds.
    #[pyo3(signature = (name, frame, points = None, friction = 0.8, min_force = 0.0, max_force = 1e4, ramp_time = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn add_contact(
        &mut self,
        name: &str,
        frame: FrameRef,
        points: Option<Matrix<'_>>,
        friction: f64,
        min_force: f64,
        max_force: f64,
        ramp_time: f64,
    ) -> PyResult<()> {
        let m = self.inner.model();
        let id = frame.id(m)?;
        let shape = match points {
            Some(p) => ContactShape::Surface(convert::to_points(&p, "points")?),
            None => ContactShape::Point,
        };
        let c = Contact::new(m, name, id, shape, friction, min_force, max_force);
        self.inner
            .add_contact(c, ramp_time)
            .map_err(errors::control)
    }

    /// Breaks a contact by name, its force bound ramping down over `ramp_time` seconds.
    #[pyo3(signature = (name, ramp_time = 0.0))]
    fn remove_contact(&mut self, name: &str, ramp_time: f64) -> PyResult<()> {
        self.inner
            .remove_contact(name, ramp_time)
            .map_err(errors::control)
    }

    /// The contacts' names.
    #[getter]
    fn contact_names(&self) -> Vec<String> {
        self.inner
            .contacts()
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// Sets the known external generalised force τ_ext (nv), e.g. a disturbance estimate.
    fn set_external_force(&mut self, tau_ext: Vector<'_>) -> PyResult<()> {
        self.inner
            .set_external_force(&convert::to_vec(&tau_ext))
            .map_err(errors::control)
    }

    /// Sets the torque limits (n_actuated, N·m).
    fn set_torque_limits(&mut self, limits: Vector<'_>) -> PyResult<()> {
        self.inner
            .set_torque_limits(&convert::to_vec(&limits))
            .map_err(errors::control)
    }

    /// Whether the exact active-set solve is tried first (else clarabel every tick).
    #[getter]
    fn get_active_set(&self) -> bool {
        self.inner.settings.active_set
    }

    #[setter]
    fn set_active_set(&mut self, on: bool) {
        self.inner.settings.active_set = on;
    }

    /// Controller time (s): ticks × dt.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The number of priority levels.
    #[getter]
    fn n_levels(&self) -> usize {
        self.inner.n_levels()
    }

    /// The last command.
    #[getter]
    fn command(&self) -> PyCommand {
        PyCommand {
            inner: self.inner.command().clone(),
        }
    }

    /// The CoM of the last tick's state (world).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.data().com.as_slice())
    }

    /// The model (a copy).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            inner: self.inner.model().clone(),
        }
    }
}

/// The controller's disturbance observer fed by one's own force sensing: a generalised-momentum
/// observer (De Luca) of gain `gain` (1/s) whose known forces are the last command's torques and
/// the sensed contact forces, its estimate explained as one wrench on `torso_frame` and set as
/// the controller's external force — what `wbc balance` runs with the built-in plant.
#[pyclass(name = "DisturbanceObserver", module = "wbc")]
pub struct PyObserver {
    inner: wbc::lab::trial::PlantObserver,
    forces: Vec<Vector3<f64>>,
}

#[pymethods]
impl PyObserver {
    /// An observer for `controller`, explaining what it sees on `torso_frame`.
    #[new]
    #[pyo3(signature = (controller, torso_frame, gain = wbc::estimation::DEFAULT_OBSERVER_GAIN))]
    fn new(controller: &PyController, torso_frame: &str, gain: f64) -> PyResult<Self> {
        let inner = wbc::lab::trial::PlantObserver::new(&controller.inner, gain, torso_frame)
            .map_err(errors::lab)?;
        Ok(PyObserver {
            inner,
            forces: Vec::new(),
        })
    }

    /// One period, before `controller.step`: the sensed velocity v, the world contact forces at
    /// the controller's contact points (n × 3, contact then point order) and the period dt (s).
    fn update(
        &mut self,
        controller: &mut PyController,
        v: Vector<'_>,
        forces: Matrix<'_>,
        dt: f64,
    ) -> PyResult<()> {
        let a = forces.as_array();
        if a.ncols() != 3 {
            return Err(ControlError::new_err("forces: expected an n × 3 array"));
        }
        self.forces.clear();
        self.forces
            .extend((0..a.nrows()).map(|i| Vector3::new(a[(i, 0)], a[(i, 1)], a[(i, 2)])));
        let v = convert::to_vec(&v);
        self.inner
            .update_with_forces(&mut controller.inner, &v, &self.forces, dt)
            .map_err(errors::lab)
    }
}

/// Adds the robot, command, controller and observer classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyCommand>()?;
    m.add_class::<PyController>()?;
    m.add_class::<PyObserver>()?;
    Ok(())
}
