//! Defects found in the review of the first layout, each with the test that failed before its
//! fix: the cached conic program must follow every change that alters its sparsity (joint
//! limits, solver options, the frames of the contacts), and campaign errors are errors, not falls.

use integration_tests::check_constraints;
use nalgebra::DVector;
use robots::Robot;
use tasks::{Contact, ContactShape};
use wbc::{Controller, SolvePath, Status};

/// The biped's balance controller with clarabel solving every tick, and its standing state.
fn clarabel_controller() -> (Robot, Controller, DVector<f64>, DVector<f64>) {
    let robot = Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    ctrl.settings.active_set = false;
    let v = DVector::from_element(robot.model.nv, 0.05);
    (robot, ctrl, q0, v)
}

#[test]
fn toggling_joint_limits_after_the_first_tick_rebuilds_the_program() {
    let (_, mut ctrl, q, v) = clarabel_controller();
    for joint_limits in [false, true, false, true] {
        ctrl.settings.joint_limits = joint_limits;
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        assert_eq!(cmd.status, Status::Solved, "joint limits {joint_limits}");
        assert_eq!(cmd.stats.path, SolvePath::Clarabel);
        check_constraints(&ctrl, q.as_slice(), v.as_slice())
            .unwrap_or_else(|e| panic!("joint limits {joint_limits}: {e}"));
        let st = ctrl.stacked_problem();
        assert_eq!(st.layout.joint_limits, joint_limits);
        if joint_limits {
            let cmd = ctrl.command();
            for i in 0..st.layout.na {
                let a = cmd.qdd[st.layout.actuated_dof(i)];
                let (lo, hi) = (st.qdd_lo[i], st.qdd_hi[i]);
                assert!(a >= lo - 1e-5 * lo.abs().max(1.0) && a <= hi + 1e-5 * hi.abs().max(1.0));
            }
        }
    }
}

#[test]
fn a_changed_solver_option_takes_effect_after_the_first_tick() {
    let (_, mut ctrl, q, v) = clarabel_controller();
    let first = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    assert_eq!(first.status, Status::Solved);
    assert!(first.stats.iterations > 2, "{}", first.stats.iterations);
    // Two interior-point iterations cannot solve this problem: the new limit must be obeyed.
    ctrl.settings.solver.max_iter = 2;
    let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    assert!(cmd.stats.iterations <= 2, "{}", cmd.stats.iterations);
    assert_eq!(cmd.status, Status::FallbackLastCommand);
    assert!(cmd.tau.iter().all(|t| t.is_finite()));
    ctrl.settings.solver.max_iter = 60;
    assert_eq!(
        ctrl.step(q.as_slice(), v.as_slice()).unwrap().status,
        Status::Solved
    );
}

#[test]
fn contacts_re_added_under_their_names_on_other_bodies_get_their_own_pattern() {
    let (_, mut ctrl, q, v) = clarabel_controller();
    assert!(ctrl
        .step(q.as_slice(), v.as_slice())
        .unwrap()
        .status
        .is_solved());
    // The same names, order and point counts, on swapped feet: each point's Jacobian columns are
    // now the other leg's.
    let [left, right] = [0, 1].map(|k| ctrl.contacts()[k].clone());
    assert_eq!(
        (left.name.as_str(), right.name.as_str()),
        ("left_foot", "right_foot")
    );
    ctrl.remove_contact("left_foot", 0.0).unwrap();
    ctrl.remove_contact("right_foot", 0.0).unwrap();
    for (name, frame) in [("left_foot", right.frame), ("right_foot", left.frame)] {
        let shape = ContactShape::Surface(left.local_points().to_vec());
        let model = ctrl.model().clone();
        ctrl.add_contact(
            Contact::new(&model, name, frame, shape, 0.8, 0.0, 1500.0),
            0.0,
        )
        .unwrap();
    }
    let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    assert!(cmd.status.is_solved(), "{:?}", cmd.status);
    check_constraints(&ctrl, q.as_slice(), v.as_slice()).unwrap();
}

#[test]
fn a_fault_campaign_whose_trial_cannot_run_is_an_error_not_a_fall() {
    let robot = Robot::builtin("biped").unwrap();
    let faults = vec![(
        "a patch under a foot the robot does not have",
        wbc::lab::trial::TrialOptions {
            plant: wbc::lab::plant::PlantConfig {
                patches: vec![wbc::lab::plant::FrictionPatch {
                    contact: "no_such_foot".into(),
                    friction: 0.2,
                }],
                ..Default::default()
            },
            ..Default::default()
        },
    )];
    let err = wbc::lab::faults::run_faults(&robot, 1, 0.5, faults).unwrap_err();
    assert!(err.to_string().contains("no_such_foot"), "{err}");
}

#[test]
fn a_contact_on_a_frame_fixed_to_the_world_is_an_error_naming_it() {
    // A fixed-base arm: its root link's frame is attached to the world.
    let model = dynamics::Model::from_urdf_str(
        robots::course::ARM_2R_URDF,
        dynamics::BuildOptions::default(),
    )
    .unwrap();
    let base = model
        .frames
        .iter()
        .position(|f| f.parent.is_none())
        .unwrap();
    let mut ctrl = Controller::new(model.clone(), wbc::Settings::default());
    let c = Contact::new(&model, "base", base, ContactShape::Point, 0.8, 0.0, 100.0);
    let err = ctrl.add_contact(c, 0.0).unwrap_err();
    assert!(err.to_string().contains(&model.frames[base].name), "{err}");
}
