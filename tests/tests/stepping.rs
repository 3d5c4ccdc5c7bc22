//! Reactive stepping in the closed loop (`wbc::lab::stepping`): pushes beyond the ankle
//! strategy's reach recovered by a step, on the built-in biped (derived step limits) and on
//! Talos (its config's `[stepping]` table); a second push during the swing moves the landing
//! and is recovered (step adjustment); the landings stay inside the step limits and the soles
//! never intersect; a push the ankle holds is not stepped on; every tick of a stepping trial
//! solves; the recording shows the footsteps.

use nalgebra::{Vector2, Vector3};
use robots::Robot;
use wbc::lab::stepping::{SoftLanding, StepperSettings};
use wbc::lab::trial::{run_trial, LaterPush, Strategy, TrialOptions, TrialSummary};

/// A 0.1 s push through the CoM at `angle_deg` of `ratio` times the direction's finite-push
/// 0-step bound, from 0.5 s, judged 3 s after it ends.
fn push(robot: &Robot, angle_deg: f64, ratio: f64, strategy: Strategy) -> TrialSummary {
    push_with(
        robot,
        angle_deg,
        ratio,
        strategy,
        StepperSettings::default(),
    )
}

/// [`push`] with the stepper's `settings`.
fn push_with(
    robot: &Robot,
    angle_deg: f64,
    ratio: f64,
    strategy: Strategy,
    settings: StepperSettings,
) -> TrialSummary {
    let a = angle_deg.to_radians();
    let dir = Vector2::new(a.cos(), a.sin());
    let bound = wbc::lab::bounds::standing_bounds(robot, &dir, 0.1).finite_push;
    let f = ratio * bound / 0.1;
    let opts = TrialOptions {
        push_force: Vector3::new(f * dir.x, f * dir.y, 0.0),
        push_start: 0.5,
        duration: 3.6,
        strategy,
        stepper: settings,
        ..TrialOptions::default()
    };
    run_trial(robot, &opts, None).unwrap()
}

/// The step-strategy trial recovered with exactly one step that landed where it was last
/// planned, within the 1-step bound, with at most `failures` ticks unsolved (fallbacks), and the
/// tick stayed an active-set tick through the contact switches: #16's floor of 98 % of the ticks
/// settled (measured 99.6–99.9 % on these four trials; 93 % and 26 % on the biped's and Talos's
/// forward trials before a collapsed point's apex was taken as always dual-feasible).
fn assert_one_step_recovery(robot: &Robot, s: &TrialSummary, failures: usize) {
    let limits = robot.step_limits().expect("a biped's step limits");
    let peak_descent = (0..=1000)
        .map(|i| {
            wbc::lab::stepping::swing::lift_profile(i as f64 / 1000.0)
                .1
                .abs()
        })
        .fold(0.0, f64::max)
        * limits.lift_height
        / limits.swing_time;
    assert_eq!(
        s.recovered,
        Some(true),
        "{:?} {:?}",
        s.fall_reason,
        s.recovery
    );
    assert_eq!(s.strategy, "step");
    assert_eq!(s.steps.len(), 1, "{:?}", s.steps);
    let st = &s.steps[0];
    let landed = st.landed_xy.expect("the step landed");
    let miss = (landed[0] - st.planned_xy[0]).hypot(landed[1] - st.planned_xy[1]);
    // The swing task tracks its reference within a few centimetres at touchdown.
    assert!(miss < 0.03, "landed {miss} m from the plan");
    let swing = st.touchdown_s.unwrap() - st.liftoff_s;
    assert!((0.2..0.45).contains(&swing), "swing of {swing} s");
    // The sole meets the ground descending, slower than its reference's fastest descent
    // (`h max|b'| / T`, 0.49 m/s on the biped, 0.51 on Talos): a foot that lags its reference
    // catches up on the way down (measured 0.19–0.38 m/s; a soft landing meets #17's 0.1 m/s,
    // `a_soft_landing_puts_the_sole_on_its_plan_slowly`).
    let impact = st.impact_speed_mps.expect("the impact was sensed");
    assert!(
        impact > 0.0 && impact < peak_descent,
        "impact at {impact} m/s"
    );
    assert!(s.push.impulse_ns < s.bounds_ns.one_step.unwrap());
    assert!(
        s.qp_failures <= failures,
        "{} unsolved ticks",
        s.qp_failures
    );
    // Recovered means at rest with no stance point slid more than 1 cm (each stretch on the
    // ground, the stepping foot's after its touchdown).
    assert!(s.recovery.max_slip_m <= 0.01);
    assert!(
        s.active_set_share >= 0.98,
        "{:.4} of the ticks settled by the active set",
        s.active_set_share
    );
}

