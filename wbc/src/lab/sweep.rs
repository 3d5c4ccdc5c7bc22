//! Push sweeps: per push direction, the largest impulse the robot **recovers** from (at rest by
//! the end of the settle window, see [`super::recovery`]), found by bisection over the push
//! magnitude at a fixed duration; directions run in parallel (rayon); a sweep can be split into
//! shards for a cluster's job array; the pushes just below each edge can be checked, since the
//! recovered set is not always an interval (the floor, [`DirectionResult::floor_ns`]); the
//! result is written as JSON, CSV and a polar recovery map beside both 0-step bounds (the ratio
//! is against the finite-push bound).

use super::bounds::standing_bounds_of;
use super::plant::PlantConfig;
use super::stepping::StepperSettings;
use super::trial::{run_trial, PushPoint, Strategy, TrialOptions};
use super::LabError;
use nalgebra::{Vector2, Vector3};
use rayon::prelude::*;
use robots::Robot;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Options of a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Number of directions over 360°.
    pub directions: usize,
    /// Push duration (s).
    pub push_duration: f64,
    /// Bisection steps per direction.
    pub steps: usize,
    /// Pushes checked below each direction's bisected edge, at the bisection's final
    /// resolution (0: none): a bisection assumes that every push below a recovered one recovers,
    /// and with stepping that does not always hold (see [`DirectionResult::floor_ns`]).
    pub verify: usize,
    /// Shard `(i, n)`: this process runs directions k with k mod n = i.
    pub shard: (usize, usize),
    /// Trial length (s); the push starts at 0.5 s, and the length must leave the recovery's
    /// settle window (3 s) after it.
    pub trial_duration: f64,
    /// The plant (default: the model's twin).
    pub plant: PlantConfig,
    /// Ground friction override.
    pub friction: Option<f64>,
    /// Where on the torso's body the pushes act (default: through the standing CoM, the bounds'
    /// experiment).
    pub push_point: PushPoint,
    /// The controller's disturbance-observer gain (1/s; `None`: off; see
    /// [`TrialOptions::observer_gain`]).
    pub observer_gain: Option<f64>,
    /// Ankle or step.
    pub strategy: Strategy,
    /// The stepper's settings (with the step strategy).
    pub stepper: StepperSettings,
    /// The seed of every trial (the plant's random draws: mass perturbations, sensor noise).
    pub seed: u64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            directions: 16,
            push_duration: 0.1,
            steps: 8,
            verify: 0,
            shard: (0, 1),
            trial_duration: 3.6,
            plant: PlantConfig::ideal(),
            friction: None,
            observer_gain: TrialOptions::default().observer_gain,
            push_point: PushPoint::Com,
            strategy: Strategy::Ankle,
            stepper: StepperSettings::default(),
            seed: 0,
        }
    }
}

/// Progress of a sweep (a progress bar in the CLI); called from worker threads.
pub trait Progress: Sync {
    /// The number of trials to run.
    fn start(&self, _trials: u64) {}
    /// One trial done.
    fn advance(&self) {}
}

/// No progress reporting.
impl Progress for () {}

/// One direction's result (a row of `sweep.json` / `sweep.csv`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct DirectionResult {
    /// Push direction (degrees from +x, counter-clockwise).
    pub angle_deg: f64,
    /// Largest recovered impulse found (N·s).
    pub survived_ns: f64,
    /// Smallest impulse found not to recover (N·s): the bisection's upper end.
    pub fell_ns: f64,
    /// Finite-push 0-step bound for the direction (N·s), the yardstick.
    pub bound_ns: f64,
    /// survived / finite-push bound.
    pub ratio: f64,
    /// Impulsive 0-step bound (N·s).
    pub bound_impulsive_ns: f64,
    /// survived / impulsive bound.
    pub ratio_impulsive: f64,
    /// Torque-limited finite-push bound (N·s): the CoP's reach limited by what the legs carry.
    pub bound_torque_limited_ns: f64,
    /// survived / torque-limited bound.
    pub ratio_torque_limited: f64,
    /// 1-step capture bound (with stepping; `None` for the ankle strategy).
    pub bound_one_step_ns: Option<f64>,
    /// survived / 1-step bound.
    pub ratio_one_step: Option<f64>,
    /// Planar 1-step capture bound (the capture point followed in the plane,
    /// [`super::bounds::Bounds::one_step_planar`]; `None` for the ankle strategy).
    #[serde(default)]
    pub bound_one_step_planar_ns: Option<f64>,
    /// survived / planar 1-step bound.
    #[serde(default)]
    pub ratio_one_step_planar: Option<f64>,
    /// Steps taken at the largest recovered push (0 with the ankle strategy).
    pub steps: usize,
    /// With [`SweepOptions::verify`]: the largest checked push below every checked push that did
    /// not recover (N·s), the bisection's and the check's alike. It is `survived_ns` when every
    /// push checked below the edge recovered; below it, the recovered set is not an interval,
    /// and this is the impulse up to which every push tried recovered. `None` when not checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_ns: Option<f64>,
    /// With [`SweepOptions::verify`]: how many of the pushes checked below `survived_ns` did not
    /// recover.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below_failures: Option<usize>,
}

