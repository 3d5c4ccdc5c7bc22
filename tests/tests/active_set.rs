//! The exact active-set tick against clarabel solving the same conic program tightly (tolerance
//! 1e-12, iterative refinement on): on seeded campaigns of random states (each from a cold guess)
//! and along closed-loop push-recovery trials (warm-started tick to tick), wherever the active set
//! settles a tick, its command satisfies every constraint, its objective is no higher than
//! clarabel's, and clarabel's solution lies within its own tolerance of it.

use integration_tests::check_constraints;
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;
use wbc::{Command, Controller, SolvePath};

fn fast(robot: &Robot) -> Controller {
    let q0 = robot.standing_configuration();
    wbc::lab::scenario::balance_controller(robot, q0.as_slice(), 1e-3).unwrap()
}

/// Tolerances of the tight reference and of the second one used on the ticks the first does not
/// reach.
const REFERENCE_TOLERANCES: [f64; 2] = [1e-12, 1e-10];

/// The same controller, clarabel only, solved to tolerance `tol`.
fn reference(robot: &Robot, tol: f64) -> Controller {
    clarabel_only(fast(robot), tol)
}

/// `c` with clarabel alone, solved to tolerance `tol` with iterative refinement.
fn clarabel_only(mut c: Controller, tol: f64) -> Controller {
    c.settings.active_set = false;
    c.settings.solver.tolerance = tol;
    c.settings.solver.iterative_refinement = true;
    c.settings.solver.max_iter = 200;
    c
}

/// The share of ticks the active set settled must be at least `min_settled`.
fn assert_settled(what: &str, settled: usize, ticks: usize, min_settled: f64) {
    assert!(
        settled as f64 >= min_settled * ticks as f64,
        "{what}: only {settled} of {ticks} ticks settled by the active set (on every level)"
    );
}

/// The comparison of the active-set command `a` with a reference `b` solved to tolerance ε:
/// q̈'s largest difference relative to max(1, ‖q̈_b‖∞); the distance of the two points in the
/// cost's own metric, `½ Δq̈ᵀHΔq̈ + ½ w_F ‖ΔF‖²`, and the objective excess `J_a − J_b`, both in units
/// of `ε max(1, |J_b|)`; and, for the record, the forces' and torques' largest relative
/// differences.
#[derive(Clone, Copy, Debug, Default)]
struct Difference {
    qdd: f64,
    metric: f64,
    objective: f64,
    forces: f64,
    tau: f64,
}

fn difference(fast: &Controller, b: &Command, eps: f64) -> Difference {
    fn rel(x: &[f64], y: &[f64]) -> f64 {
        let scale = y.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        x.iter()
            .zip(y)
            .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
            / scale
    }
    let a = fast.command();
    let st = fast.stacked_problem();
    let dq = &a.qdd - &b.qdd;
    let mut metric = 0.5 * dq.dot(&(&st.hessian * &dq));
    for (fa, fb) in a.forces.iter().zip(&b.forces) {
        metric += 0.5 * st.force_weight * (fa - fb).norm_squared();
    }
    let unit = eps * b.stats.objective.abs().max(1.0);
    let flat =
        |f: &[Vector3<f64>]| -> Vec<f64> { f.iter().flat_map(|v| [v.x, v.y, v.z]).collect() };
    Difference {
        qdd: rel(a.qdd.as_slice(), b.qdd.as_slice()),
        metric: metric / unit,
        objective: (a.stats.objective - b.stats.objective) / unit,
        forces: rel(&flat(&a.forces), &flat(&b.forces)),
        tau: rel(a.tau.as_slice(), b.tau.as_slice()),
    }
}

