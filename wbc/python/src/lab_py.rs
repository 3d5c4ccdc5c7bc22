//! `wbc.lab`: the experiments of the `wbc` CLI as functions returning plain dicts (the JSON of
//! `wbc balance --json` and of `wbc push-sweep`), so that a study is a Python loop or a
//! Ray/Dask map over trials; and `wbc.Recorder`, the Rust recorder for a loop of one's own
//! (the same entity layout as `wbc balance`'s recordings).

use crate::control_py::{PyController, PyRobot};
use crate::convert::{self, Vector};
use crate::errors::{self, LabError};
use crate::plant_py::plant_options;
use nalgebra::Vector2;
use numpy::PyArray2;
use pyo3::prelude::*;
use wbc::lab::trial::{run_trial, Strategy, TickObserver, TrialTick};
use wbc::record::{MeshSearch, Recorder, TickFrame};

fn strategy_of(name: Option<&str>, robot: &robots::Robot) -> PyResult<Strategy> {
    match name {
        None => Ok(Strategy::default_for(robot)),
        Some("ankle") => Ok(Strategy::Ankle),
        Some("step") => Ok(Strategy::Step),
        Some(other) => Err(LabError::new_err(format!(
            "strategy: '{other}' is not one of ankle, step"
        ))),
    }
}

/// Collects the applied torques of every tick (and forwards to a recorder).
struct Torques<'a> {
    rows: Vec<Vec<f64>>,
    recorder: Option<&'a mut Recorder>,
}

impl TickObserver for Torques<'_> {
    fn observe(&mut self, tick: &TrialTick) {
        self.rows
            .push(tick.controller.command().tau.as_slice().to_vec());
        if let Some(r) = self.recorder.as_deref_mut() {
            r.observe(tick);
        }
    }

    fn destination(&self) -> Option<String> {
        self.recorder.as_ref().and_then(|r| r.destination())
    }
}

/// One push-recovery trial on the built-in plant, as `wbc balance` runs it (`push_force` in N,
/// world; None is `wbc balance`'s default, 120 N sideways): returns the summary
/// of `wbc balance --json` as a dict (recovered, recovery figures, bounds, steps, tick times,
/// prediction error…). `recording` writes a Rerun recording there; `observer` runs the
/// disturbance observer (as `wbc balance` does); `return_torques` adds `tau`, the commanded
/// torques of every tick (ticks × n_actuated).
#[pyfunction]
#[pyo3(signature = (robot, push_force = None, push_start = 1.0, push_duration = 0.1, duration = 4.5, friction = None, seed = 0, strategy = None, observer = true, recording = None, return_torques = false))]
#[allow(clippy::too_many_arguments)]
fn balance<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    push_force: Option<Vector<'py>>,
    push_start: f64,
    push_duration: f64,
    duration: f64,
    friction: Option<f64>,
    seed: u64,
    strategy: Option<&str>,
    observer: bool,
    recording: Option<String>,
    return_torques: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let r = &robot.inner;
    let default_push = push_force.is_none();
    let mut opts = plant_options(push_force, push_start, push_duration, friction, seed)?;
    if default_push {
        opts.push_force = wbc::lab::trial::TrialOptions::default().push_force;
    }
    opts.duration = duration;
    opts.strategy = strategy_of(strategy, r)?;
    if !observer {
        opts.observer_gain = None;
    }
    let mut recorder = match &recording {
        Some(path) => {
            let meshes = MeshSearch::new(r.urdf_dir.clone(), Vec::new());
            Some(
                Recorder::create_with_meshes(path, &r.model, &r.urdf_text, &meshes)
                    .map_err(errors::record)?,
            )
        }
        None => None,
    };
    let summary = if return_torques {
        let mut t = Torques {
            rows: Vec::new(),
            recorder: recorder.as_mut(),
        };
        let s = py
            .detach(|| run_trial(r, &opts, Some(&mut t)))
            .map_err(errors::lab)?;
        let rows = t.rows;
        let n = rows.first().map_or(0, Vec::len);
        let tau = convert::array2(py, rows.len(), n, |i, j| rows[i][j]);
        (s, Some(tau))
    } else {
        let s = py
            .detach(|| {
                let obs = recorder.as_mut().map(|x| x as &mut dyn TickObserver);
                run_trial(r, &opts, obs)
            })
            .map_err(errors::lab)?;
        (s, None)
    };
    if let Some(rec) = &recorder {
        rec.flush().map_err(errors::record)?;
    }
    let out = convert::plain(py, &summary.0)?;
    if let Some(tau) = summary.1 {
        out.set_item("tau", tau)?;
    }
    Ok(out)
}

