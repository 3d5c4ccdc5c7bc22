//! The zoo (issue 15, item 8): robots nobody here tuned, each from its vendor URDF (copied from
//! example-robot-data, `tests/data/zoo/`) and a config of at most 12 lines written by `wbc init`.
//! What every one of them must do with the default gains: stand 10 s at rest with zero QP
//! failures and no slip, recover pushes (through the CoM) of a share of the finite-push 0-step
//! bound in each of 8 directions with zero QP failures (0.9 for Alexander, Romeo, G1 and Talos,
//! 0.8 for Go2 and ANYmal C, 0.75 for Solo-12, 0.7 for HyQ; 0.9 of the torque-limited bound for
//! ANYmal C, HyQ and Solo-12), and end pushes of 3 × the bound in a clean fall, never a blown-up
//! state. What they do not yet do — 0.9 × the pendulum's bound on the quadrupeds' diagonals, and
//! on Go2's front diagonals 0.9 of either bound — is measured in the README, not asserted.

use robots::Robot;
use std::path::PathBuf;
use wbc::lab::faults::campaign_trial;
use wbc::lab::trial::{run_trial, TrialOptions};

/// Go2, ANYmal C and HyQ (quadrupeds); Romeo, G1 and Alexander (humanoids).
const ZOO: [&str; 6] = ["go2", "anymal_c", "hyq", "romeo", "g1", "alexander"];

fn zoo_robot(name: &str) -> Robot {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo");
    Robot::from_files(&dir.join(format!("{name}.toml")), None)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Alexander's feet have no collision geometry, only a visual mesh: `wbc init` takes each sole
/// from the bottom of the vendor's `Foot.obj` (copied into the test data), and the zoo config's
/// points are exactly what it writes.
#[test]
fn alexanders_soles_are_what_wbc_init_reads_from_its_foot_mesh() {
    use robots::starter::{starter_config, StarterOptions};
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo");
    let urdf = std::fs::read_to_string(dir.join("alexander_v1.lowerBodyOnly.urdf")).unwrap();
    let opts = StarterOptions {
        meshes: robots::meshes::MeshSearch::new(None, vec![dir.join("meshes")]),
        ..Default::default()
    };
    let text = starter_config(&urdf, "alexander_v1.lowerBodyOnly.urdf", &opts).unwrap();
    let started = robots::parse_config(&text, "starter").unwrap();
    let zoo = zoo_robot("alexander");
    let feet: Vec<&str> = started.contacts.iter().map(|c| c.frame.as_str()).collect();
    assert_eq!(feet, ["LEFT_FOOT", "RIGHT_FOOT"], "{text}");
    for (a, b) in started.contacts.iter().zip(&zoo.config.contacts) {
        assert_eq!(a.points, b.points, "{text}");
    }
    assert!(text.contains("0.200 × 0.089 m"), "{text}");
}

#[test]
fn zoo_configs_are_short() {
    for name in ZOO {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo");
        let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
        assert!(
            text.lines().count() <= 30,
            "{name}: {} lines",
            text.lines().count()
        );
    }
}

#[test]
fn every_zoo_robot_stands_ten_seconds_at_rest() {
    for name in ZOO {
        let robot = zoo_robot(name);
        let opts = TrialOptions {
            push_force: nalgebra::Vector3::zeros(),
            duration: 10.0,
            ..Default::default()
        };
        let s = run_trial(&robot, &opts, None).unwrap();
        assert!(s.survived, "{name}: {:?}", s.fall_reason);
        assert_eq!(s.recovered, Some(true), "{name}: {:?}", s.recovery.failed);
        assert_eq!(s.qp_failures, 0, "{name}");
        assert!(
            s.recovery.max_slip_m < 1e-3,
            "{name}: slip {}",
            s.recovery.max_slip_m
        );
        assert!(s.recovery.com_speed_mps < 1e-3, "{name}");
    }
}

#[test]
fn pushes_of_three_times_the_bound_end_every_zoo_robot_in_a_clean_fall() {
    let base = TrialOptions::default();
    for name in ZOO {
        let robot = zoo_robot(name);
        for k in 0..4 {
            let angle = std::f64::consts::FRAC_PI_2 * k as f64;
            let mut opts = campaign_trial(&robot, &base, angle, 3.0, k).unwrap();
            opts.duration = 2.5;
            let s = run_trial(&robot, &opts, None).unwrap();
            let reason = s.fall_reason.clone().unwrap_or_default();
            assert!(!s.survived, "{name} at {:.0}° survived", angle.to_degrees());
            assert!(
                !reason.contains("non-finite"),
                "{name} at {:.0}°: {reason}",
                angle.to_degrees()
            );
        }
    }
}

/// The eight directions, 0° … 315°.
const EIGHT: [f64; 8] = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0];

/// `robot` recovers, with zero QP failures, in each of `directions` (degrees), from pushes of
/// every share of the finite-push bound on the grid 0.6, 0.7, 0.8, 0.9 up to `share`, and of
/// `share` itself: the bisection of a sweep assumes that a robot that recovers from a push
/// recovers from every smaller one, and the grid checks it.
fn recovers_up_to(robot: &Robot, directions: &[f64], share: f64) {
    recovers_against(robot, directions, share, 0, Yardstick::FinitePush);
}

/// The bound a share is of.
#[derive(Clone, Copy)]
enum Yardstick {
    /// The pendulum's finite-push 0-step bound (every CoP in the polygon reachable).
    FinitePush,
    /// The same over the CoPs the torque limits and friction allow
    /// (`wbc::lab::actuated_reach`).
    TorqueLimited,
}