/// Agreement bounds. The optimum is unique (the Hessian is positive definite on y = [q̈ | F]) and
/// the active set returns it to a KKT residual below 1e-9, so the differences are clarabel's. It
/// stops when its gap and residuals are below ε (relative), so its objective is within about
/// ε max(1, |J|) of the optimum — plus what its residual infeasibility buys: its point is feasible
/// to ~1e-13 absolute in the dynamics rows, whose multipliers (the rows' prices, ~10) make that
/// worth ~1e-12 of objective, as much as ε|J| itself. The active set's objective may not exceed
/// clarabel's by more than 10 units (`OBJECTIVE_BOUND`, the same 10× allowance for clarabel's
/// infeasibility as the metric's; measured with every corner's 1 % minimum load: 0.25 on the
/// biped's closed loop, 0.002 on Talos's). It is the bound that caught an accepted boundary cone
/// whose Newton curvature still pulled its force (10.6 units on Talos, clarabel's point feasible
/// to 2e-15; see `ActiveSet::curvature_vanishes`). By strong convexity a feasible point's
/// distance from the
/// optimum in the cost's metric, `½‖y − y*‖²_H`, is at most its objective excess, so clarabel's point
/// lies within a few ε|J| of the active set's (`METRIC_BOUND`, 10× for its residual
/// infeasibility). In that metric the force split between the corners of one sole weighs only
/// w_F = 1e-5, so forces and torques may differ by √(2·10ε|J|/w_F) (≈ 1e-6 relative at ε = 1e-12,
/// 10× more at 1e-10, as measured: recorded, not asserted separately); q̈, weighted by the tasks,
/// agrees to 1e-6 relative (scaled by √(ε/1e-12)).
const OBJECTIVE_BOUND: f64 = 10.0;
const METRIC_BOUND: f64 = 10.0;
const QDD_TOL: f64 = 1e-6;

#[derive(Default, Debug)]
struct Tally {
    ticks: usize,
    settled: usize,
    reference_failed: usize,
    loose_reference: usize,
    with_active_rows: usize,
    worst: Difference,
}

impl Tally {
    /// Compares the active-set controller's tick (`fast` just stepped at (q, v)) with the first
    /// reference that solved it (`refs` in the order of [`REFERENCE_TOLERANCES`]).
    fn add(&mut self, fast: &Controller, refs: [&Command; 2], q: &[f64], v: &[f64]) {
        self.ticks += 1;
        let a = fast.command();
        if a.stats.path != SolvePath::ActiveSet {
            return;
        }
        self.settled += 1;
        assert!(a.tau.iter().all(|t| t.is_finite()));
        check_constraints(fast, q, v).unwrap();
        // clarabel does not always reach 1e-12 (it then stops "almost solved" or fails).
        let Some(k) = refs.iter().position(|b| b.status == wbc::Status::Solved) else {
            self.reference_failed += 1;
            return;
        };
        self.loose_reference += k;
        self.with_active_rows += (a.stats.active_rows > 0) as usize;
        let eps = REFERENCE_TOLERANCES[k];
        let d = difference(fast, refs[k], eps);
        // q̈, forces and torques in units of their ε = 1e-12 scale.
        let s = (eps / REFERENCE_TOLERANCES[0]).sqrt();
        let w = &mut self.worst;
        w.qdd = w.qdd.max(d.qdd / s);
        w.metric = w.metric.max(d.metric);
        w.objective = w.objective.max(d.objective);
        w.forces = w.forces.max(d.forces / s);
        w.tau = w.tau.max(d.tau / s);
    }

    fn check(&self, what: &str, min_settled: f64) {
        eprintln!("{what}: {self:?}");
        assert_settled(what, self.settled, self.ticks, min_settled);
        assert!(
            self.reference_failed * 50 <= self.settled && self.loose_reference * 4 <= self.settled,
            "{what}: the tight reference failed on {} ticks, both on {}",
            self.loose_reference,
            self.reference_failed
        );
        let w = &self.worst;
        assert!(w.qdd <= QDD_TOL, "{what}: q̈ differs by {:e}", w.qdd);
        assert!(
            w.metric <= METRIC_BOUND,
            "{what}: the solutions are {} ε|J| apart in the cost's metric",
            w.metric
        );
        assert!(
            w.objective <= OBJECTIVE_BOUND,
            "{what}: objective higher by {} ε|J|",
            w.objective
        );
    }
}

