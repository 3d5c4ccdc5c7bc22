//! Fault campaigns: recovery rates of push-recovery trials under plant faults and model
//! mismatch, against the fault-free rate, at a fixed push (a fraction of the finite-push bound)
//! in evenly spread directions; and single controller ticks under ill-posed settings and bad
//! states.

use super::bounds::standing_bounds_of;
use super::plant::{FrictionPatch, JointFriction, PlantConfig, StateNoise};
use super::trial::{run_trial, TrialOptions};
use super::LabError;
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
    /// Trials without a fall.
    pub survived: usize,
    /// Trials recovered (at rest by the end of the settle window).
    pub recovered: usize,
    /// The directions (degrees) that did not recover.
    pub not_recovered_deg: Vec<f64>,
    /// How often each recovery condition failed ("fell", "com_speed", "capture_point", "slip",
    /// "joint_limit").
    pub failed_conditions: std::collections::BTreeMap<&'static str, usize>,
    /// Ticks whose QP did not solve, over all trials.
    pub qp_failures: usize,
}

/// A plant with one change from the ideal.
fn plant(change: impl FnOnce(&mut PlantConfig)) -> TrialOptions {
    let mut p = PlantConfig::ideal();
    change(&mut p);
    TrialOptions {
        plant: p,
        ..Default::default()
    }
}

/// The mismatch the acceptance test holds the controller to: +10 % link masses, the base body's
/// CoM 2 cm forward, joint friction (0.3 N·m Coulomb, 0.05 N·m·s/rad viscous).
pub fn reference_mismatch() -> PlantConfig {
    PlantConfig {
        mass_scale: 1.1,
        com_offset: [0.02, 0.0, 0.0],
        joint_friction: JointFriction {
            coulomb: 0.3,
            viscous: 0.05,
        },
        ..PlantConfig::ideal()
    }
}

/// The plant faults and mismatches of `wbc faults`: none; sensor noise; base-estimate bias;
/// actuator latency; compute latency; actuator bandwidth; torque saturation; torque–speed;
/// joint friction; armature; link masses and CoMs; a soft ground; a low-friction patch; a push
/// during a contact ramp; and everything at once.
pub fn standard_faults(robot: &Robot) -> Vec<(&'static str, TrialOptions)> {
    let first = robot
        .config
        .contacts
        .first()
        .map(|c| c.name.clone())
        .unwrap_or_default();
    let patch = vec![FrictionPatch {
        contact: first,
        friction: 0.2,
    }];
    vec![
        ("none", TrialOptions::default()),
        (
            "sensor noise (1 mrad enc., 2 mrad IMU)",
            plant(|p| p.state_noise = StateNoise::typical()),
        ),
        (
            "base estimate biased (5 mrad roll, 2 cm/s forward)",
            plant(|p| {
                p.state_noise.orientation_bias = [5e-3, 0.0, 0.0];
                p.state_noise.base_velocity_bias = [0.02, 0.0, 0.0];
            }),
        ),
        ("actuator latency 1 ms", plant(|p| p.latency = 1e-3)),
        ("actuator latency 3 ms", plant(|p| p.latency = 3e-3)),
        (
            "compute latency (a tick's overrun delays its command)",
            plant(|p| p.compute_latency = true),
        ),
        (
            "actuator bandwidth 30 Hz",
            plant(|p| p.actuator_bandwidth = Some(30.0)),
        ),
        (
            "torque saturation at 50 % of the limits",
            plant(|p| p.effort_scale = 0.5),
        ),
        (
            "torque-speed curve (no-load = 1.5 × velocity limit)",
            plant(|p| p.torque_speed = Some(1.5)),
        ),
        (
            "soft ground (k/20, c×2)",
            plant(|p| {
                p.ground.stiffness = Some(1e6);
                p.ground.damping = Some(40.0);
            }),
        ),
        (
            "one foot on a μ = 0.2 patch",
            plant(|p| p.patches = patch.clone()),
        ),
        (
            "push during a contact ramp (one foot re-made over 0.2 s)",
            TrialOptions {
                ramp_at_push: Some(0.2),
                ..Default::default()
            },
        ),
    ]
    .into_iter()
    .chain(model_mismatch())
    .chain([
        (
            "masses +10 %, CoM 2 cm, joint friction (the acceptance mismatch)",
            plant(|p| *p = reference_mismatch()),
        ),
        (
            "all of it: mismatch + noise + 1 ms latency + 60 Hz bandwidth + stops",
            plant(|p| {
                *p = reference_mismatch();
                p.state_noise = StateNoise::typical();
                p.latency = 1e-3;
                p.actuator_bandwidth = Some(60.0);
                p.joint_stops = true;
            }),
        ),
    ])
    .collect()
}

