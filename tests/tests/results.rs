//! Results that mean what they say: recovery against the finite-push bound (on a plant that is
//! not the model's twin), recovered versus survived, joint limits in closed loop, a failed
//! hierarchy level, the constraint checker on AlmostSolved answers.

use dynamics::{Data, Model};
use nalgebra::{DVector, Vector3};
use robots::Robot;
use std::path::PathBuf;
use tasks::{PostureTask, Task, TaskContext, TaskRows};
use wbc::lab::faults::{reference_mismatch, run_faults};
use wbc::lab::sweep::{direction_trial, run_sweep, SweepOptions};
use wbc::lab::trial::run_trial;
use wbc::{Controller, Settings, Status};

fn biped() -> Robot {
    Robot::builtin("biped").unwrap()
}

/// The claim of the README: on a plant with +10 % link masses, the base CoM 2 cm forward and
/// joint friction, the biped recovers (at rest 3 s after a 0.1 s push through the CoM) from
/// 0.90–1.05 × the finite-push 0-step bound of the plant in every one of 8 directions (measured
/// 0.96–0.98). Eight bisection steps from 1.5 × the bound resolve the ratio to 1.5/2⁷ = 0.012.
#[test]
fn biped_recovers_within_the_band_of_the_finite_push_bound_on_a_mismatched_plant() {
    let opts = SweepOptions {
        directions: 8,
        steps: 8,
        plant: reference_mismatch(),
        ..Default::default()
    };
    let result = run_sweep(&biped(), &opts, &()).unwrap();
    assert!(result.plant_mismatch);
    for d in &result.directions {
        assert!(
            (0.90..=1.05).contains(&d.ratio),
            "{:.0}°: recovered {:.2} N·s = {:.3} of the finite-push bound {:.2} N·s",
            d.angle_deg,
            d.survived_ns,
            d.ratio,
            d.bound_ns
        );
    }
}

/// On the model's twin, pushed through the CoM, the biped recovers 0.94–0.96 of the bound in every
/// one of 8 directions with the disturbance observer (README, "Push recovery"): held at 0.9, so
/// that a regression shows.
#[test]
fn biped_on_the_ideal_twin_recovers_at_least_0_9_of_the_finite_push_bound() {
    let opts = SweepOptions {
        directions: 8,
        steps: 6,
        ..Default::default()
    };
    let result = run_sweep(&biped(), &opts, &()).unwrap();
    for d in &result.directions {
        assert!(
            (0.90..=1.05).contains(&d.ratio),
            "{:.0}°: {:.3} of the finite-push bound",
            d.angle_deg,
            d.ratio
        );
    }
}

/// Just above the recovery limit sideways the capture point ends on the polygon's edge: the
/// robot has not fallen by 2.5 s ("survived"), and is not recovered when the run is long enough
/// to tell (it falls).
#[test]
fn a_capture_point_just_outside_the_polygon_survives_2_5_s_but_does_not_recover() {
    let robot = biped();
    let opts = SweepOptions {
        directions: 4,
        steps: 9,
        shard: (1, 4), // 90°
        plant: reference_mismatch(),
        ..Default::default()
    };
    let result = run_sweep(&robot, &opts, &()).unwrap();
    let d = &result.directions[0];
    assert_eq!(d.angle_deg, 90.0);
    // The smallest impulse found not to recover, within 0.3 % of the largest that does.
    assert!(d.fell_ns - d.survived_ns < 0.01 * d.bound_ns, "{d:?}");
    // 0.6 % above the smallest impulse that did not recover. At that impulse itself the outcome
    // is the knife edge's, decided by rounding: after a change of the kernels' summation order
    // its trial was still moving 3 s after the push (not recovered by the sweep's criterion) but
    // at rest after 6 s. Measured from 1.003 to 1.01 × it: every fact below holds (the capture
    // point 0.26–0.62 m outside at 2.5 s, fallen at 2.5–2.9 s); 1.02 × falls before 2.5 s.
    let mut trial = direction_trial(d.angle_deg, 1.006 * d.fell_ns, &opts);
    trial.duration = 2.5;
    let short = run_trial(&robot, &trial, None).unwrap();
    assert!(short.survived, "{short:?}");
    assert_eq!(short.recovered, None, "2.5 s is too short to judge");
    // The capture point reached the polygon's edge and left it, diverging slowly enough not to
    // fall by 2.5 s (pushed at the torso frame's origin, whose moment the bound does not count,
    // it was outside sooner).
    assert!(
        short.min_capture_point_margin_m < 2e-3,
        "capture point margin {}",
        short.min_capture_point_margin_m
    );
    trial.duration = 6.0;
    let long = run_trial(&robot, &trial, None).unwrap();
    assert_eq!(long.recovered, Some(false), "{:?}", long.recovery);
    assert!(!long.recovery.failed.is_empty());
}

