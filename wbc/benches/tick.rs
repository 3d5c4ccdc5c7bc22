//! Criterion benchmarks of one control tick (dynamics update + assembly + solve) on the built-in
//! biped and on Talos (TSID's balance problem: two sole contacts, CoM, posture, torso), over the
//! states of a push-recovery trial replayed in order (what a control loop sees; TSID's script times
//! the same kind of trial), with the active set (the default) and with clarabel alone; and over
//! independent random perturbed states (a stress set).

use criterion::{criterion_group, criterion_main, Criterion};
use wbc::lab::states::{push_trial_states, random_standing_states};

fn bench(c: &mut Criterion) {
    for (name, push) in [("biped", 120.0), ("talos", 100.0)] {
        let robot = robots::Robot::builtin(name).unwrap();
        let q0 = robot.standing_configuration();
        let sets = [
            (
                "closed_loop",
                push_trial_states(&robot, push, 1500).unwrap(),
            ),
            ("random", random_standing_states(&robot, 64, 2).unwrap()),
        ];
        for (set, states) in &sets {
            for (path, active_set) in [("active_set", true), ("clarabel", false)] {
                let mut ctrl =
                    wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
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
