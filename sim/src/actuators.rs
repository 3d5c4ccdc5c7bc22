//! Actuators: saturation, delay and noise of the joint torques (the plant's side of the
//! command).

use crate::simulator::Simulator;
use rand_distr::{Distribution, Normal};

/// Actuator model: saturation, delay and noise of the joint torques.
#[derive(Clone, Debug, Default)]
pub struct Actuators {
    /// Per actuated joint effort limit (N·m or N); `None`: the URDF's.
    pub effort_limits: Option<Vec<f64>>,
    /// Delay in whole control periods.
    pub delay_periods: usize,
    /// Gaussian torque noise, standard deviation (N·m).
    pub torque_noise_std: f64,
}

impl Simulator {
    /// The torques the joints receive this period from the command: through the delay line of
    /// whole periods (zero torque until the first command has travelled through it), with
    /// Gaussian noise, saturated at the effort limits; into `report.tau_applied` and `tau_full`.
    pub(crate) fn actuate(&mut self, tau_cmd: &[f64]) {
        let na = self.model.n_actuated();
        // Delay line of whole periods: a ring of d + 1 columns; zero torque until the first command
        // has travelled through it.
        let d1 = self.delay.ncols();
        self.delay.set_column(
            self.delay_head,
            &nalgebra::DVectorView::from_slice(tau_cmd, na),
        );
        self.delay_head = (self.delay_head + 1) % d1;
        let oldest = self.delay_head;
        let noise =
            Normal::new(0.0, self.config.actuators.torque_noise_std.max(0.0)).expect("finite std");
        let mut saturated = 0;
        for i in 0..na {
            let mut t = self.delay[(i, oldest)];
            if !t.is_finite() {
                t = 0.0;
            }
            if self.config.actuators.torque_noise_std > 0.0 {
                t += noise.sample(&mut self.rng);
            }
            let lim = self.effort[i];
            if t.abs() > lim {
                t = t.clamp(-lim, lim);
                saturated += 1;
            }
            self.report.tau_applied[i] = t;
        }
        self.report.saturated = saturated;
        let off = self.model.actuated_offset();
        self.tau_full.as_mut_slice().fill(0.0);
        for i in 0..na {
            self.tau_full[off + i] = self.report.tau_applied[i];
        }
    }
}