/// The acceptance mismatch at 0.6 × the finite-push bound, 8 directions: every trial recovers.
#[test]
fn a_mismatched_plant_recovers_from_0_6_of_the_bound_in_8_directions() {
    let faults = vec![(
        "acceptance mismatch",
        wbc::lab::trial::TrialOptions {
            plant: reference_mismatch(),
            ..Default::default()
        },
    )];
    let r = &run_faults(&biped(), 8, 0.6, faults).unwrap()[0];
    assert_eq!(
        r.recovered, 8,
        "not recovered in directions {:?}",
        r.not_recovered_deg
    );
}

/// A fixed-base Panda driven by a stiff posture task towards a target 0.3 rad beyond joint 4's
/// upper limit, from rest and arriving at speed (2 rad/s towards the limit), on a plant without
/// joint stops: the viable acceleration bounds keep it within 1 mrad of the limit.
#[test]
fn a_posture_target_beyond_a_joint_limit_never_drives_the_joint_past_it() {
    let model = Model::from_urdf_file(robots::robot_file("panda", "urdf"), false).unwrap();
    let k = 3; // panda_joint4: [-3.0718, -0.0698]
    let j = model.actuated_joint(k).clone();
    assert!(j.upper.is_finite());
    for v0 in [0.0, 2.0] {
        let mut q0 = DVector::from_fn(model.nq, |i, _| {
            let jm = model.actuated_joint(i);
            0.5 * (jm.lower + jm.upper)
        });
        q0[j.idx_q] = j.upper - 0.4;
        let mut target = q0.clone();
        target[j.idx_q] = j.upper + 0.3;
        let mut ctrl = Controller::new(
            model.clone(),
            Settings {
                joint_limits: true,
                ..Settings::default()
            },
        );
        ctrl.add_task(
            Box::new(PostureTask::new(&model, target.as_slice(), 400.0)),
            1.0,
        )
        .unwrap();
        let mut plant =
            sim::Simulator::new(model.clone(), sim::SimConfig::default(), vec![]).unwrap();
        let mut v = DVector::zeros(model.nv);
        v[j.idx_v] = v0;
        plant.set_state(q0.as_slice(), v.as_slice()).unwrap();
        let mut peak = f64::NEG_INFINITY;
        for tick in 0..2000 {
            let (q, v) = plant.sense();
            let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
            assert!(cmd.status.is_solved(), "tick {tick}: {:?}", cmd.status);
            let tau = cmd.tau.clone();
            plant.step(tau.as_slice()).unwrap();
            peak = peak.max(plant.q()[j.idx_q]);
        }
        assert!(
            peak <= j.upper + 1e-3,
            "from {v0} rad/s: joint reached {peak} > {} + 1 mrad",
            j.upper
        );
        // And it did go to the limit (the bound is not simply stopping it early).
        assert!(peak > j.upper - 0.01, "from {v0} rad/s: stopped at {peak}");
    }
}

/// A level-1 task whose rows are not finite (a broken user task): level 1 cannot be solved.
struct BrokenTask {
    rows: TaskRows,
}

impl Task for BrokenTask {
    fn name(&self) -> &str {
        "broken"
    }
    fn dim(&self) -> usize {
        self.rows.b.len()
    }
    fn update(&mut self, _ctx: &TaskContext) {
        self.rows.b.fill(f64::NAN);
        self.rows.a.fill(1.0);
    }
    fn rows(&self) -> &TaskRows {
        &self.rows
    }
}

#[test]
fn a_failed_lower_level_returns_the_higher_levels_solution_and_names_the_level() {
    let model = Model::from_urdf_file(robots::robot_file("panda", "urdf"), false).unwrap();
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let q = dynamics::random_configuration(&model, &mut rng);
    let v = DVector::zeros(model.nv);
    let ee = model.frame_id("panda_hand").unwrap();
    let mut data = Data::new(&model);
    dynamics::compute_all_terms(&model, &mut data, q.as_slice(), v.as_slice()).unwrap();
    let m = dynamics::kinematics::frame_placement_of(&model, &data, ee);
    let level0 = |c: &mut Controller| {
        let hand = tasks::FrameTask::new(
            "hand",
            &model,
            ee,
            [true, true, true, false, false, false],
            m.translation + Vector3::new(0.1, -0.05, 0.05),
            m.rotation,
            100.0,
        );
        c.add_task_at_level(Box::new(hand), 1.0, 0).unwrap();
    };
    // The same level 0 alone, solved by the same solver (the active set, which solves every
    // level of a hierarchy until one does not settle).
    let mut alone = Controller::new(model.clone(), Settings::default());
    level0(&mut alone);
    let expected = alone.step(q.as_slice(), v.as_slice()).unwrap().clone();
    assert_eq!(expected.status, Status::Solved);
    let mut ctrl = Controller::new(model.clone(), Settings::default());
    level0(&mut ctrl);
    let broken = BrokenTask {
        rows: TaskRows::zeros(3, model.nv),
    };
    ctrl.add_task_at_level(Box::new(broken), 1.0, 1).unwrap();
    let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    assert_eq!(cmd.status, Status::LevelFailed { level: 1 });
    assert!(cmd.status.is_solved() && !cmd.status.is_fallback());
    assert!(cmd.status.name().contains("level 1"));
    let scale = expected.qdd.amax().max(1.0);
    assert!(
        (&cmd.qdd - &expected.qdd).amax() < 1e-9 * scale,
        "{} vs {}",
        cmd.qdd,
        expected.qdd
    );
    assert!((&cmd.tau - &expected.tau).amax() < 1e-9 * expected.tau.amax().max(1.0));
}

