//! The swing foot's reference: a quintic re-planned every tick toward a landing point that may
//! move (step adjustment), and a vertical profile that lifts the sole and sets it down with zero
//! velocity and acceleration at touchdown.

use nalgebra::{Matrix3, Vector2, Vector3, Vector6};

/// One coordinate's state `(x, ẋ, ẍ)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematic1 {
    /// Position.
    pub x: f64,
    /// Velocity.
    pub v: f64,
    /// Acceleration.
    pub a: f64,
}

/// The quintic from state `s` to rest at `goal` over `t` seconds, sampled `h` seconds in:
/// the minimum-jerk boundary-value polynomial `x(τ) = Σ cᵢ τⁱ` with
/// `c₀ = x₀, c₁ = v₀, c₂ = a₀/2`,
/// `c₃ = (20 Δ − 12 v₀ t − 3 a₀ t²) / (2 t³)`, `c₄ = (−30 Δ + 16 v₀ t + 3 a₀ t²) / (2 t⁴)`,
/// `c₅ = (12 Δ − 6 v₀ t − a₀ t²) / (2 t⁵)`, `Δ = goal − x₀` (zero end velocity and acceleration).
/// Re-planning it from its own sample every tick follows one minimum-jerk curve while the goal
/// stays, and bends smoothly when it moves. With `t ≤ h` the sample is the goal at rest.
pub fn quintic_to_rest(s: Kinematic1, goal: f64, t: f64, h: f64) -> Kinematic1 {
    if t <= h {
        return Kinematic1 {
            x: goal,
            v: 0.0,
            a: 0.0,
        };
    }
    let d = goal - s.x;
    let (t2, t3) = (t * t, t * t * t);
    let c2 = 0.5 * s.a;
    let c3 = (20.0 * d - 12.0 * s.v * t - 3.0 * s.a * t2) / (2.0 * t3);
    let c4 = (-30.0 * d + 16.0 * s.v * t + 3.0 * s.a * t2) / (2.0 * t3 * t);
    let c5 = (12.0 * d - 6.0 * s.v * t - s.a * t2) / (2.0 * t3 * t2);
    let (h2, h3, h4) = (h * h, h * h * h, h * h * h * h);
    Kinematic1 {
        x: s.x + s.v * h + c2 * h2 + c3 * h3 + c4 * h4 + c5 * h4 * h,
        v: s.v + 2.0 * c2 * h + 3.0 * c3 * h2 + 4.0 * c4 * h3 + 5.0 * c5 * h4,
        a: 2.0 * c2 + 6.0 * c3 * h + 12.0 * c4 * h2 + 20.0 * c5 * h3,
    }
}

/// The lift profile `b(s) = 64 s³ (1 − s)³` on `s ∈ [0, 1]` with its first and second
/// derivatives in s: 0 with zero slope and curvature at both ends, 1 at `s = ½`.
pub fn lift_profile(s: f64) -> (f64, f64, f64) {
    if !(0.0..=1.0).contains(&s) {
        return (0.0, 0.0, 0.0);
    }
    let u = 1.0 - s;
    let b = 64.0 * s.powi(3) * u.powi(3);
    let db = 192.0 * s * s * u * u * (u - s);
    let ddb = 384.0 * s * u * (u * u - 3.0 * s * u + s * s);
    (b, db, ddb)
}

/// The swing reference ends this far below the lift-off height (m): a sole that tracks it a few
/// millimetres high still touches down on time instead of searching for the ground.
pub const TOUCHDOWN_DEPTH: f64 = 0.005;

/// Speed at which a late foot keeps descending after its planned touchdown until the ground is
/// sensed (m/s), without a soft landing ([`Approach`]).
pub const SEARCH_SPEED: f64 = 0.15;

/// The share of the swing at whose start the foot only rises, and at whose end it only descends:
/// the horizontal motion runs over `s ∈ [HORIZONTAL_WINDOW, 1 − HORIZONTAL_WINDOW]`. Its
/// minimum-jerk start and end keep the sole near the vertical there all the same: at
/// `s = 0.1` it has risen `b(0.1) = 0.047` of the lift (2 mm of 4 cm) and moved 0.2 % of the
/// step. Measured (README, Stepping): 0.15 left the horizontal motion 70 % of the swing and
/// asked a 0.3 m step for a peak acceleration the stance foot could not react (the foot fell
/// 25–40 m/s² short of its reference, lagged and landed late); 0.05 gives it 90 % (peak
/// acceleration × 0.6) and raised the biped's sweep 1.90 → 2.02 × the 0-step bound forward,
/// 2.06 → 2.27 backward, 0.92 → 1.03 at 135°, Talos's 1.57 → 1.64 backward; 0 (moving along
/// the ground from the first instant) made the biped's 1.5 × forward and backward trials fail.
pub const HORIZONTAL_WINDOW: f64 = 0.05;

