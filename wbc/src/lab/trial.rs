//! The push-recovery trial: the robot stands on the plant, is pushed, and the controller keeps
//! it up; the closed loop is wired here once (sense → `Controller::step` → plant), for the CLI,
//! the sweeps, the fault campaigns and the tests.

use super::metrics::{PredictionError, TickTimes, TrialMetrics};
use super::{bounds, scenario, LabError};
use crate::Controller;
use nalgebra::{Vector2, Vector3};
use robots::Robot;
use serde::Serialize;
use sim::{Push, SimConfig, Simulator};
use std::time::Instant;

/// Options of a trial.
#[derive(Clone, Debug)]
pub struct TrialOptions {
    /// Push force (N, world).
    pub push_force: Vector3<f64>,
    /// Push start (s).
    pub push_start: f64,
    /// Push duration (s).
    pub push_duration: f64,
    /// Pushed frame (default: the config's torso frame).
    pub push_link: Option<String>,
    /// Trial length (s).
    pub duration: f64,
    /// Ground friction override.
    pub friction: Option<f64>,
    /// Seed of noise.
    pub seed: u64,
    /// Sensor noise on (encoders 1 mrad, velocities 0.01 rad/s, IMU 2 mrad, gyro 0.01 rad/s).
    pub noise: bool,
    /// Actuator delay in control periods.
    pub delay: usize,
    /// Log every N ticks to the recording.
    pub log_every: usize,
    /// Scale of the actuators' effort limits in the plant (torque saturation fault).
    pub effort_scale: f64,
    /// A low-friction patch: the named contact's points get this friction coefficient.
    pub patch: Option<(String, f64)>,
    /// At the push start, re-make the first contact with a force ramp of this duration (s): the
    /// push lands while that foot's force bound ramps up from zero.
    pub ramp_at_push: Option<f64>,
    /// Solve every tick with clarabel (the active-set solve off), for comparison.
    pub clarabel_only: bool,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            push_force: Vector3::new(0.0, 120.0, 0.0),
            push_start: 1.0,
            push_duration: 0.1,
            push_link: None,
            duration: 4.0,
            friction: None,
            seed: 0,
            noise: false,
            delay: 0,
            log_every: 1,
            effort_scale: 1.0,
            patch: None,
            ramp_at_push: None,
            clarabel_only: false,
        }
    }
}

/// Push description in the summary.
#[derive(Clone, Debug, Serialize)]
pub struct PushSummary {
    /// Force (N).
    pub force_n: [f64; 3],
    /// Start (s).
    pub start_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Impulse magnitude (N·s).
    pub impulse_ns: f64,
}

/// The result of a trial (`wbc balance --json`).
#[derive(Clone, Debug, Serialize)]
pub struct TrialSummary {
    /// Robot name.
    pub robot: String,
    /// Survived the whole run.
    pub survived: bool,
    /// Time of the fall.
    pub fell_at_s: Option<f64>,
    /// Why it fell.
    pub fall_reason: Option<String>,
    /// Length of the run (s).
    pub duration_s: f64,
    /// The push.
    pub push: PushSummary,
    /// LIP capture-point bound for the push direction (N·s).
    pub capture_point_bound_ns: f64,
    /// Impulse / bound.
    pub impulse_to_bound: f64,
    /// Peak CoM distance from its initial position (m).
    pub peak_com_error_m: f64,
    /// Peak capture-point excursion from its initial position (m).
    pub peak_capture_point_excursion_m: f64,
    /// Smallest capture-point margin inside the support polygon over the run (m; negative: outside).
    pub min_capture_point_margin_m: f64,
    /// Controller tick time.
    pub tick_us: TickTimes,
    /// Mean clarabel iterations per solved tick (0 on ticks the active set settled).
    pub qp_iterations_mean: f64,
    /// Share of ticks the exact active-set solve settled (the rest went to clarabel).
    pub active_set_share: f64,
    /// Mean time in the solvers per tick (µs).
    pub qp_solve_us_mean: f64,
    /// Mean time filling dynamics, tasks and the QP per tick (µs).
    pub assemble_us_mean: f64,
    /// Mean time spent logging to the recording per tick (µs; after the controller returned, so
    /// outside the tick time).
    pub log_us_mean: f64,
    /// Ticks whose QP did not solve (fallbacks).
    pub qp_failures: usize,
    /// Plant versus prediction.
    pub prediction_error: PredictionError,
    /// Recording path.
    pub recording: Option<String>,
    /// Ticks run.
    pub ticks: usize,
}

