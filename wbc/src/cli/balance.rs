//! `wbc balance`: one push-recovery trial with a recording and a summary.

use super::{CliError, RobotArgs};
use crate::lab::trial::{run_trial, PushPoint, Strategy, TickObserver, TrialOptions, TrialSummary};
use crate::record::{MeshSearch, Recorder};
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `wbc balance`.
#[derive(clap::Args)]
pub struct BalanceArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Push force FX,FY,FZ (N, world frame).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 120.0, 0.0], allow_hyphen_values = true)]
    push_force: Vec<f64>,
    /// Push start (s).
    #[arg(long, default_value_t = 1.0)]
    push_start: f64,
    /// Push duration (s).
    #[arg(long, default_value_t = 0.1)]
    push_duration: f64,
    /// Frame the push acts on (default: the config's torso_frame).
    #[arg(long)]
    push_link: Option<String>,
    /// Where on the pushed frame's body the push acts: through the standing CoM (the experiment
    /// of the 0-step bounds) or at the frame's origin (above the CoM: a moment the bounds do not
    /// count).
    #[arg(long, value_enum, default_value_t = PushPoint::Com)]
    push_point: PushPoint,
    /// Length of the run (s); recovery is judged when it ends at least 3 s after the push.
    #[arg(long, default_value_t = 4.5)]
    duration: f64,
    /// Ground friction coefficient (default: the config's per contact).
    #[arg(long)]
    friction: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A plant that differs from the model: a TOML file of `[plant]` keys (overrides the robot
    /// config's `[plant]` table).
    #[arg(long, value_name = "FILE.toml")]
    plant: Option<PathBuf>,
    /// Typical sensor noise on (1 mrad encoders, 2 mrad IMU; adds to the plant's).
    #[arg(long)]
    noise: bool,
    /// Actuator latency in control periods (adds to the plant's).
    #[arg(long, default_value_t = 0)]
    delay: usize,
    /// Solve every tick with clarabel (the exact active-set solve off), for comparison.
    #[arg(long)]
    clarabel_only: bool,
    /// Recover with the feet where they are (ankle) or by stepping (step; a robot with two
    /// feet). Default: step for a robot whose config has a `[stepping]` table, else ankle.
    #[arg(long, value_enum)]
    strategy: Option<Strategy>,
    /// Step with a soft landing (`StepperSettings::soft_landing`): the sole meets the ground at
    /// this speed (m/s; 0.05 without a value) on its planned point, at some cost in recovery.
    #[arg(long, value_name = "M/S", num_args = 0..=1, default_missing_value = "0.05")]
    soft_landing: Option<f64>,
    /// The gain K (1/s) of the controller's disturbance observer, which estimates the push from
    /// the generalised momentum and the feet's contact forces (time constant 1/K).
    #[arg(long, default_value_t = crate::estimation::DEFAULT_OBSERVER_GAIN, conflicts_with = "no_observer")]
    observer_gain: f64,
    /// Turn the disturbance observer off (the controller then sees a push only through the
    /// state it moved).
    #[arg(long)]
    no_observer: bool,
    /// A real-time budget per tick (ms, wall clock): clarabel stops when it runs out and the tick
    /// falls back (status "over budget", counted in the summary). Off by default, so that a run
    /// gives the same result on any machine.
    #[arg(long, value_name = "MS")]
    tick_budget: Option<f64>,
    /// Recording file.
    #[arg(long, default_value = "balance.rrd")]
    save: PathBuf,
    /// Do not write a recording.
    #[arg(long, conflicts_with_all = ["spawn", "connect"])]
    no_save: bool,
    /// Stream to a newly spawned viewer instead of a file.
    #[arg(long)]
    spawn: bool,
    /// Stream to a running viewer (gRPC URL, loopback by default).
    #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    connect: Option<String>,
    /// Log every N ticks.
    #[arg(long, default_value_t = 1)]
    log_every: usize,
    /// A folder holding the packages that `package://` mesh paths name (repeatable; also
    /// `ROS_PACKAGE_PATH`, and the URDF's folder and its ancestors).
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Print the summary as JSON on stdout (human summary on stderr).
    #[arg(long)]
    json: bool,
}

