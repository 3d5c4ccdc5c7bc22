//! `wbc.Stepper`: reactive stepping for a loop of one's own (the step strategy of
//! `wbc balance --strategy step`), driven by the feet's sensed normal forces.

use crate::control_py::{PyController, PyRobot};
use crate::convert;
use crate::errors::{self, LabError};
use pyo3::prelude::*;
use wbc::lab::stepping::{Phase, Stepper};

/// The stepper: watches the capture point before each tick and, when the 0-step test fails,
/// unloads a foot, swings it to a landing that captures, and loads it again (the phase machine
/// of `wbc::lab::stepping`). It drives the controller through its public API only: contacts
/// broken and made with their ramps, the "swing_foot" SE(3) task, the CoM reference.
#[pyclass(name = "Stepper", module = "wbc", unsendable)]
pub struct PyStepper {
    inner: Stepper,
}

#[pymethods]
impl PyStepper {
    /// A stepper for `controller` with `robot`'s step limits (its `[stepping]` table, or the
    /// limits derived from its legs); `LabError` when the robot has no two feet to step with.
    #[new]
    fn new(controller: &mut PyController, robot: &PyRobot) -> PyResult<Self> {
        let limits = robot.inner.step_limits().ok_or_else(|| {
            LabError::new_err(format!(
                "robot '{}' has no step limits (a floating base with two feet, or a [stepping] \
                 table naming its feet)",
                robot.inner.name
            ))
        })?;
        let inner = Stepper::new(&mut controller.inner, limits).map_err(errors::control)?;
        Ok(PyStepper { inner })
    }

    /// One tick, before `controller.step`: the two feet's sensed normal forces (N, in the order
    /// of `feet`) decide touchdown.
    fn update(&mut self, controller: &mut PyController, loads: [f64; 2]) -> PyResult<()> {
        self.inner
            .update(&mut controller.inner, loads)
            .map_err(errors::control)
    }

    /// The two feet's contact names.
    #[getter]
    fn feet(&self) -> [String; 2] {
        [0, 1].map(|k| self.inner.foot_name(k).to_string())
    }

    /// The phase: "standing", "unloading", "swinging" or "loading".
    #[getter]
    fn phase(&self) -> &'static str {
        match self.inner.phase() {
            Phase::Standing => "standing",
            Phase::Unloading { .. } => "unloading",
            Phase::Swinging { .. } => "swinging",
            Phase::Loading { .. } => "loading",
        }
    }

    /// The steps taken: foot, liftoff_s, touchdown_s, planned_xy, stance_xy,
    /// stance_heading_rad, landed_xy, impact_speed_mps each (as in `wbc balance --json`).
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::plain(py, &self.inner.steps().to_vec())
    }
}

/// Adds the stepper.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStepper>()?;
    Ok(())
}
