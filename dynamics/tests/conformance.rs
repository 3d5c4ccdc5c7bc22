//! Every quantity of every case of every Pinocchio reference file at 1e-9 relative error
//! (error = max |ours − ref| / max(1, max |ref|), as the conformance README defines it).

fn check(robot: &str) {
    let path = robots::robot_file(robot, "json");
    let report = dynamics::conformance::check_file(&path).expect("reference file loads");
    assert!(report.cases >= 2, "{robot}: too few cases");
    for q in dynamics::conformance::QUANTITIES {
        let e = report
            .quantities
            .iter()
            .find(|e| e.quantity == q)
            .unwrap_or_else(|| panic!("{robot}: {q} not compared"));
        assert!(
            e.max_rel < 1e-9,
            "{robot}: {q} relative error {:.3e}",
            e.max_rel
        );
    }
}

#[test]
fn talos_matches_pinocchio() {
    check("talos");
}

#[test]
fn solo12_matches_pinocchio() {
    check("solo12");
}

#[test]
fn panda_matches_pinocchio() {
    check("panda");
}

#[test]
fn double_pendulum_continuous_matches_pinocchio() {
    check("double_pendulum_continuous");
}

#[test]
fn joint_order_is_pinocchio_order_on_talos() {
    // Talos lists torso_1_joint first in the file; Pinocchio (depth-first, names ascending) starts
    // with leg_left_1_joint.
    let m = dynamics::Model::from_urdf_file(robots::robot_file("talos", "urdf"), true).unwrap();
    assert_eq!(m.root_link, "base_link");
    assert_eq!(m.joints[1].name, "leg_left_1_joint");
    assert_eq!(m.nv, 38);
    assert_eq!(m.nq, 39);
    assert!((m.total_mass() - 90.272192).abs() < 1e-6);
}
