//! The plant: forward dynamics of a floating- or fixed-base robot on a compliant ground.
//!
//! Integration: RKMK4 (classical fourth-order Runge–Kutta on the configuration manifold, stages
//! `q ⊕ c v` with the `dexp⁻¹` correction of the free-flyer's stage velocities), one substep per
//! 1 ms control period by default. Semi-implicit Euler (`v⁺ = v + h q̈`, `q⁺ = q ⊕ h v⁺`) is available;
//! it was rejected as the default because it drifts: 15 % of the energy of a passive double pendulum
//! over 10 s even at 0.2 ms, where RKMK4 at 1 ms stays within the 0.1 % the tests require and
//! conserves free-flight momentum to 1e-9. The contact law's stiffness and damping are capped by each
//! contact point's effective mass so that the step stays stable (see [`contact::StabilityLimits`]).
//!
//! The simulator knows nothing of the controller: it takes joint torques and returns the state.
#![warn(missing_docs)]

pub mod actuators;
pub mod contact;
pub mod disturbances;
pub mod error;
pub mod falls;
pub mod integrator;
pub mod sensing;
pub mod simulator;

pub use actuators::Actuators;
pub use contact::{ContactParams, ContactState, Ground};
pub use disturbances::Push;
pub use error::SimError;
pub use falls::FallReason;
pub use integrator::Integrator;
pub use sensing::Sensors;
pub use simulator::{ContactPoint, SimConfig, Simulator, StepReport};
