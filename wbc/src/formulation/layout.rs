//! The decision vector and the row blocks of the whole-body program: the one place that knows
//! their index ranges.
//!
//! ```text
//! x = [ q̈ (nv) | f_0 … f_{np−1} (3 each, world) | τ (na) ]
//! x = [ q̈ | F | τ | s_c (n_motion) | s_q (na, with joint limits) ]        (relaxed problem)
//! ```
//!
//! The conic program's rows, in order (clarabel's cones, see [`crate::solvers::conic`]):
//!
//! ```text
//! zero cone        dynamics (nv) | contact motion (n_motion)
//! nonnegative      force bounds (2 per point) | per joint: τ ≤, −τ ≤ [, q̈ ≤, −q̈ ≤]
//! SOC(3) per point friction cones
//! zero (Σ d_j)     the earlier priority levels' task values, `W_j^{1/2} A_j q̈ = z_j*`
//! ```

use std::ops::Range;

/// Index ranges of the decision vector and of the row blocks for one contact set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DecisionLayout {
    /// Tangent dimension (length of q̈).
    pub nv: usize,
    /// Number of force points (all contacts' points).
    pub np: usize,
    /// Number of actuated joints (length of τ).
    pub na: usize,
    /// First actuated dof in v (6 with a free-flyer, else 0).
    pub actuated_offset: usize,
    /// Number of contact motion rows.
    pub n_motion: usize,
    /// Whether the q̈ bounds of the joint limits are rows of the program.
    pub joint_limits: bool,
    /// The relaxed problem: slack columns on the contact motion rows and the joint-limit rows
    /// (see [`crate::formulation::Relaxation`]).
    pub relaxed: bool,
}

impl DecisionLayout {
    /// Length of the decision vector, `nv + 3 np + na` (plus the slacks when relaxed).
    pub fn n(&self) -> usize {
        self.nv + 3 * self.np + self.na + self.n_slack()
    }

    /// Number of slack columns: one per contact motion row and one per actuated joint with
    /// joint limits, when relaxed; else 0.
    pub fn n_slack(&self) -> usize {
        if self.relaxed {
            self.n_motion + if self.joint_limits { self.na } else { 0 }
        } else {
            0
        }
    }

    /// The contact-motion slacks `s_c` (`J_c q̈ − s_c = r_c`; empty unless relaxed).
    pub fn motion_slack(&self) -> Range<usize> {
        let s = self.nv + 3 * self.np + self.na;
        s..s + if self.relaxed { self.n_motion } else { 0 }
    }

    /// The joint-limit slacks `s_q` (`q̈_lo ≤ q̈_i − s_q,i ≤ q̈_hi`; empty unless relaxed with
    /// joint limits).
    pub fn joint_slack(&self) -> Range<usize> {
        let s = self.motion_slack().end;
        s..self.n()
    }

    /// Length of `y = [q̈ | F]` (the active set's variables, τ eliminated).
    pub fn ny(&self) -> usize {
        self.nv + 3 * self.np
    }

    /// q̈'s range.
    pub fn qdd(&self) -> Range<usize> {
        0..self.nv
    }

    /// Point p's force (3 entries, world).
    pub fn force(&self, p: usize) -> Range<usize> {
        let f0 = self.nv + 3 * p;
        f0..f0 + 3
    }

    /// All forces.
    pub fn forces(&self) -> Range<usize> {
        self.nv..self.nv + 3 * self.np
    }

    /// τ's range.
    pub fn tau(&self) -> Range<usize> {
        self.nv + 3 * self.np..self.nv + 3 * self.np + self.na
    }

    /// The dof (index in v and in q̈) of actuated joint i.
    pub fn actuated_dof(&self, i: usize) -> usize {
        self.actuated_offset + i
    }

    /// Rows of the dynamics `M q̈ − J_cᵀF − Sᵀτ = −h`.
    pub fn dynamics_rows(&self) -> Range<usize> {
        0..self.nv
    }

    /// Rows of the contact motion constraints `J_c q̈ = r_c`.
    pub fn motion_rows(&self) -> Range<usize> {
        self.nv..self.nv + self.n_motion
    }

    /// Number of zero-cone (equality) rows.
    pub fn n_equality(&self) -> usize {
        self.nv + self.n_motion
    }

    /// Rows per actuated joint in the nonnegative block: τ upper and lower, and with joint
    /// limits q̈ upper and lower.
    pub fn rows_per_joint(&self) -> usize {
        if self.joint_limits {
            4
        } else {
            2
        }
    }

    /// Point p's normal-force bound rows `n·f ≤ f_max`, `−n·f ≤ −f_min`.
    pub fn force_bound_rows(&self, p: usize) -> Range<usize> {
        let r = self.n_equality() + 2 * p;
        r..r + 2
    }

    /// Actuated joint i's bound rows (τ ≤, −τ ≤, then q̈ ≤, −q̈ ≤ with joint limits).
    pub fn joint_bound_rows(&self, i: usize) -> Range<usize> {
        let r = self.n_equality() + 2 * self.np + self.rows_per_joint() * i;
        r..r + self.rows_per_joint()
    }

    /// Number of nonnegative-cone rows.
    pub fn n_inequality(&self) -> usize {
        2 * self.np + self.rows_per_joint() * self.na
    }

    /// Point p's friction-cone rows `(μ n·f, t₁·f, t₂·f) ∈ SOC(3)`.
    pub fn cone_rows(&self, p: usize) -> Range<usize> {
        let r = self.n_equality() + self.n_inequality() + 3 * p;
        r..r + 3
    }

    /// First row of the earlier levels' rows (after every cone).
    pub fn hierarchy_start(&self) -> usize {
        self.n_equality() + self.n_inequality() + 3 * self.np
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_the_vector_and_the_rows() {
        let l = DecisionLayout {
            nv: 18,
            np: 8,
            na: 12,
            actuated_offset: 6,
            n_motion: 12,
            joint_limits: true,
            relaxed: false,
        };
        assert_eq!(l.qdd().end, l.forces().start);
        assert_eq!(l.forces().end, l.tau().start);
        assert_eq!(l.tau().end, l.n());
        assert_eq!(l.force(7).end, l.tau().start);
        assert_eq!(l.motion_rows().end, l.force_bound_rows(0).start);
        assert_eq!(l.force_bound_rows(7).end, l.joint_bound_rows(0).start);
        assert_eq!(l.joint_bound_rows(11).end, l.cone_rows(0).start);
        assert_eq!(l.cone_rows(7).end, l.hierarchy_start());
        assert_eq!(l.n_slack(), 0);
        let r = DecisionLayout { relaxed: true, ..l };
        assert_eq!(r.tau().end, r.motion_slack().start);
        assert_eq!(r.motion_slack().len(), 12);
        assert_eq!(r.motion_slack().end, r.joint_slack().start);
        assert_eq!(r.joint_slack().len(), 12);
        assert_eq!(r.joint_slack().end, r.n());
        assert_eq!(r.hierarchy_start(), l.hierarchy_start());
    }
}
