//! Errors of the simulator.

use thiserror::Error;

/// Errors of the simulator.
#[derive(Debug, Error)]
pub enum SimError {
    /// A dynamics call failed (bad state or input).
    #[error("dynamics: {0}")]
    Dynamics(#[from] dynamics::Error),
    /// A vector of the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A contact point or push names a frame the model does not have.
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
}
