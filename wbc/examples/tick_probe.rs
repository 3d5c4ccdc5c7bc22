//! Times the control tick under solver variants, on two state sets:
//!
//! - `closed-loop`: the states of a push-recovery trial (TSID's: 1.5 s standing, a 0.1 s lateral
//!   push at 0.3 s of 100 N on Talos, 120 N on the biped), replayed in order, so the active set
//!   is warm-started from the previous tick as it is in a control loop;
//! - `random`: 400 independent perturbed standing states (±0.02 rad, ±0.1 rad/s on every joint,
//!   projected back onto the standing contacts), a stress set where nothing carries over between
//!   ticks.
//!
//! `cargo run --release -p wbc --example tick_probe -- biped|talos [closed-loop|random]` prints,
//! per variant, the median, p99 and max wall-clock tick (µs), the share of ticks the active set
//! settled, its mean rounds and the mean clarabel iterations. The README's tick tables come from it.

use std::time::Instant;
use wbc::lab::states::{push_trial_states, random_standing_states};

/// A named change to the controller settings.
type Variant = (&'static str, Box<dyn Fn(&mut wbc::Settings)>);

fn main() {
    let name = std::env::args().nth(1).unwrap_or("biped".into());
    let set = std::env::args().nth(2).unwrap_or("closed-loop".into());
    let robot = robots::Robot::builtin(&name).unwrap();
    let states = match set.as_str() {
        "closed-loop" => {
            let push = if name == "talos" { 100.0 } else { 120.0 };
            push_trial_states(&robot, push, 1500).unwrap()
        }
        "random" => random_standing_states(&robot, 400, 2).unwrap(),
        other => panic!("unknown state set '{other}' (closed-loop or random)"),
    };
    let variants: Vec<Variant> = vec![
        (
            "clarabel, defaults",
            Box::new(|s| {
                s.active_set = false;
                s.solver.iterative_refinement = true;
            }),
        ),
        ("clarabel, tuned", Box::new(|s| s.active_set = false)),
        ("active set", Box::new(|_s| {})),
        (
            "active set, no joint limits",
            Box::new(|s| s.joint_limits = false),
        ),
    ];
    let q0 = robot.standing_configuration();
    for (label, f) in variants {
        let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
        f(&mut ctrl.settings);
        let mut times = Vec::new();
        let (mut its, mut rounds, mut fast) = (0.0, 0.0, 0usize);
        for (k, (q, v)) in states.iter().enumerate() {
            let t = Instant::now();
            let c = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
            let dt = t.elapsed().as_secs_f64() * 1e6;
            if k > 0 {
                times.push(dt);
                its += c.stats.iterations as f64;
                rounds += c.stats.active_set_rounds as f64;
                fast += (c.stats.path == wbc::SolvePath::ActiveSet) as usize;
            }
        }
        times.sort_by(f64::total_cmp);
        let n = times.len() as f64;
        println!(
            "{name} {set} {label:<28} median {:>6.0} µs  p99 {:>6.0} µs  max {:>6.0} µs  \
             active set {:>5.1} % ({:.2} rounds)  clarabel {:.1} iterations",
            times[times.len() / 2],
            times[times.len() * 99 / 100],
            times[times.len() - 1],
            100.0 * fast as f64 / n,
            rounds / n,
            its / n
        );
    }
}