/// The step's planned landing is inside the robot's reach (`StepLimits::ellipse_norm` ≤ 1
/// about the swing foot's home `(0, ±w₀)` in the frame of the stance sole the landing was last
/// planned beside, `StepRecord::stance_xy` and `stance_heading_rad`: the planner keeps it on or
/// inside the ellipse, so only rounding separates the norm from 1), and where the sole landed the
/// two soles do not intersect and are no closer across than `min_step_width` less the 3 cm
/// landing tolerance of [`assert_one_step_recovery`].
fn assert_landing_within_limits(robot: &Robot, s: &TrialSummary) {
    let limits = robot.step_limits().expect("a biped's step limits");
    let st = &s.steps[0];
    let size = robot
        .config
        .contacts
        .iter()
        .find(|c| c.name == *st.foot)
        .map(|c| {
            // A rectangle's size, or the extent of the sole's points (a sole from its collision
            // geometry) in the contact frame.
            c.size.unwrap_or_else(|| robots::xy_extent(&c.points()))
        })
        .expect("a stepping sole");
    let (c, h) = (Vector2::from(st.stance_xy), st.stance_heading_rad);
    let (forward, left) = (
        Vector2::new(h.cos(), h.sin()),
        Vector2::new(-h.sin(), h.cos()),
    );
    let local = |p: [f64; 2]| {
        let d = Vector2::from(p) - c;
        (d.dot(&forward), d.dot(&left))
    };
    let (x, y) = local(st.planned_xy);
    let side = y.signum();
    let norm = limits.ellipse_norm([x, (y - side * limits.geometry.standing_width) * side]);
    assert!(
        norm <= 1.0 + 1e-9,
        "planned landing {:?} outside the reach ({norm})",
        st.planned_xy
    );
    let (along, across) = local(st.landed_xy.unwrap());
    let (along, across) = (along.abs(), across * side);
    assert!(
        across >= limits.min_step_width - 0.03,
        "the soles {across} m apart across (least {})",
        limits.min_step_width
    );
    assert!(
        across >= size[1] || along >= size[0],
        "the soles intersect: {across} m across, {along} m along"
    );
}

#[test]
fn beyond_the_ankles_bound_the_biped_recovers_forward_and_backward_by_one_step() {
    let biped = Robot::builtin("biped").unwrap();
    for angle in [0.0, 180.0] {
        let ankle = push(&biped, angle, 1.5, Strategy::Ankle);
        assert_ne!(
            ankle.recovered,
            Some(true),
            "{angle}°: the ankle holds 1.5 bounds?"
        );
        assert!(ankle.steps.is_empty());
        let step = push(&biped, angle, 1.5, Strategy::Step);
        assert_one_step_recovery(&biped, &step, 0);
        assert_landing_within_limits(&biped, &step);
    }
}

#[test]
fn a_push_during_the_swing_moves_the_landing_and_the_robot_recovers() {
    // Step adjustment: the landing is re-planned every tick from the measured capture point,
    // so a second push during the swing (0.4 of the 0.05 s side bound towards the swing foot's
    // side, from 0.65 s: the foot lifts off at about 0.56 s and lands at about 0.86 s) moves
    // where the foot lands, and the step still recovers the robot.
    let biped = Robot::builtin("biped").unwrap();
    let bound = wbc::lab::bounds::standing_bounds(&biped, &Vector2::x(), 0.1).finite_push;
    let trial = |later_pushes: Vec<LaterPush>| {
        let opts = TrialOptions {
            push_force: Vector3::new(1.5 * bound / 0.1, 0.0, 0.0),
            push_start: 0.5,
            duration: 3.6,
            strategy: Strategy::Step,
            later_pushes,
            ..TrialOptions::default()
        };
        run_trial(&biped, &opts, None).unwrap()
    };
    let plain = trial(Vec::new());
    let side = wbc::lab::bounds::standing_bounds(&biped, &Vector2::y(), 0.05).finite_push;
    let pushed = trial(vec![LaterPush {
        force: Vector3::new(0.0, -0.4 * side / 0.05, 0.0),
        start: 0.65,
        duration: 0.05,
    }]);
    let landed = |s: &TrialSummary| s.steps[0].landed_xy.expect("the step landed");
    assert_one_step_recovery(&biped, &plain, 0);
    assert_one_step_recovery(&biped, &pushed, 0);
    assert_landing_within_limits(&biped, &pushed);
    let (a, b) = (landed(&plain), landed(&pushed));
    // The right foot swings (y < 0); the capture point runs towards −y after the second push,
    // and the foot lands further out (measured: 11 cm, from y = −0.096 to −0.207 m).
    assert!(a[1] < 0.0, "the right foot steps");
    let moved = b[1] - a[1];
    assert!(
        moved < -0.02,
        "the landing moved {moved} m along the second push"
    );
}

