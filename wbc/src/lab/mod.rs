//! Experiments as a library (feature `lab`): a robot and a plant set up from a robot config
//! ([`scenario`]), the closed-loop push-recovery trial with its metrics ([`trial`],
//! [`metrics`]), the capture-point bounds it is judged against ([`bounds`]), direction sweeps
//! ([`sweep`]), studies over grids of sweeps in shards ([`study`]), fault campaigns ([`faults`]),
//! the soak ([`soak`]), the state sets that time the
//! tick ([`states`]) and the dynamics timings ([`bench`]). The CLI, the tests, the benches and
//! any script call the same functions.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use wbc::lab::trial::{run_trial, TrialOptions};
//! let robot = robots::Robot::builtin("biped")?;
//! let summary = run_trial(&robot, &TrialOptions::default(), None)?;
//! println!("survived: {}, {:.2} of the bound", summary.survived, summary.impulse_to_bound);
//! # Ok(())
//! # }
//! ```

pub mod actuated_reach;
pub mod bench;
pub mod bounds;
pub mod capturability;
pub mod faults;
pub mod metrics;
pub mod plant;
pub mod plot;
pub mod recovery;
pub mod scenario;
pub mod soak;
pub mod states;
pub mod stepping;
pub mod study;
pub mod sweep;
pub mod tick_bench;
pub mod trial;

use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// Why an experiment could not run (a trial that falls is a result, not an error).
#[derive(Debug, Error)]
pub enum LabError {
    /// The controller rejected its set-up or a state.
    #[error(transparent)]
    Control(#[from] crate::ControlError),
    /// The plant could not be built or stepped.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The robot's model or a frame name.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// The robot config.
    #[error(transparent)]
    Config(#[from] robots::ConfigError),
    /// The disturbance observer's gain or input.
    #[error(transparent)]
    Observer(#[from] crate::estimation::ObserverError),
    /// An option that does not fit the robot (names the option and the value).
    #[error("{option}: {reason}")]
    Option {
        /// The option (e.g. `--push-link`).
        option: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A stop request (Ctrl-C) ended a trial of a sweep or campaign before its end: its result
    /// would not mean what it says.
    #[error("interrupted")]
    Interrupted,
    /// A trial that had to stand fell (state sets for timing).
    #[error("the trial fell: {0}")]
    Fell(String),
    /// An output file could not be written.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        reason: String,
    },
    /// A plant-mismatch key (`[plant]` or `--plant`) whose value is not allowed.
    #[error("plant `{key}`: {reason}")]
    Plant {
        /// The key, e.g. `joint_friction.coulomb`.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// The recovery map could not be drawn.
    #[error("recovery map: {0}")]
    Plot(String),
}

impl LabError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        LabError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}

static STOP: AtomicBool = AtomicBool::new(false);

/// Asks running trials, sweeps and soaks to stop at their next tick (a Ctrl-C handler calls it;
/// recordings are then flushed and closed).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}
