//! wbc: a whole-body force controller for legged robots.
#![warn(missing_docs)]

pub mod active_set;
pub mod controller;
pub mod qp;
pub mod stack;

pub use controller::{
    Command, ControlError, Controller, Settings, SolvePath, Stats, Status, TaskEntry,
};
pub use stack::StackedProblem;

#[cfg(feature = "cli")]
pub mod cli;