fn random_campaign(name: &str, states: usize, seed: u64) -> Tally {
    let robot = Robot::builtin(name).unwrap();
    let q0 = robot.standing_configuration();
    let model = &robot.model;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut tally = Tally::default();
    for _ in 0..states {
        let scale = rng.random_range(0.001..0.03);
        let dq = DVector::from_fn(model.nv, |_, _| rng.random_range(-scale..scale));
        let mut q = q0.clone();
        dynamics::integrate(model, q0.as_slice(), dq.as_slice(), q.as_mut_slice()).unwrap();
        let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-2.0 * scale..2.0 * scale));
        let mut a = fast(&robot);
        let [mut b, mut c] = REFERENCE_TOLERANCES.map(|tol| reference(&robot, tol));
        a.step(q.as_slice(), v.as_slice()).unwrap();
        b.step(q.as_slice(), v.as_slice()).unwrap();
        c.step(q.as_slice(), v.as_slice()).unwrap();
        tally.add(&a, [b.command(), c.command()], q.as_slice(), v.as_slice());
    }
    tally
}

/// A push-recovery trial under the default (active-set) controller; a fresh active-set controller
/// and the references solve every tick's sensed state in order.
fn closed_loop(name: &str, push: f64, seconds: f64) -> Tally {
    let robot = Robot::builtin(name).unwrap();
    let states =
        wbc::lab::states::push_trial_states(&robot, push, (seconds / 1e-3) as usize).unwrap();
    replay(&robot, &states)
}

/// One active-set controller and the references solve `states` in order (the active set
/// warm-started from the previous state's solution).
fn replay(robot: &Robot, states: &wbc::lab::states::States) -> Tally {
    let mut a = fast(robot);
    let [mut b, mut c] = REFERENCE_TOLERANCES.map(|tol| reference(robot, tol));
    let mut tally = Tally::default();
    for (q, v) in states {
        a.step(q.as_slice(), v.as_slice()).unwrap();
        b.step(q.as_slice(), v.as_slice()).unwrap();
        c.step(q.as_slice(), v.as_slice()).unwrap();
        tally.add(&a, [b.command(), c.command()], q.as_slice(), v.as_slice());
    }
    tally
}

// The campaigns' states are not projected onto the contacts: most soles read as lifted, and
// on Talos every corner of both feet often does (no contact force at all, every cone at its
// apex). Measured settled shares, from a cold guess: the biped 150 of 150, Talos 91 of 100,
// Solo-12 150 of 150.

#[test]
fn active_set_equals_clarabel_on_random_biped_states() {
    random_campaign("biped", 150, 11).check("biped, random states", 0.95);
}

#[test]
fn active_set_equals_clarabel_on_random_talos_states() {
    random_campaign("talos", 100, 12).check("talos, random states", 0.85);
}

#[test]
fn active_set_equals_clarabel_on_random_solo12_states() {
    random_campaign("solo12", 150, 13).check("solo12, random states", 0.95);
}

/// `wbc bench-tick --states random`'s stress set, in order: every tick's guess is the last,
/// unrelated state's. Measured: 400 of 400 settled on Talos and on the biped (before one
/// inequality entered per round and inconsistent dependent rows were released, Talos settled
/// 89.5 % of the bench's 400).
#[test]
fn active_set_settles_the_stress_set_from_unrelated_guesses() {
    for (name, seed) in [("talos", 2), ("biped", 3)] {
        let robot = Robot::builtin(name).unwrap();
        let states = wbc::lab::states::random_standing_states(&robot, 400, seed).unwrap();
        replay(&robot, &states).check(&format!("{name}, stress set"), 0.98);
    }
}