/// [`recovers_up_to`] against `yardstick`, with at most `failed_ticks` QP failures per trial.
fn recovers_against(
    robot: &Robot,
    directions: &[f64],
    share: f64,
    failed_ticks: usize,
    yardstick: Yardstick,
) {
    let base = TrialOptions::default();
    let grid = [0.6, 0.7, 0.8, 0.9]
        .into_iter()
        .filter(|g| *g < share - 1e-9);
    for level in grid.chain([share]) {
        for deg in directions {
            let angle = deg.to_radians();
            let u = nalgebra::Vector2::new(angle.cos(), angle.sin());
            let b = wbc::lab::bounds::standing_bounds(robot, &u, 0.1);
            let fraction = match yardstick {
                Yardstick::FinitePush => level,
                Yardstick::TorqueLimited => level * b.torque_limited / b.finite_push,
            };
            let opts = campaign_trial(robot, &base, angle, fraction, 0).unwrap();
            let s = run_trial(robot, &opts, None).unwrap();
            assert_eq!(
                s.recovered,
                Some(true),
                "{} at {deg:.0}°, {level} of the bound: {:?}",
                robot.name,
                s.recovery.failed
            );
            assert!(
                s.qp_failures <= failed_ticks,
                "{} at {deg:.0}°, {level} of the bound: {} failed ticks",
                robot.name,
                s.qp_failures
            );
        }
    }
}

// The floors below sit under each robot's worst direction in the README's 8-direction sweep
// (`wbc push-sweep --directions 8 --steps 6`, resolution 0.023 of the bound; pushes through the
// CoM, the disturbance observer on, the rolling support on): Go2 0.84–0.96, ANYmal C 0.84–0.94,
// HyQ 0.73–0.96, Romeo 0.91–1.01, G1 0.94–0.96, Alexander 0.94–1.01, Talos 0.96–1.01, Solo-12
// 0.80–0.91. The bisection assumes that a robot that recovers from a push recovers from every
// smaller one, and the grid checks it (it found G1's front-diagonal pocket; README, "The zoo").

#[test]
fn go2_and_anymal_c_recover_0_8_of_the_bound_in_eight_directions() {
    recovers_up_to(&zoo_robot("go2"), &EIGHT, 0.8);
    recovers_up_to(&zoo_robot("anymal_c"), &EIGHT, 0.8);
}

/// G1's light feet (47 g of effective mass under four sole points) recovered 0.40 sideways before
/// the observer (pushed at the pelvis origin, 12 % above the CoM). With a lift height of 1 mm on
/// every sole — 1.0° of roll across G1's 6 cm — its front diagonals were not monotonic: at 45°
/// and 315° it recovered 0.6, 0.7 and 0.9 but fell at 0.8 (a sole held flat on its toe edge with
/// its heel just off the ground); the lift height is now a tilt across the sole's width
/// (`tasks::support::LIFT_TILT`).
#[test]
fn g1_recovers_0_9_of_the_bound_in_eight_directions() {
    recovers_up_to(&zoo_robot("g1"), &EIGHT, 0.9);
}

/// Alexander, whose soles `wbc init` took from its foot mesh. Before the viable joint bounds
/// stopped asking a rolling foot's ankle to regain viability within one period (740 rad/s²),
/// its front diagonals had two infeasible ticks from 0.6 of the bound.
#[test]
fn alexander_recovers_0_9_of_the_bound_in_eight_directions() {
    recovers_up_to(&zoo_robot("alexander"), &EIGHT, 0.9);
}

/// With zero QP failures since the rolling support: without it, one or two ticks of 3,600 on its
/// front diagonals (45°, 315°) at 0.6–0.7 of the bound were infeasible (its sole rolled while the
/// QP held it flat), and with it landing at half the lift height, one at 0.8–0.9 (a corner loaded
/// while still in the air; `tasks::support::LANDING_SHARE`).
#[test]
fn romeo_recovers_0_9_of_the_bound_in_eight_directions() {
    recovers_up_to(&zoo_robot("romeo"), &EIGHT, 0.9);
}

/// Talos (built-in; μ = 0.3). Its diagonals fell from 0.6 of the bound while the controller
/// held a sole flat that the plant had tipped onto one corner (342 of 1,038 ticks infeasible at
/// 45°); with the rolling support they recover.
#[test]
fn talos_recovers_0_9_of_the_bound_in_eight_directions() {
    recovers_up_to(&Robot::builtin("talos").unwrap(), &EIGHT, 0.9);
}

#[test]
fn solo12_recovers_0_75_of_the_bound_in_eight_directions() {
    recovers_up_to(&Robot::builtin("solo12").unwrap(), &EIGHT, 0.75);
}

/// HyQ's diagonals are the zoo's weakest directions against the pendulum's bound.
#[test]
fn hyq_recovers_0_7_of_the_bound_in_eight_directions() {
    recovers_up_to(&zoo_robot("hyq"), &EIGHT, 0.7);
}

/// Against the bound that fits a robot whose legs cannot carry every CoP of the polygon — the
/// torque-limited finite-push bound — ANYmal C, HyQ and Solo-12 recover 0.9 in every direction
/// (their sweeps: 0.91–0.95, 0.92–0.96 and 0.91–1.04); their diagonals' shortfall against the
/// pendulum's bound is what their legs can carry, not the controller.
#[test]
fn anymal_c_hyq_and_solo12_recover_0_9_of_the_torque_limited_bound_in_eight_directions() {
    for robot in [
        zoo_robot("anymal_c"),
        zoo_robot("hyq"),
        Robot::builtin("solo12").unwrap(),
    ] {
        recovers_against(&robot, &EIGHT, 0.9, 0, Yardstick::TorqueLimited);
    }
}
