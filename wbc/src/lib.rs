//! wbc: a whole-body force controller for legged robots.
#![warn(missing_docs)]

pub mod controller;
pub mod qp;

pub use controller::{Command, ControlError, Controller, Settings, Stats, Status, TaskEntry};

#[cfg(feature = "cli")]
pub mod cli;
