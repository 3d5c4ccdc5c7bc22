//! wbc: a whole-body force controller for legged robots.
#![warn(missing_docs)]

#[cfg(feature = "cli")]
pub mod cli;