/// The rate `k` (1/s) of the soft landing's approach: a foot that descends at
/// [`approach_speed`] lands at the touchdown speed, `ḣ = −(v_td + k h)` (time constant 50 ms).
pub const APPROACH_RATE: f64 = 20.0;

/// The fastest descent a soft landing allows at `height` above the landing height (m/s):
/// `v_td + k max(height, 0)` with `k` = [`APPROACH_RATE`] and `v_td` the touchdown speed.
pub fn approach_speed(height: f64, touchdown_speed: f64) -> f64 {
    touchdown_speed + APPROACH_RATE * height.max(0.0)
}

/// A soft landing's sensed state for [`SwingTrajectory::advance`]: the frame origin's measured
/// height `z` and vertical speed `vz` (world), the touchdown speed (m/s), and the swing task's
/// `kp / kd` (1/s), with which its feedback turns a position error into a velocity target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// Measured height of the frame origin (m, world).
    pub z: f64,
    /// Measured vertical speed of the frame origin (m/s, world).
    pub vz: f64,
    /// The speed at which the sole meets the ground (m/s).
    pub touchdown_speed: f64,
    /// The swing task's `kp / kd` (1/s).
    pub gain_ratio: f64,
}

/// A swing foot's reference from lift-off to touchdown: the sole frame's origin moves
/// horizontally along [`quintic_to_rest`] toward the goal within the [`HORIZONTAL_WINDOW`],
/// vertically by `lift · b(s)` above the lift-off height (`s` the share of the swing time), and
/// after the planned touchdown descends at [`SEARCH_SPEED`] until touchdown; its orientation is
/// held. With an [`Approach`] (a soft landing) the descent is never asked to be faster than
/// [`approach_speed`] at the foot's sensed height, and a late foot keeps to that speed.
#[derive(Clone, Debug)]
pub struct SwingTrajectory {
    /// Lift-off time (s).
    pub t0: f64,
    /// Swing time (s).
    pub duration: f64,
    /// Apex above the lift-off height (m).
    pub lift: f64,
    /// The frame's height at lift-off (m): the landing height on flat ground.
    pub ground_z: f64,
    /// The held orientation (the sole parallel to the ground, as at lift-off).
    pub rotation: Matrix3<f64>,
    /// The horizontal goal of the frame origin (m).
    pub goal: Vector2<f64>,
    /// The last reference position [`SwingTrajectory::advance`] returned (m).
    pub reference: Vector3<f64>,
    horizontal: [Kinematic1; 2],
}

impl SwingTrajectory {
    /// A swing starting at rest at `start` (the frame origin) at time `t0`.
    pub fn new(
        t0: f64,
        duration: f64,
        lift: f64,
        start: Vector3<f64>,
        rotation: Matrix3<f64>,
    ) -> Self {
        let k = |x| Kinematic1 {
            x,
            ..Default::default()
        };
        SwingTrajectory {
            t0,
            duration: duration.max(1e-3),
            lift,
            ground_z: start.z,
            rotation,
            goal: start.xy(),
            reference: start,
            horizontal: [k(start.x), k(start.y)],
        }
    }

    /// The planned touchdown time.
    pub fn touchdown_time(&self) -> f64 {
        self.t0 + self.duration
    }