/// What an observer of a trial sees after each logged tick.
pub struct TrialTick<'a> {
    /// Tick index.
    pub tick: usize,
    /// Plant time after the tick (s).
    pub time: f64,
    /// The controller after its step.
    pub controller: &'a Controller,
    /// The plant after its step.
    pub plant: &'a Simulator,
    /// The support polygon (convex hull of the contact points on the ground).
    pub support_polygon: &'a [Vector2<f64>],
    /// The capture point.
    pub capture_point: Vector2<f64>,
}

/// Something that watches a trial tick by tick (a recorder), outside the tick's timing.
pub trait TickObserver {
    /// Called every `log_every` ticks, after the plant stepped.
    fn observe(&mut self, tick: &TrialTick);
    /// Where the observation goes (a recording path), for the summary.
    fn destination(&self) -> Option<String> {
        None
    }
}

/// The plant's configuration for a trial's options: control period, seed, sensor noise,
/// actuator delay and effort scale.
fn plant_config(robot: &Robot, opts: &TrialOptions, dt: f64) -> SimConfig {
    let mut config = SimConfig {
        control_period: dt,
        seed: opts.seed,
        ..SimConfig::default()
    };
    if opts.noise {
        config.sensors = sim::Sensors {
            q_std: 1e-3,
            v_std: 1e-2,
            orientation_std: 2e-3,
            gyro_std: 1e-2,
        };
    }
    config.actuators.delay_periods = opts.delay;
    if opts.effort_scale != 1.0 {
        let m = &robot.model;
        config.actuators.effort_limits = Some(
            (0..m.n_actuated())
                .map(|i| m.actuated_joint(i).effort_limit * opts.effort_scale)
                .collect(),
        );
    }
    config
}

/// The plant of a trial: standing, with its low-friction patch and its push.
fn plant(robot: &Robot, q0: &[f64], opts: &TrialOptions, dt: f64) -> Result<Simulator, LabError> {
    let mut plant = scenario::simulator(robot, q0, plant_config(robot, opts, dt), opts.friction)?;
    if let Some((name, mu)) = &opts.patch {
        let prefix = format!("{name}_");
        let idx: Vec<usize> = (0..plant.contact_points().len())
            .filter(|&i| plant.contact_points()[i].name.starts_with(&prefix))
            .collect();
        if idx.is_empty() {
            return Err(LabError::Option {
                option: "low-friction patch",
                reason: format!("no contact named '{name}'"),
            });
        }
        for i in idx {
            plant.set_point_friction(i, Some(*mu));
        }
    }
    let frame = opts
        .push_link
        .as_deref()
        .unwrap_or(&robot.config.torso_frame);
    let (body, point) = scenario::push_target(robot, frame)?;
    plant.add_push(Push {
        body,
        point,
        force: opts.push_force,
        start: opts.push_start,
        duration: opts.push_duration,
    });
    Ok(plant)
}

/// Runs one trial. `observer` sees every `log_every`-th tick after the controller returned.
pub fn run_trial(
    robot: &Robot,
    opts: &TrialOptions,
    mut observer: Option<&mut dyn TickObserver>,
) -> Result<TrialSummary, LabError> {
    let q0 = robot.standing_configuration();
    let dt = 1e-3;
    let mut ctrl = scenario::balance_controller(robot, q0.as_slice(), dt)?;
    ctrl.settings.active_set = !opts.clarabel_only;
    let mut plant = plant(robot, q0.as_slice(), opts, dt)?;
    let ticks = (opts.duration / dt).round() as usize;
    let mut metrics = TrialMetrics::with_capacity(ticks);
    let mut fell: Option<(f64, String)> = None;
    let ramp_tick = opts
        .ramp_at_push
        .map(|_| (opts.push_start / dt).round() as usize);
    for tick in 0..ticks {
        if let (true, Some(ramp)) = (Some(tick) == ramp_tick, opts.ramp_at_push) {
            remake_first_contact(&mut ctrl, ramp)?;
        }
        closed_loop_tick(&mut ctrl, &mut plant, &mut metrics, opts.delay == 0)?;
        let (hull, xi) = balance_state(&ctrl, &plant);
        metrics.record_balance(&ctrl.data().com, &xi, &hull);
        if let Some(obs) = observer.as_deref_mut() {
            if tick % opts.log_every.max(1) == 0 {
                let t_log = Instant::now();
                obs.observe(&TrialTick {
                    tick,
                    time: plant.time(),
                    controller: &ctrl,
                    plant: &plant,
                    support_polygon: &hull,
                    capture_point: xi,
                });
                metrics.log_us += t_log.elapsed().as_secs_f64() * 1e6;
            }
        }
        if let Some(reason) = plant.fallen() {
            fell = Some((plant.time(), reason.to_string()));
            break;
        }
        if super::stop_requested() {
            break;
        }
    }
    let recording = observer.and_then(|o| o.destination());
    Ok(summarise(robot, opts, &metrics, ticks, fell, recording))
}

