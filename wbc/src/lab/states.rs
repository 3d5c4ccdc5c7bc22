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
    let mut contacts = StandingContacts::new(robot, q0.as_slice())?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut states = Vec::with_capacity(n);
    for _ in 0..n {
        let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.02..0.02));
        let mut q = q0.clone();
        dynamics::integrate(model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())?;
        let q = contacts.project(q)?;
        let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.1..0.1));
        let v = contacts.still(q.as_slice(), v)?;
        states.push((q, v));
    }
    Ok(states)
}

/// The default balance controller's contact frames held at their standing placements: each
/// frame's motion rows (6 for a surface, the 3 position rows for a point).
struct StandingContacts<'a> {
    model: &'a dynamics::Model,
    data: dynamics::Data,
    /// `(frame, rows)` per contact.
    frames: Vec<(usize, usize)>,
    /// Each frame's standing placement.
    targets: Vec<Se3>,
}

impl<'a> StandingContacts<'a> {
    fn new(robot: &'a Robot, q0: &[f64]) -> Result<Self, LabError> {
        let ctrl = scenario::balance_controller(robot, q0, 1e-3)?;
        let frames = ctrl
            .contacts()
            .iter()
            .map(|c| (c.frame, c.n_motion_rows()))
            .collect();
        let mut s = StandingContacts {
            model: &robot.model,
            data: dynamics::Data::new(&robot.model),
            frames,
            targets: Vec::new(),
        };
        s.targets = s.placements(q0)?;
        Ok(s)
    }

    /// The frames' placements at q (joint Jacobians updated too, for [`Self::jacobian`]).
    fn placements(&mut self, q: &[f64]) -> Result<Vec<Se3>, LabError> {
        dynamics::compute_joint_jacobians(self.model, &mut self.data, q)?;
        Ok(self
            .frames
            .iter()
            .map(|&(f, _)| dynamics::kinematics::frame_placement_of(self.model, &self.data, f))
            .collect())
    }

    /// The stacked motion rows of the frames' Jacobians (LOCAL_WORLD_ALIGNED) at the last
    /// [`Self::placements`].
    fn jacobian(&self) -> DMatrix<f64> {
        let rows = self.frames.iter().map(|f| f.1).sum();
        let mut j = DMatrix::zeros(rows, self.model.nv);
        let mut r = 0;
        for &(f, k) in &self.frames {
            let jf = dynamics::statics::frame_jacobian_lwa(self.model, &self.data, f);
            j.rows_mut(r, k).copy_from(&jf.rows(0, k));
            r += k;
        }
        j
    }

    /// Gauss–Newton steps `δq = J_c⁺ e_c` until every frame is back at its target.
    fn project(&mut self, mut q: DVector<f64>) -> Result<DVector<f64>, LabError> {
        let mut next = q.clone();
        for _ in 0..PROJECTION_STEPS {
            let current = self.placements(q.as_slice())?;
            let mut e = DVector::zeros(self.frames.iter().map(|f| f.1).sum());
            let mut r = 0;
            for ((&(_, k), c), t) in self.frames.iter().zip(&current).zip(&self.targets) {
                e.rows_mut(r, k)
                    .copy_from_slice(&dynamics::ik::frame_error(c, t)[..k]);
                r += k;
            }
            if e.amax() < 1e-12 {
                break;
            }
            let step = pseudo_inverse_solve(&self.jacobian(), &e);
            dynamics::integrate(
                self.model,
                q.as_slice(),
                step.as_slice(),
                next.as_mut_slice(),
            )?;
            std::mem::swap(&mut q, &mut next);
        }
        Ok(q)
    }

    /// `v − J_c⁺ J_c v`: the velocity with the frames still.
    fn still(&mut self, q: &[f64], v: DVector<f64>) -> Result<DVector<f64>, LabError> {
        dynamics::compute_joint_jacobians(self.model, &mut self.data, q)?;
        let j = self.jacobian();
        let correction = pseudo_inverse_solve(&j, &(&j * &v));
        Ok(v - correction)
    }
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
