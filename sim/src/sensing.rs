//! Sensing: the state the controller sees, the true state plus seeded Gaussian noise on the
//! encoders, joint velocities, IMU orientation and gyro, and the base-state estimator's noise and
//! bias (orientation and linear velocity of the root).

use crate::simulator::Simulator;
use nalgebra::{DVector, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// Measurement noise of the state the controller sees (Gaussian standard deviations).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sensors {
    /// Joint encoder position noise (rad or m).
    pub q_std: f64,
    /// Joint velocity noise (rad/s or m/s).
    pub v_std: f64,
    /// IMU orientation noise per axis (rad).
    pub orientation_std: f64,
    /// IMU gyro noise (rad/s).
    pub gyro_std: f64,
    /// Base linear-velocity estimation noise (m/s, root frame).
    pub base_velocity_std: f64,
    /// Constant orientation bias of the base estimate (rad, a rotation vector in the root frame).
    pub orientation_bias: [f64; 3],
    /// Constant bias of the base linear-velocity estimate (m/s, root frame).
    pub base_velocity_bias: [f64; 3],
}

impl Simulator {
    /// The state the controller sees: the true state plus seeded Gaussian noise on encoders, joint
    /// velocities, IMU orientation and gyro.
    pub fn sense(&mut self) -> (DVector<f64>, DVector<f64>) {
        let mut q = self.q.clone();
        let mut v = self.v.clone();
        let s = self.config.sensors;
        let off = self.model.actuated_offset();
        let ff = self.model.has_free_flyer();
        // A non-finite or non-positive standard deviation draws nothing.
        let draw = |rng: &mut StdRng, std: f64| match Normal::new(0.0, std) {
            Ok(n) if std > 0.0 => n.sample(rng),
            _ => 0.0,
        };
        for i in 0..self.model.n_actuated() {
            let j = self.model.actuated_joint(i);
            q[j.idx_q] += draw(&mut self.rng, s.q_std);
            v[off + i] += draw(&mut self.rng, s.v_std);
        }
        if ff {
            let e = Vector3::new(
                draw(&mut self.rng, s.orientation_std),
                draw(&mut self.rng, s.orientation_std),
                draw(&mut self.rng, s.orientation_std),
            ) + Vector3::from(s.orientation_bias);
            let quat = dynamics::configuration::base_quaternion(q.as_slice())
                * UnitQuaternion::from_scaled_axis(e);
            q[3] = quat.i;
            q[4] = quat.j;
            q[5] = quat.k;
            q[6] = quat.w;
            for k in 0..3 {
                v[k] += draw(&mut self.rng, s.base_velocity_std) + s.base_velocity_bias[k];
            }
            for k in 3..6 {
                v[k] += draw(&mut self.rng, s.gyro_std);
            }
        }
        (q, v)
    }
}
