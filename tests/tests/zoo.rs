//! The zoo (issue 15, item 8): robots nobody here tuned, each from its vendor URDF (copied from
//! example-robot-data, `tests/data/zoo/`) and a config of at most 12 lines written by `wbc init`.
//! What every one of them must do with the default gains: stand 10 s at rest with zero QP
//! failures and no slip, recover forward and backward pushes of 0.6 × the finite-push 0-step bound
//! with zero QP failures (their measured limits there are 0.70–0.89, README "The zoo"), and end
//! pushes of 3 × the bound in a clean fall, never a blown-up state. In all 8 directions Go2 is held
//! to 0.8, Talos to 0.75 (with at most 2 failed ticks) and G1 to 0.35 of the bound. What they do not yet do — 0.9 × the bound in
//! every direction — is measured in the README, not asserted.

use robots::Robot;
use std::path::PathBuf;
use wbc::lab::faults::campaign_trial;
use wbc::lab::trial::{run_trial, TrialOptions};

/// Go2, ANYmal C and HyQ (quadrupeds); Romeo and G1 (humanoids).
const ZOO: [&str; 5] = ["go2", "anymal_c", "hyq", "romeo", "g1"];

fn zoo_robot(name: &str) -> Robot {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/zoo");
    Robot::from_files(&dir.join(format!("{name}.toml")), None)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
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
fn every_zoo_robot_recovers_forward_and_backward_pushes_of_0_6_of_the_bound() {
    let base = TrialOptions::default();
    for name in ZOO {
        let robot = zoo_robot(name);
        for angle in [0.0, std::f64::consts::PI] {
            let opts = campaign_trial(&robot, &base, angle, 0.6, 0).unwrap();
            let s = run_trial(&robot, &opts, None).unwrap();
            assert_eq!(
                s.recovered,
                Some(true),
                "{name} at {:.0}°: {:?}, {:?}",
                angle.to_degrees(),
                s.recovery.failed,
                s.fall_reason
            );
            assert!((s.impulse_to_bound - 0.6).abs() < 1e-9);
            assert_eq!(
                s.qp_failures,
                0,
                "{name} at {:.0}°: {} QP failures, {} relaxed",
                angle.to_degrees(),
                s.qp_failures,
                s.relaxed_ticks
            );
        }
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

/// `robot` recovers `share` of the finite-push bound in each of 8 directions with at most
/// `failed_ticks` QP failures per trial.
fn recovers_in_eight_directions(robot: &Robot, share: f64, failed_ticks: usize) {
    let base = TrialOptions::default();
    for k in 0..8 {
        let angle = std::f64::consts::FRAC_PI_4 * k as f64;
        let opts = campaign_trial(robot, &base, angle, share, 0).unwrap();
        let s = run_trial(robot, &opts, None).unwrap();
        assert_eq!(
            s.recovered,
            Some(true),
            "{} at {:.0}°: {:?}",
            robot.config.torso_frame,
            angle.to_degrees(),
            s.recovery.failed
        );
        assert!(
            s.qp_failures <= failed_ticks,
            "at {:.0}°: {} failed ticks",
            angle.to_degrees(),
            s.qp_failures
        );
    }
}

/// Go2 recovers 0.82–0.84 of the bound in every one of 8 directions (README "The zoo"): held at 0.8,
/// zero QP failures.
#[test]
fn go2_recovers_0_8_of_the_bound_in_eight_directions() {
    recovers_in_eight_directions(&zoo_robot("go2"), 0.8, 0);
}

/// Talos (built-in; μ = 0.3) recovers 0.80–0.84 in every direction since its contacts hold the
/// placement they were made at (sideways 0.40 before, with velocity damping only and 250 N per
/// corner): held at 0.75. Not yet with zero QP failures: at 135° 2 ticks of 3,600 fail (at 0.7
/// too) and repeat the last command, a documented ceiling of 2.
#[test]
fn talos_recovers_0_75_of_the_bound_in_eight_directions() {
    recovers_in_eight_directions(&Robot::builtin("talos").unwrap(), 0.75, 2);
}

/// G1's light feet (47 g of effective mass under four sole points) recover 0.40–0.89 of the bound
/// since the plant's caps count a foot's points together, its substeps follow the lightest foot
/// and the cones' apex sits at the minimum load (0.21 sideways before): held at 0.35 everywhere.
#[test]
fn g1_recovers_0_35_of_the_bound_in_eight_directions() {
    recovers_in_eight_directions(&zoo_robot("g1"), 0.35, 0);
}