/// The model-mismatch entries of [`standard_faults`]: joint friction, armature, link masses and
/// CoMs the model does not have.
fn model_mismatch() -> Vec<(&'static str, TrialOptions)> {
    vec![
        (
            "joint friction (0.3 N·m Coulomb, 0.05 viscous)",
            plant(|p| p.joint_friction = reference_mismatch().joint_friction),
        ),
        ("armature 0.05 kg·m²", plant(|p| p.armature = 0.05)),
        ("link masses +10 %", plant(|p| p.mass_scale = 1.1)),
        (
            "link masses ±10 % random, CoMs ±1 cm random",
            plant(|p| {
                p.mass_random = 0.1;
                p.com_random = 0.01;
            }),
        ),
        (
            "base CoM 2 cm forward",
            plant(|p| p.com_offset = [0.02, 0.0, 0.0]),
        ),
    ]
}

/// Runs `directions` trials per fault of [`standard_faults`] with a push of `fraction` × the
/// finite-push bound per direction.
pub fn campaign(
    robot: &Robot,
    directions: usize,
    fraction: f64,
) -> Result<Vec<FaultResult>, LabError> {
    run_faults(robot, directions, fraction, standard_faults(robot))
}

/// The trial of one direction of a campaign: a 0.1 s push of `fraction` × the finite-push bound
/// (of the plant's model) at 0.5 s, 3.6 s long (the settle window of 3 s after the push).
pub fn campaign_trial(
    robot: &Robot,
    base: &TrialOptions,
    angle: f64,
    fraction: f64,
    seed: u64,
) -> Result<TrialOptions, LabError> {
    let duration = 0.1;
    let model = base.plant.perturbed_model(&robot.model, seed)?;
    let dir = Vector2::new(angle.cos(), angle.sin());
    let bound = standing_bounds_of(robot, &model, &dir, duration);
    let f = fraction * bound.finite_push / duration;
    Ok(TrialOptions {
        push_force: Vector3::new(f * angle.cos(), f * angle.sin(), 0.0),
        push_start: 0.5,
        push_duration: duration,
        duration: 3.6,
        seed,
        ..base.clone()
    })
}

