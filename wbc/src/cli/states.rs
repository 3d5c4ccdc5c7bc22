//! State sets for timing the control tick: the sensed states of a closed-loop push-recovery trial
//! (what a control loop sees, and the kind of trial TSID's `tsid_bench.py` times) and independent
//! random perturbations of the standing posture (a stress set).

use crate::cli::setup;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;

/// A list of `(q, v)` states.
pub type States = Vec<(DVector<f64>, DVector<f64>)>;

/// The sensed states of `ticks` control periods (1 ms) of a standing trial under the default
/// balance controller, with a lateral push of `push` N along world y on the torso frame from 0.3 s
/// for 0.1 s. Errors if the robot falls.
pub fn push_trial_states(robot: &Robot, push: f64, ticks: usize) -> Result<States, String> {
    let q0 = robot.standing_configuration();
    let mut ctrl =
        setup::balance_controller(robot, q0.as_slice(), 1e-3).map_err(|e| e.to_string())?;
    let config = sim::SimConfig {
        control_period: 1e-3,
        ..sim::SimConfig::default()
    };
    let mut plant =
        setup::simulator(robot, q0.as_slice(), config, None).map_err(|e| e.to_string())?;
    let fid = robot
        .model
        .frame_id(&robot.config.torso_frame)
        .map_err(|e| e.to_string())?;
    let frame = &robot.model.frames[fid];
    plant.add_push(sim::Push {
        body: frame
            .parent
            .ok_or("the torso frame is fixed to the world")?,
        point: frame.placement.translation,
        force: Vector3::new(0.0, push, 0.0),
        start: 0.3,
        duration: 0.1,
    });
    let mut states = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let (q, v) = plant.sense();
        let tau = ctrl
            .step(q.as_slice(), v.as_slice())
            .map_err(|e| e.to_string())?
            .tau
            .clone();
        states.push((q, v));
        plant.step(tau.as_slice()).map_err(|e| e.to_string())?;
    }
    match plant.fallen() {
        Some(reason) => Err(format!("the trial fell: {reason}")),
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
