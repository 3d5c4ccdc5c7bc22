//! The inverse-dynamics formulation (TSID's `formulations/`): the tasks, contacts, bounds and
//! priority levels of the controller, and the stacked problem they produce each tick.
//!
//! ```text
//! minimise   ½ Σ_t w_t ‖A_t q̈ − b_t‖² + ½ w_F ‖F − F_ref‖² + ½ ε ‖q̈‖²     (tasks of the level)
//! subject to M q̈ − J_cᵀ F − Sᵀ τ = −h                                     (dynamics)
//!            J_frame q̈ = −J̇ v − k_d J v + k_p e   for every contact         (contact motion)
//!            s f_min ≤ n·f_p ≤ s f_max   (s the contact's ramp)             (force bounds)
//!            |τ| ≤ τ_max,  q̈_lo ≤ q̈_a ≤ q̈_hi                                (bounds)
//!            ‖(t₁·f_p, t₂·f_p)‖ ≤ μ (n·f_p − s f_min)                        (exact friction cones)
//!            every earlier level j kept at its optimum                       (strict hierarchy)
//! ```
//!
//! [`DecisionLayout`] alone knows the index ranges of `x = [q̈ | F | τ]` and of the row blocks;
//! [`StackedProblem`] holds the values every solver reads.

mod feasibility;
mod inverse_dynamics;
mod layout;
mod relaxation;
mod stack;

pub use feasibility::{Violation, FEASIBILITY_TOL};
pub use inverse_dynamics::{
    InverseDynamics, TaskEntry, TickInput, MAX_CONTACTS, MAX_LEVELS, MAX_PARKED,
};
pub use layout::DecisionLayout;
pub use relaxation::{relaxed_rows, Relaxation, Relaxed, SLACK_TOL};
pub use stack::{LevelRows, StackedProblem};