/// Contact switches along the biped's push-recovery states: the left foot's contact re-made
/// with a 0.1 s force ramp (tick 300), broken over a 50 ms ramp (tick 600; its points leave
/// the problem at tick 650) and made again with a 50 ms ramp (tick 800). The active-set
/// controller and the references make the same switches; every tick the active set settles
/// meets every constraint and equals clarabel's, and it settles the tick of each switch, whose
/// guess is carried over from the points that persist. (The states are the trial's, not the
/// switches' own motion: a solver test, not a balance one.)
#[test]
fn active_set_settles_contact_switches() {
    let robot = Robot::builtin("biped").unwrap();
    let states = wbc::lab::states::push_trial_states(&robot, 120.0, 1000).unwrap();
    let mut a = fast(&robot);
    let mut refs = REFERENCE_TOLERANCES.map(|tol| reference(&robot, tol));
    let mut tally = Tally::default();
    let mut switch_ticks = Vec::new();
    let mut points = a.stacked_problem().n_points();
    for (k, (q, v)) in states.iter().enumerate() {
        for c in std::iter::once(&mut a).chain(refs.iter_mut()) {
            let left = c.contacts().iter().find(|x| x.name == "left_foot").cloned();
            match (k, left) {
                (300, Some(left)) => {
                    c.remove_contact("left_foot", 0.0).unwrap();
                    c.add_contact(left, 0.1).unwrap();
                }
                (600, Some(_)) => c.remove_contact("left_foot", 0.05).unwrap(),
                (800, None) => {
                    let left = wbc::lab::scenario::balance_controller(
                        &robot,
                        robot.standing_configuration().as_slice(),
                        1e-3,
                    )
                    .unwrap()
                    .contacts()
                    .iter()
                    .find(|x| x.name == "left_foot")
                    .cloned()
                    .unwrap();
                    c.add_contact(left, 0.05).unwrap();
                }
                _ => {}
            }
        }
        a.step(q.as_slice(), v.as_slice()).unwrap();
        for r in refs.iter_mut() {
            r.step(q.as_slice(), v.as_slice()).unwrap();
        }
        tally.add(
            &a,
            [refs[0].command(), refs[1].command()],
            q.as_slice(),
            v.as_slice(),
        );
        let now = a.stacked_problem().n_points();
        if k == 300 || (k > 0 && now != points) {
            let stats = a.command().stats;
            switch_ticks.push((k, stats.path, stats.active_set_rounds));
        }
        points = now;
    }
    tally.check("biped, contact switches", 0.98);
    eprintln!("switch ticks (tick, path, rounds): {switch_ticks:?}");
    let ticks: Vec<usize> = switch_ticks.iter().map(|s| s.0).collect();
    assert!(
        ticks.len() == 3 && ticks[0] == 300 && (640..=660).contains(&ticks[1]) && ticks[2] == 800,
        "the switches happened when scheduled: {ticks:?}"
    );
    for (k, path, _) in switch_ticks {
        assert_eq!(
            path,
            SolvePath::ActiveSet,
            "tick {k} (a contact switch) not settled"
        );
    }
}

#[test]
fn active_set_equals_clarabel_along_a_biped_push_recovery() {
    let t = closed_loop("biped", 120.0, 1.2);
    t.check("biped, closed loop", 0.98);
    assert!(
        t.with_active_rows > 0,
        "the push makes some inequality active"
    );
}

#[test]
fn active_set_equals_clarabel_along_a_talos_push_recovery() {
    let t = closed_loop("talos", 100.0, 1.0);
    t.check("talos, closed loop", 0.98);
    assert!(
        t.with_active_rows > 0,
        "the push makes some inequality active"
    );
}

#[test]
fn active_set_equals_clarabel_along_a_solo12_push_recovery() {
    // Point feet: 3 motion rows and one cone per foot.
    let t = closed_loop("solo12", 15.0, 1.0);
    t.check("solo12, closed loop", 0.98);
}

/// The difference of two values of a level's task residual `r = ‖W^{1/2}(A q̈ − b)‖` as values
/// of its objective `½ r²`, relative to max(1, ½ r²): an interior-point reference meets its
/// tolerance on objective values, and a residual near zero magnifies an objective error δ into
/// δ / r (measured on the Panda, whose hand-position level is held to r ≈ 0.01 by its bounds:
/// clarabel at 1e-10 left r 1.2e-6 above the active set's, 1.2e-8 in ½ r²).
fn value_difference(r: f64, r_ref: f64) -> f64 {
    let (j, j_ref) = (0.5 * r * r, 0.5 * r_ref * r_ref);
    (j - j_ref).abs() / j_ref.max(1.0)
}

/// Per level of a strict hierarchy, the largest difference of the task residuals
/// `‖W^{1/2}(A q̈ − b)‖` of the active set's command and clarabel's (as objective values,
/// [`value_difference`]), and of each level's optimum against the same level's when the levels
/// after it are removed.
#[derive(Default, Debug)]
struct LevelTally {
    ticks: usize,
    settled: usize,
    worst: Vec<f64>,
    /// The largest change of a level's optimal residual that the levels after it make.
    worst_truncated: Vec<f64>,
    /// Ticks the active set settled and the reference did not solve.
    reference_failed: usize,
    /// Ticks where clarabel's value was above the active set's at the first level they differ.
    reference_short: usize,
}