#[test]
fn a_side_push_the_ankle_holds_is_not_stepped_on() {
    // Sideways a side step does worse than the ankle (the stance sole's CoP is on the far side
    // during the swing): the stepper keeps the feet where they are.
    let biped = Robot::builtin("biped").unwrap();
    let s = push(&biped, 90.0, 0.9, Strategy::Step);
    assert_eq!(s.recovered, Some(true), "{:?}", s.recovery);
    assert!(s.steps.is_empty(), "{:?}", s.steps);
}

#[test]
fn talos_recovers_one_and_a_half_bounds_forward_and_backward_by_stepping() {
    let talos = Robot::builtin("talos").unwrap();
    assert_eq!(Strategy::default_for(&talos), Strategy::Step);
    // Forward, 4 ticks early in the swing are infeasible even relaxed (the single stance sole
    // rolled on its toe edge at Talos's ankle torque limits) and fall back to the last command;
    // measured 4 forward, 0 backward.
    for (angle, failures) in [(0.0, 4), (180.0, 0)] {
        let step = push(&talos, angle, 1.5, Strategy::Step);
        assert_one_step_recovery(&talos, &step, failures);
        assert_landing_within_limits(&talos, &step);
    }
}

/// A robot nobody here tuned: the zoo's G1 (`tests/data/zoo/g1.toml`, its vendor URDF and a
/// 10-line config without a `[stepping]` table: step limits derived from its legs). Its rear
/// sole rolls onto a corner during the swing; at rest after the step its three other corners
/// must bear again (`tasks::support::REST_LANDING_SHARE`), or the CoP stays pinned at that
/// corner and the CoM runs off the support a second later (it fell at 3.86 s).
#[test]
fn the_zoos_g1_steps_out_of_one_and_a_half_bounds_forward() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo");
    let g1 = Robot::from_files(&dir.join("g1.toml"), None).unwrap();
    assert!(g1.config.stepping.is_none(), "derived step limits");
    let ankle = push(&g1, 0.0, 1.5, Strategy::Ankle);
    assert_ne!(ankle.recovered, Some(true), "the ankle holds 1.5 bounds?");
    // Judged 5.4 s after the push: the pinned CoP's drift takes a second to show, and the
    // default 3 s judged the trial recovered (its CoM then 2 cm off the support's middle and
    // accelerating).
    let bound = wbc::lab::bounds::standing_bounds(&g1, &Vector2::x(), 0.1).finite_push;
    let opts = TrialOptions {
        push_force: Vector3::new(1.5 * bound / 0.1, 0.0, 0.0),
        push_start: 0.5,
        duration: 6.0,
        strategy: Strategy::Step,
        ..TrialOptions::default()
    };
    let step = run_trial(&g1, &opts, None).unwrap();
    assert_one_step_recovery(&g1, &step, 0);
    assert_landing_within_limits(&g1, &step);
}

