//! Disturbances: pushes, forces applied to a body at a point over a time window.

use nalgebra::Vector3;

/// A force applied to a body at a point over a time window (several may overlap).
#[derive(Clone, Debug)]
pub struct Push {
    /// The body (joint index).
    pub body: usize,
    /// Application point in the body frame.
    pub point: Vector3<f64>,
    /// Force in world axes (N).
    pub force: Vector3<f64>,
    /// Start time (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
}

impl Push {
    /// Whether the push acts at time t.
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && t < self.start + self.duration
    }
}
