//! Closed-loop balance on the built-in biped: standing still, and a short push sweep whose outputs
//! are written and parse.

use nalgebra::{DVector, Vector3};
use robots::Robot;
use sim::SimConfig;

#[test]
fn standing_still_for_ten_seconds_the_com_drifts_less_than_5mm_and_the_feet_do_not_slip() {
    let robot = Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let mut plant =
        wbc::lab::scenario::simulator(&robot, q0.as_slice(), SimConfig::default(), None).unwrap();
    let feet: Vec<usize> = ["l_sole", "r_sole"]
        .iter()
        .map(|f| robot.model.frame_id(f).unwrap())
        .collect();
    let foot_positions = |plant: &sim::Simulator| -> Vec<Vector3<f64>> {
        feet.iter()
            .map(|&f| {
                dynamics::kinematics::frame_placement_of(&robot.model, plant.data(), f).translation
            })
            .collect()
    };
    let mut com0 = None;
    let mut feet0 = None;
    let mut worst_com = 0.0f64;
    let mut worst_slip = 0.0f64;
    for tick in 0..10_000 {
        let (q, v) = plant.sense();
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        assert!(cmd.status.is_solved(), "tick {tick}: {:?}", cmd.stats);
        let tau = cmd.tau.clone();
        plant.step(tau.as_slice()).unwrap();
        assert!(plant.fallen().is_none());
        let com = ctrl.data().com;
        // Reference after the first 100 ms of settling into the compliant ground.
        if tick == 100 {
            com0 = Some(com);
            feet0 = Some(foot_positions(&plant));
        }
        if let (Some(c0), Some(f0)) = (com0, feet0.as_ref()) {
            worst_com = worst_com.max((com - c0).norm());
            for (p, p0) in foot_positions(&plant).iter().zip(f0) {
                worst_slip = worst_slip.max((p - p0).xy().norm());
            }
        }
    }
    assert!(worst_com < 5e-3, "CoM drift {worst_com} m");
    assert!(worst_slip < 1e-3, "foot slip {worst_slip} m");
}

