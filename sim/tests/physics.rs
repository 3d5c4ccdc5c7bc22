//! The plant against physics (not against itself): free-flight dynamics, conservation laws,
//! resting and sliding contact, impulses, saturation, robustness.

use dynamics::{BuildOptions, Model};
use nalgebra::{DVector, Vector3};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use sim::{ContactPoint, Ground, Push, SimConfig, Simulator};

const G: f64 = 9.81;

/// A floating box of mass m and half-sizes (a, b, c) with its 4 bottom corners as contact points.
fn box_sim(mass: f64, half: [f64; 3], config: SimConfig) -> Simulator {
    let [a, b, c] = half;
    let (ixx, iyy, izz) = (
        mass / 3.0 * (b * b + c * c),
        mass / 3.0 * (a * a + c * c),
        mass / 3.0 * (a * a + b * b),
    );
    let urdf = format!(
        "<robot name=\"box\"><link name=\"box\"><inertial><mass value=\"{mass}\"/>\
         <inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{izz}\"/></inertial></link></robot>"
    );
    let model = Model::from_urdf_str(
        &urdf,
        BuildOptions {
            floating_base: true,
        },
    )
    .unwrap();
    let mut points = Vec::new();
    for (k, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .enumerate()
    {
        points.push(
            ContactPoint::at_frame(
                &model,
                &format!("c{k}"),
                "box",
                Vector3::new(sx * a, sy * b, -c),
            )
            .unwrap(),
        );
    }
    Simulator::new(model, config, points).unwrap()
}

fn place_box(sim: &mut Simulator, z: f64, rotation_y: f64) {
    let mut q = dynamics::neutral(sim.model());
    let quat = nalgebra::UnitQuaternion::from_euler_angles(0.0, rotation_y, 0.0);
    q[2] = z;
    q[3] = quat.i;
    q[4] = quat.j;
    q[5] = quat.k;
    q[6] = quat.w;
    let v = DVector::zeros(6);
    sim.set_state(q.as_slice(), v.as_slice()).unwrap();
}

fn run(sim: &mut Simulator, seconds: f64) {
    let steps = (seconds / sim.config.control_period).round() as usize;
    let na = sim.model().n_actuated();
    let zero = vec![0.0; na];
    for _ in 0..steps {
        sim.step(&zero).unwrap();
    }
}

#[test]
fn free_flight_accelerations_equal_aba_reference() {
    let path = robots::robot_file("talos", "json");
    let (mut model, doc) = dynamics::conformance::load_model(&path).unwrap();
    model.gravity = Vector3::new(0.0, 0.0, -9.81);
    let config = SimConfig {
        ground: Ground {
            height: -100.0,
            ..Ground::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config, vec![]).unwrap();
    for case in doc["cases"].as_array().unwrap() {
        let (q, v, _) = dynamics::conformance::case_state(&model, &doc, case).unwrap();
        sim.set_state(q.as_slice(), v.as_slice()).unwrap();
        let tau: Vec<f64> = case["tau_in"]
            .as_array()
            .unwrap()
            .iter()
            .skip(6)
            .map(|x| x.as_f64().unwrap())
            .collect();
        let qdd = sim.forward_dynamics(&tau).unwrap();
        let reference: Vec<f64> = case["ddq_aba"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let scale = reference.iter().map(|x| x.abs()).fold(1.0, f64::max);
        let err = qdd
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        assert!(err < 1e-9, "case {}: {err:e}", case["label"]);
    }
}

#[test]
fn zero_gravity_free_body_conserves_momentum() {
    let mut model = Model::from_urdf_file(robots::robot_file("solo12", "urdf"), true).unwrap();
    model.gravity = Vector3::zeros();
    let config = SimConfig {
        ground: Ground {
            height: -100.0,
            ..Ground::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(model, config, vec![]).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let q = dynamics::random_configuration(sim.model(), &mut rng);
    let v = DVector::from_fn(18, |_, _| rng.random_range(-1.0..1.0));
    sim.set_state(q.as_slice(), v.as_slice()).unwrap();
    let h0 = sim.momentum();
    run(&mut sim, 5.0);
    let h1 = sim.momentum();
    let scale = h0.to_vector().norm();
    let err = (h1.to_vector() - h0.to_vector()).norm() / scale;
    assert!(err < 1e-9, "momentum drift {err:e}");
}

#[test]
fn passive_pendulum_chain_keeps_its_energy() {
    let model = Model::from_urdf_file(
        robots::robot_file("double_pendulum_continuous", "urdf"),
        false,
    )
    .unwrap();
    let mut sim = Simulator::new(
        model,
        SimConfig {
            ground: Ground {
                height: -100.0,
                ..Ground::default()
            },
            ..SimConfig::default()
        },
        vec![],
    )
    .unwrap();
    sim.set_state(&[1.0, -0.5], &[0.0, 0.0]).unwrap();
    let (k0, p0) = sim.energy();
    let e0 = k0 + p0;
    // Energy scale: the swing's potential range, so that the reference point of PE does not matter.
    let mut worst = 0.0f64;
    let mut swing = 0.0f64;
    for _ in 0..10_000 {
        sim.step(&[0.0, 0.0]).unwrap();
        let (k, p) = sim.energy();
        worst = worst.max((k + p - e0).abs());
        swing = swing.max(k);
    }
    let rel = worst / swing;
    assert!(
        rel < 1e-3,
        "energy error {:.3} % of the kinetic energy range",
        rel * 100.0
    );
}

#[test]
fn box_at_rest_carries_its_weight_with_small_penetration() {
    let mass = 90.0;
    let mut sim = box_sim(mass, [0.1, 0.06, 0.05], SimConfig::default());
    place_box(&mut sim, 0.05, 0.0);
    run(&mut sim, 2.0);
    let fz: f64 = sim.mean_contact_forces().iter().map(|f| f.z).sum();
    assert!(
        (fz - mass * G).abs() / (mass * G) < 0.005,
        "normal force {fz} vs mg {}",
        mass * G
    );
    let pen = sim
        .contact_states()
        .iter()
        .map(|s| s.penetration)
        .fold(0.0, f64::max);
    assert!(pen < 2e-3 && pen > 0.0, "penetration {pen}");
}

fn slope_run(angle: f64, mu: f64, seconds: f64) -> (Simulator, f64, Vec<(f64, f64)>) {
    let cfg = SimConfig {
        ground: Ground::slope(angle, mu),
        ..SimConfig::default()
    };
    let mut sim = box_sim(10.0, [0.1, 0.1, 0.05], cfg);
    // Rest the box on the slope: rotate it with the plane, centre 5 cm above it.
    let n = Ground::slope(angle, mu).normal;
    let mut q = dynamics::neutral(sim.model());
    let quat = nalgebra::UnitQuaternion::from_euler_angles(0.0, angle, 0.0);
    let c = n * 0.0499;
    q[0] = c.x;
    q[2] = c.z;
    q[3] = quat.i;
    q[4] = quat.j;
    q[5] = quat.k;
    q[6] = quat.w;
    sim.set_state(q.as_slice(), &[0.0; 6]).unwrap();
    run(&mut sim, 0.3);
    let x0 = sim.q()[0];
    let mut trace = Vec::new();
    let steps = (seconds / 1e-3) as usize;
    for k in 0..steps {
        sim.step(&[]).unwrap();
        // Distance travelled down the slope (direction [−cos θ, 0, sin θ]... measured along x/cos).
        trace.push((k as f64 * 1e-3, (sim.q()[0] - x0) / angle.cos()));
    }
    let drift = (sim.q()[0] - x0).abs() / angle.cos();
    (sim, drift, trace)
}

#[test]
fn box_sticks_on_a_slope_below_the_friction_angle() {
    // tan 20° = 0.36 < μ = 0.6
    let (_, drift, _) = slope_run(20f64.to_radians(), 0.6, 2.0);
    assert!(drift < 1e-3, "drift {drift} m");
}

#[test]
fn box_slides_on_a_steep_slope_with_coulomb_acceleration() {
    // tan 30° = 0.577 > μ = 0.3: a = g (sin θ − μ cos θ)
    let (theta, mu) = (30f64.to_radians(), 0.3);
    let (_, _, trace) = slope_run(theta, mu, 1.0);
    let expected = G * (theta.sin() - mu * theta.cos());
    // Fit s(t) = s0 + v0 t + ½ a t² by least squares over the second half (steady sliding).
    let pts: Vec<_> = trace[trace.len() / 2..].to_vec();
    let n = pts.len() as f64;
    let (mut st, mut st2, mut st3, mut st4, mut ss, mut sts, mut st2s) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(t, s) in &pts {
        st += t;
        st2 += t * t;
        st3 += t * t * t;
        st4 += t * t * t * t;
        ss += s;
        sts += t * s;
        st2s += t * t * s;
    }
    let m = nalgebra::Matrix3::new(n, st, st2, st, st2, st3, st2, st3, st4);
    let coef = m.lu().solve(&Vector3::new(ss, sts, st2s)).unwrap();
    // Positive x is down this slope's... the box moves along −x·cos θ; take magnitudes.
    let a = 2.0 * coef[2].abs();
    assert!(
        (a - expected).abs() / expected < 0.03,
        "sliding acceleration {a:.4} vs {expected:.4}"
    );
}

#[test]
fn push_impulse_changes_momentum_by_the_impulse() {
    let cfg = SimConfig {
        ground: Ground {
            height: -100.0,
            ..Ground::default()
        },
        ..SimConfig::default()
    };
    let sim = box_sim(5.0, [0.1, 0.1, 0.1], cfg);
    let mut model = sim.model().clone();
    model.gravity = Vector3::zeros();
    let points = sim.contact_points().to_vec();
    let mut sim = Simulator::new(model, sim.config.clone(), points).unwrap();
    place_box(&mut sim, 1.0, 0.3);
    let h = sim.config.control_period / sim.config.substeps as f64;
    let force = Vector3::new(30.0, -20.0, 10.0);
    sim.add_push(Push {
        body: 0,
        point: Vector3::new(0.05, 0.0, 0.02),
        force,
        start: 0.01 + h / 2.0,
        duration: 0.1,
    });
    let p0 = sim.momentum().linear;
    run(&mut sim, 0.2);
    let dp = sim.momentum().linear - p0;
    let j = force * 0.1;
    assert!((dp - j).norm() / j.norm() < 1e-6, "Δp {dp} vs J {j}");
}

#[test]
fn dropped_box_settles_without_gaining_energy() {
    let mut sim = box_sim(20.0, [0.1, 0.1, 0.05], SimConfig::default());
    place_box(&mut sim, 0.15, 0.05);
    let (k, p) = sim.energy();
    let e0 = k + p;
    let mut peak = f64::NEG_INFINITY;
    for _ in 0..2000 {
        sim.step(&[]).unwrap();
        let (k, p) = sim.energy();
        peak = peak.max(k + p);
    }
    assert!(peak <= e0 + 1e-9, "energy rose from {e0} to {peak}");
    let (k, _) = sim.energy();
    assert!(k < 1e-4, "still moving: kinetic energy {k}");
}

#[test]
fn torques_above_the_limit_are_clipped_and_reported() {
    let model = Model::from_urdf_file(
        robots::robot_file("double_pendulum_continuous", "urdf"),
        false,
    )
    .unwrap();
    let limits = vec![2.0, 1.0];
    let cfg = SimConfig {
        actuators: sim::Actuators {
            effort_limits: Some(limits),
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(model, cfg, vec![]).unwrap();
    let report = sim.step(&[5.0, -0.5]).unwrap();
    assert_eq!(report.saturated, 1);
    assert_eq!(report.tau_applied.as_slice(), &[2.0, -0.5]);
}

/// Solo-12 (free-flying) with its four feet as contact points.
fn solo12_on_its_feet(config: SimConfig) -> Simulator {
    let model = Model::from_urdf_file(robots::robot_file("solo12", "urdf"), true).unwrap();
    let points = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
        .iter()
        .map(|foot| ContactPoint::at_frame(&model, foot, foot, Vector3::zeros()).unwrap())
        .collect();
    Simulator::new(model, config, points).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]
    #[test]
    fn random_states_and_torques_stay_finite(seed: u64) {
        let mut sim = solo12_on_its_feet(SimConfig::default());
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut q = dynamics::random_configuration(sim.model(), &mut rng);
        q[2] = rng.random_range(0.3..0.6);
        let v = DVector::from_fn(18, |_, _| rng.random_range(-2.0..2.0));
        sim.set_state(q.as_slice(), v.as_slice()).unwrap();
        for _ in 0..1000 {
            let tau: Vec<f64> = (0..12).map(|_| rng.random_range(-3.0..3.0)).collect();
            sim.step(&tau).unwrap();
        }
        prop_assert!(sim.q().iter().chain(sim.v().iter()).all(|x| x.is_finite()));
    }
}

/// Total energy of the plant: kinetic, gravity and the contact law's springs.
fn total_energy(sim: &mut Simulator) -> f64 {
    let (k, p) = sim.energy();
    k + p + sim.contact_energy()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, .. ProptestConfig::default() })]
    /// The contact law never creates energy: a passive Solo-12 (links of tens of grams, a 1 kg
    /// base) dropped onto its feet from up to 10 cm with random joint and base velocities bounces,
    /// slides and settles with its total energy (kinetic + gravity + the springs of the contact
    /// law) never more than 10⁻⁶ of the energy in play above where it was one control period
    /// before, at the plant's default step (1 ms, the contact substeps the feet ask for). What is
    /// left is the integrator's error: worst 3·10⁻¹¹ of it over 16 seeds (10⁻¹⁵, rounding, at 20
    /// substeps). The anchors are counted as the law keeps them ([`Simulator::contact_energy`]):
    /// counted stale, a foot sliding at 5 m/s when it touched down mid-period showed a spurious
    /// 1.1·10⁻³ rise (seed 8452605731215772961).
    #[test]
    fn the_contact_law_never_creates_energy(seed: u64) {
        let mut sim = solo12_on_its_feet(SimConfig::default());
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut q = dynamics::neutral(sim.model());
        for k in 7..19 {
            q[k] = rng.random_range(-0.5..0.5);
        }
        // Lowest foot 0–10 cm above the ground.
        let mut data = dynamics::Data::new(sim.model());
        dynamics::update_placements(sim.model(), &mut data, q.as_slice()).unwrap();
        let lowest = sim
            .contact_points()
            .iter()
            .map(|p| data.o_m_i[p.body].act_point(&p.point).z)
            .fold(f64::INFINITY, f64::min);
        q[2] -= lowest - rng.random_range(0.0..0.1);
        let v = DVector::from_fn(18, |i, _| {
            if i < 6 { rng.random_range(-0.5..0.5) } else { rng.random_range(-3.0..3.0) }
        });
        sim.set_state(q.as_slice(), v.as_slice()).unwrap();
        let mut before = total_energy(&mut sim);
        let scale = before.abs().max(sim.model().total_mass() * G * 0.1);
        let mut worst_rise = f64::NEG_INFINITY;
        let mut touched = false;
        for _ in 0..1000 {
            sim.step(&[0.0; 12]).unwrap();
            touched |= sim.contact_states().iter().any(|s| s.active);
            let now = total_energy(&mut sim);
            worst_rise = worst_rise.max(now - before);
            before = now;
        }
        prop_assert!(touched, "the feet never reached the ground");
        prop_assert!(
            worst_rise <= 1e-6 * scale,
            "energy rose by {worst_rise:.3e} J in a period (energy in play {scale:.3} J)"
        );
    }
}

/// RK4's amplification of the mode `z = h s`: `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`.
fn rk4_amplification(z: nalgebra::Complex<f64>) -> f64 {
    (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
}

/// Every mode the capped contact law can give a body, `m s² + d s + k = 0` with `d` up to the
/// damping cap and `k` up to the stiffness cap, is one RK4 integrates without growth at the step
/// the caps were taken for.
#[test]
fn the_stability_caps_keep_every_contact_mode_inside_rk4s_region() {
    use nalgebra::Complex;
    for &(m, h) in &[(0.02, 1e-3), (0.15, 1e-3), (2.0, 5e-4)] {
        let caps = sim::contact::StabilityLimits::for_mass(m, h, 2e7);
        let mut worst: f64 = 0.0;
        for i in 0..=60 {
            for j in 0..=60 {
                let d = caps.max_damping * i as f64 / 60.0;
                let k = caps.max_stiffness * j as f64 / 60.0;
                let disc = Complex::new(d * d - 4.0 * m * k, 0.0).sqrt();
                for root in [(-d + disc) / (2.0 * m), (-d - disc) / (2.0 * m)] {
                    worst = worst.max(rk4_amplification(root * h));
                }
            }
        }
        assert!(worst <= 1.0 + 1e-12, "m {m} h {h}: |R| {worst}");
    }
}

/// The contact substeps are the fewest that integrate the lightest foot's tangential spring
/// uncapped, `n = ⌈T √(k_t/m) / 1.5⌉`: Solo-12's feet weigh tens of grams, so n > 1, and n − 1
/// would not do. Switched off, the period is one step.
#[test]
fn contact_substeps_follow_the_lightest_foot() {
    let mut sim = solo12_on_its_feet(SimConfig::default());
    let q0 = dynamics::neutral(sim.model());
    let mut q = q0.clone();
    q[2] = 0.5;
    sim.set_state(q.as_slice(), &[0.0; 18]).unwrap();
    sim.step(&[0.0; 12]).unwrap();
    let m = sim.lightest_contact_mass();
    assert!(m > 1e-3 && m < 0.1, "Solo-12's lightest foot: {m} kg");
    let cfg = SimConfig::default();
    let omega_t = (cfg.contact.tangential_stiffness / m).sqrt();
    let n = sim.substeps_now();
    assert!(n > 1, "{n}");
    assert!(
        cfg.control_period / n as f64 * omega_t <= 1.5,
        "{n} substeps"
    );
    assert!(
        cfg.control_period / (n - 1) as f64 * omega_t > 1.5,
        "{n} substeps"
    );
    let mut off = solo12_on_its_feet(SimConfig {
        contact_substeps: false,
        ..SimConfig::default()
    });
    off.set_state(q.as_slice(), &[0.0; 18]).unwrap();
    off.step(&[0.0; 12]).unwrap();
    assert_eq!(off.substeps_now(), 1);
}
