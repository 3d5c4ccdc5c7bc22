//! Measures the control tick under clarabel setting variants on 400 perturbed standing states
//! (median and p99 wall-clock µs, mean iterations): `cargo run --release -p wbc --example
//! tick_probe -- biped|talos`. The README's settings table comes from it.

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use std::time::Instant;
/// A named change to the controller settings.
type Variant = (&'static str, Box<dyn Fn(&mut wbc::Settings)>);

fn main() {
    let name = std::env::args().nth(1).unwrap_or("biped".into());
    let robot = robots::Robot::builtin(&name).unwrap();
    let q0 = robot.standing_configuration();
    let variants: Vec<Variant> = vec![
        ("default", Box::new(|_s| {})),
        ("clarabel only", Box::new(|s| s.active_set = false)),
        (
            "no equilibration",
            Box::new(|s| s.solver.equilibrate = false),
        ),
        ("no joint limits", Box::new(|s| s.joint_limits = false)),
        ("tol 1e-5", Box::new(|s| s.solver.tolerance = 1e-5)),
        ("tol 1e-8", Box::new(|s| s.solver.tolerance = 1e-8)),
        (
            "refinement on",
            Box::new(|s| s.solver.iterative_refinement = true),
        ),
    ];
    for (label, f) in variants {
        let mut ctrl = wbc::cli::setup::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
        f(&mut ctrl.settings);
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let mut times = Vec::new();
        let mut its = 0.0;
        let mut fast = 0usize;
        for k in 0..400 {
            let dq = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.02..0.02));
            let mut q = q0.clone();
            dynamics::integrate(&robot.model, q0.as_slice(), dq.as_slice(), q.as_mut_slice())
                .unwrap();
            let v = DVector::from_fn(robot.model.nv, |_, _| rng.random_range(-0.1..0.1));
            let t = Instant::now();
            let c = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
            let dt = t.elapsed().as_secs_f64() * 1e6;
            if k > 0 {
                times.push(dt);
                its += c.stats.iterations as f64;
                fast += (c.stats.path == wbc::SolvePath::ActiveSet) as usize;
            }
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{name} {label:<18} median {:>6.0} µs p99 {:>6.0} µs iters {:.1} active-set {:.1} %",
            times[times.len() / 2],
            times[times.len() * 99 / 100],
            its / times.len() as f64,
            100.0 * fast as f64 / times.len() as f64
        );
    }
}