/// The constraint checker rejects what the solvers must not return: a vector off the dynamics,
/// outside a cone, past a torque limit; and accepts the controller's own solution.
#[test]
fn the_constraint_checker_accepts_solutions_and_names_the_violated_rows() {
    let robot = biped();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let v = vec![0.0; robot.model.nv];
    ctrl.settings.active_set = false;
    let cmd = ctrl.step(q0.as_slice(), &v).unwrap().clone();
    let st = ctrl.stacked_problem();
    let l = st.layout;
    let mut x = vec![0.0; l.n()];
    x[l.qdd()].copy_from_slice(cmd.qdd.as_slice());
    for (p, f) in cmd.forces.iter().enumerate() {
        x[l.force(p)].copy_from_slice(f.as_slice());
    }
    x[l.tau()].copy_from_slice(cmd.tau.as_slice());
    let ok = st.violation(&x);
    assert!(ok.acceptable(), "{ok:?}");
    let mut bad = x.clone();
    bad[l.tau().start] += 1.0;
    assert_eq!(st.violation(&bad).constraint, "dynamics");
    let mut bad = x.clone();
    bad[l.qdd().start] += 1.0;
    assert!(!st.violation(&bad).acceptable());
    let mut bad = x.clone();
    // A tangential force far outside point 0's cone, the dynamics kept by the free-flyer rows
    // failing as well: the worst is named.
    let f0 = l.force(0).start;
    bad[f0] += 1e4;
    assert!(!st.violation(&bad).acceptable());
    let mut bad = x.clone();
    let t0 = l.tau().start;
    bad[t0] = 10.0 * st.tau_max[0];
    assert!(!st.violation(&bad).acceptable());
    let mut nan = x;
    nan[0] = f64::NAN;
    assert!(!st.violation(&nan).acceptable());
}

/// The biped with its feet stated as a vendor URDF would allow — on the ankle-roll links, the
/// contact points from their collision boxes — stands and recovers like the built-in one.
#[test]
fn feet_from_collision_geometry_recover_like_the_sole_frames() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let robot = Robot::from_files(&dir.join("biped_from_collision.toml"), None).unwrap();
    let opts = wbc::lab::trial::TrialOptions::default();
    let vendor = run_trial(&robot, &opts, None).unwrap();
    let builtin = run_trial(&biped(), &opts, None).unwrap();
    assert_eq!(vendor.recovered, Some(true), "{:?}", vendor.recovery);
    assert_eq!(vendor.qp_failures, 0);
    assert!(
        (vendor.peak_com_error_m - builtin.peak_com_error_m).abs()
            < 1e-3 * builtin.peak_com_error_m,
        "{} vs {}",
        vendor.peak_com_error_m,
        builtin.peak_com_error_m
    );
    assert!((vendor.bounds_ns.finite_push - builtin.bounds_ns.finite_push).abs() < 1e-9);
}

/// A run of failed ticks fades the last good torques out (× 0.95 per tick) instead of driving
/// the joints with a stale torque; a solved tick resets it.
#[test]
fn consecutive_fallbacks_damp_the_last_command() {
    let robot = biped();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    ctrl.settings.active_set = false;
    let v = vec![0.0; robot.model.nv];
    let good = ctrl.step(q0.as_slice(), &v).unwrap().tau.clone();
    ctrl.settings.solver.max_iter = 1;
    for k in 1..=20 {
        let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
        assert_eq!(cmd.status, Status::FallbackLastCommand);
        let expected = &good * wbc::controller::FALLBACK_DECAY.powi(k);
        assert!((&cmd.tau - &expected).amax() < 1e-12, "tick {k}");
    }
    ctrl.settings.solver.max_iter = 60;
    assert!(ctrl.step(q0.as_slice(), &v).unwrap().status.is_solved());
}

