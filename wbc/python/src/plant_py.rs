//! `wbc.Simulator` (the built-in plant: rigid bodies on Hunt–Crossley contacts, the plant of
//! `wbc balance`) and `wbc.RecoveryJudge` (the recovery criteria of `wbc balance` applied to any
//! plant's states, e.g. MuJoCo's).

use crate::control_py::PyRobot;
use crate::convert::{self, Vector};
use crate::errors;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use robots::Robot;
use sim::Simulator;
use wbc::lab::recovery::{RecoveryCriteria, RecoveryWatch};
use wbc::lab::trial::{trial_plant, TrialOptions};

/// The options of a trial's plant from the Python keywords.
pub fn plant_options(
    push_force: Option<Vector<'_>>,
    push_start: f64,
    push_duration: f64,
    friction: Option<f64>,
    seed: u64,
) -> PyResult<TrialOptions> {
    Ok(TrialOptions {
        push_force: match push_force {
            Some(f) => convert::vector3(&f, "push_force")?,
            None => nalgebra::Vector3::zeros(),
        },
        push_start,
        push_duration,
        friction,
        seed,
        ..TrialOptions::default()
    })
}

/// The built-in plant of a robot standing at `robot.q0` (control period 1 ms), with an optional
/// push through the standing CoM on the torso from `push_start` for `push_duration` seconds —
/// the plant of `wbc.lab.balance` with the same arguments.
#[pyclass(name = "Simulator", module = "wbc")]
pub struct PySimulator {
    /// The Rust simulator.
    pub inner: Simulator,
}

#[pymethods]
impl PySimulator {
    /// The plant of `robot` (friction μ overrides the config's; `seed` draws its sensor noise).
    #[new]
    #[pyo3(signature = (robot, push_force = None, push_start = 1.0, push_duration = 0.1, friction = None, seed = 0))]
    fn new(
        robot: &PyRobot,
        push_force: Option<Vector<'_>>,
        push_start: f64,
        push_duration: f64,
        friction: Option<f64>,
        seed: u64,
    ) -> PyResult<Self> {
        let opts = plant_options(push_force, push_start, push_duration, friction, seed)?;
        let q0 = robot.inner.standing_configuration();
        let inner = trial_plant(&robot.inner, q0.as_slice(), &opts, 1e-3).map_err(errors::lab)?;
        Ok(PySimulator { inner })
    }

    /// The sensed state (q, v), what a controller sees (with the config's sensor noise).
    fn sense<'py>(
        &mut self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (q, v) = self.inner.sense();
        (
            convert::array1(py, q.as_slice()),
            convert::array1(py, v.as_slice()),
        )
    }

    /// Applies the torques `tau` (n_actuated) for one control period.
    fn step(&mut self, tau: Vector<'_>) -> PyResult<()> {
        let mut scratch = Vec::new();
        self.inner
            .step(convert::slice(&tau, &mut scratch))
            .map(|_| ())
            .map_err(errors::sim)
    }

    /// The true configuration.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.q().as_slice())
    }

    /// The true velocity.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array1(py, self.inner.v().as_slice())
    }

    /// Plant time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The contact points' names (`{contact}_{k}`).
    #[getter]
    fn contact_point_names(&self) -> Vec<String> {
        self.inner
            .contact_points()
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }

    /// The contact points' forces (world, n × 3) at the end of the last period.
    fn contact_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f: Vec<_> = self
            .inner
            .contact_states()
            .iter()
            .map(|s| s.force)
            .collect();
        convert::points(py, &f)
    }

    /// Why the robot fell ("base too low …", "… touched the ground", "non-finite state"), or
    /// None while it stands.
    fn fallen(&mut self) -> Option<String> {
        self.inner.fallen().map(|r| r.to_string())
    }
}

/// The recovery judgement of `wbc balance` (`recovery` in its JSON) over the states of any
/// plant: after the push, the final CoM speed below 5 cm/s, the capture point inside the support
/// polygon, no stance point sliding more than 1 cm while on the ground, no joint more than 1 mrad
/// past its limits, and no fall (a base below half its standing height, a body other than the
/// feet on the ground, a non-finite state).
///
/// Feed it the true state in wbc's convention every tick (`observe`), call `mark_push_start` when
/// the push starts and `result()` at the end.
#[pyclass(name = "RecoveryJudge", module = "wbc")]
pub struct PyJudge {
    shadow: Simulator,
    watch: RecoveryWatch,
    fell: Option<String>,
}

fn shadow_plant(robot: &Robot) -> PyResult<Simulator> {
    let opts = TrialOptions {
        push_force: nalgebra::Vector3::zeros(),
        ..TrialOptions::default()
    };
    let q0 = robot.standing_configuration();
    let mut s = trial_plant(robot, q0.as_slice(), &opts, 1e-3).map_err(errors::lab)?;
    // Judged on the standing geometry: contact points on z = 0 count as support.
    s.set_state(q0.as_slice(), &vec![0.0; robot.model.nv])
        .map_err(errors::sim)?;
    Ok(s)
}

#[pymethods]
impl PyJudge {
    /// A judge for `robot` with `wbc balance`'s default criteria.
    #[new]
    fn new(robot: &PyRobot) -> PyResult<Self> {
        let mut shadow = shadow_plant(&robot.inner)?;
        let _ = shadow.fallen();
        let watch = RecoveryWatch::new(&shadow, RecoveryCriteria::default());
        Ok(PyJudge {
            shadow,
            watch,
            fell: None,
        })
    }

    /// The plant's true state now (wbc's convention: q = [x y z qx qy qz qw, joints], the base
    /// twist in the base frame). Returns the fall reason once the robot has fallen, else None.
    fn observe(&mut self, q: Vector<'_>, v: Vector<'_>) -> PyResult<Option<String>> {
        let (q, v) = (convert::to_vec(&q), convert::to_vec(&v));
        if q.iter().chain(&v).any(|x| !x.is_finite()) {
            self.fell
                .get_or_insert_with(|| "non-finite state".to_string());
            return Ok(self.fell.clone());
        }
        self.shadow.set_state(&q, &v).map_err(errors::sim)?;
        // `fallen` also updates the shadow's placements, which the watch reads.
        if let Some(r) = self.shadow.fallen() {
            self.fell.get_or_insert_with(|| r.to_string());
        }
        self.watch.observe(&self.shadow);
        Ok(self.fell.clone())
    }

    /// Anchors the stance points where they are now (call at the push start).
    fn mark_push_start(&mut self) {
        self.watch.mark_push_start(&self.shadow);
    }

    /// The fall reason, or None.
    #[getter]
    fn fell(&self) -> Option<String> {
        self.fell.clone()
    }

    /// The judgement on the last state observed: a dict with `recovered` (bool), `fell` (reason
    /// or None) and `recovery` (the figures of `wbc balance --json`: com_speed_mps,
    /// capture_point_margin_m, max_slip_m, joint_limit_excess_rad, failed).
    fn result<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let r = self.watch.judge(&self.shadow, self.fell.is_some());
        let d = pyo3::types::PyDict::new(py);
        d.set_item("recovered", r.failed.is_empty())?;
        d.set_item("fell", self.fell.clone())?;
        d.set_item("recovery", convert::plain(py, &r)?)?;
        Ok(d)
    }
}

/// Adds the simulator and the judge.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()?;
    m.add_class::<PyJudge>()?;
    Ok(())
}
