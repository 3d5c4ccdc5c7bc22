//! `wbc bench-tick`: wall-clock times of the control tick (`Controller::step`: dynamics update,
//! assembly, solve) over a state set, for users and scripts that time ticks without writing an
//! example (the criterion benches in `wbc/benches/tick.rs` use the same state sets).

use super::metrics::{percentile, TickTimes};
use super::states::{push_trial_states, random_standing_states, States};
use super::{scenario, LabError};
use crate::SolvePath;
use robots::Robot;
use serde::Serialize;
use std::time::Instant;

/// Which states the ticks are timed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateSet {
    /// The sensed states of a closed-loop trial with a lateral push, replayed in order (what a
    /// control loop sees: the active set warm-started tick to tick).
    ClosedLoop,
    /// Independent random perturbations of the standing posture with the feet kept on the ground
    /// ([`super::states::random_standing_states`]; a stress set: each tick's guess is the last,
    /// unrelated state's).
    Random,
    /// A closed-loop stepping trial, run live (the stepper makes and breaks contacts, so the
    /// states cannot be replayed into a controller without it): a forward push of
    /// [`STEPPING_PUSH`] times the finite-push 0-step bound on the torso from 0.5 s for 0.1 s,
    /// with the step strategy; the robot needs step limits.
    Stepping,
}

/// The stepping set's push, in finite-push 0-step bounds: beyond what the ankle strategy holds.
pub const STEPPING_PUSH: f64 = 1.5;

/// What to time.
#[derive(Clone, Copy, Debug)]
pub struct TickBenchOptions {
    /// The state set.
    pub states: StateSet,
    /// Number of ticks timed.
    pub ticks: usize,
    /// Strict priority levels of the default tasks: 1 (all weighted in one level), 3 or 4
    /// ([`HIERARCHIES`]; the contacts are constraints of every level).
    pub levels: usize,
    /// Whether the exact active set is tried first (else clarabel alone).
    pub active_set: bool,
    /// The closed-loop trial's push (N, along world y on the torso from 0.3 s for 0.1 s).
    pub push: f64,
}

/// The tick times of a run (µs) and how the ticks were solved.
#[derive(Clone, Debug, Serialize)]
pub struct TickBench {
    /// Median.
    pub median_us: f64,
    /// 99th percentile.
    pub p99_us: f64,
    /// 99.9th percentile.
    pub p999_us: f64,
    /// Slowest tick.
    pub max_us: f64,
    /// Share of the ticks the active set settled.
    pub active_set_share: f64,
    /// Mean active-set rounds (KKT solves, over all levels) per tick, settled or not: the part
    /// of the cost that does not depend on the machine's speed.
    pub rounds_mean: f64,
    /// Ticks that did not solve (a fallback command).
    pub failed_ticks: usize,
    /// The ticks whose contact set changed (the stepping set's touchdowns and lift-offs): their
    /// number and their slowest time (µs); `None` for the other sets.
    pub contact_switches: Option<(usize, f64)>,
    /// The median time of each priority level within the tick (µs; prepared and solved,
    /// [`crate::Stats::level_us`]), one entry per level up to [`crate::controller::TIMED_LEVELS`];
    /// `None` for the stepping set (timed by its trial, as whole ticks). What the levels leave of
    /// the median tick is the dynamics and the tasks' computation.
    pub level_median_us: Option<Vec<f64>>,
    /// Ticks timed.
    pub ticks: usize,
}

/// The strict hierarchies of the balance controller's default tasks that [`split_into_levels`]
/// makes, by number of levels: each task's level (a task not named stays at level 0).
pub const HIERARCHIES: [(usize, &[(&str, usize)]); 3] = [
    (1, &[]),
    // CoM and angular momentum (0), torso orientation (1), posture (2).
    (3, &[("torso", 1), ("posture", 2)]),
    // CoM (0), angular momentum (1), torso orientation (2), posture (3).
    (4, &[("angular_momentum", 1), ("torso", 2), ("posture", 3)]),
];

/// Splits the balance controller's default tasks into `levels` strict levels
/// ([`HIERARCHIES`]: 1, 3 or 4; the contacts are constraints of every level).
pub fn split_into_levels(ctrl: &mut crate::Controller, levels: usize) -> Result<(), LabError> {
    let Some((_, split)) = HIERARCHIES.iter().find(|(n, _)| *n == levels) else {
        return Err(LabError::Option {
            option: "--levels",
            reason: format!("1, 3 or 4, not {levels}"),
        });
    };
    for (name, level) in split.iter() {
        if let Some(entry) = ctrl.task_mut(name) {
            entry.level = *level;
        }
    }
    Ok(())
}

