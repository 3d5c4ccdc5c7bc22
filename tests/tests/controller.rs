//! The controller's QP against its own constraints, the dynamics, and the properties the issue
//! names: consistency, exact cones, strict hierarchy, contact ramps, infeasibility, fallbacks.

use dynamics::{Data, Model};
use integration_tests::check_constraints;
use nalgebra::{DVector, Vector3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use robots::Robot;
use tasks::{ComTask, FrameTask, PostureTask};
use wbc::{Controller, Settings, Status};

fn biped() -> Robot {
    Robot::builtin("biped").unwrap()
}

fn controller(robot: &Robot) -> (Controller, DVector<f64>) {
    let q0 = robot.standing_configuration();
    (
        wbc::lab::scenario::balance_controller(robot, q0.as_slice(), 1e-3).unwrap(),
        q0,
    )
}

fn perturbed_state(
    robot: &Robot,
    q0: &DVector<f64>,
    seed: u64,
    scale: f64,
) -> (DVector<f64>, DVector<f64>) {
    let model = &robot.model;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-scale..scale));
    let mut q = q0.clone();
    dynamics::integrate(model, q0.as_slice(), dq.as_slice(), q.as_mut_slice()).unwrap();
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-4.0 * scale..4.0 * scale));
    (q, v)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn perturbed_states_solve_and_satisfy_every_constraint_biped(seed: u64, scale in 0.001f64..0.08) {
        let robot = biped();
        let (mut ctrl, q0) = controller(&robot);
        let (q, v) = perturbed_state(&robot, &q0, seed, scale);
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        prop_assert!(cmd.tau.iter().all(|t| t.is_finite()));
        // Every such state is feasible (a standing robot, mildly perturbed): it must solve.
        prop_assert!(cmd.status == Status::Solved, "{:?} {:?}", cmd.status, cmd.stats);
        check_constraints(&ctrl, q.as_slice(), v.as_slice()).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn perturbed_states_solve_and_satisfy_every_constraint_solo12(seed: u64, scale in 0.001f64..0.08) {
        let robot = Robot::builtin("solo12").unwrap();
        let (mut ctrl, q0) = controller(&robot);
        let (q, v) = perturbed_state(&robot, &q0, seed, scale);
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        prop_assert!(cmd.tau.iter().all(|t| t.is_finite()));
        // Every such state is feasible (a standing robot, mildly perturbed): it must solve.
        prop_assert!(cmd.status == Status::Solved, "{:?} {:?}", cmd.status, cmd.stats);
        check_constraints(&ctrl, q.as_slice(), v.as_slice()).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn fixed_base_arm_torques_are_rnea_of_the_planned_accelerations() {
    let model = Model::from_urdf_file(robots::robot_file("panda", "urdf"), false).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let q = dynamics::random_configuration(&model, &mut rng);
    let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.5..0.5));
    let mut ctrl = Controller::new(model.clone(), Settings::default());
    let target = DVector::from_fn(model.nq, |i, _| q[i] + 0.1);
    ctrl.add_task(
        Box::new(PostureTask::new(&model, target.as_slice(), 50.0)),
        1.0,
    )
    .unwrap();
    let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap().clone();
    assert!(cmd.status.is_solved(), "{:?}", cmd.status);
    let mut data = Data::new(&model);
    dynamics::rnea(
        &model,
        &mut data,
        q.as_slice(),
        v.as_slice(),
        cmd.qdd.as_slice(),
        None,
    )
    .unwrap();
    let err = (&data.tau - &cmd.tau).amax() / data.tau.amax().max(1.0);
    assert!(err < 1e-6, "τ − RNEA(q, v, q̈*) = {err:e}");
}

