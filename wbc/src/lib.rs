//! wbc: a whole-body force controller for legged robots.
//!
//! Every control tick builds one conic program over the joint accelerations q̈, the contact
//! forces F and the joint torques τ, constrained by the floating-base equation of motion
//! `M(q) q̈ + h(q, q̇) = Sᵀτ + J_cᵀF`, torque and joint limits and exact friction cones, and
//! solves it: exactly by a warm-started active-set method when it settles, by clarabel
//! otherwise (see [`formulation`] and [`solvers`]).
//!
//! The crate's rooms: [`Controller`] (the public API and the fallback policy),
//! [`formulation`] (tasks, contacts, bounds and levels → the stacked problem), [`solvers`]
//! (one trait, two solvers), and behind features `lab` (experiments: trials, sweeps, faults,
//! soak), `record` (Rerun recordings) and `cli` (the `wbc` binary; the default).
//!
//! A control loop needs no feature at all:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use dynamics::{BuildOptions, Model};
//! use nalgebra::{DVector, Vector3};
//! use tasks::{ComTask, Contact, ContactShape, PostureTask};
//! use wbc::{Controller, Settings, Status};
//!
//! let urdf = include_str!("../../robots/biped/biped.urdf");
//! let model = Model::from_urdf_str(urdf, BuildOptions { floating_base: true })?;
//! let mut ctrl = Controller::new(model.clone(), Settings::default());
//! let corners: Vec<_> = [(0.11, 0.06), (0.11, -0.06), (-0.11, 0.06), (-0.11, -0.06)]
//!     .iter()
//!     .map(|&(x, y)| Vector3::new(x, y, 0.0))
//!     .collect();
//! for (name, frame) in [("left_foot", "l_sole"), ("right_foot", "r_sole")] {
//!     let shape = ContactShape::Surface(corners.clone());
//!     let contact = Contact::new(&model, name, model.frame_id(frame)?, shape, 0.8, 0.0, 1500.0);
//!     ctrl.add_contact(contact, 0.0)?;
//! }
//! // Standing: knees bent, soles on z = 0.
//! let mut q = dynamics::neutral(&model);
//! for (joint, angle) in [("l_hip_pitch", -0.35), ("l_knee", 0.7), ("l_ankle_pitch", -0.35),
//!                        ("r_hip_pitch", -0.35), ("r_knee", 0.7), ("r_ankle_pitch", -0.35)] {
//!     q[model.joints[model.joint_id(joint)?].idx_q] = angle;
//! }
//! let mut data = dynamics::Data::new(&model);
//! dynamics::update_placements(&model, &mut data, q.as_slice())?;
//! q[2] = -dynamics::kinematics::frame_placement_of(&model, &data, model.frame_id("l_sole")?)
//!     .translation
//!     .z;
//! let v = DVector::zeros(model.nv);
//! dynamics::compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice())?;
//! ctrl.add_task(Box::new(ComTask::new(model.nv, data.com, 50.0)), 1.0)?;
//! ctrl.add_task(Box::new(PostureTask::new(&model, q.as_slice(), 30.0)), 0.05)?;
//!
//! let cmd = ctrl.step(q.as_slice(), v.as_slice())?.clone();
//! assert_eq!(cmd.status, Status::Solved);
//! // Newton for the whole robot at rest: Σ f = m (c̈ − g), with c̈ = J_com q̈ the QP's prediction.
//! let (m, g) = (model.total_mass(), 9.81);
//! let fz: f64 = cmd.forces.iter().map(|f| f.z).sum();
//! let com_acc = ctrl.data().jcom.clone() * &cmd.qdd;
//! assert!((fz - m * (g + com_acc.z)).abs() < 1e-6 * m * g, "Σ f_z = {fz} N");
//! assert!(com_acc.norm() < 0.1, "standing still: c̈ = {com_acc}");
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

pub mod contact_wrench;
pub mod controller;
pub mod error;
pub mod estimation;
pub mod formulation;
pub mod solvers;

pub use controller::{Command, Controller, Settings, Stats, Status};
pub use error::ControlError;
pub use formulation::{StackedProblem, TaskEntry};
pub use solvers::SolvePath;

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "lab")]
pub mod lab;
#[cfg(feature = "record")]
pub mod record;
