//! The relaxed problem (issue 15, item 4): a tick whose hard problem has no solution — torque
//! limits and friction cones that together cannot hold the feet, a tilted contact whose cone
//! cannot carry the weight, a joint-limit bound that contradicts the contacts — gets a command of this tick
//! from the relaxed problem, with a status that names what was relaxed, and that command still
//! satisfies every hard row (dynamics, torque limits, force bounds, friction cones).

use nalgebra::DVector;
use robots::Robot;
use wbc::{Controller, Status};

fn biped() -> Robot {
    Robot::builtin("biped").unwrap()
}

/// `x = [q̈ | F | τ]` of the last command.
fn command_vector(ctrl: &Controller) -> Vec<f64> {
    let cmd = ctrl.command();
    let mut x: Vec<f64> = cmd.qdd.iter().copied().collect();
    for f in &cmd.forces {
        x.extend(f.iter());
    }
    x.extend(cmd.tau.iter());
    x
}

/// The command satisfies the hard rows of the (unrelaxed) problem to the checker's tolerance,
/// its torques are finite and within their limits.
fn assert_hard_rows_hold(ctrl: &Controller) {
    let x = command_vector(ctrl);
    let v = ctrl.stacked_problem().hard_violation(&x);
    assert!(v.acceptable(), "hard rows violated: {v:?}");
    let cmd = ctrl.command();
    for (t, m) in cmd.tau.iter().zip(ctrl.torque_limits()) {
        assert!(
            t.is_finite() && t.abs() <= m * (1.0 + 1e-9),
            "τ {t} over {m}"
        );
    }
}

/// The biped standing, both solvers tried, fallback to the relaxed problem on.
fn standing(robot: &Robot) -> (Controller, DVector<f64>, Vec<f64>) {
    let q0 = robot.standing_configuration();
    let ctrl = wbc::lab::scenario::balance_controller(robot, q0.as_slice(), 1e-3).unwrap();
    let v = vec![0.0; robot.model.nv];
    (ctrl, q0, v)
}

/// Torque limits alone never make a floating base's problem infeasible: with its feet held the
/// robot can still collapse (q̈ is free), carried by forces inside its cones. The hard problem
/// solves; nothing is relaxed.
#[test]
fn torque_starvation_alone_is_feasible_the_robot_may_collapse() {
    let robot = biped();
    let (mut ctrl, q0, v) = standing(&robot);
    let starved: Vec<f64> = ctrl.torque_limits().iter().map(|t| 0.01 * t).collect();
    ctrl.set_torque_limits(&starved).unwrap();
    let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
    assert_eq!(cmd.status, Status::Solved);
    assert!(
        cmd.qdd.iter().take(6).any(|a| a.abs() > 1.0),
        "the base falls"
    );
}

/// Torque- and friction-starved: 2 % torque limits and μ = 0.01. The collapse the torques
/// allow needs more friction than the cones give, so no motion holds the feet: the contact motion
/// is relaxed, the cones and torque limits are not.
#[test]
fn torque_and_friction_starved_stance_relaxes_the_contacts_only() {
    let mut robot = biped();
    for c in &mut robot.config.contacts {
        c.friction = 0.01;
    }
    let (mut ctrl, q0, v) = standing(&robot);
    let starved: Vec<f64> = ctrl.torque_limits().iter().map(|t| 0.02 * t).collect();
    ctrl.set_torque_limits(&starved).unwrap();
    ctrl.settings.relax_infeasible = false;
    let hard = ctrl.step(q0.as_slice(), &v).unwrap().status;
    assert!(
        hard.is_fallback(),
        "the hard problem must be infeasible: {hard:?}"
    );
    ctrl.settings.relax_infeasible = true;
    let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
    assert_eq!(
        cmd.status,
        Status::Relaxed {
            contact_motion: true,
            joint_limits: false
        },
        "{:?}",
        cmd.stats
    );
    assert_eq!(cmd.status.name(), "relaxed: contact motion");
    assert!(
        cmd.stats.relaxed.contact_motion > 1e-2,
        "{:?}",
        cmd.stats.relaxed
    );
    assert!(cmd.status.is_solved() && !cmd.status.is_fallback());
    assert_hard_rows_hold(&ctrl);
}

