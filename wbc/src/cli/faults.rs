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
        (
            "push during a contact ramp (one foot re-made over 0.2 s)",
            TrialOptions {
                ramp_at_push: Some(0.2),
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

/// Status counts of one controller scenario.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioResult {
    /// Scenario name.
    pub scenario: String,
    /// Ticks tried.
    pub ticks: usize,
    /// Ticks rejected as invalid input (an error, last command kept).
    pub rejected: usize,
    /// Solved.
    pub solved: usize,
    /// Solved to reduced accuracy.
    pub almost_solved: usize,
    /// Fell back to the last good command.
    pub fallback_last: usize,
    /// Fell back to zero torques.
    pub fallback_zero: usize,
    /// Outputs with a non-finite torque (must be 0).
    pub non_finite_torques: usize,
}

/// A seeded random campaign of single ticks of the balance controller on perturbed states under
/// ill-posed settings: tiny torque limits, μ = 0.05, contradictory tasks, straight (singular)
/// knees, and bad states (NaN, inf, non-unit quaternions, far outside limits, upside down).
pub fn controller_campaign(robot: &Robot, states: usize, seed: u64) -> Vec<ScenarioResult> {
    use crate::Status;
    use nalgebra::DVector;
    use rand::{Rng, SeedableRng};
    let q0 = robot.standing_configuration();
    let model = &robot.model;
    let mut out = Vec::new();
    let scenarios = [
        "nominal",
        "torque limits at 5 %",
        "friction 0.05",
        "contradictory tasks",
        "straight knees (singular legs)",
        "bad states",
    ];
    for (si, name) in scenarios.iter().enumerate() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed + si as u64);
        let mut r = ScenarioResult {
            scenario: name.to_string(),
            ticks: 0,
            rejected: 0,
            solved: 0,
            almost_solved: 0,
            fallback_last: 0,
            fallback_zero: 0,
            non_finite_torques: 0,
        };
        let mut robot_s = robot.clone();
        if *name == "friction 0.05" {
            for c in &mut robot_s.config.contacts {
                c.friction = 0.05;
            }
        }
        let mut base_q = q0.clone();
        if name.starts_with("straight knees") {
            for j in [
                "l_knee",
                "r_knee",
                "l_hip_pitch",
                "r_hip_pitch",
                "l_ankle_pitch",
                "r_ankle_pitch",
            ] {
                if let Ok(id) = model.joint_id(j) {
                    base_q[model.joints[id].idx_q] = 0.0;
                }
            }
        }
        let Ok(mut ctrl) = super::setup::balance_controller(&robot_s, base_q.as_slice(), 1e-3)
        else {
            continue;
        };
        if *name == "torque limits at 5 %" {
            let l: Vec<f64> = ctrl.torque_limits().iter().map(|x| x * 0.05).collect();
            ctrl.set_torque_limits(&l);
        }
        if *name == "contradictory tasks" {
            let mut data = dynamics::Data::new(model);
            let _ = dynamics::compute_all_terms(
                model,
                &mut data,
                base_q.as_slice(),
                &vec![0.0; model.nv],
            );
            let _ = ctrl.remove_task("com");
            let far = tasks::ComTask::new(
                model.nv,
                data.com + nalgebra::Vector3::new(2.0, -2.0, 1.0),
                400.0,
            );
            let _ = ctrl.add_task(Box::new(far), 10.0);
        }
        for _ in 0..states {
            let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.1..0.1));
            let mut q = base_q.clone();
            let _ = dynamics::integrate(model, base_q.as_slice(), dq.as_slice(), q.as_mut_slice());
            let mut v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.5..0.5));
            if *name == "bad states" {
                match rng.random_range(0..6) {
                    0 => q[rng.random_range(0..model.nq)] = f64::NAN,
                    1 => v[rng.random_range(0..model.nv)] = f64::INFINITY,
                    2 => q[6] *= 5.0,
                    3 => (7..model.nq).for_each(|i| q[i] = 20.0),
                    4 => {
                        q[3] = 1.0;
                        q[6] = 0.0;
                    }
                    _ => q.as_mut_slice()[3..7].fill(0.0),
                }
            }
            r.ticks += 1;
            match ctrl.step(q.as_slice(), v.as_slice()) {
                Err(_) => r.rejected += 1,
                Ok(cmd) => {
                    if !cmd.tau.iter().all(|t| t.is_finite()) {
                        r.non_finite_torques += 1;
                    }
                    match cmd.status {
                        Status::Solved => r.solved += 1,
                        Status::AlmostSolved => r.almost_solved += 1,
                        Status::FallbackLastCommand => r.fallback_last += 1,
                        Status::FallbackZero => r.fallback_zero += 1,
                    }
                }
            }
        }
        out.push(r);
    }
    out
}
