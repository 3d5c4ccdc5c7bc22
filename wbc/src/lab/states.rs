//! State sets for timing the control tick: the sensed states of a closed-loop push-recovery trial
//! (what a control loop sees, and the kind of trial TSID's `tsid_bench.py` times) and independent
//! random perturbations of the standing posture (a stress set).

use super::{scenario, LabError};
use dynamics::spatial::Se3;
use nalgebra::{DMatrix, DVector, Vector3};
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

/// `n` independent standing states, from `seed`: every coordinate perturbed uniformly by ±0.02
/// rad (`integrate(q₀, δ)`) and every velocity by ±0.1 rad/s, then projected onto the standing
/// contacts — the posture by Gauss–Newton steps `δq = −J_c⁺ e_c` until each contact frame is
/// back at its standing placement (`e_c` its [`dynamics::ik::frame_error`] rows, position only
/// for a point contact), the velocity onto the null space of `J_c` (`v − J_c⁺ J_c v`). The feet
/// stay on the ground and still, as a standing robot's sensors report them: the rolling-foot
/// support ([`tasks::support`]) would otherwise see every sole corner lifted (a rise of ±2 cm
/// against a lift height of about 1 mm) and give the QP no contact force at all.
pub fn random_standing_states(robot: &Robot, n: usize, seed: u64) -> Result<States, LabError> {
    let model = &robot.model;
    let q0 = robot.standing_configuration();
    let ctrl = scenario::balance_controller(robot, q0.as_slice(), 1e-3)?;
    let contacts: Vec<(usize, usize)> = ctrl
        .contacts()
        .iter()
        .map(|c| (c.frame, c.n_motion_rows()))
        .collect();
    let mut data = dynamics::Data::new(model);
    let placements = |data: &mut dynamics::Data, q: &[f64]| -> Result<Vec<Se3>, LabError> {
        dynamics::compute_joint_jacobians(model, data, q)?;
        Ok(contacts
            .iter()
            .map(|&(f, _)| dynamics::kinematics::frame_placement_of(model, data, f))
            .collect())
    };
    let targets = placements(&mut data, q0.as_slice())?;
    let rows: usize = contacts.iter().map(|c| c.1).sum();
    let jacobian = |data: &dynamics::Data| {
        let mut j = DMatrix::zeros(rows, model.nv);
        let mut r = 0;
        for &(f, k) in &contacts {
            let jf = dynamics::statics::frame_jacobian_lwa(model, data, f);
            j.rows_mut(r, k).copy_from(&jf.rows(0, k));
            r += k;
        }
        j
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut states = Vec::with_capacity(n);
    for _ in 0..n {
        let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.02..0.02));
        let mut q = q0.clone();
        dynamics::integrate(model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())?;
        let mut next = q.clone();
        for _ in 0..PROJECTION_STEPS {
            let current = placements(&mut data, q.as_slice())?;
            let mut e = DVector::zeros(rows);
            let mut r = 0;
            for ((&(_, k), c), t) in contacts.iter().zip(&current).zip(&targets) {
                let ek = dynamics::ik::frame_error(c, t);
                e.rows_mut(r, k).copy_from_slice(&ek[..k]);
                r += k;
            }
            if e.amax() < 1e-12 {
                break;
            }
            let step = pseudo_inverse_solve(&jacobian(&data), &e);
            dynamics::integrate(model, q.as_slice(), step.as_slice(), next.as_mut_slice())?;
            std::mem::swap(&mut q, &mut next);
        }
        dynamics::compute_joint_jacobians(model, &mut data, q.as_slice())?;
        let j = jacobian(&data);
        let mut v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.1..0.1));
        v -= pseudo_inverse_solve(&j, &(&j * &v));
        states.push((q, v));
    }
    Ok(states)
}

/// Gauss–Newton steps of the contact projection (it converges quadratically from a ±0.02 rad
/// perturbation: 1e-12 within four or five).
const PROJECTION_STEPS: usize = 20;

/// The least-norm `x` with `J x = e` (J of full row rank: `x = Jᵀ (J Jᵀ)⁻¹ e`).
fn pseudo_inverse_solve(j: &DMatrix<f64>, e: &DVector<f64>) -> DVector<f64> {
    let jjt = j * j.transpose();
    match jjt.cholesky() {
        Some(c) => j.tr_mul(&c.solve(e)),
        None => DVector::zeros(j.ncols()),
    }
}
