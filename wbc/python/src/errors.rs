//! The Rust errors as Python exceptions: one class per crate's error type, all subclasses of
//! `wbc.WbcError` (itself a `ValueError`: every one of them is a bad input, a bad file or an
//! impossible request), carrying the Rust error's message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    wbc,
    WbcError,
    PyValueError,
    "Base class of every wbc error (a ValueError)."
);
create_exception!(
    wbc,
    ModelError,
    WbcError,
    "A URDF that does not build, a state of the wrong size or not finite, an unknown frame or joint."
);
create_exception!(
    wbc,
    ConfigError,
    WbcError,
    "A robot config that does not parse or does not fit its URDF (the message names the key)."
);
create_exception!(
    wbc,
    ControlError,
    WbcError,
    "A controller request that cannot be met (unknown task or contact, wrong reference size)."
);
create_exception!(
    wbc,
    SimError,
    WbcError,
    "A simulator request that cannot be met (a contact frame that does not exist, a bad state)."
);
create_exception!(
    wbc,
    LabError,
    WbcError,
    "A trial, sweep or recording that cannot run (names the option and the reason)."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("WbcError", py.get_type::<WbcError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("LabError", py.get_type::<LabError>())?;
    Ok(())
}

/// A dynamics error as [`ModelError`].
pub fn model(e: ::dynamics::Error) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// A robot-config error as [`ConfigError`].
pub fn config(e: robots::ConfigError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// A controller error as [`ControlError`].
pub fn control(e: wbc::ControlError) -> PyErr {
    ControlError::new_err(e.to_string())
}

/// A simulator error as [`SimError`].
pub fn sim(e: ::sim::SimError) -> PyErr {
    SimError::new_err(e.to_string())
}

/// A lab error as [`LabError`].
pub fn lab(e: wbc::lab::LabError) -> PyErr {
    LabError::new_err(e.to_string())
}

/// A recording error as [`LabError`].
pub fn record(e: wbc::record::RecordError) -> PyErr {
    LabError::new_err(e.to_string())
}
