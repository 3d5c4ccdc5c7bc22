//! Rigid-body dynamics for whole-body control, in Pinocchio's conventions.
//!
//! An immutable [`Model`] (kinematic tree from URDF) and a preallocated [`Data`] workspace; every
//! algorithm is a free function `algo(&model, &mut data, q, v, …)` that writes its result into
//! `Data`. Spatial vectors are `[linear; angular]`; the free-flyer is
//! `q = [x, y, z, qx, qy, qz, qw, joints…]`, `v = [v_lin; ω]` of the root link in its own frame.
//!
//! | quantity | function | field |
//! |---|---|---|
//! | `τ = M a + C v + g − Σ Jᵀ f_ext` | [`rnea`] | `data.tau` |
//! | `C v + g` | [`nonlinear_effects`] | `data.nle` |
//! | `g(q)` | [`compute_generalized_gravity`] | `data.gravity` |
//! | `M(q)` | [`crba`] | `data.mass_matrix` |
//! | `q̈ = M⁻¹(τ − C v − g + Σ Jᵀ f_ext)` | [`aba`] | `data.ddq` |
//! | `C(q, v)`, `Ṁ − 2C` skew | [`compute_coriolis_matrix`] | `data.coriolis` |
//! | frame Jacobian, drift | [`frame_jacobian`], [`frame_drift`] | — |
//! | CoM, `J_c`, drift | [`compute_all_terms`] | `data.com`, `data.jcom`, `data.acom` |
//! | centroidal `A_g`, `Ȧ_g v` | [`compute_all_terms`] | `data.ag`, `data.dhg` |
//!
//! The course's formulations live in [`statics`] (τ = JᵀF, wrench estimation, ellipsoids),
//! [`lagrange`] (energy-based M and G, Christoffel symbols) and [`ik`] (damped least squares).
#![warn(missing_docs)]

pub mod aba;
pub mod all_terms;
pub mod centroidal;
pub mod com;
pub mod configuration;
pub mod conformance;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod error;
pub mod ik;
pub mod jacobian;
pub mod joint;
pub mod kinematics;
pub mod lagrange;
pub mod model;
pub mod parsers;
pub mod rnea;
pub mod spatial;
pub mod statics;

pub use aba::aba;
pub use all_terms::compute_all_terms;
pub use configuration::{difference, integrate, neutral, normalize, random_configuration};
pub use coriolis::compute_coriolis_matrix;
pub use crba::{crba, kinetic_energy, potential_energy};
pub use data::Data;
pub use error::{Error, Result};
pub use jacobian::{
    compute_joint_jacobians, frame_drift, frame_jacobian, frame_velocity, ReferenceFrame,
};
pub use joint::JointKind;
pub use kinematics::{forward_kinematics, update_frame_placements, update_placements};
pub use model::{BuildOptions, Frame, FrameKind, JointModel, Model};
pub use rnea::{compute_generalized_gravity, nonlinear_effects, rnea};
pub use spatial::{Force, Inertia, Motion, Se3};
