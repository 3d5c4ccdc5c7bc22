//! The `wbc` command-line tool and the experiment runner (feature `cli`).

pub mod conformance;
pub mod info;
