//! Errors of the controller API: bad input and bad set-up, each naming the task, contact, level
//! or joint. A failed solve is not an error: it is a [`crate::Status`].

use thiserror::Error;

/// Errors of the controller and its formulation.
#[derive(Debug, Error)]
pub enum ControlError {
    /// Invalid state (wrong length, non-finite, zero quaternion) or unknown frame, from `dynamics`.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// No task or contact of that name.
    #[error("no task or contact named '{0}'")]
    UnknownName(String),
    /// A task or contact name used twice.
    #[error("name '{0}' is already used")]
    DuplicateName(String),
    /// A priority level beyond [`crate::formulation::MAX_LEVELS`].
    #[error("task '{task}': level {level}, but at most {max} levels", max = crate::formulation::MAX_LEVELS)]
    TooManyLevels {
        /// The task.
        task: String,
        /// Its level.
        level: usize,
    },
    /// A task weight that is not finite and positive.
    #[error("task '{task}': weight {weight} must be finite and > 0")]
    BadWeight {
        /// The task.
        task: String,
        /// The weight given.
        weight: f64,
    },
    /// More contacts than [`crate::formulation::MAX_CONTACTS`].
    #[error("contact '{0}': at most {max} contacts", max = crate::formulation::MAX_CONTACTS)]
    TooManyContacts(String),
    /// A contact on a frame fixed to the world (it cannot exert a force on the robot).
    #[error("contact '{contact}': frame '{frame}' is fixed to the world")]
    ContactOnWorld {
        /// The contact.
        contact: String,
        /// Its frame.
        frame: String,
    },
    /// A reference of the wrong dimension for a task.
    #[error("task '{task}' does not take a reference of dimension {dim}")]
    ReferenceDimension {
        /// The task.
        task: String,
        /// The reference's dimension.
        dim: usize,
    },
    /// The task has no row mask ([`tasks::Task::set_mask`]), or the mask's length is not its
    /// dimension, or an entry is outside [0, 1].
    #[error("task '{task}' does not take a row mask of {len} entries in [0, 1]")]
    TaskMask {
        /// Task name.
        task: String,
        /// Length of the mask given.
        len: usize,
    },
    /// A stepper setting outside its range (`crate::lab::stepping::StepperSettings`).
    #[error("stepper setting '{key}' = {value}: must be {range}")]
    StepperSetting {
        /// The setting.
        key: &'static str,
        /// Its value.
        value: f64,
        /// Its range, in words.
        range: &'static str,
    },
    /// A task whose rows do not have the model's nv columns (or whose `A` and `b` disagree).
    #[error(
        "task '{task}': rows of {rows} × {cols} with {b} targets, but the model has nv = {nv}"
    )]
    TaskDimension {
        /// The task.
        task: String,
        /// Rows of its `A`.
        rows: usize,
        /// Columns of its `A`.
        cols: usize,
        /// Entries of its `b`.
        b: usize,
        /// The model's velocity dimension.
        nv: usize,
    },
    /// Torque limits that do not fit the model.
    #[error(transparent)]
    Bounds(#[from] tasks::BoundsError),
}
