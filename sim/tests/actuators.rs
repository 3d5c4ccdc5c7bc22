//! The plant's actuator and joint mismatch against closed-form answers: latency, bandwidth,
//! torque–speed curve, Coulomb and viscous friction, armature, hard joint stops, base-state bias.

use dynamics::{BuildOptions, Model};
use sim::{Actuators, SimConfig, Simulator};

/// One revolute joint about the vertical axis carrying a body of inertia `izz` about it (gravity
/// does no work on it), position limits `±limit`.
fn spinner(izz: f64, limit: f64) -> Model {
    let urdf = format!(
        "<robot name=\"spinner\"><link name=\"base\"/>\
         <link name=\"rotor\"><inertial><mass value=\"1\"/>\
         <inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"{izz}\"/></inertial></link>\
         <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"rotor\"/>\
         <axis xyz=\"0 0 1\"/><limit lower=\"{}\" upper=\"{limit}\" effort=\"10\" velocity=\"10\"/></joint></robot>",
        -limit
    );
    Model::from_urdf_str(
        &urdf,
        BuildOptions {
            floating_base: false,
        },
    )
    .unwrap()
}

fn plant(model: Model, actuators: Actuators, joint_stops: bool, v0: f64) -> Simulator {
    let cfg = SimConfig {
        actuators,
        joint_stops,
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(model, cfg, vec![]).unwrap();
    sim.set_state(&[0.0], &[v0]).unwrap();
    sim
}

#[test]
fn latency_shifts_commands_and_an_overrun_adds_to_it() {
    let mut sim = plant(
        spinner(0.1, 3.0),
        Actuators {
            latency: 2e-3,
            ..Default::default()
        },
        false,
        0.0,
    );
    let applied: Vec<f64> = (1..=5)
        .map(|k| sim.step(&[k as f64 * 0.01]).unwrap().tau_applied[0])
        .collect();
    assert_eq!(applied, vec![0.0, 0.0, 0.01, 0.02, 0.03]);
    // A command 1.5 periods late (due at 8.5 ms) holds back the next one (due at 8 ms: commands
    // arrive in the order they were computed); both arrive at 8.5 ms, and the command of 7 ms
    // (due at 9 ms) then applies from 9 ms.
    let a = sim.step_with_latency(&[1.0], 1.5e-3).unwrap().tau_applied[0];
    let b = sim.step(&[2.0]).unwrap().tau_applied[0];
    assert_eq!((a, b), (0.04, 0.05));
    let c = sim.step(&[3.0]).unwrap().tau_applied[0];
    let d = sim.step(&[4.0]).unwrap().tau_applied[0];
    let e = sim.step(&[5.0]).unwrap().tau_applied[0];
    assert_eq!((c, d, e), (0.05, 0.05, 3.0));
}

#[test]
fn bandwidth_is_a_first_order_lag() {
    let f = 20.0;
    let mut sim = plant(
        spinner(0.1, 3.0),
        Actuators {
            bandwidth_hz: Some(f),
            ..Default::default()
        },
        false,
        0.0,
    );
    for n in 1..=50 {
        let t = sim.step(&[1.0]).unwrap().tau_applied[0];
        let expected = 1.0 - (-std::f64::consts::TAU * f * n as f64 * 1e-3).exp();
        assert!(
            (t - expected).abs() < 1e-12,
            "period {n}: {t} vs {expected}"
        );
    }
}

#[test]
fn torque_speed_curve_limits_motoring_not_braking() {
    let actuators = Actuators {
        no_load_speed: Some(vec![4.0]),
        ..Default::default()
    };
    // At 1 rad/s of a 4 rad/s no-load speed, 75 % of the 10 N·m limit drives, all of it brakes.
    let mut sim = plant(spinner(0.1, 3.0), actuators.clone(), false, 1.0);
    assert!((sim.step(&[10.0]).unwrap().tau_applied[0] - 7.5).abs() < 1e-12);
    let mut sim = plant(spinner(0.1, 3.0), actuators, false, 1.0);
    assert_eq!(sim.step(&[-10.0]).unwrap().tau_applied[0], -10.0);
}

#[test]
fn coulomb_friction_stops_the_joint_without_reversing_it() {
    // I = 0.1 kg·m², F_c = 0.05 N·m: deceleration 0.5 rad/s², from 1 rad/s at rest after 2 s,
    // 1 rad travelled.
    let mut sim = plant(
        spinner(0.1, 3.0),
        Actuators {
            coulomb_friction: 0.05,
            ..Default::default()
        },
        false,
        1.0,
    );
    for _ in 0..1000 {
        sim.step(&[0.0]).unwrap();
    }
    assert!((sim.v()[0] - 0.5).abs() < 1e-3, "v(1 s) = {}", sim.v()[0]);
    for _ in 0..2000 {
        sim.step(&[0.0]).unwrap();
        assert!(sim.v()[0] >= -1e-9, "reversed: {}", sim.v()[0]);
    }
    assert!(sim.v()[0].abs() < 1e-6, "still moving: {}", sim.v()[0]);
    assert!((sim.q()[0] - 1.0).abs() < 2e-3, "travelled {}", sim.q()[0]);
}

#[test]
fn viscous_friction_and_armature_follow_their_closed_forms() {
    // I = 0.1 + armature 0.1: b = 0.1 N·m·s/rad gives v = v₀ e^{−b t / I}.
    let mut model = spinner(0.1, 3.0);
    model.joints[0].armature = 0.1;
    let mut sim = plant(
        model,
        Actuators {
            viscous_friction: 0.1,
            ..Default::default()
        },
        false,
        1.0,
    );
    for _ in 0..1000 {
        sim.step(&[0.0]).unwrap();
    }
    let expected = (-0.1f64 / 0.2).exp();
    // Friction is held over each substep (explicit), an O(h) error: 1e-3 relative at 1 ms.
    assert!(
        (sim.v()[0] - expected).abs() < 1e-3,
        "{} vs {expected}",
        sim.v()[0]
    );
}

#[test]
fn hard_joint_stops_hold_a_joint_arriving_at_speed() {
    let mut sim = plant(spinner(0.1, 0.5), Actuators::default(), true, 2.0);
    let mut peak: f64 = 0.0;
    for _ in 0..1000 {
        sim.step(&[0.5]).unwrap();
        peak = peak.max(sim.q()[0]);
    }
    // It meets the stop at v = √(2² + 2 · 5 rad/s² · 0.5 rad) = 3 rad/s. A critically damped stop
    // at ω_s = 300 rad/s overshoots by v/(e ω_s) = 3.7 mrad (+0.06 mrad static deflection under
    // the push); 20 % allowed for the 1 ms step (ω_s h = 0.3).
    let bound = 1.2 * 3.0 / (std::f64::consts::E * 300.0);
    assert!(peak < 0.5 + bound, "overshoot {} > {bound}", peak - 0.5);
    assert!(sim.q()[0] > 0.49, "bounced off: {}", sim.q()[0]);
    assert!(sim.v()[0].abs() < 1e-3);
    // Without stops the joint runs through.
    let mut free = plant(spinner(0.1, 0.5), Actuators::default(), false, 2.0);
    for _ in 0..1000 {
        free.step(&[0.5]).unwrap();
    }
    assert!(free.q()[0] > 2.0);
}

/// The fall detector judges a body by its geometry probes when it has them: a 0.2 m cube
/// dropped from rest touches with its corners (centre 0.1 m up) long before its origin comes
/// within the 2 cm origin clearance.
#[test]
fn a_body_is_fallen_when_its_geometry_touches_not_its_origin() {
    let urdf = "<robot name=\"cube\"><link name=\"cube\"><inertial><mass value=\"1\"/>\
        <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link></robot>";
    let model = Model::from_urdf_str(
        urdf,
        BuildOptions {
            floating_base: true,
        },
    )
    .unwrap();
    let drop = |probes: bool| {
        let mut sim = Simulator::new(model.clone(), SimConfig::default(), vec![]).unwrap();
        if probes {
            let corners = (0..8)
                .map(|k| {
                    let s = |b: usize| if k & b == 0 { -0.1 } else { 0.1 };
                    nalgebra::Vector3::new(s(1), s(2), s(4))
                })
                .collect();
            sim.set_body_probes(vec![corners]);
        }
        sim.set_state(&[0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0], &[0.0; 6])
            .unwrap();
        for _ in 0..2000 {
            sim.step(&[]).unwrap();
            if sim.fallen().is_some() {
                return sim.q()[2];
            }
        }
        f64::NAN
    };
    let (with, without) = (drop(true), drop(false));
    assert!(
        (with - 0.102).abs() < 0.01,
        "fallen at centre height {with}"
    );
    assert!(without < 0.02, "fallen at centre height {without}");
}
