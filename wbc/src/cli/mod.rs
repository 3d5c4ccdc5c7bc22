//! The `wbc` command-line tool and the experiment runner (feature `cli`).

pub mod balance;
pub mod bench;
pub mod capture_point;
pub mod conformance;
pub mod ellipsoids;
pub mod faults;
pub mod info;
pub mod record;
pub mod rrd;
pub mod setup;
pub mod soak;
pub mod states;
pub mod sweep;

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs a Ctrl-C / SIGTERM handler that asks running trials to stop (so recordings are
/// flushed and closed).
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
}

/// Whether an interrupt was requested.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
