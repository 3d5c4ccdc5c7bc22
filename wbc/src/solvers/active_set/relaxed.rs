//! The relaxed problem ([`crate::formulation::Relaxation`]) in the active set, its slacks
//! eliminated. A penalised slack is a function of q̈ at the optimum, so the relaxed problem is the
//! hard one with two rows turned into cost terms:
//!
//! ```text
//! J_c q̈ − s_c = r_c,  ½ w_c ‖s_c‖²          →  ½ w_c ‖J_c q̈ − r_c‖²            (s_c = J_c q̈ − r_c)
//! lo ≤ q̈_a − s_q ≤ hi,  ½ w_q s_q²          →  ½ w_q dist(q̈_a, [lo, hi])²       (s_q = q̈_a − clamp)
//! ```
//!
//! The first is a quadratic, added to H and g once per tick. The second is convex and piecewise
//! quadratic: on the guess's side of a soft bound (`Bound::Upper`: the joint past hi) it is
//! `½ w_q (q̈_a − hi)²`, a diagonal term of H, and 0 in between. A guess is optimal when every joint
//! lies on the piece it was given (Free within [lo, hi], Upper at or past hi, Lower at or before
//! lo): that is stationarity of the relaxed problem with the row's multiplier `w_q s_q` of the
//! right sign, the KKT conditions of its soft rows. The hard rows — dynamics, torque limits,
//! normal-force bounds, friction cones — are the active set's as in the hard problem.

// The penalties are written entry by entry as the formulas index them.
#![allow(clippy::needless_range_loop)]

use super::guess::Entering;
use super::{ActiveSet, Bound, PRIMAL_TOL};
use crate::formulation::{DecisionLayout, StackedProblem};

/// Whether the relaxed problem fits the eliminated form: finite, non-negative penalty weights,
/// and each joint's acceleration bounds ordered (`lo ≤ hi`, so that `clamp` is defined).
pub(super) fn applies(stack: &StackedProblem) -> bool {
    let r = stack.relaxation;
    let weight_ok = |w: f64| w.is_finite() && w >= 0.0;
    let ordered = !stack.layout.joint_limits
        || stack
            .qdd_lo
            .iter()
            .zip(stack.qdd_hi.iter())
            .all(|(lo, hi)| lo <= hi);
    weight_ok(r.motion_weight) && weight_ok(r.joint_weight) && ordered
}

impl ActiveSet {
    /// Adds the slack penalties to the cost being factorised (H's lower triangle in `chol`, the
    /// linear term in `c`): `w_c J_cᵀJ_c` and `−w_c J_cᵀ r_c`, and for each joint on a soft
    /// bound `w_q e_k e_kᵀ` and `−w_q bound e_k`.
    pub(super) fn add_slack_penalties(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        let (nv, wc) = (d.nv, stack.relaxation.motion_weight);
        for r in 0..d.n_motion {
            let a = stack.motion_jacobian.row(r);
            for i in 0..nv {
                let wa = wc * a[i];
                if wa == 0.0 {
                    continue;
                }
                for j in 0..=i {
                    self.chol[i * nv + j] += wa * a[j];
                }
                self.c[i] -= wa * stack.motion_rhs[r];
            }
        }
        if !d.joint_limits {
            return;
        }
        let wq = stack.relaxation.joint_weight;
        for i in 0..d.na {
            let bound = match self.guess.qdd[i] {
                Bound::Free => continue,
                Bound::Upper => stack.qdd_hi[i],
                Bound::Lower => stack.qdd_lo[i],
            };
            let k = d.actuated_dof(i);
            self.chol[k * nv + k] += wq;
            self.c[k] -= wq * bound;
        }
    }

