//! The constraint checker of the stacked problem: how far a decision vector `x = [q̈ | F | τ]`
//! (with the slacks of the relaxed problem, when relaxed) is from satisfying every row (dynamics, contact motion, force bounds, friction cones, torque
//! and acceleration bounds, earlier levels). Every solver's answer passes through it before the
//! controller accepts it: the active set's exact solution and clarabel's `Solved` and
//! `AlmostSolved` alike. Allocation-free (row by row).

use super::StackedProblem;

/// Largest scaled violation a solution may have to be accepted: each row's violation divided by
/// `max(1, the row's scale)` (‖h‖∞ for the dynamics, ‖f‖ for a point's bounds and cone, the bound
/// for a bound). Clarabel's `Solved` is at ~1e-8, its `AlmostSolved` at ~1e-5 (then checked here).
pub const FEASIBILITY_TOL: f64 = 1e-6;

/// The worst violated constraint of a decision vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violation {
    /// The scaled violation (0 when every row holds).
    pub amount: f64,
    /// Which block it is in: "dynamics", "contact motion", "normal force", "friction cone",
    /// "torque limit", "acceleration bound", "earlier level" (or "none").
    pub constraint: &'static str,
}

impl Violation {
    /// Whether the vector is within [`FEASIBILITY_TOL`].
    pub fn acceptable(&self) -> bool {
        self.amount <= FEASIBILITY_TOL
    }

    fn note(&mut self, amount: f64, constraint: &'static str) {
        // NaN counts as the worst violation.
        if amount > self.amount || amount.is_nan() {
            self.amount = if amount.is_nan() {
                f64::INFINITY
            } else {
                amount
            };
            self.constraint = constraint;
        }
    }
}

impl StackedProblem {
    /// The worst constraint violation of `x` (length `layout.n()`).
    pub fn violation(&self, x: &[f64]) -> Violation {
        self.check(x, true)
    }

    /// The worst violation of the hard rows alone (dynamics, force bounds, friction cones, torque
    /// limits, earlier levels): what a relaxed solution must still satisfy when `x` is read
    /// against the unrelaxed problem (the contact motion and acceleration-bound rows skipped).
    pub fn hard_violation(&self, x: &[f64]) -> Violation {
        self.check(x, false)
    }

    fn check(&self, x: &[f64], soft_rows: bool) -> Violation {
        let l = self.layout;
        let mut worst = Violation {
            amount: 0.0,
            constraint: "none",
        };
        if x.len() < l.n() {
            worst.note(f64::INFINITY, "dynamics");
            return worst;
        }
        let (qdd, tau) = (&x[l.qdd()], &x[l.tau()]);
        let force = |p: usize| &x[l.force(p)];
        // Dynamics: M q̈ + h − Sᵀτ − Σ J_pᵀ f_p = 0.
        let scale = self.nle.amax().max(1.0);
        for r in 0..l.nv {
            // Row r of M is its column r (M is symmetric), contiguous.
            let mut res = self.nle[r]
                + crate::solvers::linalg::dot(self.mass_matrix.column(r).as_slice(), qdd);
            if r >= l.actuated_offset {
                res -= tau[r - l.actuated_offset];
            }
            for (p, jac) in self.point_jacobians.iter().enumerate().take(l.np) {
                let f = force(p);
                res -= jac[(0, r)] * f[0] + jac[(1, r)] * f[1] + jac[(2, r)] * f[2];
            }
            worst.note(res.abs() / scale, "dynamics");
        }
        // Contact motion: J_c q̈ − s_c = r_c (s_c only in the relaxed problem).
        let motion_slack = &x[l.motion_slack()];
        // Scaled by the row's terms, max(1, |r_c|, |s_c|): a relaxed row carrying a slack of
        // 90 m/s² is met to clarabel's tolerance relative to that, not to |r_c|.
        for r in 0..if soft_rows { l.n_motion } else { 0 } {
            let slack = motion_slack.get(r).copied().unwrap_or(0.0);
            let mut res = -self.motion_rhs[r] - slack;
            for (c, a) in qdd.iter().enumerate() {
                res += self.motion_jacobian[(r, c)] * a;
            }
            let scale = self.motion_rhs[r].abs().max(slack.abs()).max(1.0);
            worst.note(res.abs() / scale, "contact motion");
        }
        for p in 0..l.np {
            let f = force(p);
            let [n, t1, t2] = &self.point_frames[p];
            let dot = |u: &nalgebra::Vector3<f64>| u.x * f[0] + u.y * f[1] + u.z * f[2];
            let (fn_, ft) = (dot(n), dot(t1).hypot(dot(t2)));
            let s = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt().max(1.0);
            worst.note(
                (self.fmin[p] - fn_).max(fn_ - self.fmax[p]) / s,
                "normal force",
            );
            worst.note(
                (ft - self.mu[p] * (fn_ - self.fmin[p])) / s,
                "friction cone",
            );
        }
        for (i, t) in tau.iter().enumerate() {
            let m = self.tau_max[i];
            worst.note((t.abs() - m) / m.max(1.0), "torque limit");
        }
        if l.joint_limits && soft_rows {
            let joint_slack = &x[l.joint_slack()];
            for i in 0..l.na {
                let a = qdd[l.actuated_dof(i)] - joint_slack.get(i).copied().unwrap_or(0.0);
                let (lo, hi) = (self.qdd_lo[i], self.qdd_hi[i]);
                worst.note((lo - a) / lo.abs().max(1.0), "acceleration bound");
                worst.note((a - hi) / hi.abs().max(1.0), "acceleration bound");
            }
        }
        for level in self.earlier_levels() {
            for r in 0..level.a.nrows() {
                let target = level.value[r];
                let mut e = -target;
                for (c, a) in qdd.iter().enumerate() {
                    e += level.a[(r, c)] * a;
                }
                worst.note(e.abs() / target.abs().max(1.0), "earlier level");
            }
        }
        worst
    }
}