/// Runs `directions` trials per fault (faults in parallel); a trial that cannot run (a bad
/// option, a plant error) is an error of the campaign, never counted as a fall.
pub fn run_faults(
    robot: &Robot,
    directions: usize,
    fraction: f64,
    faults: Vec<(&'static str, TrialOptions)>,
) -> Result<Vec<FaultResult>, LabError> {
    faults
        .into_par_iter()
        .map(|(name, base)| {
            let mut r = FaultResult {
                fault: name.to_string(),
                trials: directions,
                survived: 0,
                recovered: 0,
                not_recovered_deg: Vec::new(),
                failed_conditions: Default::default(),
                qp_failures: 0,
            };
            for k in 0..directions {
                let a = std::f64::consts::TAU * k as f64 / directions as f64;
                let opts = campaign_trial(robot, &base, a, fraction, k as u64)?;
                let s = run_trial(robot, &opts, None)?;
                if s.interrupted_at_s.is_some() {
                    return Err(LabError::Interrupted);
                }
                r.survived += s.survived as usize;
                if s.recovered == Some(true) {
                    r.recovered += 1;
                } else {
                    r.not_recovered_deg.push(a.to_degrees());
                }
                for c in &s.recovery.failed {
                    *r.failed_conditions.entry(c).or_default() += 1;
                }
                r.qp_failures += s.qp_failures;
            }
            Ok(r)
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
    /// Solved the relaxed problem (the hard one infeasible).
    pub relaxed: usize,
    /// Fell back to the last good command (a failed solve or an exhausted tick budget).
    pub fallback_last: usize,
    /// Fell back to zero torques.
    pub fallback_zero: usize,
    /// Outputs with a non-finite torque (must be 0).
    pub non_finite_torques: usize,
}

/// The scenarios of [`controller_campaign`].
pub const SCENARIOS: [&str; 6] = [
    "nominal",
    "torque limits at 5 %",
    "friction 0.05",
    "contradictory tasks",
    "straight knees (singular legs)",
    "bad states",
];

/// A seeded random campaign of single ticks of the balance controller on perturbed states under
/// ill-posed settings: tiny torque limits, μ = 0.05, contradictory tasks, straight (singular)
/// knees, and bad states (NaN, inf, non-unit quaternions, far outside limits, upside down).
pub fn controller_campaign(
    robot: &Robot,
    states: usize,
    seed: u64,
) -> Result<Vec<ScenarioResult>, LabError> {
    use rand::SeedableRng;
    let mut out = Vec::new();
    for (si, name) in SCENARIOS.iter().enumerate() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed + si as u64);
        let (mut ctrl, base_q) = scenario_controller(robot, name)?;
        let mut r = ScenarioResult {
            scenario: name.to_string(),
            ticks: 0,
            rejected: 0,
            solved: 0,
            almost_solved: 0,
            relaxed: 0,
            fallback_last: 0,
            fallback_zero: 0,
            non_finite_torques: 0,
        };
        for _ in 0..states {
            let (q, v) = perturbed_state(&robot.model, &base_q, *name == "bad states", &mut rng);
            r.tally(ctrl.step(q.as_slice(), v.as_slice()));
        }
        out.push(r);
    }
    Ok(out)
}

impl ScenarioResult {
    fn tally(&mut self, tick: Result<&crate::Command, crate::ControlError>) {
        use crate::Status;
        self.ticks += 1;
        match tick {
            Err(_) => self.rejected += 1,
            Ok(cmd) => {
                if !cmd.tau.iter().all(|t| t.is_finite()) {
                    self.non_finite_torques += 1;
                }
                match cmd.status {
                    Status::Solved => self.solved += 1,
                    Status::AlmostSolved | Status::LevelFailed { .. } => self.almost_solved += 1,
                    Status::Relaxed { .. } => self.relaxed += 1,
                    Status::FallbackLastCommand | Status::OverBudget => self.fallback_last += 1,
                    Status::FallbackZero => self.fallback_zero += 1,
                }
            }
        }
    }
}

/// The balance controller of one scenario and the configuration its states perturb.
fn scenario_controller(
    robot: &Robot,
    name: &str,
) -> Result<(crate::Controller, nalgebra::DVector<f64>), LabError> {
    let model = &robot.model;
    let mut robot_s = robot.clone();
    if name == "friction 0.05" {
        for c in &mut robot_s.config.contacts {
            c.friction = 0.05;
        }
    }
    let mut base_q = robot.standing_configuration();
    if name.starts_with("straight knees") {
        let legs = [
            "l_knee",
            "r_knee",
            "l_hip_pitch",
            "r_hip_pitch",
            "l_ankle_pitch",
            "r_ankle_pitch",
        ];
        for j in legs {
            if let Ok(id) = model.joint_id(j) {
                base_q[model.joints[id].idx_q] = 0.0;
            }
        }
    }
    let mut ctrl = super::scenario::balance_controller(&robot_s, base_q.as_slice(), 1e-3)?;
    if name == "torque limits at 5 %" {
        let l: Vec<f64> = ctrl.torque_limits().iter().map(|x| x * 0.05).collect();
        ctrl.set_torque_limits(&l)?;
    }
    if name == "contradictory tasks" {
        let mut data = dynamics::Data::new(model);
        dynamics::compute_all_terms(model, &mut data, base_q.as_slice(), &vec![0.0; model.nv])?;
        ctrl.remove_task("com")?;
        let far = tasks::ComTask::new(model.nv, data.com + Vector3::new(2.0, -2.0, 1.0), 400.0);
        ctrl.add_task(Box::new(far), 10.0)?;
    }
    Ok((ctrl, base_q))
}

/// A random state near `base_q` (±0.1 on every coordinate, ±0.5 on every velocity), made bad
/// (NaN, inf, a non-unit, reversed or zero quaternion, joints far outside limits) when `bad`.
fn perturbed_state(
    model: &dynamics::Model,
    base_q: &nalgebra::DVector<f64>,
    bad: bool,
    rng: &mut rand::rngs::StdRng,
) -> (nalgebra::DVector<f64>, nalgebra::DVector<f64>) {
    use nalgebra::DVector;
    use rand::Rng;
    let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.1..0.1));
    let mut q = base_q.clone();
    let _ = dynamics::integrate(model, base_q.as_slice(), dq.as_slice(), q.as_mut_slice());
    let mut v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.5..0.5));
    if bad {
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
    (q, v)
}
