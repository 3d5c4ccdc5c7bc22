//! State sets for timing the control tick: the sensed states of a closed-loop push-recovery trial
//! (what a control loop sees, and the kind of trial TSID's `tsid_bench.py` times) and independent
//! random perturbations of the standing posture (a stress set).

use super::{scenario, LabError};
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;

/// A list of `(q, v)` states.
pub type States = Vec<(DVector<f64>, DVector<f64>)>;

/// The sensed states of `ticks` control periods (1 ms) of a standing trial under the default
/// balance controller, with a lateral push of `push` N along world y on the torso frame from 0.3 s
/// for 0.1 s. Errors if the robot falls.
pub fn push_trial_states(robot: &Robot, push: f64, ticks: usize) -> Result<States, LabError> {
    let q0 = robot.standing_configuration();
    let mut ctrl = scenario::balance_controller(robot, q0.as_slice(), 1e-3)?;
    let config = sim::SimConfig {
        control_period: 1e-3,
        ..sim::SimConfig::default()
    };
    let mut plant = scenario::simulator(robot, q0.as_slice(), config, None)?;
    plant.add_push(scenario::torso_push(
        robot,
        Vector3::new(0.0, push, 0.0),
        0.3,
        0.1,
    )?);
    let mut states = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let sensed = super::trial::closed_loop_step(&mut ctrl, &mut plant, None, false)?;
        states.push((sensed.q, sensed.v));
    }
    match plant.fallen() {
        Some(reason) => Err(LabError::Fell(reason.to_string())),
        None => Ok(states),
    }
}

/// `n` independent standing states perturbed uniformly by ±0.02 rad on every coordinate
/// (`integrate(q₀, δ)`) and ±0.1 rad/s on every velocity, from `seed`.
pub fn random_standing_states(robot: &Robot, n: usize, seed: u64) -> States {
    let q0 = robot.standing_configuration();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let dq = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.02..0.02));
            let mut q = q0.clone();
            dynamics::integrate(&robot.model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())
                .expect("the standing configuration and a perturbation of its size");
            let v = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.1..0.1));
            (q, v)
        })
        .collect()
}