impl DirectionResult {
    /// The columns of [`DirectionResult::csv_fields`] (`sweep.csv`'s header; `study.csv` adds
    /// the cell before them and the trials' figures after).
    pub const CSV_HEADER: &'static str = "angle_deg,survived_ns,fell_ns,bound_ns,ratio,\
bound_impulsive_ns,ratio_impulsive,bound_torque_limited_ns,ratio_torque_limited,\
bound_one_step_ns,ratio_one_step,bound_one_step_planar_ns,ratio_one_step_planar,steps,floor_ns,\
below_failures";

    /// The result as comma-separated fields, in [`DirectionResult::CSV_HEADER`]'s order (an
    /// absent 1-step bound, floor or failure count is an empty field).
    pub fn csv_fields(&self) -> String {
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6}"));
        format!(
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{},{},{},{},{}",
            self.angle_deg,
            self.survived_ns,
            self.fell_ns,
            self.bound_ns,
            self.ratio,
            self.bound_impulsive_ns,
            self.ratio_impulsive,
            self.bound_torque_limited_ns,
            self.ratio_torque_limited,
            opt(self.bound_one_step_ns),
            opt(self.ratio_one_step),
            opt(self.bound_one_step_planar_ns),
            opt(self.ratio_one_step_planar),
            self.steps,
            opt(self.floor_ns),
            self.below_failures.map_or(String::new(), |n| n.to_string())
        )
    }
}

/// A sweep's result (`sweep.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepResult {
    /// Robot name.
    pub robot: String,
    /// "ankle" or "step".
    pub strategy: String,
    /// Push duration (s).
    pub push_duration_s: f64,
    /// Whether the plant differed from the model.
    pub plant_mismatch: bool,
    /// Per direction.
    pub directions: Vec<DirectionResult>,
    /// The plant the trials ran on when it is not the built-in simulator (e.g. "MuJoCo 3.3.7":
    /// the Python package's `wbc.mujoco_sweep`); absent for the built-in plant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
}

impl SweepResult {
    /// The name of the recovered curve on a recovery map: the strategy, and the plant when it
    /// is not the built-in one.
    pub fn curve_name(&self) -> String {
        match &self.plant {
            Some(p) => format!("{} strategy, {p} plant", self.strategy),
            None => format!("{} strategy", self.strategy),
        }
    }
}

/// The trial of a sweep: a push of `impulse` N·s at `angle_deg` on the torso at 0.5 s.
pub fn direction_trial(angle_deg: f64, impulse: f64, opts: &SweepOptions) -> TrialOptions {
    let (f, a) = (impulse / opts.push_duration, angle_deg.to_radians());
    TrialOptions {
        push_force: Vector3::new(f * a.cos(), f * a.sin(), 0.0),
        push_start: 0.5,
        push_duration: opts.push_duration,
        duration: opts.trial_duration,
        plant: opts.plant.clone(),
        friction: opts.friction,
        observer_gain: opts.observer_gain,
        push_point: opts.push_point,
        strategy: opts.strategy,
        stepper: opts.stepper,
        seed: opts.seed,
        ..TrialOptions::default()
    }
}

/// What the trials of one direction's bisection did besides recovering or not: solver figures
/// that depend only on the trial (deterministic) and wall-clock tick times (not).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BisectionStats {
    /// Trials run (the counted bisection steps and the first failed bracket trial).
    pub trials: usize,
    /// Mean over the trials of the share of ticks the active set settled.
    pub active_set_share: f64,
    /// QP failures (fallback ticks) over all trials.
    pub qp_failures: usize,
    /// Median over the trials of each trial's median tick (µs, wall clock).
    pub tick_median_us: f64,
    /// Largest p99 tick of the trials (µs, wall clock).
    pub tick_p99_us: f64,
}