/// Times `opts.ticks` ticks of the default balance controller of `robot` over the state set
/// (cycled when shorter), after one untimed tick on its first state.
pub fn bench_tick(robot: &Robot, opts: &TickBenchOptions) -> Result<TickBench, LabError> {
    let ticks = opts.ticks.max(1);
    let q0 = robot.standing_configuration();
    let mut ctrl = scenario::balance_controller(robot, q0.as_slice(), 1e-3)?;
    ctrl.settings.active_set = opts.active_set;
    split_into_levels(&mut ctrl, opts.levels)?;
    let states: States = match opts.states {
        StateSet::ClosedLoop => push_trial_states(robot, opts.push, ticks)?,
        StateSet::Random => random_standing_states(robot, ticks, 2)?,
        StateSet::Stepping => return stepping_bench(robot, opts, ticks),
    };
    ctrl.step(states[0].0.as_slice(), states[0].1.as_slice())?;
    let mut times = Vec::with_capacity(ticks);
    let timed_levels = ctrl.n_levels().min(crate::controller::TIMED_LEVELS);
    let mut level_times = vec![Vec::with_capacity(ticks); timed_levels];
    let (mut settled, mut failed, mut rounds) = (0, 0, 0u64);
    for k in 0..ticks {
        let (q, v) = &states[k % states.len()];
        let t = Instant::now();
        let cmd = ctrl.step(q.as_slice(), v.as_slice())?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
        for (l, lt) in level_times.iter_mut().enumerate() {
            lt.push(cmd.stats.level_us[l]);
        }
        settled += (cmd.stats.path == SolvePath::ActiveSet) as usize;
        failed += (!cmd.status.is_solved()) as usize;
        rounds += u64::from(cmd.stats.active_set_rounds);
    }
    times.sort_by(f64::total_cmp);
    let t = TickTimes::of_sorted(&times);
    Ok(TickBench {
        median_us: t.median,
        p99_us: t.p99,
        p999_us: percentile(&times, 0.999),
        max_us: t.max,
        active_set_share: settled as f64 / ticks as f64,
        rounds_mean: rounds as f64 / ticks as f64,
        failed_ticks: failed,
        contact_switches: None,
        level_median_us: Some(
            level_times
                .iter_mut()
                .map(|lt| {
                    lt.sort_by(f64::total_cmp);
                    percentile(lt, 0.5)
                })
                .collect(),
        ),
        ticks,
    })
}

/// The stepping set's trial: a forward push of [`STEPPING_PUSH`] times the finite-push 0-step
/// bound through the CoM from 0.5 s for 0.1 s, `--strategy step`, the default duration (the
/// criterion bench and the allocation test run the same trial).
pub fn stepping_trial(robot: &Robot) -> super::trial::TrialOptions {
    use super::trial::{Strategy, TrialOptions};
    let dir = nalgebra::Vector2::new(1.0, 0.0);
    let bound = super::bounds::standing_bounds(robot, &dir, 0.1).finite_push;
    TrialOptions {
        push_force: nalgebra::Vector3::new(STEPPING_PUSH * bound / 0.1, 0.0, 0.0),
        push_start: 0.5,
        strategy: Strategy::Step,
        ..TrialOptions::default()
    }
}

/// The stepping set: a live stepping trial of `ticks` ticks (at least 3 s: the push at 0.5 s,
/// the step and its capture), timed by the trial itself.
fn stepping_bench(
    robot: &Robot,
    opts: &TickBenchOptions,
    ticks: usize,
) -> Result<TickBench, LabError> {
    use super::trial::{run_trial, TrialOptions};
    if opts.levels != 1 {
        return Err(LabError::Option {
            option: "--levels",
            reason: "the stepping set runs the default single level".into(),
        });
    }
    let trial = TrialOptions {
        duration: (ticks as f64 * 1e-3).max(3.0),
        clarabel_only: !opts.active_set,
        ..stepping_trial(robot)
    };
    let s = run_trial(robot, &trial, None)?;
    if let Some(reason) = s.fall_reason {
        return Err(LabError::Fell(reason));
    }
    Ok(TickBench {
        median_us: s.tick_us.median,
        p99_us: s.tick_us.p99,
        p999_us: s.tick_us.p999,
        max_us: s.tick_us.max,
        active_set_share: s.active_set_share,
        rounds_mean: s.active_set_rounds_mean,
        failed_ticks: s.qp_failures,
        contact_switches: Some((s.contact_switches, s.contact_switch_tick_us.max)),
        level_median_us: None,
        ticks: s.ticks,
    })
}