#[test]
fn a_stepping_trial_records_its_footsteps() {
    let biped = Robot::builtin("biped").unwrap();
    let dir = std::env::temp_dir().join(format!("wbc-steps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("steps.rrd");
    let mut rec =
        wbc::record::Recorder::create(&path.to_string_lossy(), &biped.model, &biped.urdf_text)
            .unwrap();
    let bound = wbc::lab::bounds::standing_bounds(&biped, &Vector2::x(), 0.1).finite_push;
    let opts = TrialOptions {
        push_force: Vector3::new(15.0 * bound, 0.0, 0.0),
        push_start: 0.5,
        duration: 1.5,
        strategy: Strategy::Step,
        log_every: 5,
        ..TrialOptions::default()
    };
    let s = run_trial(&biped, &opts, Some(&mut rec)).unwrap();
    rec.flush().unwrap();
    drop(rec);
    assert_eq!(s.steps.len(), 1);
    let rows = wbc::record::readback::entity_rows(&path.to_string_lossy()).unwrap();
    let n = |e: &str| rows.get(e).copied().unwrap_or(0);
    // Logged every 5th tick: the swing lasts about 0.3 s (≈ 60 rows); the landing is planned
    // from the trigger to touchdown, and the footstep is logged from touchdown to the end.
    assert!(n("/world/steps/swing_reference") >= 40, "{rows:?}");
    assert!(n("/world/steps/planned") >= 40);
    assert!(n("/world/steps/reach") >= 40);
    assert!(n("/world/steps/landed") >= 100);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn masking_the_swinging_legs_posture_lands_the_sole_nearer_its_plan() {
    // The posture task's pull toward the standing angles is most of the swing foot's lag
    // (`StepperSettings::swing_posture_share`): keeping a tenth of it on the swinging leg's
    // joints lands the 1.5 × forward step nearer its final plan (measured 9.2 mm → 4.0 mm;
    // 13.0 → 5.1 mm before the swing's horizontal window widened to 90 %), and the robot still
    // recovers.
    let biped = Robot::builtin("biped").unwrap();
    let bound = wbc::lab::bounds::standing_bounds(&biped, &Vector2::x(), 0.1).finite_push;
    let miss = |share: f64| {
        let mut opts = TrialOptions {
            push_force: Vector3::new(1.5 * bound / 0.1, 0.0, 0.0),
            push_start: 0.5,
            duration: 3.6,
            strategy: Strategy::Step,
            ..TrialOptions::default()
        };
        opts.stepper.swing_posture_share = share;
        let s = run_trial(&biped, &opts, None).unwrap();
        assert_eq!(s.recovered, Some(true), "share {share}: {:?}", s.recovery);
        let st = &s.steps[0];
        let landed = st.landed_xy.expect("the step landed");
        (landed[0] - st.planned_xy[0]).hypot(landed[1] - st.planned_xy[1])
    };
    let (whole, masked) = (miss(1.0), miss(0.1));
    assert!(
        masked < 0.6 * whole && masked < 0.006,
        "landed {masked} m from the plan with the leg's posture masked, {whole} m without"
    );
}

#[test]
fn a_soft_landing_puts_the_sole_on_its_plan_slowly() {
    // #17's touchdown: within 5 mm of the final planned point, at a normal speed below
    // 0.1 m/s, on the four 1.5 × trials (biped and Talos, forward and backward) with
    // `StepperSettings::soft_landing` at its default 0.05 m/s (measured 0.0–3.2 mm at
    // 0.04–0.09 m/s; the default stepper misses by 7.6–11.2 mm at 0.19–0.38 m/s). Each still
    // recovers with one step.
    let settings = StepperSettings {
        soft_landing: Some(SoftLanding::default()),
        ..StepperSettings::default()
    };
    for name in ["biped", "talos"] {
        let robot = Robot::builtin(name).unwrap();
        for angle in [0.0, 180.0] {
            let s = push_with(&robot, angle, 1.5, Strategy::Step, settings);
            assert_eq!(s.recovered, Some(true), "{name} {angle}°: {:?}", s.recovery);
            assert_eq!(s.steps.len(), 1, "{name} {angle}°: {:?}", s.steps);
            let st = &s.steps[0];
            let landed = st.landed_xy.expect("the step landed");
            let miss = (landed[0] - st.planned_xy[0]).hypot(landed[1] - st.planned_xy[1]);
            let impact = st.impact_speed_mps.expect("the impact was sensed");
            assert!(
                miss < 0.005,
                "{name} {angle}°: landed {miss} m from the plan"
            );
            assert!(
                impact > 0.0 && impact < 0.1,
                "{name} {angle}°: touched down at {impact} m/s"
            );
        }
    }
}

#[test]
fn a_soft_landing_out_of_range_is_refused() {
    let biped = Robot::builtin("biped").unwrap();
    for (speed, weight) in [
        (0.0, 10.0),
        (f64::NAN, 10.0),
        (0.05, 0.5),
        (0.05, f64::INFINITY),
    ] {
        let mut opts = TrialOptions {
            strategy: Strategy::Step,
            duration: 0.1,
            ..TrialOptions::default()
        };
        opts.stepper.soft_landing = Some(SoftLanding {
            touchdown_speed: speed,
            weight,
        });
        let e = run_trial(&biped, &opts, None).expect_err("refused");
        assert!(e.to_string().contains("soft_landing"), "{e}");
    }
}

#[test]
fn the_bipeds_stepping_sweep_keeps_its_figures_in_eight_directions() {
    // #17's sweep regression (`wbc push-sweep --strategy step --directions 8`), each direction
    // against the yardstick that fits it. Measured: 2.07 / 2.25 × the finite-push 0-step bound
    // forward / backward (#17's target 2.0), 0.97 / 0.95 of the 1-step bound there, 0.97 of the
    // (0-step) bound sideways, and on the diagonals 1.07–1.20 × the 0-step bound, 0.85–0.87 of
    // the planar 1-step bound (0.73 of the 1-step bound along the push, which a diagonal step
    // cannot reach: README, Stepping). #17's 0.8 holds against the fitting bound everywhere.
    let biped = Robot::builtin("biped").unwrap();
    let opts = wbc::lab::sweep::SweepOptions {
        directions: 8,
        strategy: Strategy::Step,
        ..Default::default()
    };
    let r = wbc::lab::sweep::run_sweep(&biped, &opts, &()).unwrap();
    for d in &r.directions {
        let a = d.angle_deg;
        let one_step = d.ratio_one_step.unwrap();
        let planar = d.ratio_one_step_planar.unwrap();
        // Stepping never does worse than the ankle's yardstick by more than the ankle itself
        // (0.97 of the 0-step bound in every direction).
        assert!(d.ratio >= 0.95, "{a}°: {:.3} × the 0-step bound", d.ratio);
        if a % 180.0 == 0.0 {
            assert!(d.ratio >= 2.0, "{a}°: {:.3} × the 0-step bound", d.ratio);
            assert!(one_step >= 0.9, "{a}°: {one_step:.3} of the 1-step bound");
        } else if a % 90.0 == 0.0 {
            assert!(one_step >= 0.95, "{a}°: {one_step:.3} of the 1-step bound");
        } else {
            assert!(
                planar >= 0.8,
                "{a}°: {planar:.3} of the planar 1-step bound"
            );
        }
    }
}

#[test]
fn a_sweep_s_floor_is_a_push_that_recovers_below_every_one_that_does_not() {
    // A bisection takes every push below a recovered one to recover; with stepping that does not
    // always hold (measured, `wbc push-sweep --strategy step --verify 4`: at 157.5° two of the
    // four pushes just below the 44.70 N·s edge fall, and the floor is 42.57 N·s). The floor is
    // the largest push tried below every push tried that did not recover: it recovers itself,
    // and every push the check found not recovering lies above it.
    let biped = Robot::builtin("biped").unwrap();
    let opts = wbc::lab::sweep::SweepOptions {
        strategy: Strategy::Step,
        verify: 4,
        ..Default::default()
    };
    let (d, stats) =
        wbc::lab::sweep::bisect(&biped, 157.5, &opts, &()).expect("the direction's trials run");
    assert_eq!(stats.trials, opts.steps + 1 + opts.verify, "{stats:?}");
    let (floor, failures) = (d.floor_ns.unwrap(), d.below_failures.unwrap());
    assert!(floor > 0.0 && floor <= d.survived_ns, "{d:?}");
    assert_eq!(failures == 0, floor == d.survived_ns, "{d:?}");
    let trial = |impulse: f64| {
        run_trial(
            &biped,
            &wbc::lab::sweep::direction_trial(157.5, impulse, &opts),
            None,
        )
        .unwrap()
    };
    assert_eq!(trial(floor).recovered, Some(true), "the floor {floor} N·s");
    let resolution = d.fell_ns - d.survived_ns;
    for i in 1..=opts.verify {
        let impulse = d.survived_ns - i as f64 * resolution;
        if impulse > floor {
            continue;
        }
        assert_eq!(
            trial(impulse).recovered,
            Some(true),
            "{impulse} N·s, at or below the floor {floor} N·s"
        );
    }
}