/// Tilted contact normals (30°) with μ = 0.05 and 5 % torques: the weight's share along the
/// tilted soles cannot be carried by the cones; the command relaxes the contact motion and every
/// force stays inside its (tilted) cone.
#[test]
fn friction_starved_tilted_contacts_relax_the_contact_motion_never_the_cone() {
    let mut robot = biped();
    let tilt = 30f64.to_radians();
    for c in &mut robot.config.contacts {
        c.normal = Some([0.0, -tilt.sin(), tilt.cos()]);
        c.friction = 0.05;
    }
    let (mut ctrl, q0, v) = standing(&robot);
    let starved: Vec<f64> = ctrl.torque_limits().iter().map(|t| 0.05 * t).collect();
    ctrl.set_torque_limits(&starved).unwrap();
    ctrl.settings.relax_infeasible = false;
    assert!(ctrl.step(q0.as_slice(), &v).unwrap().status.is_fallback());
    ctrl.settings.relax_infeasible = true;
    let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
    assert!(
        matches!(
            cmd.status,
            Status::Relaxed {
                contact_motion: true,
                ..
            }
        ),
        "{:?}",
        cmd.status
    );
    assert_hard_rows_hold(&ctrl);
}

#[test]
fn a_joint_bound_that_contradicts_the_contacts_is_relaxed_and_named() {
    let robot = biped();
    let (mut ctrl, q0, mut v) = standing(&robot);
    // The left knee 0.5 mrad from its lower limit, closing at 3 rad/s: the viable bound
    // asks a deceleration of ~9000 rad/s² that torque-limited legs with held feet cannot give.
    let knee = robot.model.joint_id("l_knee").unwrap();
    let j = &robot.model.joints[knee];
    let mut q = q0.clone();
    q[j.idx_q] = j.lower + 5e-4;
    v[j.idx_v] = -3.0;
    ctrl.settings.relax_infeasible = false;
    assert!(ctrl.step(q.as_slice(), &v).unwrap().status.is_fallback());
    // Relaxing it needs thousands of rad/s²: beyond `max_slack` (10) the robot is not held by
    // anything a command could trust, and the tick falls back, saying why.
    ctrl.settings.relax_infeasible = true;
    let cmd = ctrl.step(q.as_slice(), &v).unwrap();
    assert!(cmd.status.is_fallback(), "{:?}", cmd.status);
    assert_eq!(cmd.stats.solver_status, "relaxation too large");
    assert!(
        cmd.stats.relaxed.largest() > 10.0,
        "{:?}",
        cmd.stats.relaxed
    );
    // Allowed any slack, the relaxed command is applied and names what it relaxed.
    ctrl.settings.relaxation.max_slack = f64::INFINITY;
    let cmd = ctrl.step(q.as_slice(), &v).unwrap();
    assert!(
        matches!(cmd.status, Status::Relaxed { .. }),
        "{:?} {:?}",
        cmd.status,
        cmd.stats.solver_status
    );
    assert!(
        cmd.stats.relaxed.joint_limits > 1e-2 || cmd.stats.relaxed.contact_motion > 1e-2,
        "{:?}",
        cmd.stats.relaxed
    );
    // One level, so its time holds both of the tick's solves, the hard one and the relaxed one
    // (`Stats::level_us`), and lies inside the tick.
    let s = &cmd.stats;
    assert!(s.level_us[1..].iter().all(|&t| t == 0.0), "{s:?}");
    assert!(
        s.solve_us <= s.level_us[0] && s.level_us[0] <= s.assemble_us + s.solve_us,
        "{s:?}"
    );
    assert_ne!(
        cmd.status.name(),
        "relaxed",
        "the status names what was relaxed"
    );
    assert_hard_rows_hold(&ctrl);
}

#[test]
fn a_feasible_tick_is_never_relaxed() {
    let robot = biped();
    let (mut ctrl, q0, v) = standing(&robot);
    for _ in 0..5 {
        let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
        assert_eq!(cmd.status, Status::Solved);
        assert_eq!(cmd.stats.relaxed, wbc::formulation::Relaxed::default());
    }
}

#[test]
fn an_exhausted_tick_budget_returns_the_damped_last_command_flagged() {
    let robot = biped();
    let (mut ctrl, q0, v) = standing(&robot);
    ctrl.settings.active_set = false;
    let good = ctrl.step(q0.as_slice(), &v).unwrap().tau.clone();
    // A budget of 1 ns has run out before clarabel's first iteration.
    ctrl.settings.tick_budget = Some(1e-9);
    let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
    assert_eq!(cmd.status, Status::OverBudget);
    assert!(cmd.status.is_fallback());
    assert_eq!(cmd.stats.solver_status, "over budget");
    let expected = &good * wbc::controller::FALLBACK_DECAY;
    assert!((&cmd.tau - &expected).amax() < 1e-12);
    // The default budget (the control period) is ample for a standing tick on any machine we
    // run on... but the test must not depend on speed: without a budget it always solves.
    ctrl.settings.tick_budget = None;
    assert_eq!(ctrl.step(q0.as_slice(), &v).unwrap().status, Status::Solved);
}