    /// The penalties' part of `H y` in the stationarity residual (their linear part is in `c`):
    /// `w_c J_cᵀ(J_c q̈)` and `w_q q̈_k` for each joint on a soft bound. Returns the largest
    /// entry of that part, a term of the residual's sum (`residuals` scales by its terms).
    pub(super) fn add_penalty_curvature(
        &mut self,
        d: DecisionLayout,
        stack: &StackedProblem,
    ) -> f64 {
        let nv = d.nv;
        let wc = stack.relaxation.motion_weight;
        let part = &mut self.tmp[..nv];
        part.fill(0.0);
        for r in 0..d.n_motion {
            let aq = motion_row_times(stack, r, &self.y[..nv]);
            let a = stack.motion_jacobian.row(r);
            for i in 0..nv {
                part[i] += wc * a[i] * aq;
            }
        }
        if d.joint_limits {
            let wq = stack.relaxation.joint_weight;
            for i in 0..d.na {
                if self.guess.qdd[i] != Bound::Free {
                    let k = d.actuated_dof(i);
                    part[k] += wq * self.y[k];
                }
            }
        }
        let mut largest: f64 = 0.0;
        for i in 0..nv {
            self.res_d[i] += part[i];
            largest = largest.max(part[i].abs());
        }
        largest
    }

    /// The soft joint bounds' KKT conditions at the solution: a free joint within its bounds, a
    /// joint on a soft bound at or past it (its slack, and the row's multiplier `w_q s_q`, of the
    /// bound's sign). A free joint past a bound is queued to enter that piece; a joint on a
    /// piece it left is freed. Returns whether all hold.
    pub(super) fn check_soft_joint_bounds(
        &mut self,
        d: DecisionLayout,
        stack: &StackedProblem,
    ) -> bool {
        let tol = |bound: f64| PRIMAL_TOL * bound.abs().max(1.0);
        let excess = |v: f64, bound: f64| (v - bound) / bound.abs().max(1.0);
        let mut ok = true;
        for i in 0..d.na {
            let (a, lo, hi) = (self.y[d.actuated_dof(i)], stack.qdd_lo[i], stack.qdd_hi[i]);
            match self.guess.qdd[i] {
                Bound::Free if a > hi + tol(hi) => {
                    self.entering
                        .push((excess(a, hi), Entering::Qdd(i, Bound::Upper)));
                    ok = false;
                }
                Bound::Free if a < lo - tol(lo) => {
                    self.entering
                        .push((excess(-a, -lo), Entering::Qdd(i, Bound::Lower)));
                    ok = false;
                }
                Bound::Upper if a < hi - tol(hi) => {
                    self.guess.qdd[i] = Bound::Free;
                    ok = false;
                }
                Bound::Lower if a > lo + tol(lo) => {
                    self.guess.qdd[i] = Bound::Free;
                    ok = false;
                }
                _ => {}
            }
        }
        ok
    }

    /// Writes the relaxed solution's slacks after `[q̈ | F | τ]` in `solution`: `s_c = J_c q̈ − r_c`
    /// and `s_q = q̈_a − bound` on a soft bound (0 for a free joint).
    pub(super) fn write_slacks(&mut self, d: DecisionLayout, stack: &StackedProblem) {
        let qdd = &self.y[..d.nv];
        let (sc, sq) = (d.motion_slack(), d.joint_slack());
        for r in 0..d.n_motion {
            self.solution[sc.start + r] = motion_row_times(stack, r, qdd) - stack.motion_rhs[r];
        }
        for (i, s) in sq.enumerate() {
            let a = qdd[d.actuated_dof(i)];
            self.solution[s] = match self.guess.qdd[i] {
                Bound::Free => 0.0,
                Bound::Upper => a - stack.qdd_hi[i],
                Bound::Lower => a - stack.qdd_lo[i],
            };
        }
    }
}

/// `(J_c q̈)_r`, contact-motion row r times q̈.
fn motion_row_times(stack: &StackedProblem, r: usize, qdd: &[f64]) -> f64 {
    let a = stack.motion_jacobian.row(r);
    (0..qdd.len()).map(|i| a[i] * qdd[i]).sum()
}