    /// Advances the horizontal reference by `h` to time `t + h` and returns the frame's reference
    /// at `t + h`: position, twist `[ṗ; 0]` and its rate `[p̈; 0]` (world axes). Over the descent
    /// (`s > ½`), with `approach`: when the velocity the swing task drives the foot toward,
    /// `ż_ref + (kp/kd)(z_ref − z)`, is a faster descent than `v = approach_speed(z − z_ground)`,
    /// the vertical reference becomes the approach itself: `z_ref = z`, `ż_ref = −v`,
    /// `z̈_ref = −k ż` (the rate of `−v` along the sensed motion).
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        approach: Option<Approach>,
    ) -> (Vector3<f64>, Vector6<f64>, Vector6<f64>) {
        let start = self.t0 + HORIZONTAL_WINDOW * self.duration;
        if t + h > start {
            let end = self.t0 + (1.0 - HORIZONTAL_WINDOW) * self.duration;
            // The first sample after the window opens moves for the part of h inside it.
            let step = (t + h - start).min(h);
            for k in 0..2 {
                self.horizontal[k] =
                    quintic_to_rest(self.horizontal[k], self.goal[k], end - (t + h - step), step);
            }
        }
        let tn = t + h;
        let s = (tn - self.t0) / self.duration;
        let (mut z, mut vz, mut az) = if s <= 1.0 {
            let (b, db, ddb) = lift_profile(s.max(0.0));
            // Over the second half, a minimum-jerk descent to TOUCHDOWN_DEPTH below the ground.
            let (m, dm, ddm) = if s > 0.5 {
                let u = 2.0 * s - 1.0;
                (
                    10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5),
                    2.0 * (30.0 * u * u - 60.0 * u.powi(3) + 30.0 * u.powi(4)),
                    4.0 * (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3)),
                )
            } else {
                (0.0, 0.0, 0.0)
            };
            let d = self.duration;
            (
                self.ground_z + self.lift * b - TOUCHDOWN_DEPTH * m,
                (self.lift * db - TOUCHDOWN_DEPTH * dm) / d,
                (self.lift * ddb - TOUCHDOWN_DEPTH * ddm) / (d * d),
            )
        } else {
            let late = tn - self.touchdown_time();
            (
                self.ground_z - TOUCHDOWN_DEPTH - SEARCH_SPEED * late,
                -SEARCH_SPEED,
                0.0,
            )
        };
        if let Some(a) = approach.filter(|a| s > 0.5 && a.z.is_finite() && a.vz.is_finite()) {
            let v = approach_speed(a.z - self.ground_z, a.touchdown_speed);
            if vz + a.gain_ratio * (z - a.z) < -v {
                z = a.z;
                vz = -v;
                az = -APPROACH_RATE * a.vz;
            }
        }
        let [x, y] = self.horizontal;
        self.reference = Vector3::new(x.x, y.x, z);
        (
            self.reference,
            Vector6::new(x.v, y.v, vz, 0.0, 0.0, 0.0),
            Vector6::new(x.a, y.a, az, 0.0, 0.0, 0.0),
        )
    }

    /// The reference's current horizontal position.
    pub fn position_xy(&self) -> Vector2<f64> {
        Vector2::new(self.horizontal[0].x, self.horizontal[1].x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_reaches_the_goal_at_rest() {
        let (t, h): (f64, f64) = (0.3, 1e-3);
        let mut s = Kinematic1 {
            x: 0.1,
            v: -0.2,
            a: 1.0,
        };
        let n = (t / h).round() as usize;
        for i in 0..n {
            s = quintic_to_rest(s, 0.4, t - i as f64 * h, h);
        }
        assert!((s.x - 0.4).abs() < 1e-9, "{s:?}");
        assert!(s.v.abs() < 1e-9 && s.a.abs() < 1e-9);
    }

    #[test]
    fn quintic_sample_matches_its_derivatives() {
        // Finite differences of the positions give the velocities the samples report.
        let s = Kinematic1 {
            x: 0.0,
            v: 0.3,
            a: -2.0,
        };
        let (a, b) = (
            quintic_to_rest(s, 1.0, 0.5, 0.1),
            quintic_to_rest(s, 1.0, 0.5, 0.1 + 1e-6),
        );
        assert!(((b.x - a.x) / 1e-6 - a.v).abs() < 1e-4);
        assert!(((b.v - a.v) / 1e-6 - a.a).abs() < 1e-3);
    }

    #[test]
    fn lift_profile_peaks_mid_swing_and_lands_softly() {
        let (b, db, _) = lift_profile(0.5);
        assert!((b - 1.0).abs() < 1e-12 && db.abs() < 1e-12);
        for s in [0.0, 1.0] {
            let (b, db, ddb) = lift_profile(s);
            assert!(b.abs() < 1e-12 && db.abs() < 1e-12 && ddb.abs() < 1e-12);
        }
        let e = 1e-6;
        let (b1, db1, ddb1) = lift_profile(0.3);
        let (b2, db2, _) = lift_profile(0.3 + e);
        assert!(((b2 - b1) / e - db1).abs() < 1e-4);
        assert!(((db2 - db1) / e - ddb1).abs() < 1e-3);
    }
}
