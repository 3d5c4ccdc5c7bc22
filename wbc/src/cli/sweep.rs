//! `wbc push-sweep`: a sweep with a progress bar, its outputs, and optionally the recordings of
//! the largest recovered and the first not-recovered trial of each direction.

use super::{CliError, RobotArgs};
use crate::lab::study::{CellResult, Study};
use crate::lab::sweep::{
    direction_trial, run_sweep_with_stats, write_outputs, BisectionStats, Progress, SweepOptions,
    SweepResult,
};
use crate::lab::trial::{run_trial, PushPoint, Strategy};
use crate::record::Recorder;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Flags of `wbc push-sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Number of push directions.
    #[arg(long, default_value_t = 16)]
    directions: usize,
    /// Push duration (s).
    #[arg(long, default_value_t = 0.1)]
    push_duration: f64,
    /// Bisection steps per direction.
    #[arg(long, default_value_t = 8)]
    steps: usize,
    /// Pushes checked below each direction's bisected edge, at the bisection's resolution: the
    /// floor column is the largest checked push below every one that did not recover (a
    /// bisection assumes the recovered pushes are an interval; with stepping they are not
    /// always).
    #[arg(long, default_value_t = 0)]
    verify: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run shard I of N (directions k with k mod N = I), e.g. `--shard 0/4`.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Trial length (s); the push starts at 0.5 s and recovery is judged 3 s after it ends.
    #[arg(long, default_value_t = 3.6)]
    trial_duration: f64,
    /// A plant that differs from the model (TOML of `[plant]` keys; overrides the robot
    /// config's `[plant]`).
    #[arg(long, value_name = "FILE.toml")]
    plant: Option<PathBuf>,
    /// Ground friction coefficient (default: the config's per contact).
    #[arg(long)]
    friction: Option<f64>,
    /// Where on the torso's body the pushes act: through the standing CoM (the experiment of the
    /// 0-step bounds) or at the torso frame's origin.
    #[arg(long, value_enum, default_value_t = PushPoint::Com)]
    push_point: PushPoint,
    /// Turn the controller's disturbance observer off (it estimates the push from the
    /// generalised momentum and the feet's contact forces).
    #[arg(long)]
    no_observer: bool,
    /// Recover with the feet where they are (ankle) or by stepping (step). Default: step for a
    /// robot whose config has a `[stepping]` table, else ankle.
    #[arg(long, value_enum)]
    strategy: Option<Strategy>,
    /// Step with a soft landing (`StepperSettings::soft_landing`): the sole meets the ground at
    /// this speed (m/s; 0.05 without a value) on its planned point, at some cost in recovery.
    #[arg(long, value_name = "M/S", num_args = 0..=1, default_missing_value = "0.05")]
    soft_landing: Option<f64>,
    /// Another sweep's `sweep.json` (e.g. the other strategy's) whose recovered curve the
    /// recovery map draws beside this one's.
    #[arg(long, value_name = "SWEEP.json")]
    compare: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Also write the recordings of the largest recovered and the first not-recovered trial per direction
    /// (into OUT/recordings).
    #[arg(long)]
    record_worst: bool,
}

/// An indicatif bar as the sweep's progress.
pub(super) struct Bar(pub(super) ProgressBar);

impl Progress for Bar {
    fn start(&self, trials: u64) {
        self.0.set_length(trials);
    }
    fn advance(&self) {
        self.0.inc(1);
    }
}

/// `I/N` with `0 ≤ I < N`.
pub(super) fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    s.split_once('/')
        .and_then(|(i, n)| Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
        .filter(|(i, n)| *n > 0 && i < n)
        .ok_or_else(|| CliError::Usage {
            flag: "--shard",
            reason: format!("must be I/N with 0 ≤ I < N, got '{s}'"),
        })
}

/// Sets the number of worker threads (`--jobs`; default: all cores).
pub(super) fn set_jobs(jobs: Option<usize>) -> Result<(), CliError> {
    if let Some(j) = jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global()
            .map_err(|e| CliError::Usage {
                flag: "--jobs",
                reason: e.to_string(),
            })?;
    }
    Ok(())
}

/// The one-line study a push-sweep is: its flags as a study file ([`crate::lab::study`]), so
/// that its shards merge with `wbc study merge` like a study's.
fn as_study(a: &SweepArgs, opts: &SweepOptions) -> Result<String, CliError> {
    let abs = |p: &Path| -> Result<String, CliError> {
        let p = std::fs::canonicalize(p).map_err(|e| crate::lab::LabError::io(p, e))?;
        Ok(format!("{:?}", p.display().to_string()))
    };
    if a.robot.urdf.is_some() {
        return Err(CliError::Usage {
            flag: "--urdf",
            reason: "push-sweep's shards are a study, whose robots are configs: set `urdf` in \
                     the robot config instead"
                .into(),
        });
    }
    let robot = match &a.robot.robot_config {
        Some(c) => abs(c)?,
        None => format!("{:?}", a.robot.robot),
    };
    let mut text = format!(
        "# `wbc push-sweep` as a one-line study (written by push-sweep; merge shards with \
         `wbc study merge`).\nname = \"push-sweep\"\nrobots = [{robot}]\nstrategy = [\"{}\"]\n\
         directions = {}\nbisection_steps = {}\nverify = {}\nduration_s = {}\nseed = {}\npush_point = \"{}\"\n\
         observer = {}\n\n[grid]\npush_duration_s = [{}]\n",
        opts.strategy.name(),
        opts.directions,
        opts.steps,
        opts.verify,
        opts.trial_duration,
        opts.seed,
        match opts.push_point {
            PushPoint::Com => "com",
            PushPoint::Frame => "frame",
        },
        opts.observer_gain.is_some(),
        opts.push_duration,
    );
    if let Some(mu) = opts.friction {
        text.push_str(&format!("friction = [{mu}]\n"));
    }
    if let Some(p) = &a.plant {
        text.push_str(&format!("plant = [{}]\n", abs(p)?));
    }
    Ok(text)
}

/// Writes the sweep's shard as a study's: `OUT/study.toml` and `OUT/results/shard-I.jsonl`
/// (replaced: a push-sweep does not resume).
fn write_shard(
    a: &SweepArgs,
    opts: &SweepOptions,
    result: &SweepResult,
    stats: &[BisectionStats],
) -> Result<(), CliError> {
    let text = as_study(a, opts)?;
    let study = Study::parse_cells(&text)?;
    let cells = study.shard_cells(opts.shard);
    let mut lines = String::new();
    for ((cell, d), st) in cells.into_iter().zip(&result.directions).zip(stats) {
        let row = CellResult {
            cell,
            result: d.clone(),
            stats: *st,
        };
        lines.push_str(&serde_json::to_string(&row)?);
        lines.push('\n');
    }
    let results = a.out.join("results");
    std::fs::create_dir_all(&results).map_err(|e| crate::lab::LabError::io(&results, e))?;
    let path = crate::lab::study::shard_file(&a.out, opts.shard.0);
    std::fs::write(&path, lines).map_err(|e| crate::lab::LabError::io(&path, e))?;
    let copy = a.out.join("study.toml");
    std::fs::write(&copy, text).map_err(|e| crate::lab::LabError::io(&copy, e))?;
    Ok(())
}

/// Runs `wbc push-sweep`.
pub fn run(a: SweepArgs) -> Result<ExitCode, CliError> {
    let robot = a.robot.load()?;
    let shard = parse_shard(&a.shard)?;
    // Read before the sweep runs: a bad path fails at once.
    let compare = a
        .compare
        .as_deref()
        .map(crate::lab::sweep::read_result)
        .transpose()?;
    set_jobs(a.jobs)?;
    let opts = SweepOptions {
        directions: a.directions.max(1),
        push_duration: a.push_duration,
        steps: a.steps,
        verify: a.verify,
        shard,
        trial_duration: a.trial_duration,
        plant: super::plant_config(&robot, a.plant.as_deref(), false, 0)?,
        friction: a.friction,
        push_point: a.push_point,
        observer_gain: (!a.no_observer).then_some(crate::estimation::DEFAULT_OBSERVER_GAIN),
        strategy: a.strategy.unwrap_or_else(|| Strategy::default_for(&robot)),
        stepper: super::stepper_settings(a.soft_landing),
        ..SweepOptions::default()
    };
    let t = std::time::Instant::now();
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (result, stats) = run_sweep_with_stats(&robot, &opts, &Bar(bar.clone()))?;
    bar.finish_and_clear();
    write_outputs(&result, compare.as_ref(), &a.out)?;
    write_shard(&a, &opts, &result, &stats)?;
    if a.record_worst {
        record_worst(&robot, &opts, &result, &a.out.join("recordings"))?;
    }
    print_table(&result);
    println!(
        "{} directions in {:.1} s; wrote {}",
        result.directions.len(),
        t.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Re-runs the largest recovered and the first not-recovered trial of each direction with a
/// recording.
fn record_worst(
    robot: &robots::Robot,
    opts: &SweepOptions,
    result: &SweepResult,
    dir: &Path,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::lab::LabError::io(dir, e))?;
    for d in &result.directions {
        for (tag, impulse) in [("recovered", d.survived_ns), ("not_recovered", d.fell_ns)] {
            let path = dir.join(format!("dir_{:05.1}_{tag}.rrd", d.angle_deg));
            let mut rec =
                Recorder::create(&path.to_string_lossy(), &robot.model, &robot.urdf_text)?;
            run_trial(
                robot,
                &direction_trial(d.angle_deg, impulse, opts),
                Some(&mut rec),
            )?;
            rec.flush()?;
        }
    }
    Ok(())
}

fn print_table(result: &SweepResult) {
    println!("strategy: {}", result.strategy);
    println!(
        "{:>9} {:>13} {:>17} {:>7} {:>15} {:>7} {:>14} {:>7} {:>14} {:>7} {:>14} {:>7} {:>5} {:>13}",
        "angle",
        "recovered",
        "finite-push bound",
        "ratio",
        "impulsive bound",
        "ratio",
        "torque-limited",
        "ratio",
        "1-step bound",
        "ratio",
        "planar 1-step",
        "ratio",
        "steps",
        "floor"
    );
    let opt = |x: Option<f64>, unit: &str| x.map_or("—".to_string(), |v| format!("{v:.2}{unit}"));
    for d in &result.directions {
        println!(
            "{:>8.1}° {:>9.2} N·s {:>13.2} N·s {:>7.2} {:>11.2} N·s {:>7.2} {:>10.2} N·s {:>7.2} {:>14} {:>7} {:>14} {:>7} {:>5} {:>13}",
            d.angle_deg,
            d.survived_ns,
            d.bound_ns,
            d.ratio,
            d.bound_impulsive_ns,
            d.ratio_impulsive,
            d.bound_torque_limited_ns,
            d.ratio_torque_limited,
            opt(d.bound_one_step_ns, " N·s"),
            opt(d.ratio_one_step, ""),
            opt(d.bound_one_step_planar_ns, " N·s"),
            opt(d.ratio_one_step_planar, ""),
            d.steps,
            opt(d.floor_ns, " N·s")
        );
    }
    let worst = result
        .directions
        .iter()
        .map(|d| d.ratio)
        .fold(f64::INFINITY, f64::min);
    let worst_torque = result
        .directions
        .iter()
        .map(|d| d.ratio_torque_limited)
        .fold(f64::INFINITY, f64::min);
    println!(
        "worst ratio to the finite-push bound {worst:.2}, to the torque-limited bound {worst_torque:.2}"
    );
}
