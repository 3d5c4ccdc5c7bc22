//! What the controller can be asked for (TSID's `tasks/`, `contacts/`, `trajectories/`).
//!
//! A task turns (model, data, state, reference) into affine rows over the joint accelerations,
//! `A q̈ − b`, with the desired acceleration from a PD law on its reference:
//! `b = a_ref + K_p (x_ref ⊖ x) + K_d (ẋ_ref − ẋ) − J̇ v`. A contact turns the same inputs into
//! motion rows (the contact frame does not accelerate) and the points where its forces act.
#![warn(missing_docs)]

pub mod actuation_bounds;
pub mod angular_momentum;
pub mod com;
pub mod contact;
pub mod frame;
pub mod joint_bounds;
pub mod posture;
pub mod reference;
pub mod support;
pub mod task;

pub use actuation_bounds::{ActuationBounds, BoundsError};
pub use angular_momentum::AngularMomentumTask;
pub use com::ComTask;
pub use contact::{Contact, ContactShape, Ramp};
pub use frame::{placement_error, FrameTask};
pub use joint_bounds::{JointBounds, JointBoundsReport};
pub use posture::PostureTask;
pub use reference::{MinJerk, VectorReference};
pub use support::Support;
pub use task::{Task, TaskContext, TaskRows};