impl BalanceArgs {
    fn trial_options(&self, robot: &robots::Robot) -> Result<TrialOptions, CliError> {
        let [fx, fy, fz] = self.push_force[..] else {
            return Err(CliError::Usage {
                flag: "--push-force",
                reason: format!("takes FX,FY,FZ, got {} values", self.push_force.len()),
            });
        };
        Ok(TrialOptions {
            push_force: nalgebra::Vector3::new(fx, fy, fz),
            push_start: self.push_start,
            push_duration: self.push_duration,
            push_link: self.push_link.clone(),
            push_point: self.push_point,
            duration: self.duration,
            friction: self.friction,
            seed: self.seed,
            plant: super::plant_config(robot, self.plant.as_deref(), self.noise, self.delay)?,
            log_every: self.log_every,
            clarabel_only: self.clarabel_only,
            observer_gain: (!self.no_observer).then_some(self.observer_gain),
            tick_budget: self.tick_budget.map(|ms| ms * 1e-3),
            strategy: self
                .strategy
                .unwrap_or_else(|| Strategy::default_for(robot)),
            stepper: super::stepper_settings(self.soft_landing),
            ..Default::default()
        })
    }

    fn recorder(&self, robot: &robots::Robot) -> Result<Option<Recorder>, CliError> {
        let meshes = MeshSearch::new(robot.urdf_dir.clone(), self.package_path.clone());
        let rec = if self.no_save {
            return Ok(None);
        } else if self.spawn || self.connect.is_some() {
            let addr = self.connect.as_deref();
            Recorder::live(self.spawn, addr, &robot.model, &robot.urdf_text, &meshes)?
        } else {
            let path = self.save.to_string_lossy();
            Recorder::create_with_meshes(&path, &robot.model, &robot.urdf_text, &meshes)?
        };
        for w in rec.warnings() {
            eprintln!("warning: {w}");
        }
        Ok(Some(rec))
    }
}