/// The references of a strict hierarchy: clarabel level after level at 1e-10, and at 1e-8 on the
/// ticks the first stops "almost solved" (the Panda's four levels: 28 of 92).
const HIERARCHY_REFERENCE_TOLERANCES: [f64; 2] = [1e-10, 1e-8];

/// The agreement bound of each level's value ([`value_difference`]).
const LEVEL_TOL: f64 = 1e-6;

impl LevelTally {
    fn check(&self, what: &str, min_settled: f64) {
        eprintln!("{what}: {self:?}");
        assert_settled(what, self.settled, self.ticks, min_settled);
        // The comparison must not be vacuous: clarabel solved at least 90 % of the ticks
        // compared.
        assert!(
            self.reference_failed * 10 <= self.settled,
            "{what}: clarabel failed {} ticks",
            self.reference_failed
        );
        assert!(
            self.reference_short * 10 <= self.settled,
            "{what}: clarabel stopped short on {} ticks",
            self.reference_short
        );
        for (level, w) in self.worst.iter().enumerate() {
            assert!(*w <= LEVEL_TOL, "{what}: level {level} differs by {w:e}");
        }
        for (level, w) in self.worst_truncated.iter().enumerate() {
            assert!(
                *w <= LEVEL_TOL,
                "{what}: the levels after level {level} change its optimum by {w:e}"
            );
        }
    }
}

/// A controller and its copies with the last levels removed: `truncated[k]` keeps levels
/// 0..=k (the tasks of the later levels removed).
struct Hierarchy {
    full: Controller,
    /// clarabel alone at [`HIERARCHY_REFERENCE_TOLERANCES`].
    reference: [Controller; 2],
    truncated: Vec<Controller>,
}

impl Hierarchy {
    /// `make()` builds the controller with its hierarchy; the references are clarabel alone.
    fn new(make: impl Fn() -> Controller) -> Hierarchy {
        let full = make();
        let reference = HIERARCHY_REFERENCE_TOLERANCES.map(|tol| clarabel_only(make(), tol));
        let n = full.n_levels();
        let truncated = (0..n - 1)
            .map(|k| {
                let mut c = make();
                let later: Vec<String> = c
                    .tasks()
                    .iter()
                    .filter(|t| t.level > k)
                    .map(|t| t.task.name().to_string())
                    .collect();
                for name in later {
                    c.remove_task(&name).unwrap();
                }
                assert_eq!(c.n_levels(), k + 1);
                c
            })
            .collect();
        Hierarchy {
            full,
            reference,
            truncated,
        }
    }

    /// Every controller solves (q, v); the tally compares them where the active set settled
    /// every level of the full hierarchy.
    fn step(&mut self, q: &[f64], v: &[f64], tally: &mut LevelTally) {
        let n = self.full.n_levels();
        tally.worst.resize(n, 0.0);
        tally.worst_truncated.resize(n - 1, 0.0);
        let a = self.full.step(q, v).unwrap().clone();
        let refs = self
            .reference
            .each_mut()
            .map(|c| c.step(q, v).unwrap().clone());
        tally.ticks += 1;
        if a.stats.path != SolvePath::ActiveSet {
            return;
        }
        tally.settled += 1;
        check_constraints(&self.full, q, v).unwrap();
        for (k, t) in self.truncated.iter_mut().enumerate() {
            let c = t.step(q, v).unwrap();
            if c.stats.path != SolvePath::ActiveSet {
                continue;
            }
            let (rk, rt) = (self.full.level_optima()[k], t.level_optima()[k]);
            let d = value_difference(rk, rt);
            tally.worst_truncated[k] = tally.worst_truncated[k].max(d);
        }
        let Some(k) = refs.iter().position(|b| b.status == wbc::Status::Solved) else {
            tally.reference_failed += 1;
            return;
        };
        let (b, reference) = (&refs[k], &self.reference[k]);
        // Lexicographic: at the first level where the two differ by more than the bound, the
        // active set must be the lower (clarabel's interior point is feasible but may stop short
        // of the optimum; the later levels are then conditioned on different values).
        for level in 0..n {
            let ra = self.full.level_residual(level, a.qdd.as_slice());
            let rb = reference.level_residual(level, b.qdd.as_slice());
            let d = value_difference(ra, rb);
            if d > LEVEL_TOL && ra < rb {
                tally.reference_short += 1;
                break;
            }
            tally.worst[level] = tally.worst[level].max(d);
        }
    }
}