#[test]
fn standing_still_forces_carry_the_weight_and_cops_lie_inside_the_feet() {
    let robot = biped();
    let (mut ctrl, q0) = controller(&robot);
    let v = DVector::zeros(robot.model.nv);
    let cmd = ctrl.step(q0.as_slice(), v.as_slice()).unwrap().clone();
    assert_eq!(cmd.status, Status::Solved);
    let weight = robot.model.total_mass() * 9.81;
    let total: Vector3<f64> = cmd.forces.iter().sum();
    // The force regulariser (weight 1e-5 towards an equal split) trades a CoM acceleration of
    // order 1e-3 m/s² for a more even split: 2e-4 mg bounds that bias.
    assert!(
        (total.z - weight).abs() < 2e-4 * weight,
        "ΣFz = {} vs mg = {weight}",
        total.z
    );
    assert!(
        total.xy().norm() < 2e-4 * weight,
        "horizontal {}",
        total.xy()
    );
    let mut data = Data::new(&robot.model);
    dynamics::compute_all_terms(&robot.model, &mut data, q0.as_slice(), v.as_slice()).unwrap();
    for (ci, c) in ctrl.contacts().iter().enumerate() {
        let pts = c.local_points();
        let forces = &cmd.forces[4 * ci..4 * ci + 4];
        let fz: f64 = forces.iter().map(|f| f.z).sum();
        // CoP in the sole frame: Σ p f_z / Σ f_z.
        let cop: Vector3<f64> = pts
            .iter()
            .zip(forces)
            .map(|(p, f)| p * f.z)
            .sum::<Vector3<f64>>()
            / fz;
        let size = robot.config.contacts[ci].size.unwrap();
        assert!(
            cop.x.abs() < size[0] / 2.0 && cop.y.abs() < size[1] / 2.0,
            "CoP {cop} outside {}",
            c.name
        );
    }
}

#[test]
fn exact_friction_cone_binds_on_a_diagonal_demand() {
    // Solo-12 asked for a large diagonal CoM acceleration on μ = 0.3: the tangential forces saturate
    // the exact cone ‖f_t‖ = μ f_n. A pyramid |f_x|, |f_y| ≤ μ f_n would have allowed ‖f_t‖ up to
    // √2 μ f_n along the diagonal, violating the true cone by 41 %.
    let robot = Robot::builtin("solo12").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let mut data = Data::new(&robot.model);
    let v = DVector::zeros(robot.model.nv);
    dynamics::compute_all_terms(&robot.model, &mut data, q0.as_slice(), v.as_slice()).unwrap();
    ctrl.remove_task("com").unwrap();
    let mut com = ComTask::new(
        robot.model.nv,
        data.com + Vector3::new(0.3, 0.3, 0.0),
        400.0,
    );
    com.kd = 0.0;
    ctrl.add_task(Box::new(com), 100.0).unwrap();
    let mu = 0.3;
    let mut rebuilt = Controller::new(robot.model.clone(), Settings::default());
    for c in ctrl.contacts() {
        let mut c2 = c.clone();
        c2.mu = mu;
        rebuilt.add_contact(c2, 0.0).unwrap();
    }
    let mut com = ComTask::new(
        robot.model.nv,
        data.com + Vector3::new(0.3, 0.3, 0.0),
        400.0,
    );
    com.kd = 0.0;
    rebuilt.add_task(Box::new(com), 100.0).unwrap();
    rebuilt
        .add_task(
            Box::new(PostureTask::new(&robot.model, q0.as_slice(), 10.0)),
            1e-3,
        )
        .unwrap();
    let cmd = rebuilt.step(q0.as_slice(), v.as_slice()).unwrap().clone();
    assert!(cmd.status.is_solved());
    let mut max_ratio = 0.0f64;
    for f in &cmd.forces {
        let ratio = f.xy().norm() / f.z;
        assert!(ratio <= mu * (1.0 + 1e-7), "cone violated: {ratio}");
        max_ratio = max_ratio.max(ratio);
        // Diagonal: the pyramid's facets are not what binds.
        assert!(f.x.abs() < mu * f.z * 0.95 && f.y.abs() < mu * f.z * 0.95);
    }
    assert!(max_ratio > 0.99 * mu, "cone not active: {max_ratio}");
    check_constraints(&rebuilt, q0.as_slice(), v.as_slice()).unwrap();
}

fn panda_tasks(ctrl: &mut Controller, model: &Model, q: &DVector<f64>, levels: &[usize]) {
    let ee = model.frame_id("panda_hand").unwrap();
    let mut data = Data::new(model);
    dynamics::compute_all_terms(model, &mut data, q.as_slice(), &vec![0.0; model.nv]).unwrap();
    let m = dynamics::kinematics::frame_placement_of(model, &data, ee);
    // Level 0: hand position 10 cm away; level 1: CoM elsewhere; level 2: posture. They conflict.
    let task0 = FrameTask::new(
        "hand",
        model,
        ee,
        [true, true, true, false, false, false],
        m.translation + Vector3::new(0.1, -0.05, 0.05),
        m.rotation,
        100.0,
    );
    let task1 = ComTask::new(model.nv, data.com + Vector3::new(-0.1, 0.1, 0.0), 100.0);
    let target = DVector::from_fn(model.nq, |i, _| q[i] - 0.3);
    let task2 = PostureTask::new(model, target.as_slice(), 100.0);
    let tasks: Vec<Box<dyn tasks::Task>> = vec![Box::new(task0), Box::new(task1), Box::new(task2)];
    for (k, t) in tasks.into_iter().enumerate() {
        if let Some(&level) = levels.get(k) {
            ctrl.add_task_at_level(t, 1.0, level).unwrap();
        }
    }
}

