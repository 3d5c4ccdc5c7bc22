//! Criterion benchmarks of one control tick (dynamics update + assembly + solve) on the built-in
//! biped and on Talos (TSID's balance problem: two sole contacts, CoM, posture, torso), over the
//! states of a push-recovery trial replayed in order (what a control loop sees; TSID's script times
//! the same kind of trial), with the active set (the default) and with clarabel alone; over
//! independent random perturbed states (a stress set); the same trial's states with the default
//! tasks split into three strict levels; and the biped's live stepping trial (a forward push of
//! 1.5 × the 0-step bound, contact switches included; the stepper's tick and the controller's
//! timed, the plant's not). `wbc bench-tick` times the same sets from the command line.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::{Duration, Instant};
use wbc::lab::states::{push_trial_states, random_standing_states};
use wbc::lab::trial::{trial_plant, StepperLoop};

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
        let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
        wbc::lab::tick_bench::split_into_levels(&mut ctrl, 3).unwrap();
        let states = &sets[0].1;
        ctrl.step(states[0].0.as_slice(), states[0].1.as_slice())
            .unwrap();
        let mut k = 0;
        c.bench_function(
            &format!("tick/{name}/closed_loop_3_levels/active_set"),
            |b| {
                b.iter(|| {
                    let (q, v) = &states[k % states.len()];
                    k += 1;
                    ctrl.step(q.as_slice(), v.as_slice()).unwrap().status
                })
            },
        );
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

/// The biped's stepping trial, restarted every 3 s: the time of `iters` ticks of the stepper and
/// the controller.
fn stepping_ticks(iters: u64) -> Duration {
    let robot = robots::Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let opts = wbc::lab::tick_bench::stepping_trial(&robot);
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
        let mut plant = trial_plant(&robot, q0.as_slice(), &opts, 1e-3).unwrap();
        let mut stepping = StepperLoop::new(&robot, &mut ctrl, &plant, opts.stepper).unwrap();
        for _ in 0..3000 {
            if done == iters {
                break;
            }
            let (q, v) = plant.sense();
            let t = Instant::now();
            stepping.update(&mut ctrl, &plant).unwrap();
            ctrl.step(q.as_slice(), v.as_slice()).unwrap();
            total += t.elapsed();
            let tau = ctrl.command().tau.clone();
            done += 1;
            plant.step(tau.as_slice()).unwrap();
        }
    }
    total
}

fn bench_stepping(c: &mut Criterion) {
    c.bench_function("tick/biped/stepping/active_set", |b| {
        b.iter_custom(stepping_ticks)
    });
}

criterion_group!(benches, bench, bench_stepping);
criterion_main!(benches);
