//! References: position, velocity and acceleration, constant or time-parametrised.

use nalgebra::DVector;

/// A sampled reference `(x, ẋ, ẍ)`.
#[derive(Clone, Debug, PartialEq)]
pub struct VectorReference {
    /// Position.
    pub position: DVector<f64>,
    /// Velocity.
    pub velocity: DVector<f64>,
    /// Acceleration (feed-forward).
    pub acceleration: DVector<f64>,
}

impl VectorReference {
    /// Copies `other` into `self` when the dimensions agree (no allocation); returns whether it did.
    pub fn assign(&mut self, other: &VectorReference) -> bool {
        let n = self.position.len();
        if other.position.len() != n || other.velocity.len() != n || other.acceleration.len() != n {
            return false;
        }
        self.position.copy_from(&other.position);
        self.velocity.copy_from(&other.velocity);
        self.acceleration.copy_from(&other.acceleration);
        true
    }

    /// A constant reference at `x` (zero velocity and acceleration).
    pub fn constant(x: DVector<f64>) -> Self {
        let n = x.len();
        VectorReference {
            position: x,
            velocity: DVector::zeros(n),
            acceleration: DVector::zeros(n),
        }
    }
}

/// Minimum-jerk interpolation from `start` to `goal` over `[t0, t0 + duration]` (Flash & Hogan 1985):
/// `x(s) = x₀ + (x₁ − x₀)(10 s³ − 15 s⁴ + 6 s⁵)`, `s = (t − t₀)/T`; constant outside the window.
#[derive(Clone, Debug)]
pub struct MinJerk {
    /// Start point.
    pub start: DVector<f64>,
    /// Goal point.
    pub goal: DVector<f64>,
    /// Start time (s).
    pub t0: f64,
    /// Duration (s, > 0).
    pub duration: f64,
}

impl MinJerk {
    /// Samples the trajectory at time t into `out` (no allocation).
    pub fn sample_into(&self, t: f64, out: &mut VectorReference) {
        let tt = self.duration.max(1e-9);
        let s = ((t - self.t0) / tt).clamp(0.0, 1.0);
        let inside = t > self.t0 && t < self.t0 + tt;
        let (p, dp, ddp) = (
            10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
            if inside {
                (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / tt
            } else {
                0.0
            },
            if inside {
                (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (tt * tt)
            } else {
                0.0
            },
        );
        for i in 0..self.start.len() {
            let d = self.goal[i] - self.start[i];
            out.position[i] = self.start[i] + d * p;
            out.velocity[i] = d * dp;
            out.acceleration[i] = d * ddp;
        }
    }

    /// Samples the trajectory at time t.
    pub fn sample(&self, t: f64) -> VectorReference {
        let mut r = VectorReference::constant(self.start.clone());
        self.sample_into(t, &mut r);
        r
    }
}
