//! `wbc faults`: survival rates of push-recovery trials under plant faults, against the fault-free
//! rate, at a fixed push (a fraction of the capture-point bound) in evenly spread directions.

use super::balance::{run_trial, standing_bound, TrialOptions};
use nalgebra::{Vector2, Vector3};
use rayon::prelude::*;
use robots::Robot;
use serde::Serialize;

/// One fault's figures.
#[derive(Clone, Debug, Serialize)]
pub struct FaultResult {
    /// Fault name.
    pub fault: String,
    /// Trials run.
    pub trials: usize,
    /// Trials survived.
    pub survived: usize,
    /// Ticks whose QP did not solve, over all trials.
    pub qp_failures: usize,
}

/// Runs `directions` trials per fault with a push of `fraction` × the bound per direction.
pub fn campaign(robot: &Robot, directions: usize, fraction: f64) -> Vec<FaultResult> {
    let first = robot
        .config
        .contacts
        .first()
        .map(|c| c.name.clone())
        .unwrap_or_default();
    let faults: Vec<(&str, TrialOptions)> = vec![
        ("none", TrialOptions::default()),
        (
            "sensor noise (1 mrad enc., 2 mrad IMU)",
            TrialOptions {
                noise: true,
                ..Default::default()
            },
        ),
        (
            "actuator delay 1 period",
            TrialOptions {
                delay: 1,
                ..Default::default()
            },
        ),
        (
            "actuator delay 2 periods",
            TrialOptions {
                delay: 2,
                ..Default::default()
            },
        ),
        (
            "actuator delay 3 periods",
            TrialOptions {
                delay: 3,
                ..Default::default()
            },
        ),
        (
            "torque saturation at 50 % of the limits",
            TrialOptions {
                effort_scale: 0.5,
                ..Default::default()
            },
        ),
        (
            "one foot on a μ = 0.2 patch",
            TrialOptions {
                patch: Some((first, 0.2)),
                ..Default::default()
            },
        ),
    ];
    faults
        .into_par_iter()
        .map(|(name, base)| {
            let mut survived = 0;
            let mut qp_failures = 0;
            for k in 0..directions {
                let a = std::f64::consts::TAU * k as f64 / directions as f64;
                let bound = standing_bound(robot, &Vector2::new(a.cos(), a.sin()));
                let f = fraction * bound / 0.1;
                let opts = TrialOptions {
                    push_force: Vector3::new(f * a.cos(), f * a.sin(), 0.0),
                    push_start: 0.5,
                    push_duration: 0.1,
                    duration: 2.5,
                    seed: k as u64,
                    ..base.clone()
                };
                if let Ok(s) = run_trial(robot, &opts, None) {
                    survived += s.survived as usize;
                    qp_failures += s.qp_failures;
                }
            }
            FaultResult {
                fault: name.to_string(),
                trials: directions,
                survived,
                qp_failures,
            }
        })
        .collect()
}