/// The push-recovery sweep of `wbc push-sweep`: per direction, the largest impulse recovered
/// (a bisection of `steps` trials starting at 1.5 × the finite-push 0-step bound), beside the
/// bounds. `verify` more pushes below each edge, spaced by the bisection's final resolution, give
/// each direction's floor (`floor_ns`, `below_failures`: `wbc push-sweep --verify`; absent when
/// 0). Returns the dict of `sweep.json`. Trials run in parallel on all cores.
#[pyfunction]
#[pyo3(signature = (robot, directions = 8, steps = 8, push_duration = 0.1, trial_duration = 3.6, friction = None, strategy = None, observer = true, verify = 0))]
#[allow(clippy::too_many_arguments)]
fn push_sweep<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    directions: usize,
    steps: usize,
    push_duration: f64,
    trial_duration: f64,
    friction: Option<f64>,
    strategy: Option<&str>,
    observer: bool,
    verify: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let r = &robot.inner;
    if directions == 0 || steps == 0 {
        return Err(LabError::new_err("directions and steps must be at least 1"));
    }
    let opts = wbc::lab::sweep::SweepOptions {
        directions,
        steps,
        verify,
        push_duration,
        trial_duration,
        friction,
        strategy: strategy_of(strategy, r)?,
        observer_gain: if observer {
            wbc::lab::sweep::SweepOptions::default().observer_gain
        } else {
            None
        },
        ..wbc::lab::sweep::SweepOptions::default()
    };
    let result = py
        .detach(|| wbc::lab::sweep::run_sweep(r, &opts, &()))
        .map_err(errors::lab)?;
    convert::plain(py, &result)
}

/// The push bounds at the standing start for a horizontal push `direction` (2 or 3 values; its
/// length does not matter) of `duration` seconds, N·s: impulsive, finite_push (the yardstick of
/// that push), torque_limited, one_step, one_step_planar and n_step (None without step limits).
#[pyfunction]
#[pyo3(signature = (robot, direction, duration = 0.1))]
fn bounds<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    direction: Vector<'py>,
    duration: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let d = direction.as_array();
    if d.len() < 2 {
        return Err(LabError::new_err("direction: expected 2 or 3 values"));
    }
    let dir = Vector2::new(d[0], d[1]);
    if !dir.iter().all(|x| x.is_finite()) || dir.norm() == 0.0 {
        return Err(LabError::new_err(
            "direction: a finite, non-zero horizontal vector",
        ));
    }
    let b = wbc::lab::bounds::standing_bounds(&robot.inner, &dir.normalize(), duration);
    convert::plain(py, &b)
}

/// A Rerun recording of one's own control loop, written by the Rust recorder (the entity layout
/// of `wbc balance`'s recordings: the robot's links, CoM, contact forces, plots of torques,
/// solver and task errors). `Recorder(path, robot)`, then `log(controller, tick, time)` after
/// each `controller.step`, `flush()` at the end.
#[pyclass(name = "Recorder", module = "wbc", unsendable)]
pub struct PyRecorder {
    inner: Recorder,
}

#[pymethods]
impl PyRecorder {
    /// A recording written to `path` (an .rrd file) for `robot`.
    #[new]
    fn new(path: &str, robot: &PyRobot) -> PyResult<Self> {
        let r = &robot.inner;
        let meshes = MeshSearch::new(r.urdf_dir.clone(), Vec::new());
        let inner = Recorder::create_with_meshes(path, &r.model, &r.urdf_text, &meshes)
            .map_err(errors::record)?;
        Ok(PyRecorder { inner })
    }

    /// Logs the controller's last tick at `tick` and `time` (s).
    fn log(&mut self, controller: &PyController, tick: usize, time: f64) {
        self.inner
            .log_tick(&TickFrame::of_controller(tick, time, &controller.inner));
    }

    /// Writes what is buffered to the file.
    fn flush(&self) -> PyResult<()> {
        self.inner.flush().map_err(errors::record)
    }

    /// The file.
    #[getter]
    fn path(&self) -> String {
        self.inner.path().to_string()
    }
}

/// The convex hull of points (n × 2 or n × 3; x and y used), counter-clockwise: the support
/// polygon of contact points on the ground.
#[pyfunction]
fn convex_hull<'py>(
    py: Python<'py>,
    points: convert::Matrix<'py>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = points.as_array();
    if a.ncols() < 2 {
        return Err(LabError::new_err("points: expected n × 2 or n × 3"));
    }
    let p: Vec<Vector2<f64>> = (0..a.nrows())
        .map(|i| Vector2::new(a[(i, 0)], a[(i, 1)]))
        .collect();
    let h = wbc::lab::bounds::convex_hull(&p);
    Ok(convert::array2(py, h.len(), 2, |i, j| h[i][j]))
}

/// Writes a sweep's outputs as `wbc push-sweep` does: `OUT_DIR/sweep.json`, `sweep.csv` and
/// `recovery_map.png`, the map with the bounds, `result`'s recovered curve and `compare`'s (a
/// sweep of another strategy or plant, the same dict shape as `push_sweep`'s).
#[pyfunction]
#[pyo3(signature = (result, out_dir, compare = None))]
fn write_sweep(
    result: &Bound<'_, PyAny>,
    out_dir: std::path::PathBuf,
    compare: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let parse = |x: &Bound<'_, PyAny>| -> PyResult<wbc::lab::sweep::SweepResult> {
        pythonize::depythonize(x).map_err(|e| LabError::new_err(format!("not a sweep result: {e}")))
    };
    let result = parse(result)?;
    let compare = compare.map(parse).transpose()?;
    wbc::lab::sweep::write_outputs(&result, compare.as_ref(), &out_dir).map_err(errors::lab)
}

/// Adds the lab functions and the recorder.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(balance, m)?)?;
    m.add_function(wrap_pyfunction!(push_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(bounds, m)?)?;
    m.add_function(wrap_pyfunction!(convex_hull, m)?)?;
    m.add_function(wrap_pyfunction!(write_sweep, m)?)?;
    m.add_class::<PyRecorder>()?;
    Ok(())
}
