//! The plant: forward dynamics of a floating- or fixed-base robot on a compliant ground.
//!
//! Semi-implicit (symplectic) Euler on the configuration manifold, with substeps inside each control
//! period: `v⁺ = v + h q̈(q, v, τ, f_ext)` by ABA, then `q⁺ = q ⊕ h v⁺`. Symplectic Euler keeps the
//! energy of a passive system bounded (no drift) at first-order cost, which is what long standing
//! trials need; the default substep is 0.2 ms (five per 1 ms control period).
//!
//! The simulator knows nothing of the controller: it takes joint torques and returns the state.
#![warn(missing_docs)]

pub mod contact;
pub mod simulator;

pub use contact::{ContactParams, ContactState, Ground};
pub use simulator::{
    Actuators, ContactPoint, FallReason, Integrator, Push, Sensors, SimConfig, SimError, Simulator,
    StepReport,
};