/// An infeasible stance: what it is, the robot, the scale of its torque limits, and the state.
type Stance = (&'static str, Robot, f64, DVector<f64>, Vec<f64>);

/// The infeasible stances above.
fn infeasible_stances() -> Vec<Stance> {
    let mut starved = biped();
    for c in &mut starved.config.contacts {
        c.friction = 0.01;
    }
    let mut tilted = biped();
    let tilt = 30f64.to_radians();
    for c in &mut tilted.config.contacts {
        c.normal = Some([0.0, -tilt.sin(), tilt.cos()]);
        c.friction = 0.05;
    }
    let knee_robot = biped();
    let knee = knee_robot.model.joint_id("l_knee").unwrap();
    let j = &knee_robot.model.joints[knee];
    let mut q_knee = knee_robot.standing_configuration();
    q_knee[j.idx_q] = j.lower + 5e-4;
    let mut v_knee = vec![0.0; knee_robot.model.nv];
    v_knee[j.idx_v] = -3.0;
    let rest = |r: &Robot| (r.standing_configuration(), vec![0.0; r.model.nv]);
    let (q_s, v_s) = rest(&starved);
    let (q_t, v_t) = rest(&tilted);
    vec![
        ("torque- and friction-starved", starved, 0.02, q_s, v_s),
        ("tilted and friction-starved", tilted, 0.05, q_t, v_t),
        (
            "knee bound against the contacts",
            knee_robot,
            1.0,
            q_knee,
            v_knee,
        ),
    ]
}

/// Issue 16: the relaxed problem goes through the same active set as the hard one (its slacks
/// eliminated: `wbc/src/solvers/active_set/relaxed.rs`), and its answer is the relaxed
/// problem's optimum — the same command, to the agreement bounds of `tests/active_set.rs`, as
/// clarabel solving the relaxed problem to 1e-12. On every infeasible stance above the first
/// relaxed tick goes to clarabel (from a cold guess the active set needs more than its 24
/// rounds: measured, it stopped after 22–24) and hands its solution to the active set as the
/// guess; every tick after it is the active set's.
#[test]
fn the_relaxed_problem_is_settled_by_the_active_set_as_clarabel_solves_it_tightly() {
    const EPS: f64 = 1e-12;
    for (what, robot, scale, q, v) in infeasible_stances() {
        let (mut fast, _, _) = standing(&robot);
        let mut reference = standing(&robot).0;
        reference.settings.active_set = false;
        reference.settings.solver.tolerance = EPS;
        reference.settings.solver.iterative_refinement = true;
        reference.settings.solver.max_iter = 200;
        for ctrl in [&mut fast, &mut reference] {
            let limits: Vec<f64> = ctrl.torque_limits().iter().map(|t| scale * t).collect();
            ctrl.set_torque_limits(&limits).unwrap();
            ctrl.settings.relaxation.max_slack = f64::INFINITY;
        }
        for tick in 0..3 {
            let b = reference.step(q.as_slice(), &v).unwrap().clone();
            let a = fast.step(q.as_slice(), &v).unwrap().clone();
            assert!(matches!(b.status, Status::Relaxed { .. }), "{what}: {b:?}");
            assert_eq!(a.status, b.status, "{what}, tick {tick}");
            assert_hard_rows_hold(&fast);
            if tick == 0 {
                // clarabel's, at its default tolerance: the guess of the ticks after it.
                continue;
            }
            assert_eq!(
                a.stats.path,
                wbc::SolvePath::ActiveSet,
                "{what}, tick {tick}: {:?}",
                a.stats
            );
            let rel = |x: &[f64], y: &[f64]| {
                let s = y.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                x.iter()
                    .zip(y)
                    .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
                    / s
            };
            let dq = rel(a.qdd.as_slice(), b.qdd.as_slice());
            let unit = EPS * b.stats.objective.abs().max(1.0);
            let excess = (a.stats.objective - b.stats.objective) / unit;
            let (ra, rb) = (a.stats.relaxed, b.stats.relaxed);
            eprintln!(
                "{what}, tick {tick}: {} rounds, solve {:.0} µs (clarabel alone {:.0} µs), q̈ \
                 {dq:e}, objective {excess:.2} ε|J|, slacks {ra:?} vs {rb:?}",
                a.stats.active_set_rounds, a.stats.solve_us, b.stats.solve_us
            );
            assert!(dq <= 1e-6, "{what}: q̈ differs by {dq:e}");
            assert!(excess <= 10.0, "{what}: objective higher by {excess} ε|J|");
            let ds = (ra.contact_motion - rb.contact_motion)
                .abs()
                .max((ra.joint_limits - rb.joint_limits).abs());
            assert!(
                ds <= 1e-6 * rb.largest().max(1.0),
                "{what}: slacks {ra:?} vs {rb:?}"
            );
        }
    }
}