/// Runs one trial of a bisection: whether it recovered, and then the number of steps it took.
fn recovers(
    robot: &Robot,
    angle_deg: f64,
    impulse: f64,
    opts: &SweepOptions,
    stats: &mut (BisectionStats, Vec<f64>),
) -> Result<Option<usize>, LabError> {
    let s = run_trial(robot, &direction_trial(angle_deg, impulse, opts), None)?;
    if s.interrupted_at_s.is_some() {
        return Err(LabError::Interrupted);
    }
    let (st, medians) = stats;
    st.trials += 1;
    st.active_set_share += s.active_set_share;
    st.qp_failures += s.qp_failures;
    st.tick_p99_us = st.tick_p99_us.max(s.tick_us.p99);
    medians.push(s.tick_us.median);
    Ok((s.recovered == Some(true)).then_some(s.steps.len()))
}

/// The bisection of one direction: bracket `[recovered, not recovered]`, starting at 1.5 × the
/// finite-push bound (beyond what a robot recovers from without stepping) and growing by 1.5
/// while it recovers, then halving, `opts.steps` trials in all (the bracket's first failed trial
/// is not counted); then `opts.verify` pushes below the edge, spaced by the final bracket's width,
/// for the floor ([`DirectionResult::floor_ns`]). Also returns what its trials did
/// ([`BisectionStats`]).
pub fn bisect(
    robot: &Robot,
    angle_deg: f64,
    opts: &SweepOptions,
    progress: &dyn Progress,
) -> Result<(DirectionResult, BisectionStats), LabError> {
    let a = angle_deg.to_radians();
    // The yardstick is the plant's physics: its (perturbed) mass and CoM, with the trials' seed.
    let model = opts.plant.perturbed_model(&robot.model, opts.seed)?;
    let dir = Vector2::new(a.cos(), a.sin());
    let bounds = standing_bounds_of(robot, &model, &dir, opts.push_duration);
    let bound = bounds.finite_push;
    let (mut lo, mut hi) = (0.0, 1.5 * bound.max(1.0));
    let (mut steps, mut taken) = (0, 0);
    let mut stats = (BisectionStats::default(), Vec::new());
    // Every push tried and whether it recovered (for the floor).
    let mut checked = Vec::with_capacity(opts.steps + opts.verify + 1);
    while steps < opts.steps {
        let outcome = recovers(robot, angle_deg, hi, opts, &mut stats)?;
        checked.push((hi, outcome.is_some()));
        let Some(n) = outcome else {
            break;
        };
        (lo, taken) = (hi, n);
        hi *= 1.5;
        steps += 1;
        progress.advance();
    }
    while steps < opts.steps {
        let mid = 0.5 * (lo + hi);
        let outcome = recovers(robot, angle_deg, mid, opts, &mut stats)?;
        checked.push((mid, outcome.is_some()));
        match outcome {
            Some(n) => (lo, taken) = (mid, n),
            None => hi = mid,
        }
        steps += 1;
        progress.advance();
    }
    let below_failures = check_below_edge(
        robot,
        angle_deg,
        (lo, hi),
        opts,
        progress,
        &mut stats,
        &mut checked,
    )?;
    let verified = opts.verify > 0;
    let ratio = |b: f64| if b > 0.0 { lo / b } else { f64::INFINITY };
    let (mut st, mut medians) = stats;
    st.active_set_share /= st.trials.max(1) as f64;
    medians.sort_by(f64::total_cmp);
    st.tick_median_us = medians.get(medians.len() / 2).copied().unwrap_or(0.0);
    let result = DirectionResult {
        angle_deg,
        survived_ns: lo,
        fell_ns: hi,
        bound_ns: bound,
        ratio: ratio(bound),
        bound_impulsive_ns: bounds.impulsive,
        ratio_impulsive: ratio(bounds.impulsive),
        bound_torque_limited_ns: bounds.torque_limited,
        ratio_torque_limited: ratio(bounds.torque_limited),
        bound_one_step_ns: bounds.one_step,
        ratio_one_step: bounds.one_step.map(ratio),
        bound_one_step_planar_ns: bounds.one_step_planar,
        ratio_one_step_planar: bounds.one_step_planar.map(ratio),
        steps: taken,
        floor_ns: verified.then(|| floor(&checked)),
        below_failures: verified.then_some(below_failures),
    };
    Ok((result, st))
}

/// The check below a bisected bracket `(lo, hi)`: `opts.verify` pushes at `lo − i (hi − lo)`
/// (while positive), each appended to `checked` with whether it recovered; returns how many did
/// not.
fn check_below_edge(
    robot: &Robot,
    angle_deg: f64,
    (lo, hi): (f64, f64),
    opts: &SweepOptions,
    progress: &dyn Progress,
    stats: &mut (BisectionStats, Vec<f64>),
    checked: &mut Vec<(f64, bool)>,
) -> Result<usize, LabError> {
    let mut failures = 0;
    for i in 1..=opts.verify {
        let impulse = lo - i as f64 * (hi - lo);
        if impulse <= 0.0 {
            break;
        }
        let recovered = recovers(robot, angle_deg, impulse, opts, stats)?.is_some();
        checked.push((impulse, recovered));
        failures += usize::from(!recovered);
        progress.advance();
    }
    Ok(failures)
}

