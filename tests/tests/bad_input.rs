//! Bad input never produces NaN torques: the controller under bad states and ill-posed problems.

use nalgebra::DVector;

#[test]
fn the_controller_rejects_or_survives_bad_states_without_nan_torques() {
    let robot = robots::Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let nv = robot.model.nv;
    let v0 = DVector::zeros(nv);
    let mut states: Vec<(DVector<f64>, DVector<f64>)> = Vec::new();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut q = q0.clone();
        q[9] = bad;
        states.push((q, v0.clone()));
        let mut v = v0.clone();
        v[3] = bad;
        states.push((q0.clone(), v));
    }
    // A quaternion that is not unit, a zero quaternion, wrong lengths.
    let mut q = q0.clone();
    q[6] = 3.0;
    states.push((q, v0.clone()));
    let mut q = q0.clone();
    q.as_mut_slice()[3..7].copy_from_slice(&[0.0; 4]);
    states.push((q, v0.clone()));
    // Far outside the joint limits, upside down, huge velocities.
    let mut q = q0.clone();
    for i in 7..q.len() {
        q[i] = 10.0;
    }
    states.push((q, v0.clone()));
    let mut q = q0.clone();
    q[3] = 1.0;
    q[6] = 0.0;
    states.push((q, v0.clone()));
    states.push((q0.clone(), DVector::from_element(nv, 50.0)));
    let mut statuses = std::collections::BTreeMap::new();
    for (q, v) in &states {
        match ctrl.step(q.as_slice(), v.as_slice()) {
            Ok(cmd) => {
                let cmd = cmd.clone();
                assert!(cmd.tau.iter().all(|t| t.is_finite()), "non-finite torque");
                for (t, lim) in cmd.tau.iter().zip(ctrl.torque_limits().iter()) {
                    assert!(t.abs() <= *lim);
                }
                *statuses
                    .entry(format!("{:?}", ctrl.command().status))
                    .or_insert(0) += 1;
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                *statuses.entry("rejected".to_string()).or_insert(0) += 1;
            }
        }
    }
    assert_eq!(statuses["rejected"], 7, "{statuses:?}");
    let short = DVector::zeros(nv - 1);
    assert!(ctrl.step(q0.as_slice(), short.as_slice()).is_err());
}

#[test]
fn the_ill_posed_controller_campaign_never_emits_non_finite_torques() {
    let robot = robots::Robot::builtin("biped").unwrap();
    let res = wbc::lab::faults::controller_campaign(&robot, 20, 7).unwrap();
    assert_eq!(res.len(), 6);
    for r in &res {
        assert_eq!(r.non_finite_torques, 0, "{r:?}");
        assert_eq!(
            r.rejected + r.solved + r.almost_solved + r.relaxed + r.fallback_last + r.fallback_zero,
            r.ticks
        );
    }
    assert_eq!(
        res[0].solved + res[0].almost_solved,
        res[0].ticks,
        "nominal: {:?}",
        res[0]
    );
    assert!(res[5].rejected > 0, "bad states are rejected: {:?}", res[5]);
}