/// Runs `wbc balance`: exit status 0 when the trial ran, whatever its outcome.
pub fn run(a: BalanceArgs) -> Result<ExitCode, CliError> {
    let robot = a.robot.load()?;
    let opts = a.trial_options(&robot)?;
    let mut recorder = a.recorder(&robot)?;
    super::install_interrupt_handler();
    let observer = recorder.as_mut().map(|r| r as &mut dyn TickObserver);
    let summary = run_trial(&robot, &opts, observer)?;
    if let Some(r) = recorder.as_ref() {
        if let Err(e) = r.flush() {
            eprintln!("warning: {e}");
        }
    }
    drop(recorder);
    let text = describe(&summary);
    if a.json {
        eprintln!("{text}");
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("{text}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The outcome line: fell, interrupted, recovered, survived but not recovered, or not judged.
fn outcome(s: &TrialSummary) -> String {
    match (
        &s.fell_at_s,
        &s.fall_reason,
        s.interrupted_at_s,
        s.recovered,
    ) {
        (Some(t), Some(r), _, _) => format!("FELL at {t:.3} s ({r})"),
        (_, _, Some(t), _) => {
            format!("INTERRUPTED at {t:.2} s (no fall before; recovery not judged)")
        }
        (_, _, _, Some(true)) => "RECOVERED (at rest after the push)".to_string(),
        (_, _, _, Some(false)) => format!(
            "SURVIVED, NOT RECOVERED (failed: {})",
            s.recovery.failed.join(", ")
        ),
        _ => "SURVIVED (run too short after the push to judge recovery)".to_string(),
    }
}

/// The human summary of a trial.
pub fn describe(s: &TrialSummary) -> String {
    let outcome = outcome(s);
    let f = &s.push.force_n;
    let r = &s.recovery;
    let p = &s.prediction_error;
    let feet: Vec<String> = p
        .feet
        .iter()
        .map(|f| {
            format!(
                "{} {:.1} N / {:.2} N·m / CoP {:.1} mm",
                f.contact,
                f.force_rms_n,
                f.moment_rms_nm,
                1e3 * f.cop_rms_m
            )
        })
        .collect();
    let recording = s.recording.as_ref().map(|r| {
        format!(
            "\n  recording: {r} (logging {:.0} µs per tick, outside the tick)",
            s.log_us_mean
        )
    });
    let steps: Vec<String> = s
        .steps
        .iter()
        .map(|st| {
            let landed = st.landed_xy.map_or("not landed".to_string(), |l| {
                let impact = st
                    .impact_speed_mps
                    .map_or(String::new(), |v| format!(" at {v:.3} m/s"));
                let at = st.touchdown_s.map_or(String::new(), |t| {
                    format!(" {:.3} s after lift-off", t - st.liftoff_s)
                });
                format!("landed ({:.3}, {:.3}){at}{impact}", l[0], l[1])
            });
            format!(
                "{} off at {:.3} s, planned ({:.3}, {:.3}), {landed}",
                st.foot, st.liftoff_s, st.planned_xy[0], st.planned_xy[1]
            )
        })
        .collect();
    let stepping = format!(
        "\n  strategy {}: {} step(s){}{}; 1-step bound {} (planar {})",
        s.strategy,
        s.steps.len(),
        if steps.is_empty() { "" } else { ": " },
        steps.join("; "),
        s.bounds_ns
            .one_step
            .map_or("none".to_string(), |b| format!("{b:.2} N·s")),
        s.bounds_ns
            .one_step_planar
            .map_or("none".to_string(), |b| format!("{b:.2} N·s")),
    );
    format!(
        "{robot}: {outcome}{mismatch}{stepping}\n  push {:.1} N on {} {} for {:.3} s at {:.2} s = {:.2} N·s; 0-step bounds: finite-push {:.2} N·s (ratio {:.2}), torque-limited {:.2} N·s, impulsive {:.2} N·s\n  \
         at the end: CoM speed {:.3} m/s, capture-point margin {:.4} m; max stance slip {:.4} m{}; max joint-limit excess {:.2e} rad\n  \
         peak CoM excursion {:.4} m, peak capture-point excursion {:.4} m, min capture-point margin {:.4} m\n  \
         tick {:.0} µs mean ({:.0} assembly + {:.0} solve), {:.0} µs median, {:.0} µs p99, {:.0} µs max; {} ticks over the {:.0} ms period; {:.2} % settled by the active set, {:.1} clarabel iterations per tick; {} QP failures ({} over budget), {} relaxed, over {} ticks\n  \
         plant vs prediction (after {:.1} s, no push, {} ticks): q̈ relative RMS median {:.3}, worst {:.3} ({}); per foot: {}{}",
        (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
        s.push.frame,
        s.push.point.name(),
        s.push.duration_s,
        s.push.start_s,
        s.push.impulse_ns,
        s.bounds_ns.finite_push,
        s.impulse_to_bound,
        s.bounds_ns.torque_limited,
        s.bounds_ns.impulsive,
        r.com_speed_mps,
        r.capture_point_margin_m,
        r.max_slip_m,
        r.max_slip_point.as_ref().map_or(String::new(), |p| format!(" ({p})")),
        r.joint_limit_excess_rad,
        s.peak_com_error_m,
        s.peak_capture_point_excursion_m,
        s.min_capture_point_margin_m,
        s.tick_us.mean,
        s.assemble_us_mean,
        s.qp_solve_us_mean,
        s.tick_us.median,
        s.tick_us.p99,
        s.tick_us.max,
        s.deadline_misses,
        1.0,
        100.0 * s.active_set_share,
        s.qp_iterations_mean,
        s.qp_failures,
        s.over_budget_ticks,
        s.relaxed_ticks,
        s.ticks,
        p.settle_s,
        p.ticks,
        p.median_relative,
        p.worst_relative,
        p.worst_coordinate,
        feet.join("; "),
        recording.unwrap_or_default(),
        robot = s.robot,
        mismatch = if s.plant_mismatch { " [plant differs from the model]" } else { "" },
    )
}