/// Hard pushes, up to 3 × the finite-push bound, end cleanly on the three built-in robots: never
/// recovered, never a blown-up state. Nearly all end in a fall (the base low or a body on the
/// ground); Solo-12 pushed forward at 3 × slides away on its spinning legs for the whole 2.5 s
/// (a clean, not-recovered end, not a fall the detector can name), so the test asks for no
/// recovery, and for falls on the biped and Talos.
#[test]
fn hard_pushes_end_in_clean_falls() {
    for (name, directions) in [("biped", 8), ("solo12", 4), ("talos", 4)] {
        let robot = Robot::builtin(name).unwrap();
        for k in 0..directions {
            let a = std::f64::consts::TAU * k as f64 / directions as f64;
            for fraction in [1.5, 3.0] {
                let base = wbc::lab::trial::TrialOptions::default();
                let mut opts =
                    wbc::lab::faults::campaign_trial(&robot, &base, a, fraction, k as u64).unwrap();
                opts.duration = 2.5;
                let s = run_trial(&robot, &opts, None).unwrap();
                assert_ne!(
                    s.recovered,
                    Some(true),
                    "{name} {:.0}° × {fraction} recovered",
                    a.to_degrees()
                );
                assert!(
                    name == "solo12" || !s.survived,
                    "{name} {:.0}° × {fraction} survived",
                    a.to_degrees()
                );
                let reason = s.fall_reason.unwrap_or_default();
                assert!(
                    !reason.contains("non-finite"),
                    "{name} {:.0}° × {fraction}: {reason}",
                    a.to_degrees()
                );
            }
        }
    }
}

/// The CoM height and the polygon distance `d` along `u` at `model`'s standing start, from the
/// pendulum's impulsive bound `m ω d`.
fn polygon_distance(robot: &Robot, model: &Model, u: &nalgebra::Vector2<f64>) -> (f64, f64) {
    let mut data = Data::new(model);
    let q0 = robot.standing_configuration();
    dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &vec![0.0; model.nv]).unwrap();
    let z = data.com.z;
    let omega = (9.81f64 / z).sqrt();
    let b = wbc::lab::bounds::standing_bounds_of(robot, model, u, 0.0);
    (z, b.impulsive / (model.total_mass() * omega))
}

/// The torque-limited reach (`wbc::lab::actuated_reach`): where the biped's torques do not bind,
/// the program's CoP reach is the support polygon's distance (its base rows put the CoP at
/// `c + d u`); on ice it is the pendulum's friction limit `μ z` (the decelerating force
/// `m ω² d ≤ μ m g`); Go2's legs cannot carry the CoP of its front diagonals, whose reach is
/// shorter than the polygon's, and ten times the torque limits give the polygon's back.
#[test]
fn the_torque_limited_reach_is_the_polygon_the_friction_limit_or_what_the_legs_carry() {
    use wbc::lab::actuated_reach::actuated_reach;
    let biped = biped();
    let mut ice = biped.clone();
    for c in &mut ice.config.contacts {
        c.friction = 0.05;
    }
    for k in 0..8 {
        let a = std::f64::consts::FRAC_PI_4 * k as f64;
        let u = nalgebra::Vector2::new(a.cos(), a.sin());
        let (z, d) = polygon_distance(&biped, &biped.model, &u);
        let reach = actuated_reach(&biped, &biped.model, &u).unwrap();
        assert!((reach - d).abs() < 1e-6 * d.max(1.0), "{k}: {reach} vs {d}");
        let slippery = actuated_reach(&ice, &ice.model, &u).unwrap();
        assert!(0.05 * z < d);
        assert!(
            (slippery - 0.05 * z).abs() < 1e-6,
            "{k}: {slippery} vs {}",
            0.05 * z
        );
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo/go2.toml");
    let go2 = Robot::from_files(&dir, None).unwrap();
    let mut strong = go2.model.clone();
    for j in &mut strong.joints {
        j.effort_limit *= 10.0;
    }
    for deg in [45.0f64, 315.0] {
        let u = nalgebra::Vector2::new(deg.to_radians().cos(), deg.to_radians().sin());
        let (_, d) = polygon_distance(&go2, &go2.model, &u);
        let reach = actuated_reach(&go2, &go2.model, &u).unwrap();
        assert!(reach < 0.95 * d, "{deg}°: {reach} of {d}");
        let reach = actuated_reach(&go2, &strong, &u).unwrap();
        assert!((reach - d).abs() < 1e-6, "{deg}°: {reach} vs {d}");
    }
}
