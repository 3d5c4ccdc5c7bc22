//! Criterion benchmarks of one control tick (dynamics update + assembly + solve) on the built-in
//! biped and on Talos (TSID's balance problem: two sole contacts, CoM, posture, torso), over the
//! states of a push-recovery trial replayed in order (what a control loop sees; TSID's script times
//! the same kind of trial), with the active set (the default) and with clarabel alone; and over
//! independent random perturbed states (a stress set).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};

type States = Vec<(DVector<f64>, DVector<f64>)>;

/// The sensed states of a 1.5 s trial with a 0.1 s lateral push at 0.3 s.
fn closed_loop_states(robot: &robots::Robot, push: f64) -> States {
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::cli::setup::balance_controller(robot, q0.as_slice(), 1e-3).unwrap();
    let config = sim::SimConfig {
        control_period: 1e-3,
        ..sim::SimConfig::default()
    };
    let mut plant = wbc::cli::setup::simulator(robot, q0.as_slice(), config, None).unwrap();
    let fid = robot.model.frame_id(&robot.config.torso_frame).unwrap();
    let frame = &robot.model.frames[fid];
    plant.add_push(sim::Push {
        body: frame.parent.unwrap(),
        point: frame.placement.translation,
        force: Vector3::new(0.0, push, 0.0),
        start: 0.3,
        duration: 0.1,
    });
    (0..1500)
        .map(|_| {
            let (q, v) = plant.sense();
            let tau = ctrl.step(q.as_slice(), v.as_slice()).unwrap().tau.clone();
            plant.step(tau.as_slice()).unwrap();
            (q, v)
        })
        .collect()
}

/// 64 independent perturbed standing states (±0.02 rad, ±0.1 rad/s on every joint).
fn random_states(robot: &robots::Robot) -> States {
    let q0 = robot.standing_configuration();
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    (0..64)
        .map(|_| {
            let dq = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.02..0.02));
            let mut q = q0.clone();
            dynamics::integrate(&robot.model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())
                .unwrap();
            let v = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.1..0.1));
            (q, v)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    for (name, push) in [("biped", 120.0), ("talos", 100.0)] {
        let robot = robots::Robot::builtin(name).unwrap();
        let q0 = robot.standing_configuration();
        let sets = [
            ("closed_loop", closed_loop_states(&robot, push)),
            ("random", random_states(&robot)),
        ];
        for (set, states) in &sets {
            for (path, active_set) in [("active_set", true), ("clarabel", false)] {
                let mut ctrl =
                    wbc::cli::setup::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
                ctrl.settings.active_set = active_set;
                ctrl.step(states[0].0.as_slice(), states[0].1.as_slice())
                    .unwrap();
                let mut k = 0;
                c.bench_function(&format!("tick/{name}/{set}/{path}"), |b| {
                    b.iter(|| {
                        let (q, v) = &states[k % states.len()];
                        k += 1;
                        ctrl.step(q.as_slice(), v.as_slice()).unwrap().status
                    })
                });
            }
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
