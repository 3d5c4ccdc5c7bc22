//! Criterion benchmarks of one control tick (dynamics update + assembly + clarabel solve) on the
//! built-in biped and on Talos (TSID's balance problem: two sole contacts, CoM, posture, torso).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use rand::{Rng, SeedableRng};

fn bench(c: &mut Criterion) {
    for name in ["biped", "talos"] {
        let robot = robots::Robot::builtin(name).unwrap();
        let q0 = robot.standing_configuration();
        let mut ctrl = wbc::cli::setup::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        // 64 perturbed standing states, cycled.
        let states: Vec<(DVector<f64>, DVector<f64>)> = (0..64)
            .map(|_| {
                let dq = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.02..0.02));
                let mut q = q0.clone();
                dynamics::integrate(&robot.model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())
                    .unwrap();
                (
                    q,
                    DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.1..0.1)),
                )
            })
            .collect();
        ctrl.step(states[0].0.as_slice(), states[0].1.as_slice())
            .unwrap();
        let mut k = 0;
        c.bench_function(&format!("tick/{name}"), |b| {
            b.iter(|| {
                let (q, v) = &states[k % states.len()];
                k += 1;
                ctrl.step(q.as_slice(), v.as_slice()).unwrap().status
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