#[test]
fn strict_hierarchy_keeps_each_level_at_its_optimum() {
    let model = Model::from_urdf_file(robots::robot_file("panda", "urdf"), false).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let q = dynamics::random_configuration(&model, &mut rng);
    let v = DVector::zeros(model.nv);
    let optima = |levels: &[usize]| {
        let mut c = Controller::new(model.clone(), Settings::default());
        panda_tasks(&mut c, &model, &q, levels);
        let cmd = c.step(q.as_slice(), v.as_slice()).unwrap().clone();
        assert!(cmd.status.is_solved(), "{:?}", cmd.stats);
        let finals: Vec<f64> = (0..c.n_levels())
            .map(|l| c.level_residual(l, cmd.qdd.as_slice()))
            .collect();
        (c.level_optima().to_vec(), finals)
    };
    let (o3, f3) = optima(&[0, 1, 2]);
    let (o2, _) = optima(&[0, 1]);
    let (o1, _) = optima(&[0]);
    // Each level's optimum equals the one it has when the levels below it are removed.
    assert!(
        (o3[0] - o1[0]).abs() < 1e-6 * o1[0].max(1.0),
        "{o3:?} vs {o1:?}"
    );
    assert!(
        (o3[1] - o2[1]).abs() < 1e-6 * o2[1].max(1.0),
        "{o3:?} vs {o2:?}"
    );
    // Later levels only use the remaining freedom: the final q̈ keeps every level at its optimum.
    for l in 0..3 {
        assert!(
            f3[l] <= o3[l] + 1e-5 * o3[l].max(1.0),
            "level {l}: {} > {}",
            f3[l],
            o3[l]
        );
    }
    // And the levels really conflict: level 1 cannot reach zero residual under level 0.
    assert!(o3[1] > 1e-3, "level 1 is not in conflict with level 0");
}

#[test]
fn breaking_a_contact_ramps_its_force_down_linearly() {
    let robot = biped();
    let (mut ctrl, q0) = controller(&robot);
    let v = DVector::zeros(robot.model.nv);
    ctrl.step(q0.as_slice(), v.as_slice()).unwrap();
    let ramp = 0.2;
    ctrl.remove_contact("left_foot", ramp).unwrap();
    let start = ctrl.contacts()[0].ramp_from.clone();
    assert_eq!(start.len(), 4);
    let mut prev: Option<Vec<f64>> = None;
    let mut ticks = 0;
    while ctrl.contacts().len() == 2 {
        let cmd = ctrl.step(q0.as_slice(), v.as_slice()).unwrap().clone();
        ticks += 1;
        assert!(cmd.tau.iter().all(|t| t.is_finite()));
        if ctrl.contacts().len() != 2 {
            assert_eq!(cmd.forces.len(), 4, "the broken contact's points are gone");
            break;
        }
        let c = &ctrl.contacts()[0];
        let left: Vec<f64> = cmd.forces[..4].iter().map(|f| f.z).collect();
        for (k, f) in left.iter().enumerate() {
            let bound = c.max_normal_force(k);
            assert!(
                *f <= bound + 1e-6 * start[k],
                "left force {f} above the ramp bound {bound}"
            );
        }
        if let Some(p) = &prev {
            for (k, (a, b)) in p.iter().zip(&left).enumerate() {
                let max_step = start[k] * 1e-3 / ramp;
                // Forces are solved to clarabel's 1e-6 tolerances on a problem of scale ~500 N:
                // 0.01 N absolute slack.
                assert!(
                    (a - b).abs() <= max_step + 1e-2,
                    "force jump {} > {max_step}",
                    (a - b).abs()
                );
            }
        }
        prev = Some(left);
        assert!(ticks < 400);
    }
    assert!(
        (ticks as f64 - ramp / 1e-3).abs() <= 2.0,
        "removed after {ticks} ticks"
    );
    let last = prev.unwrap();
    assert!(
        last.iter()
            .zip(&start)
            .all(|(f, s)| *f < 2.0 * s * 1e-3 / ramp + 1e-2),
        "not ramped to zero: {last:?}"
    );
}

