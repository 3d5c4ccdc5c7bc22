//! The relaxed problem (issue 4's "soft constraints"): when the program of a tick is infeasible —
//! torque limits, joint limits and friction cones that no contact-holding motion can satisfy — the
//! controller solves it again with a slack on each *soft* row and a quadratic penalty on it:
//!
//! ```text
//! J_c q̈ − s_c = r_c                      contact motion: a foot may accelerate (tilt, slide)
//! q̈_lo ≤ q̈_i − s_q,i ≤ q̈_hi               joint limits: a joint may brake later than viable
//! cost += ½ w_c ‖s_c‖² + ½ w_q ‖s_q‖²
//! ```
//!
//! The dynamics, the torque limits, the normal-force bounds and the friction cones stay hard: the
//! command is still one the robot can produce and the ground can carry. With q̈ free, the relaxed
//! problem is always feasible (τ = 0 and any F inside its cones give q̈ = M⁻¹(J_cᵀF − h)), so a
//! tick that fails only because its constraints contradict each other gets a command of this
//! tick, with a status that names what was relaxed, instead of a stale one.
//!
//! Which ticks are infeasible: a floating base with its feet held can always collapse (q̈ is
//! free), so torque limits alone or friction alone never are; the hard problem fails when the
//! collapse the torque limits allow needs more friction than the cones give (starved torque
//! *and* friction, a tilted contact), or when a joint-limit bound asks an acceleration the held
//! contacts and the torques cannot give. The tasks were soft
//! already (they are costs); earlier priority levels are not kept (the relaxed problem is level
//! 0's cost with the penalties). This is TSID's and Del Prete's "contact as a soft task" fallback,
//! applied only when the hard problem has no solution.

use super::StackedProblem;

/// Tolerance below which a slack counts as zero (m/s² or rad/s²): the interior-point solution's
/// slacks are never exactly zero.
pub const SLACK_TOL: f64 = 1e-4;

/// The penalty weights of the relaxed problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxation {
    /// `w_c` on the contact-motion slacks ((m/s²)⁻² on the linear rows): 1e4 against the CoM task's
    /// weight 1, so a foot accelerates only by what the constraints force.
    pub motion_weight: f64,
    /// `w_q` on the joint-limit slacks ((rad/s²)⁻²).
    pub joint_weight: f64,
    /// The largest slack a relaxed command may use (m/s² or rad/s²; default 10, about 1 g): a
    /// relaxation that needs more is a robot no longer held by its contacts (falling), and the
    /// tick falls back to the damped last command instead of driving light links with it.
    pub max_slack: f64,
}

impl Default for Relaxation {
    fn default() -> Self {
        Relaxation {
            motion_weight: 1e4,
            joint_weight: 1e4,
            max_slack: 10.0,
        }
    }
}

/// What a relaxed solution relaxed: the largest slack of each kind (0 when that kind held).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Relaxed {
    /// `max |s_c|`: the largest contact acceleration the solution allows (m/s² or rad/s²).
    pub contact_motion: f64,
    /// `max |s_q|`: the largest excess over a joint's acceleration bound (rad/s² or m/s²).
    pub joint_limits: f64,
}

impl Relaxed {
    /// The largest slack of either kind.
    pub fn largest(&self) -> f64 {
        self.contact_motion.max(self.joint_limits)
    }

    /// Whether any contact-motion slack is above [`SLACK_TOL`].
    pub fn contact_motion_relaxed(&self) -> bool {
        self.contact_motion > SLACK_TOL
    }

    /// Whether any joint-limit slack is above [`SLACK_TOL`].
    pub fn joint_limits_relaxed(&self) -> bool {
        self.joint_limits > SLACK_TOL
    }

    /// What was relaxed, as text (see [`relaxed_rows`]).
    pub fn name(&self) -> &'static str {
        relaxed_rows(self.contact_motion_relaxed(), self.joint_limits_relaxed())
    }
}

/// The rows a relaxed solution relaxed, as text: "contact motion", "joint limits", both, or
/// "nothing".
pub fn relaxed_rows(contact_motion: bool, joint_limits: bool) -> &'static str {
    match (contact_motion, joint_limits) {
        (true, true) => "contact motion and joint limits",
        (true, false) => "contact motion",
        (false, true) => "joint limits",
        (false, false) => "nothing",
    }
}

impl StackedProblem {
    /// The slacks' penalty `½ w_c ‖s_c‖² + ½ w_q ‖s_q‖²` of a relaxed decision vector (0 when the
    /// layout is not relaxed): the relaxed objective is [`StackedProblem::objective`] plus this.
    pub fn slack_penalty(&self, x: &[f64]) -> f64 {
        let l = self.layout;
        let half_sq = |r: std::ops::Range<usize>| {
            x.get(r)
                .map_or(0.0, |s| 0.5 * crate::solvers::linalg::dot(s, s))
        };
        self.relaxation.motion_weight * half_sq(l.motion_slack())
            + self.relaxation.joint_weight * half_sq(l.joint_slack())
    }

    /// The slacks of a relaxed decision vector (zero when the layout is not relaxed).
    pub fn relaxed_amounts(&self, x: &[f64]) -> Relaxed {
        let l = self.layout;
        let amax = |r: std::ops::Range<usize>| {
            x.get(r)
                .map_or(0.0, |s| s.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
        };
        Relaxed {
            contact_motion: amax(l.motion_slack()),
            joint_limits: amax(l.joint_slack()),
        }
    }
}
