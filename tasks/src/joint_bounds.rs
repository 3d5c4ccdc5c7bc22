//! Joint position and velocity limits as viable acceleration bounds (TSID's
//! `TaskJointPosVelAccBounds`, after A. Del Prete, "Joint position and velocity bounds in
//! discrete-time acceleration/torque control of robot manipulators", IEEE RA-L 3(1), 2018).
//!
//! The joint is a discrete-time double integrator over the control period `dt`:
//! `q' = q + dt v + ½ dt² a`, `v' = v + dt a`. Three families of bounds on `a`:
//! - **position**: `q'` within `[q_min, q_max]`: `a ≤ 2 (q_max − q − dt v) / dt²` (and the mirror);
//! - **viability**: from `(q', v')` the joint can still stop before the limit with the deceleration
//!   `ā` it is assumed to have, `v' ≤ √(2 ā (q_max − q'))`. With `x = v'` this is the quadratic
//!   `x² + ā dt x − ā (2 (q_max − q) − dt v) ≤ 0`, so
//!   `a ≤ (x⁺ − v)/dt`, `x⁺ = ½ (−ā dt + √(ā² dt² + 4 ā (2 (q_max − q) − dt v)))`;
//!   a state already past viability (`v² > 2 ā (q_max − q)`) gets instead the constant
//!   deceleration that stops exactly at the limit, `a ≤ −v² / (2 (q_max − q))` (more than `ā`,
//!   but not the thousands of rad/s² of regaining viability within one period, which no
//!   torque-limited joint can give: a foot that rolls spins its ankle past viability), and a
//!   state past the limit gets `−ā`;
//! - **velocity**: `|v'| ≤ v_max`, `a ∈ [(−v_max − v)/dt, (v_max − v)/dt]`.
//!
//! `ā` is an assumption for braking only: it bounds the braking distance, not the joint's
//! acceleration elsewhere. The bounds are intersected in priority order, position and viability
//! first, then velocity; when the velocity interval does not meet the position interval it is
//! dropped for the tick (the position bound wins) and counted as a conflict. The result always has `lo ≤ hi`; it is never
//! swapped (a swap would admit exactly the accelerations that violate both bounds).

use dynamics::Model;

/// Largest acceleration bound (rad/s² or m/s²) for a joint without limits.
pub const UNBOUNDED: f64 = 1e4;

/// Viable acceleration bounds for every actuated joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBounds {
    /// The control period `dt` (s) of the discrete-time double integrator.
    pub dt: f64,
    /// The deceleration `ā` each joint is assumed able to produce (rad/s² or m/s²): the braking
    /// distance from speed `v` is `v² / (2 ā)`. It must be below what the torque limits can
    /// deliver for the viability guarantee to hold on the robot.
    pub max_acceleration: f64,
}

/// What [`JointBounds::fill`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct JointBoundsReport {
    /// Joints whose velocity bound conflicted with the position bound and was dropped for this
    /// tick.
    pub conflicts: u32,
}

/// An interval `[lo, hi]`.
#[derive(Clone, Copy, Debug)]
struct Interval {
    lo: f64,
    hi: f64,
}

impl Interval {
    /// `self ∩ other` when they meet, else `self` unchanged and `false`.
    fn restrict(&mut self, other: Interval) -> bool {
        let (lo, hi) = (self.lo.max(other.lo), self.hi.min(other.hi));
        if lo <= hi {
            *self = Interval { lo, hi };
            true
        } else {
            false
        }
    }
}

impl JointBounds {
    /// The upper bound on `a` of the position and viability conditions for a limit at distance
    /// `gap = q_max − q` approached at speed `v` (mirror it for the lower limit); `+∞` when the
    /// limit is infinite.
    pub fn upper_position_bound(&self, gap: f64, v: f64) -> f64 {
        if !gap.is_finite() {
            return f64::INFINITY;
        }
        let (dt, a) = (self.dt, self.max_acceleration);
        if gap < 0.0 {
            // Past the limit (a state the bounds never lead to, but a sensed one can be): come
            // back at the assumed deceleration rather than within one period (which would ask
            // for thousands of rad/s² and make the problem infeasible).
            return -a;
        }
        let position = 2.0 * (gap - dt * v) / (dt * dt);
        let disc = a * a * dt * dt + 4.0 * a * (2.0 * gap - dt * v);
        let regain = if disc >= 0.0 {
            let x = 0.5 * (-a * dt + disc.sqrt());
            (x - v) / dt
        } else {
            -a
        };
        // Within the viable set `regain ≥ −v²/(2 gap)`, so this changes only states past it.
        let stop = if v > 0.0 {
            -v * v / (2.0 * gap)
        } else {
            f64::NEG_INFINITY
        };
        position.min(regain.max(stop))
    }

    /// The bounds of one joint at `(q, v)` with limits `[lower, upper]` and velocity limit
    /// `v_max`; returns `(lo, hi, conflict)`.
    pub fn joint(&self, q: f64, v: f64, lower: f64, upper: f64, v_max: f64) -> (f64, f64, bool) {
        let mut kept = Interval {
            lo: -self.upper_position_bound(q - lower, -v),
            hi: self.upper_position_bound(upper - q, v),
        };
        if kept.lo > kept.hi {
            // Outside both limits at once (a state no trajectory within them reaches): head for
            // the nearer side's bound.
            let mid = if upper - q < q - lower {
                kept.hi
            } else {
                kept.lo
            };
            kept = Interval { lo: mid, hi: mid };
        }
        let dt = self.dt;
        let velocity = Interval {
            lo: (-v_max - v) / dt,
            hi: (v_max - v) / dt,
        };
        let conflict = !kept.restrict(velocity);
        let lo = kept.lo.clamp(-UNBOUNDED, UNBOUNDED);
        let hi = kept.hi.clamp(-UNBOUNDED, UNBOUNDED);
        (lo, hi, conflict)
    }

    /// Writes `lo ≤ q̈_a ≤ hi` for every actuated joint (within `±`[`UNBOUNDED`]).
    pub fn fill(
        &self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        lo: &mut [f64],
        hi: &mut [f64],
    ) -> JointBoundsReport {
        let off = model.actuated_offset();
        let mut report = JointBoundsReport::default();
        for i in 0..model.n_actuated() {
            let j = model.actuated_joint(i);
            let (l, h, conflict) =
                self.joint(q[j.idx_q], v[off + i], j.lower, j.upper, j.velocity_limit);
            lo[i] = l;
            hi[i] = h;
            report.conflicts += conflict as u32;
        }
        report
    }
}