#[test]
fn impossible_problems_fall_back_with_finite_torques() {
    let robot = biped();
    let (mut ctrl, q0) = controller(&robot);
    let v = DVector::zeros(robot.model.nv);
    // Torque limits of 1 N·m while standing: whatever clarabel says, τ is finite and within limits.
    let na = robot.model.n_actuated();
    ctrl.set_torque_limits(&vec![1.0; na]).unwrap();
    let cmd = ctrl.step(q0.as_slice(), v.as_slice()).unwrap().clone();
    assert!(
        cmd.tau.iter().all(|t| t.is_finite() && t.abs() <= 1.0),
        "{:?}",
        cmd.tau
    );
    // Contradictory force bounds (f_min > f_max): infeasible; no good command yet → zero torques.
    let robot = biped();
    let (mut ctrl, q0) = controller(&robot);
    let mut bad = Controller::new(robot.model.clone(), Settings::default());
    for c in ctrl.contacts() {
        let mut c2 = c.clone();
        c2.fmin = 2000.0;
        c2.fmax = 1000.0;
        bad.add_contact(c2, 0.0).unwrap();
    }
    bad.add_task(
        Box::new(PostureTask::new(&robot.model, q0.as_slice(), 10.0)),
        1.0,
    )
    .unwrap();
    let cmd = bad.step(q0.as_slice(), v.as_slice()).unwrap().clone();
    assert_eq!(cmd.status, Status::FallbackZero, "{:?}", cmd.stats);
    assert!(cmd.tau.iter().all(|t| *t == 0.0));
    // After a good tick, a failure repeats the last good command.
    let good = ctrl.step(q0.as_slice(), v.as_slice()).unwrap().clone();
    assert!(good.status.is_solved());
    let mut nan_q = q0.clone();
    nan_q[7] = f64::NAN;
    assert!(ctrl.step(nan_q.as_slice(), v.as_slice()).is_err());
    assert_eq!(
        ctrl.command().tau,
        good.tau,
        "an invalid state must leave the last command untouched"
    );
}

#[test]
fn unknown_names_are_errors() {
    let robot = biped();
    let (mut ctrl, _) = controller(&robot);
    assert!(ctrl.remove_task("nope").is_err());
    assert!(ctrl.remove_contact("nope", 0.1).is_err());
    let dup = PostureTask::new(&robot.model, robot.standing_configuration().as_slice(), 1.0);
    assert!(ctrl.add_task(Box::new(dup), 1.0).is_err());
}

/// A foot rolled onto its toe edge (its heel 5 mm up, `tasks::support`): the heel's points may
/// carry nothing (f_max = 0), and clarabel's interior-point answer, which meets that bound only
/// to its tolerance, is projected onto it before the constraint check — the command's heel
/// forces are exactly zero, the toe carries, and every constraint holds.
#[test]
fn a_rolled_foot_s_lifted_points_carry_exactly_nothing_under_clarabel() {
    let robot = biped();
    let (mut ctrl, q0) = controller(&robot);
    ctrl.settings.active_set = false;
    let v = DVector::zeros(robot.model.nv);
    ctrl.step(q0.as_slice(), v.as_slice()).unwrap();
    // Ankle pitch: the sole rotates about the ankle, toe down into the ground, heel up.
    let j = &robot.model.joints[robot.model.joint_id("l_ankle_pitch").unwrap()];
    let mut q = q0.clone();
    let heel = ctrl.contacts()[0].local_points()[2].x.abs();
    q[j.idx_q] += 0.005 / heel;
    let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap().clone();
    assert!(cmd.status.is_solved(), "{:?}", cmd.status);
    let c = &ctrl.contacts()[0];
    let lifted: Vec<usize> = (0..4).filter(|&k| c.is_lifted(k)).collect();
    assert!(!lifted.is_empty(), "the heel has lifted: {:?}", c.support());
    for k in 0..4 {
        if lifted.contains(&k) {
            assert_eq!(cmd.forces[k], Vector3::zeros(), "lifted point {k}");
        } else {
            assert!(
                cmd.forces[k].z > 1.0,
                "bearing point {k}: {}",
                cmd.forces[k].z
            );
        }
    }
    check_constraints(&ctrl, q.as_slice(), v.as_slice()).unwrap();
}