/// Re-makes the first contact with a force ramp of `ramp` seconds (a push that lands while one
/// foot's force bound ramps up from zero).
fn remake_first_contact(ctrl: &mut Controller, ramp: f64) -> Result<(), LabError> {
    if let Some(c) = ctrl.contacts().first().cloned() {
        ctrl.remove_contact(&c.name, 0.0)?;
        ctrl.add_contact(c, ramp)?;
    }
    Ok(())
}

/// What one closed-loop tick sensed, and how long the controller took.
pub struct SensedTick {
    /// The sensed configuration the controller saw.
    pub q: nalgebra::DVector<f64>,
    /// The sensed velocity.
    pub v: nalgebra::DVector<f64>,
    /// Wall-clock time of `Controller::step` (µs).
    pub tick_us: f64,
}

/// The closed loop, wired once: sense → [`Controller::step`] (timed) → actuate one control period.
/// The command is then `ctrl.command()`, the plant's period `plant.last_report()`.
pub fn closed_loop_step(
    ctrl: &mut Controller,
    plant: &mut Simulator,
) -> Result<SensedTick, LabError> {
    let (q, v) = plant.sense();
    let t0 = Instant::now();
    let cmd = ctrl.step(q.as_slice(), v.as_slice())?;
    let tick_us = t0.elapsed().as_secs_f64() * 1e6;
    plant.step(cmd.tau.as_slice())?;
    Ok(SensedTick { q, v, tick_us })
}

/// One tick of a trial: [`closed_loop_step`], its metrics, and the prediction compared when the
/// plant applied exactly what was commanded (`undelayed`) and the tick solved.
fn closed_loop_tick(
    ctrl: &mut Controller,
    plant: &mut Simulator,
    metrics: &mut TrialMetrics,
    undelayed: bool,
) -> Result<(), LabError> {
    let sensed = closed_loop_step(ctrl, plant)?;
    let cmd = ctrl.command();
    metrics.record_command(sensed.tick_us, cmd);
    if cmd.status.is_solved() && undelayed {
        let dt = plant.config.control_period;
        let pushed = plant.pushes().iter().any(|p| p.active(plant.time() - dt));
        metrics.record_prediction(plant, cmd, pushed);
    }
    Ok(())
}

/// The support polygon of the plant's grounded contact points and the capture point from the
/// controller's CoM (the state the controller saw).
fn balance_state(ctrl: &Controller, plant: &Simulator) -> (Vec<Vector2<f64>>, Vector2<f64>) {
    let d = ctrl.data();
    let g = -ctrl.model().gravity.z;
    let omega = (g / d.com.z.max(1e-3)).sqrt();
    let xi = Vector2::new(d.com.x + d.vcom.x / omega, d.com.y + d.vcom.y / omega);
    let hull = bounds::convex_hull(&scenario::support_points(plant));
    (hull, xi)
}

/// The summary of a finished (or stopped, or fallen) trial.
fn summarise(
    robot: &Robot,
    opts: &TrialOptions,
    m: &TrialMetrics,
    ticks: usize,
    fell: Option<(f64, String)>,
    recording: Option<String>,
) -> TrialSummary {
    let impulse = opts.push_force.norm() * opts.push_duration;
    let dir = Vector2::new(opts.push_force.x, opts.push_force.y);
    let bound = bounds::standing_bound(robot, &dir);
    let (solve, assemble, log) = m.means_us();
    TrialSummary {
        robot: robot.name.clone(),
        survived: fell.is_none() && m.ticks == ticks,
        fell_at_s: fell.as_ref().map(|f| f.0),
        fall_reason: fell.map(|f| f.1),
        duration_s: m.ticks as f64 * 1e-3,
        push: PushSummary {
            force_n: [opts.push_force.x, opts.push_force.y, opts.push_force.z],
            start_s: opts.push_start,
            duration_s: opts.push_duration,
            impulse_ns: impulse,
        },
        capture_point_bound_ns: bound,
        impulse_to_bound: if bound > 0.0 {
            impulse / bound
        } else {
            f64::INFINITY
        },
        peak_com_error_m: m.peak_com,
        peak_capture_point_excursion_m: m.peak_xi,
        min_capture_point_margin_m: m.min_margin,
        tick_us: TickTimes::of(&m.tick_us),
        qp_iterations_mean: m.iterations_mean(),
        active_set_share: m.active_set_ticks as f64 / m.ticks.max(1) as f64,
        qp_solve_us_mean: solve,
        assemble_us_mean: assemble,
        log_us_mean: log,
        qp_failures: m.failures,
        prediction_error: m.prediction(),
        recording,
        ticks: m.ticks,
    }
}