/// A push recovery of `name` under the default tasks split into `levels` strict levels
/// (`wbc::lab::tick_bench::HIERARCHIES`: three, CoM and angular momentum; torso; posture; or
/// four, the angular momentum a level of its own): the active set level after level against
/// clarabel level after level (tolerance 1e-10), and against its own truncations, tick by tick on
/// the same sensed states.
fn hierarchy_closed_loop(name: &str, levels: usize, push: f64, seconds: f64) -> LevelTally {
    let robot = Robot::builtin(name).unwrap();
    let states =
        wbc::lab::states::push_trial_states(&robot, push, (seconds / 1e-3) as usize).unwrap();
    hierarchy_replay(&robot, levels, &states)
}

fn hierarchy_replay(robot: &Robot, levels: usize, states: &wbc::lab::states::States) -> LevelTally {
    let mut h = Hierarchy::new(|| {
        let mut c = fast(robot);
        wbc::lab::tick_bench::split_into_levels(&mut c, levels).unwrap();
        c
    });
    assert_eq!(h.full.n_levels(), levels);
    let mut tally = LevelTally::default();
    for (q, v) in states {
        h.step(q.as_slice(), v.as_slice(), &mut tally);
    }
    tally
}

/// The strict hierarchy by the active set, level after level, each earlier level held at its
/// optimal task value — the same rows clarabel holds: wherever the active set settles every
/// level, its command satisfies every constraint and each level's task residual is clarabel's
/// (tolerance 1e-10) to 1e-6 relative (measured: 7e-8 on Talos, 1.2e-7 on the biped; clarabel
/// solved every tick), and a lower level never changes a higher one's optimum: each level's
/// optimal residual is the one it has with the levels after it removed, to 1e-6. Under the old
/// second-order-cone epigraph clarabel's posture residual was
/// 1.6 % below the linear rows' on Talos (the epigraph admits task values O(√ε) off the
/// optimum; `wbc::formulation::StackedProblem`), and clarabel at 1e-10 failed 568 of 1,000
/// standing ticks (a 0.6 N push). Settled on every level, measured: Talos 1,000 of 1,000 ticks, the
/// biped 1,199 of 1,200 (1,171 while the null directions were the factor's of `S` and points at
/// their apex were rows; 998 and 1,136 while null directions had to vanish to 1e-10 rather than
/// `dual::NULL_TOL` = 1e-8; 978 and 1,052 before the earlier levels' rows were reduced by the
/// unactuated dynamics and the multipliers of dependent rows searched for valid signs,
/// `wbc::solvers::active_set`'s `dual` module). The hierarchies are degenerate: the CoM and
/// angular-momentum level pins the total contact wrench, so with most points at their apex the
/// earlier levels' wrench rows are dependent on the loaded points' forces and the multipliers
/// are not unique; on the biped, whose two fixed feet pin q̈ too, the guess still cycles on a
/// tick (clarabel then solves it).
#[test]
fn a_three_level_hierarchy_by_the_active_set_equals_clarabel_s_along_push_recoveries() {
    for (name, push, seconds, min_settled) in
        [("talos", 100.0, 1.0, 0.999), ("biped", 120.0, 1.2, 0.995)]
    {
        hierarchy_closed_loop(name, 3, push, seconds)
            .check(&format!("{name}, three levels"), min_settled);
    }
}

/// A later level starts from the earlier level's active set of the same tick
/// (`wbc::controller::ADOPTED_ROUNDS`): what changed since the last tick changed for every level,
/// and is found once. Rounds per tick along Talos's push recovery (`wbc bench-tick --robot talos
/// --push 100 --ticks 1500`; rounds are deterministic), measured: three levels 3.42 (4.15 when
/// each level started from its own last set), four levels 4.70 (5.17); settled 100 % and 100 %
/// (100 % and 99.93 % while points at their apex were rows; 99.87 % and 99.53 % with
/// `dual::NULL_TOL` at 1e-10).
#[test]
fn later_levels_start_from_the_earlier_level_s_active_set() {
    use wbc::lab::tick_bench::{bench_tick, StateSet, TickBenchOptions};
    let talos = robots::Robot::builtin("talos").unwrap();
    for (levels, most_rounds, least_settled) in [(3, 3.5, 0.999), (4, 4.8, 0.999)] {
        let opts = TickBenchOptions {
            states: StateSet::ClosedLoop,
            ticks: 1500,
            levels,
            active_set: true,
            push: 100.0,
        };
        let b = bench_tick(&talos, &opts).unwrap();
        eprintln!(
            "talos, {levels} levels: {:.3} rounds per tick, {:.4} settled",
            b.rounds_mean, b.active_set_share
        );
        assert!(
            b.rounds_mean <= most_rounds,
            "{levels} levels: {} rounds per tick",
            b.rounds_mean
        );
        assert!(b.active_set_share >= least_settled, "{b:?}");
        assert_eq!(b.failed_ticks, 0);
    }
}