#[test]
fn a_short_sweep_writes_json_csv_and_png() {
    let robot = Robot::builtin("biped").unwrap();
    let opts = wbc::lab::sweep::SweepOptions {
        directions: 4,
        steps: 2,
        verify: 1,
        ..Default::default()
    };
    let result = wbc::lab::sweep::run_sweep(&robot, &opts, &()).unwrap();
    assert_eq!(result.directions.len(), 4);
    for d in &result.directions {
        // The floor is checked below the edge: never above it, and the edge itself when the push
        // checked below it recovered.
        let (floor, failures) = (d.floor_ns.unwrap(), d.below_failures.unwrap());
        assert!(floor <= d.survived_ns, "{d:?}");
        assert_eq!(failures == 0, floor == d.survived_ns, "{d:?}");
    }
    let dir = std::env::temp_dir().join(format!("wbc-sweep-{}", std::process::id()));
    wbc::lab::sweep::write_outputs(&result, None, &dir).unwrap();
    // The written JSON reads back, and a map with another sweep's curve beside it draws.
    let back = wbc::lab::sweep::read_result(&dir.join("sweep.json")).unwrap();
    assert_eq!(back.directions.len(), 4);
    assert_eq!(back.strategy, "ankle");
    wbc::lab::sweep::write_outputs(&result, Some(&back), &dir).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["directions"].as_array().unwrap().len(), 4);
    for d in json["directions"].as_array().unwrap() {
        for key in [
            "angle_deg",
            "survived_ns",
            "fell_ns",
            "bound_ns",
            "ratio",
            "bound_impulsive_ns",
            "ratio_impulsive",
            "bound_torque_limited_ns",
            "ratio_torque_limited",
            "steps",
            "floor_ns",
            "below_failures",
        ] {
            assert!(d[key].is_number(), "{key}");
        }
        // The biped's derived step limits give a 1-step bound above the 0-step one along the
        // feet (0° and 180°) and equal to it across them (a side step adds nothing), and the
        // ankle strategy's ratio to it below 1.
        let one_step = d["bound_one_step_ns"].as_f64().unwrap();
        let bound = d["bound_ns"].as_f64().unwrap();
        let along = d["angle_deg"].as_f64().unwrap().to_radians().cos().abs() > 0.5;
        assert!(if along {
            one_step > 1.5 * bound
        } else {
            (one_step - bound).abs() < 1e-9
        });
        assert!(d["ratio_one_step"].as_f64().unwrap() < 1.0);
        // The planar 1-step bound follows the capture point in the plane: never above the
        // bound along the push, and on the biped's axes equal to it (along the feet the same
        // step, across them no step helps either way).
        let planar = d["bound_one_step_planar_ns"].as_f64().unwrap();
        let on_axis = (d["angle_deg"].as_f64().unwrap() % 90.0).abs() < 1e-9;
        assert!(planar <= one_step * (1.0 + 1e-9) && planar >= bound * (1.0 - 1e-9));
        if on_axis {
            assert!(
                (planar - one_step).abs() <= 1e-6 * one_step,
                "{planar} {one_step}"
            );
        }
        // The finite-push bound is above the impulsive one.
        assert!(d["bound_ns"].as_f64().unwrap() > d["bound_impulsive_ns"].as_f64().unwrap());
        // The torque-limited bound is positive and never above the pendulum's.
        let tl = d["bound_torque_limited_ns"].as_f64().unwrap();
        assert!(tl > 0.0 && tl <= d["bound_ns"].as_f64().unwrap());
    }
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "angle_deg,survived_ns,fell_ns,bound_ns,ratio,bound_impulsive_ns,ratio_impulsive,\
         bound_torque_limited_ns,ratio_torque_limited,bound_one_step_ns,ratio_one_step,\
         bound_one_step_planar_ns,ratio_one_step_planar,steps,floor_ns,below_failures"
    );
    assert_eq!(lines.len(), 5);
    for l in &lines[1..] {
        assert!(
            l.split(',')
                .all(|x| x.is_empty() || x.parse::<f64>().is_ok()),
            "{l}"
        );
    }
    assert_eq!(json["strategy"], "ankle");
    let png = std::fs::read(dir.join("recovery_map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // Shards partition the directions.
    let a = wbc::lab::sweep::run_sweep(
        &robot,
        &wbc::lab::sweep::SweepOptions {
            directions: 4,
            steps: 0,
            shard: (0, 2),
            ..Default::default()
        },
        &(),
    )
    .unwrap();
    let b = wbc::lab::sweep::run_sweep(
        &robot,
        &wbc::lab::sweep::SweepOptions {
            directions: 4,
            steps: 0,
            shard: (1, 2),
            ..Default::default()
        },
        &(),
    )
    .unwrap();
    let mut angles: Vec<f64> = a
        .directions
        .iter()
        .chain(&b.directions)
        .map(|d| d.angle_deg)
        .collect();
    angles.sort_by(f64::total_cmp);
    assert_eq!(angles, vec![0.0, 90.0, 180.0, 270.0]);
}

#[test]
fn trials_with_plant_faults_run_and_name_bad_keys() {
    use wbc::lab::plant::{FrictionPatch, PlantConfig, StateNoise};
    let robot = Robot::builtin("biped").unwrap();
    let base = wbc::lab::trial::TrialOptions {
        push_force: Vector3::new(0.0, 60.0, 0.0),
        duration: 1.5,
        push_start: 0.5,
        ..Default::default()
    };
    let with = |p: PlantConfig| wbc::lab::trial::TrialOptions {
        plant: p,
        ..base.clone()
    };
    let patch = |contact: &str| PlantConfig {
        patches: vec![FrictionPatch {
            contact: contact.into(),
            friction: 0.2,
        }],
        ..PlantConfig::ideal()
    };
    let s = wbc::lab::trial::run_trial(&robot, &with(patch("left_foot")), None).unwrap();
    assert!(s.survived && s.plant_mismatch, "{s:?}");
    // Too short a run after the push to judge recovery: not judged, not claimed.
    assert_eq!(s.recovered, None);
    let faulty = PlantConfig {
        latency: 2e-3,
        effort_scale: 0.5,
        state_noise: StateNoise::typical(),
        ..PlantConfig::ideal()
    };
    let s = wbc::lab::trial::run_trial(&robot, &with(faulty), None).unwrap();
    assert!(s.survived, "{s:?}");
    let err = wbc::lab::trial::run_trial(&robot, &with(patch("nope")), None).unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
    // Plant tables: unknown keys and bad values are errors naming the key.
    let err = PlantConfig::from_toml("mass_scal = 1.1").unwrap_err();
    assert!(err.to_string().contains("mass_scal"), "{err}");
    let err = PlantConfig::from_toml("joint_friction = { coulomb = -1.0 }").unwrap_err();
    assert!(err.to_string().contains("joint_friction.coulomb"), "{err}");
    let err = PlantConfig::from_toml("[links.nope]\nmass_scale = 2.0")
        .unwrap()
        .perturbed_model(&robot.model, 0)
        .unwrap_err();
    assert!(err.to_string().contains("links.nope"), "{err}");
}

#[test]
fn a_short_soak_with_random_pushes_and_noise_has_no_failures() {
    let robot = Robot::builtin("biped").unwrap();
    let rep = wbc::lab::soak::soak(&robot, 6000, 3).unwrap();
    assert_eq!(rep.ticks, 6000);
    assert_eq!(rep.non_finite_outputs, 0);
    assert_eq!(rep.qp_failures, 0, "{rep:?}");
    assert_eq!(rep.falls, 0, "{rep:?}");
    assert!(rep.pushes >= 2);
}

#[test]
fn a_min_jerk_com_reference_is_tracked_in_closed_loop() {
    let robot = Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let mut plant =
        wbc::lab::scenario::simulator(&robot, q0.as_slice(), SimConfig::default(), None).unwrap();
    // Let the CoM task lead: the posture task only regularises.
    ctrl.task_mut("posture").unwrap().weight = 1e-3;
    let (q, v) = plant.sense();
    ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    let c0 = ctrl.data().com;
    let goal = c0 + Vector3::new(0.0, 0.03, -0.02);
    let traj = tasks::MinJerk {
        start: DVector::from_column_slice(c0.as_slice()),
        goal: DVector::from_column_slice(goal.as_slice()),
        t0: 0.1,
        duration: 1.0,
    };
    let mut r = traj.sample(0.0);
    for tick in 0..1600 {
        let t = tick as f64 * 1e-3;
        traj.sample_into(t, &mut r);
        ctrl.set_reference("com", &r).unwrap();
        let (q, v) = plant.sense();
        let tau = ctrl.step(q.as_slice(), v.as_slice()).unwrap().tau.clone();
        plant.step(tau.as_slice()).unwrap();
    }
    // The CoM task is still weighted against the posture regulariser, so the CoM may settle a little
    // short of the goal: require 90 % of the commanded shift, along it.
    let moved = ctrl.data().com - c0;
    let shift = goal - c0;
    let along = moved.dot(&shift) / shift.norm_squared();
    let across = (moved - shift * along).norm();
    assert!(along > 0.9 && along < 1.05, "moved {along:.3} of the shift");
    assert!(
        across < 0.2 * shift.norm(),
        "off the commanded direction by {across}"
    );
    // Errors: unknown task, wrong dimension (a frame task takes 3 or 6), a task without a
    // vector reference.
    let two = tasks::VectorReference::constant(DVector::zeros(2));
    assert!(ctrl.set_reference("nope", &r).is_err());
    assert!(ctrl.set_reference("com", &two).is_err());
    assert!(ctrl.set_reference("torso", &two).is_err());
    assert!(ctrl.set_reference("angular_momentum", &r).is_err());
}