/// The largest recovered push of `checked` (impulse, recovered) below every one that did not
/// recover (0 when none is).
pub fn floor(checked: &[(f64, bool)]) -> f64 {
    let lowest_failure = checked
        .iter()
        .filter(|(_, recovered)| !recovered)
        .map(|(impulse, _)| *impulse)
        .fold(f64::INFINITY, f64::min);
    checked
        .iter()
        .filter(|(impulse, recovered)| *recovered && *impulse < lowest_failure)
        .map(|(impulse, _)| *impulse)
        .fold(0.0, f64::max)
}

/// Runs the sweep (this shard's directions); a trial that cannot run is an error of the sweep.
pub fn run_sweep(
    robot: &Robot,
    opts: &SweepOptions,
    progress: &dyn Progress,
) -> Result<SweepResult, LabError> {
    run_sweep_with_stats(robot, opts, progress).map(|(r, _)| r)
}

/// [`run_sweep`], with each direction's [`BisectionStats`] (in the result's direction order).
pub fn run_sweep_with_stats(
    robot: &Robot,
    opts: &SweepOptions,
    progress: &dyn Progress,
) -> Result<(SweepResult, Vec<BisectionStats>), LabError> {
    let (i, n) = opts.shard;
    let ks: Vec<usize> = (0..opts.directions).filter(|k| k % n.max(1) == i).collect();
    progress.start((ks.len() * (opts.steps + opts.verify)) as u64);
    let mut results = ks
        .par_iter()
        .map(|&k| {
            bisect(
                robot,
                360.0 * k as f64 / opts.directions as f64,
                opts,
                progress,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    results.sort_by(|a, b| a.0.angle_deg.total_cmp(&b.0.angle_deg));
    let (directions, stats) = results.into_iter().unzip();
    Ok((
        SweepResult {
            robot: robot.name.clone(),
            strategy: opts.strategy.name().to_string(),
            push_duration_s: opts.push_duration,
            plant_mismatch: !opts.plant.is_ideal(),
            directions,
            plant: None,
        },
        stats,
    ))
}

/// Reads a `sweep.json` written by [`write_outputs`].
pub fn read_result(path: &Path) -> Result<SweepResult, LabError> {
    let text = std::fs::read_to_string(path).map_err(|e| LabError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| LabError::io(path, e))
}

/// Writes `sweep.json`, `sweep.csv` and `recovery_map.png` into `dir`; the map also draws the
/// recovered curve of `compare` (another sweep of the same robot, e.g. the other strategy).
pub fn write_outputs(
    result: &SweepResult,
    compare: Option<&SweepResult>,
    dir: &Path,
) -> Result<(), LabError> {
    std::fs::create_dir_all(dir).map_err(|e| LabError::io(dir, e))?;
    let json = serde_json::to_string_pretty(result).map_err(|e| LabError::io(dir, e))?;
    let path = dir.join("sweep.json");
    std::fs::write(&path, json).map_err(|e| LabError::io(&path, e))?;
    let mut csv = format!("{}\n", DirectionResult::CSV_HEADER);
    for d in &result.directions {
        csv.push_str(&d.csv_fields());
        csv.push('\n');
    }
    let path = dir.join("sweep.csv");
    std::fs::write(&path, csv).map_err(|e| LabError::io(&path, e))?;
    super::plot::recovery_map(result, compare, &dir.join("recovery_map.png"))
}

#[cfg(test)]
mod tests {
    use super::floor;

    #[test]
    fn the_floor_is_the_largest_recovered_push_below_every_failure() {
        // A bisection's pushes: 1.5 recovered, 2.25 not, then 1.875 recovered, 2.06 not.
        let bisection = [(1.5, true), (2.25, false), (1.875, true), (2.0625, false)];
        assert_eq!(floor(&bisection), 1.875);
        // Checked below the edge at its resolution: all recovered, the floor is the edge.
        let mut monotone = bisection.to_vec();
        monotone.extend([(1.6875, true), (1.5, true)]);
        assert_eq!(floor(&monotone), 1.875);
        // One below the edge did not recover: the floor is the largest recovered push under it.
        let mut gap = bisection.to_vec();
        gap.extend([(1.6875, false), (1.5, true)]);
        assert_eq!(floor(&gap), 1.5);
        // Nothing recovered below the lowest failure.
        assert_eq!(floor(&[(1.5, false), (0.75, false)]), 0.0);
        assert_eq!(floor(&[]), 0.0);
    }
}