/// Four strict levels (CoM; angular momentum; torso; posture) along the same push recoveries,
/// and three and four levels on the stress set of unrelated random states (each tick's guess the
/// last, unrelated state's), with the same bounds.
#[test]
fn four_levels_and_random_states_by_the_active_set_equal_clarabel_s() {
    for (name, push, seconds, min_settled) in
        [("talos", 100.0, 0.6, 0.998), ("biped", 120.0, 0.6, 0.99)]
    {
        hierarchy_closed_loop(name, 4, push, seconds)
            .check(&format!("{name}, four levels"), min_settled);
    }
    for (name, seed, min_settled) in [("talos", 21, 0.98), ("biped", 22, 0.97)] {
        let robot = Robot::builtin(name).unwrap();
        let states = wbc::lab::states::random_standing_states(&robot, 150, seed).unwrap();
        for levels in [3, 4] {
            hierarchy_replay(&robot, levels, &states).check(
                &format!("{name}, {levels} levels, random states"),
                min_settled,
            );
        }
    }
}

/// A fixed-base arm (the Panda, seeded random configurations and velocities in the middle of
/// its ranges): the hand's position (0), the CoM (1) and the posture (2), in conflict, as three
/// strict levels. The active set, warm-started from the last unrelated state, equals clarabel
/// level by level (measured: 86 of 120 ticks settled on every level, values within 2.2e-7) and
/// its truncations. With the hand's orientation as a level of its own (`make(4)`) the active
/// set settles 92 of 120, but clarabel is no yardstick there: at 1e-10 it stops "almost solved"
/// on 28 of them, and at 1e-8 it agrees with the active set to 2.5e-5 only (not asserted).
#[test]
fn a_fixed_base_arm_s_hierarchies_by_the_active_set_equal_clarabel_s() {
    use dynamics::{Data, Model};
    use tasks::{ComTask, FrameTask, PostureTask};
    let model = Model::from_urdf_file(robots::robot_file("panda", "urdf"), false).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(31);
    // Configurations in the middle half of each joint's range, velocities up to 0.5 rad/s.
    let states: Vec<(DVector<f64>, DVector<f64>)> = (0..120)
        .map(|_| {
            let mut q = DVector::zeros(model.nq);
            for j in model
                .joints
                .iter()
                .filter(|j| j.lower.is_finite() && j.upper.is_finite())
            {
                let (mid, half) = (0.5 * (j.lower + j.upper), 0.25 * (j.upper - j.lower));
                q[j.idx_q] = mid + rng.random_range(-half..half);
            }
            let v = DVector::from_fn(model.nv, |_, _| rng.random_range(-0.5..0.5));
            (q, v)
        })
        .collect();
    let q0 = states[0].0.clone();
    let make = |levels: usize| {
        let mut c = Controller::new(model.clone(), wbc::Settings::default());
        let ee = model.frame_id("panda_hand").unwrap();
        let mut data = Data::new(&model);
        dynamics::compute_all_terms(&model, &mut data, q0.as_slice(), &vec![0.0; model.nv])
            .unwrap();
        let m = dynamics::kinematics::frame_placement_of(&model, &data, ee);
        let target = m.translation + Vector3::new(0.1, -0.05, 0.05);
        let rot = nalgebra::Rotation3::from_euler_angles(0.4, -0.3, 0.2).matrix() * m.rotation;
        let position = FrameTask::new(
            "hand",
            &model,
            ee,
            [true, true, true, false, false, false],
            target,
            m.rotation,
            100.0,
        );
        let orientation = FrameTask::new(
            "hand_orientation",
            &model,
            ee,
            [false, false, false, true, true, true],
            target,
            rot,
            100.0,
        );
        let com = ComTask::new(model.nv, data.com + Vector3::new(-0.02, 0.02, 0.0), 25.0);
        let posture_target = DVector::from_fn(model.nq, |i, _| q0[i] - 0.2);
        let posture = PostureTask::new(&model, posture_target.as_slice(), 25.0);
        c.add_task_at_level(Box::new(position), 1.0, 0).unwrap();
        let mut next = 1;
        if levels == 4 {
            c.add_task_at_level(Box::new(orientation), 1.0, next)
                .unwrap();
            next += 1;
        }
        c.add_task_at_level(Box::new(com), 1.0, next).unwrap();
        c.add_task_at_level(Box::new(posture), 1.0, next + 1)
            .unwrap();
        c
    };
    for levels in [3] {
        let mut h = Hierarchy::new(|| make(levels));
        assert_eq!(h.full.n_levels(), levels);
        let mut tally = LevelTally::default();
        for (q, v) in &states {
            h.step(q.as_slice(), v.as_slice(), &mut tally);
        }
        tally.check(&format!("panda, {levels} levels"), 0.65);
    }
}

