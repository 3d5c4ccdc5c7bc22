//! Actuators: the plant's side of the command. A command reaches the joints after a latency,
//! through a first-order lag (the actuator bandwidth), with Gaussian noise, saturated at the
//! effort limit and by a linear torque–speed curve, minus the joint's Coulomb and viscous
//! friction. Evaluated once per integration substep.

use crate::simulator::Simulator;
use nalgebra::DVector;
use rand_distr::{Distribution, Normal};

/// Actuator model. The defaults are an ideal actuator: no latency, no lag, no noise, no friction,
/// the URDF's effort limits and no torque–speed limit.
#[derive(Clone, Debug, Default)]
pub struct Actuators {
    /// Per actuated joint effort limit (N·m or N); `None`: the URDF's.
    pub effort_limits: Option<Vec<f64>>,
    /// Latency (s) from [`Simulator::step`] to the joints; a command acts from the first substep
    /// that starts at or after its arrival (zero torque until the first one arrives).
    pub latency: f64,
    /// Gaussian torque noise, standard deviation (N·m).
    pub torque_noise_std: f64,
    /// Bandwidth (Hz) of the first-order lag `τ̇_m = 2π f (τ_cmd − τ_m)`; `None`: no lag.
    pub bandwidth_hz: Option<f64>,
    /// No-load speed per actuated joint (rad/s or m/s) of the linear torque–speed curve: when
    /// the torque drives the motion, `|τ| ≤ τ_max (1 − |q̇|/q̇₀)` (braking keeps `τ_max`); `None`:
    /// no torque–speed limit.
    pub no_load_speed: Option<Vec<f64>>,
    /// Coulomb friction torque per joint (N·m or N), opposing the motion.
    pub coulomb_friction: f64,
    /// Viscous friction per joint (N·m·s/rad or N·s/m).
    pub viscous_friction: f64,
}

/// Commands in flight: arrival times and torques, in order of arrival.
#[derive(Clone, Debug, Default)]
pub(crate) struct CommandQueue {
    slots: Vec<(f64, DVector<f64>)>,
    head: usize,
    len: usize,
    last_arrival: f64,
}

impl CommandQueue {
    /// Enqueues `tau` arriving at `arrival`, but not before the command queued before it (the
    /// controller computes its commands one after the other, so they arrive in order); allocates
    /// only when more commands are in flight than ever before.
    pub(crate) fn push(&mut self, arrival: f64, tau: &[f64]) {
        let arrival = arrival.max(self.last_arrival);
        self.last_arrival = arrival;
        if self.len == self.slots.len() {
            // Grow: unroll the ring so that the order is kept.
            self.slots.rotate_left(self.head);
            self.head = 0;
            self.slots.push((f64::INFINITY, DVector::zeros(tau.len())));
        }
        let n = self.slots.len();
        let slot = &mut self.slots[(self.head + self.len) % n];
        slot.0 = arrival;
        slot.1.copy_from_slice(tau);
        self.len += 1;
    }

    /// Moves every command that arrived by `t` out of the queue; the latest of them into `out`.
    /// Returns whether one arrived.
    pub(crate) fn pop_arrived(&mut self, t: f64, out: &mut DVector<f64>) -> bool {
        let mut arrived = false;
        while self.len > 0 && self.slots[self.head].0 <= t + 1e-12 {
            out.copy_from(&self.slots[self.head].1);
            self.head = (self.head + 1) % self.slots.len();
            self.len -= 1;
            arrived = true;
        }
        arrived
    }
}

impl Simulator {
    /// Queues a command (actuated dofs) to reach the joints `extra_latency` seconds after the
    /// configured latency.
    pub(crate) fn queue_command(&mut self, tau_cmd: &[f64], extra_latency: f64) {
        let arrival = self.t + self.config.actuators.latency.max(0.0) + extra_latency.max(0.0);
        self.commands.push(arrival, tau_cmd);
    }

    /// The joint torques of the substep of length `h` starting now: the latest arrived command
    /// (non-finite entries read as zero), lagged, with noise, saturated by the effort limit and the
    /// torque–speed curve, minus friction; into `report.tau_applied` and `tau_full`.
    pub(crate) fn actuate(&mut self, h: f64) {
        let na = self.model.n_actuated();
        self.commands.pop_arrived(self.t, &mut self.tau_arrived);
        let a = &self.config.actuators;
        let lag = a.bandwidth_hz.map_or(1.0, |f| {
            1.0 - (-std::f64::consts::TAU * f.max(0.0) * h).exp()
        });
        let noise_std = if a.torque_noise_std.is_finite() {
            a.torque_noise_std.max(0.0)
        } else {
            0.0
        };
        let noise = Normal::new(0.0, noise_std).ok();
        let off = self.model.actuated_offset();
        let mut saturated = 0;
        for i in 0..na {
            let cmd = if self.tau_arrived[i].is_finite() {
                self.tau_arrived[i]
            } else {
                0.0
            };
            self.tau_motor[i] += lag * (cmd - self.tau_motor[i]);
            let mut t = self.tau_motor[i];
            if let Some(n) = noise.filter(|_| noise_std > 0.0) {
                t += n.sample(&mut self.rng);
            }
            let qd = self.v[off + i];
            let mut lim = self.effort[i];
            if let Some(w0) = a.no_load_speed.as_ref().map(|w| w[i]) {
                if t * qd > 0.0 && w0 > 0.0 {
                    lim *= (1.0 - qd.abs() / w0).clamp(0.0, 1.0);
                }
            }
            if t.abs() > lim {
                t = t.clamp(-lim, lim);
                saturated += 1;
            }
            self.report.tau_applied[i] = t;
            // Friction opposes the motion; it cannot reverse the joint's velocity within one
            // substep (|τ_f| ≤ M_ii |q̇| / h, the stiction limit of an explicit step).
            // (min/max, not clamp: a blown-up state must not panic; it ends as a fall.)
            let friction = if a.coulomb_friction == 0.0 && a.viscous_friction == 0.0 {
                0.0
            } else {
                let f = a.coulomb_friction * qd.signum() + a.viscous_friction * qd;
                let cap = (self.joint_inertia[off + i] * qd.abs() / h).max(0.0);
                f.min(cap).max(-cap)
            };
            self.tau_full[off + i] = t - friction;
        }
        self.report.saturated = saturated;
        for k in 0..off {
            self.tau_full[k] = 0.0;
        }
    }
}
