//! Python bindings of wbc: the `wbc._wbc` extension module behind the `wbc` Python package
//! (`wbc/python/python/wbc/`), built by maturin (`pip install ./wbc/python`).
//!
//! One Rust type per Python class, numpy arrays in (any array-like of floats; contiguous float64
//! arrays are read in place) and out (new arrays), the Rust errors' messages as Python exceptions
//! ([`errors`]). The rooms mirror the Rust crates': [`dynamics_py`] (Pinocchio's vocabulary:
//! `rnea`, `crba`, `aba`, …), [`control_py`] (robots and the controller), [`plant_py`] (the built-in
//! simulator and the recovery judge for any plant), [`stepper_py`] (reactive stepping), [`lab_py`]
//! (trials, sweeps, bounds, recordings).

#![warn(missing_docs)]

use pyo3::prelude::*;

pub mod control_py;
pub mod convert;
pub mod dynamics_py;
pub mod errors;
pub mod lab_py;
pub mod plant_py;
pub mod stepper_py;

/// wbc, a whole-body force controller for legged robots (the Rust extension module; import the
/// `wbc` package).
#[pymodule]
fn _wbc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    dynamics_py::register(m)?;
    control_py::register(m)?;
    plant_py::register(m)?;
    lab_py::register(m)?;
    stepper_py::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