/// Each priority level's share of the tick (`Stats::level_us`) is timed where the tick spends
/// it: along a push recovery with three strict levels on the biped, every level reached has a
/// positive time, the unused fourth entry stays zero, and the levels together are inside the
/// tick (`assemble_us + solve_us`, the whole `Controller::step`). With the default single level,
/// only the first entry is set.
#[test]
fn each_level_s_time_is_part_of_its_tick() {
    let robot = Robot::builtin("biped").unwrap();
    let states = wbc::lab::states::push_trial_states(&robot, 120.0, 400).unwrap();
    for levels in [3, 1] {
        let mut c = fast(&robot);
        wbc::lab::tick_bench::split_into_levels(&mut c, levels).unwrap();
        for (q, v) in &states {
            let s = c.step(q.as_slice(), v.as_slice()).unwrap().stats;
            let (reached, rest) = s.level_us.split_at(levels);
            assert!(reached.iter().all(|&t| t > 0.0), "{levels} levels: {s:?}");
            assert!(rest.iter().all(|&t| t == 0.0), "{levels} levels: {s:?}");
            let total = s.assemble_us + s.solve_us;
            let levels_us: f64 = s.level_us.iter().sum();
            assert!(levels_us <= total, "{levels_us} µs of a {total} µs tick");
        }
    }
}

/// A recording of a controller with strict levels carries each level's time
/// (`plots/qp/level_time_us`, one row per logged tick); a single-level one only its series
/// names.
#[test]
fn a_recording_of_a_hierarchy_plots_each_level_s_time() {
    let robot = Robot::builtin("biped").unwrap();
    let states = wbc::lab::states::push_trial_states(&robot, 120.0, 30).unwrap();
    let dir = std::env::temp_dir().join(format!("wbc-levels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for levels in [3, 1] {
        let path = dir.join(format!("levels{levels}.rrd"));
        let path = path.to_string_lossy();
        let mut rec = wbc::record::Recorder::create(&path, &robot.model, &robot.urdf_text).unwrap();
        let mut c = fast(&robot);
        wbc::lab::tick_bench::split_into_levels(&mut c, levels).unwrap();
        for (k, (q, v)) in states.iter().enumerate() {
            c.step(q.as_slice(), v.as_slice()).unwrap();
            rec.log_tick(&wbc::record::TickFrame::of_controller(
                k,
                k as f64 * 1e-3,
                &c,
            ));
        }
        rec.flush().unwrap();
        drop(rec);
        let rows = wbc::record::readback::entity_rows(&path).unwrap();
        let n = |e: &str| rows.get(e).copied().unwrap_or(0);
        // One row of series names at the start, then one per tick with values (as the tick's
        // solve and assembly times have).
        assert_eq!(n("/plots/qp/time_us"), states.len() + 1, "{rows:?}");
        let expected = if levels > 1 { states.len() + 1 } else { 1 };
        assert_eq!(
            n("/plots/qp/level_time_us"),
            expected,
            "{levels} levels: {rows:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
