//! Joint position and velocity limits as acceleration bounds (TSID's `TaskJointPosVelAccBounds`).

use dynamics::Model;

/// Largest acceleration bound (rad/s² or m/s²) for a joint without limits.
pub const UNBOUNDED: f64 = 1e4;

/// The acceleration bounds that keep each actuated joint within its velocity limit after a
/// horizon `h` and within its position limits over it: with a constant acceleration `a` from
/// `(q, v)`, `q + v h + a h²/2 ≤ q_max` and `|v + a h| ≤ v_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBounds {
    /// The horizon `h` (s).
    pub horizon: f64,
}

impl JointBounds {
    /// Writes `lo ≤ q̈_a ≤ hi` for every actuated joint (`±`[`UNBOUNDED`] without limits).
    pub fn fill(&self, model: &Model, q: &[f64], v: &[f64], lo: &mut [f64], hi: &mut [f64]) {
        let off = model.actuated_offset();
        let h = self.horizon;
        for i in 0..model.n_actuated() {
            let j = model.actuated_joint(i);
            let (qi, vi) = (q[j.idx_q], v[off + i]);
            let mut upper = UNBOUNDED.min((j.velocity_limit - vi) / h);
            let mut lower = (-UNBOUNDED).max((-j.velocity_limit - vi) / h);
            if j.upper.is_finite() {
                upper = upper.min(2.0 * (j.upper - qi - vi * h) / (h * h));
            }
            if j.lower.is_finite() {
                lower = lower.max(2.0 * (j.lower - qi - vi * h) / (h * h));
            }
            if lower > upper {
                std::mem::swap(&mut lower, &mut upper);
            }
            lo[i] = lower;
            hi[i] = upper;
        }
    }
}
