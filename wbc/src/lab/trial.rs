//! The push-recovery trial: the robot stands on the plant, is pushed, and the controller keeps
//! it up; the closed loop is wired here once (sense → `Controller::step` → plant), for the CLI,
//! the sweeps, the fault campaigns and the tests.

use super::bounds::{self, Bounds};
use super::metrics::{PredictionError, TickTimes, TrialMetrics};
use super::plant::PlantConfig;
use super::recovery::{Recovery, RecoveryCriteria, RecoveryWatch};
use super::stepping::{StepRecord, Stepper, StepperSettings};
use super::{scenario, LabError};
use crate::estimation::{BodyWrench, MomentumObserver};
use crate::Controller;
use nalgebra::{DVector, Vector2, Vector3};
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
    /// Pushed frame (default: the config's torso frame): the push acts on its body.
    pub push_link: Option<String>,
    /// Where on that body the push acts (default: at the standing CoM).
    pub push_point: PushPoint,
    /// Trial length (s); recovery is judged only when it leaves the settle window after the push.
    pub duration: f64,
    /// Ground friction override (plant and contacts' μ alike).
    pub friction: Option<f64>,
    /// Seed of every random draw (noise, random mass perturbations).
    pub seed: u64,
    /// How the plant differs from the controller's model (default: its twin).
    pub plant: PlantConfig,
    /// What counts as recovered.
    pub recovery: RecoveryCriteria,
    /// Log every N ticks to the recording.
    pub log_every: usize,
    /// At the push start, re-make the first contact with a force ramp of this duration (s): the
    /// push lands while that foot's force bound ramps up from zero.
    pub ramp_at_push: Option<f64>,
    /// Solve every tick with clarabel (the active-set solve off), for comparison.
    pub clarabel_only: bool,
    /// The controller's real-time budget per tick (s; see [`crate::Settings::tick_budget`]).
    /// `None` (the default): no budget, reproducible on any machine.
    pub tick_budget: Option<f64>,
    /// The gain K (1/s) of the controller's disturbance observer ([`PlantObserver`]), fed by the
    /// plant's contact forces; `None`: the controller does not estimate external forces.
    pub observer_gain: Option<f64>,
    /// Ankle (stand on the feet it has) or step ([`super::stepping`]).
    pub strategy: Strategy,
    /// The stepper's settings (with [`Strategy::Step`]).
    pub stepper: StepperSettings,
    /// Pushes after the first, on the same point (a push during a step tests step adjustment).
    pub later_pushes: Vec<LaterPush>,
}

/// A further push of a trial, on the first push's point ([`TrialOptions::later_pushes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaterPush {
    /// Force (N, world).
    pub force: Vector3<f64>,
    /// Start (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
}

/// How a trial recovers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// Keep the feet where they are: CoP, CoM and angular momentum only (the 0-step strategy).
    Ankle,
    /// Step when the capture point leaves the support ([`super::stepping::Stepper`]).
    Step,
}

impl Strategy {
    /// The name in summaries.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Ankle => "ankle",
            Strategy::Step => "step",
        }
    }

    /// The default for a robot: `step` when its config has a `[stepping]` table, else `ankle`.
    pub fn default_for(robot: &Robot) -> Strategy {
        if robot.config.stepping.is_some() && robot.step_limits().is_some() {
            Strategy::Step
        } else {
            Strategy::Ankle
        }
    }
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            push_force: Vector3::new(0.0, 120.0, 0.0),
            push_start: 1.0,
            push_duration: 0.1,
            push_link: None,
            push_point: PushPoint::Com,
            duration: 4.5,
            friction: None,
            seed: 0,
            plant: PlantConfig::ideal(),
            recovery: RecoveryCriteria::default(),
            log_every: 1,
            ramp_at_push: None,
            clarabel_only: false,
            tick_budget: None,
            observer_gain: Some(crate::estimation::DEFAULT_OBSERVER_GAIN),
            strategy: Strategy::Ankle,
            stepper: StepperSettings::default(),
            later_pushes: Vec::new(),
        }
    }
}

/// Where on the pushed body a push acts.
///
/// The 0-step bounds of [`super::bounds`] are those of the linear inverted pendulum, a point mass
/// pushed through its centre of mass. A push at height `h_p` above the ground also applies a moment
/// about the CoM; with the robot's angular momentum held constant it is the pendulum's push scaled
/// by `h_p / z` (moments about the CoP: `m ẍ = m ω² (x − p) + F h_p / z`), 1.06–1.27 for the
/// torso frames of the zoo. So the yardstick's own experiment pushes through the CoM, and a push at
/// the frame origin is measured against a bound that does not fit it (the summary says which).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum PushPoint {
    /// The point of the pushed body at the standing CoM of the plant (the bounds' experiment).
    Com,
    /// The pushed frame's origin.
    Frame,
}

impl PushPoint {
    /// The name in summaries.
    pub fn name(self) -> &'static str {
        match self {
            PushPoint::Com => "through the CoM",
            PushPoint::Frame => "at the frame origin",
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
    /// The pushed frame.
    pub frame: String,
    /// Where on its body the push acts.
    pub point: PushPoint,
}

/// The result of a trial (`wbc balance --json`; keys of DESIGN.md).
#[derive(Clone, Debug, Serialize)]
pub struct TrialSummary {
    /// Robot name.
    pub robot: String,
    /// No fall over the ticks run.
    pub survived: bool,
    /// At rest at the end (see [`super::recovery`]); `None` when the run was interrupted or
    /// ended before the settle window after the push.
    pub recovered: Option<bool>,
    /// The recovery figures and the failed conditions.
    pub recovery: Recovery,
    /// Time of the fall.
    pub fell_at_s: Option<f64>,
    /// Why it fell.
    pub fall_reason: Option<String>,
    /// When a stop request (Ctrl-C) ended the run early.
    pub interrupted_at_s: Option<f64>,
    /// Length of the run (s).
    pub duration_s: f64,
    /// The push.
    pub push: PushSummary,
    /// The LIP bounds for this push's direction and duration, on the plant's model (its true
    /// mass and CoM when it differs from the controller's).
    pub bounds_ns: Bounds,
    /// `bounds_ns.finite_push`, the yardstick.
    pub capture_point_bound_ns: f64,
    /// Impulse / the finite-push bound.
    pub impulse_to_bound: f64,
    /// "ankle" or "step".
    pub strategy: &'static str,
    /// Steps taken (none with the ankle strategy).
    pub steps: Vec<StepRecord>,
    /// Whether the plant differed from the model (a `[plant]` table or `--plant`).
    pub plant_mismatch: bool,
    /// Peak CoM distance from its initial position (m).
    pub peak_com_error_m: f64,
    /// Peak capture-point excursion from its initial position (m).
    pub peak_capture_point_excursion_m: f64,
    /// Smallest capture-point margin inside the support polygon over the run (m; negative: outside).
    pub min_capture_point_margin_m: f64,
    /// Controller tick time.
    pub tick_us: TickTimes,
    /// The tick time of the ticks whose contact set changed (touchdowns and lift-offs); zeros
    /// without any.
    pub contact_switch_tick_us: TickTimes,
    /// Number of ticks whose contact set changed.
    pub contact_switches: usize,
    /// Ticks longer than the control period.
    pub deadline_misses: usize,
    /// Mean clarabel iterations per solved tick (0 on ticks the active set settled).
    pub qp_iterations_mean: f64,
    /// Share of ticks the exact active-set solve settled (the rest went to clarabel).
    pub active_set_share: f64,
    /// Mean active-set rounds (KKT solves, over all levels) per tick, settled or not: the
    /// machine-independent part of the tick's cost.
    pub active_set_rounds_mean: f64,
    /// Mean time in the solvers per tick (µs).
    pub qp_solve_us_mean: f64,
    /// Mean time filling dynamics, tasks and the QP per tick (µs).
    pub assemble_us_mean: f64,
    /// Mean time spent logging to the recording per tick (µs; after the controller returned, so
    /// outside the tick time).
    pub log_us_mean: f64,
    /// Ticks whose QP did not solve (fallbacks).
    pub qp_failures: usize,
    /// Ticks a lower hierarchy level failed (the higher levels' solution was applied).
    pub level_failures: usize,
    /// Ticks whose hard problem was infeasible and whose relaxed problem was applied (not
    /// failures: a command of this tick, soft rows relaxed).
    pub relaxed_ticks: usize,
    /// Ticks whose real-time budget ran out (fallbacks, counted in `qp_failures` too; only with
    /// a tick budget).
    pub over_budget_ticks: usize,
    /// Ticks whose joint velocity bounds gave way to the position bounds.
    pub joint_bound_conflict_ticks: usize,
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
    /// The stepper, with the step strategy.
    pub stepper: Option<&'a Stepper>,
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

/// The plant of a trial: the model perturbed and the simulator configured by the options'
/// [`PlantConfig`], standing at `q0`, with its friction patches and its push (control period
/// `dt`). [`run_trial`] runs on it; a control loop of one's own (the Python bindings') gets the
/// same plant from it.
pub fn trial_plant(
    robot: &Robot,
    q0: &[f64],
    opts: &TrialOptions,
    dt: f64,
) -> Result<Simulator, LabError> {
    let p = &opts.plant;
    p.validate()?;
    let model = p.perturbed_model(&robot.model, opts.seed)?;
    let mut config = SimConfig {
        control_period: dt,
        seed: opts.seed,
        ..SimConfig::default()
    };
    p.apply(&model, &mut config);
    let friction = opts.friction.or(p.ground.friction);
    let mut plant = scenario::plant_simulator(robot, model, q0, config, friction)?;
    for patch in &p.patches {
        let prefix = format!("{}_", patch.contact);
        let idx: Vec<usize> = (0..plant.contact_points().len())
            .filter(|&i| plant.contact_points()[i].name.starts_with(&prefix))
            .collect();
        if idx.is_empty() {
            return Err(LabError::Plant {
                key: "patches.contact".into(),
                reason: format!("no contact named '{}'", patch.contact),
            });
        }
        for i in idx {
            plant.set_point_friction(i, Some(patch.friction));
        }
    }
    let frame = opts
        .push_link
        .as_deref()
        .unwrap_or(&robot.config.torso_frame);
    let (body, mut point) = scenario::push_target(robot, frame)?;
    if opts.push_point == PushPoint::Com {
        point = standing_com_in_body(plant.model(), q0, body)?;
    }
    plant.add_push(Push {
        body,
        point,
        force: opts.push_force,
        start: opts.push_start,
        duration: opts.push_duration,
    });
    for p in &opts.later_pushes {
        plant.add_push(Push {
            body,
            point,
            force: p.force,
            start: p.start,
            duration: p.duration,
        });
    }
    Ok(plant)
}

/// The standing CoM of `model` at `q0` in the frame of `body`.
fn standing_com_in_body(
    model: &dynamics::Model,
    q0: &[f64],
    body: usize,
) -> Result<Vector3<f64>, LabError> {
    let mut d = dynamics::Data::new(model);
    dynamics::compute_all_terms(model, &mut d, q0, &vec![0.0; model.nv])?;
    Ok(d.o_m_i[body].act_inv_point(&d.com))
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
    ctrl.settings.tick_budget = opts.tick_budget;
    let mut plant = trial_plant(robot, q0.as_slice(), opts, dt)?;
    let mut disturbance = opts
        .observer_gain
        .map(|k| PlantObserver::new(&ctrl, k, &robot.config.torso_frame))
        .transpose()?;
    let ticks = (opts.duration / dt).round() as usize;
    let mut metrics = TrialMetrics::new(&ctrl, ticks, PREDICTION_SETTLE_S.min(opts.push_start));
    let mut watch = RecoveryWatch::new(&plant, opts.recovery);
    let mut stepping = match opts.strategy {
        Strategy::Ankle => None,
        Strategy::Step => Some(StepperLoop::new(robot, &mut ctrl, &plant, opts.stepper)?),
    };
    let mut end = TrialEnd::Completed;
    let push_tick = (opts.push_start / dt).round() as usize;
    for tick in 0..ticks {
        if tick == push_tick {
            watch.mark_push_start(&plant);
            if let Some(ramp) = opts.ramp_at_push {
                remake_first_contact(&mut ctrl, ramp)?;
            }
        }
        if let Some(s) = stepping.as_mut() {
            s.update(&mut ctrl, &plant)?;
        }
        closed_loop_tick(
            &mut ctrl,
            &mut plant,
            disturbance.as_mut(),
            &mut metrics,
            opts.plant.compute_latency,
        )?;
        watch.observe(&plant);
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
                    stepper: stepping.as_ref().map(|s| &s.stepper),
                });
                metrics.log_us += t_log.elapsed().as_secs_f64() * 1e6;
            }
        }
        if let Some(reason) = plant.fallen() {
            end = TrialEnd::Fell(plant.time(), reason.to_string());
            break;
        }
        if super::stop_requested() && tick + 1 < ticks {
            end = TrialEnd::Interrupted(plant.time());
            break;
        }
    }
    let recording = observer.and_then(|o| o.destination());
    let recovery = watch.judge(&plant, matches!(end, TrialEnd::Fell(..)));
    let dir = Vector2::new(opts.push_force.x, opts.push_force.y);
    let bounds = bounds::standing_bounds_of(robot, plant.model(), &dir, opts.push_duration);
    let steps = stepping.map_or(Vec::new(), |s| s.stepper.steps().to_vec());
    Ok(summarise(
        robot,
        opts,
        &metrics,
        end,
        (recovery, bounds, steps),
        recording,
    ))
}

/// The stepper of a trial and the plant contact points of its two feet (its force sensing):
/// what [`run_trial`] runs before each controller tick, for loops of one's own on the plant.
pub struct StepperLoop {
    stepper: Stepper,
    points: [Vec<usize>; 2],
}

impl StepperLoop {
    /// A stepper for `ctrl` with `robot`'s step limits (an error naming `--strategy` when it has
    /// none), reading the feet's loads from `plant`'s contact points of the two feet.
    pub fn new(
        robot: &Robot,
        ctrl: &mut Controller,
        plant: &Simulator,
        settings: StepperSettings,
    ) -> Result<Self, LabError> {
        let limits = robot.step_limits().ok_or_else(|| LabError::Option {
            option: "--strategy",
            reason: format!(
                "robot '{}' has no step limits (a floating base with two feet, or a [stepping] \
                 table naming its feet)",
                robot.name
            ),
        })?;
        let stepper = Stepper::with_settings(ctrl, limits, settings)?;
        let points = [0, 1].map(|k| {
            let prefix = format!("{}_", stepper.foot_name(k));
            (0..plant.contact_points().len())
                .filter(|&i| plant.contact_points()[i].name.starts_with(&prefix))
                .collect()
        });
        Ok(StepperLoop { stepper, points })
    }

    /// The stepper.
    pub fn stepper(&self) -> &Stepper {
        &self.stepper
    }

    /// The feet's sensed normal forces, then the stepper's tick (no allocation).
    pub fn update(&mut self, ctrl: &mut Controller, plant: &Simulator) -> Result<(), LabError> {
        let states = plant.contact_states();
        let loads = [0, 1].map(|k| self.points[k].iter().map(|&i| states[i].force.z).sum());
        self.stepper.update(ctrl, loads)?;
        Ok(())
    }
}

/// The prediction is compared from this time on (s): the standing start's first ticks settle the
/// contact law's penetration and are not the controller's doing.
pub const PREDICTION_SETTLE_S: f64 = 0.5;

/// How a trial ended.
#[derive(Clone, Debug)]
enum TrialEnd {
    Completed,
    Fell(f64, String),
    Interrupted(f64),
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

/// The controller's disturbance observer in the closed loop: a [`MomentumObserver`] whose known
/// forces are the last command's torques and the plant's contact point forces (the robot's foot
/// force sensing), mapped to the controller's contact points by name (`{contact}_{k}`); its
/// estimate, explained as one wrench on the torso frame ([`BodyWrench`]), is the controller's
/// external generalised force. Allocates only when the controller's contacts change.
pub struct PlantObserver {
    observer: MomentumObserver,
    torso: BodyWrench,
    /// The controller's contacts the map was built for (name, number of points).
    contacts: Vec<(String, usize)>,
    /// Plant contact point of each controller point.
    map: Vec<Option<usize>>,
    forces: Vec<Vector3<f64>>,
    known: DVector<f64>,
}

impl PlantObserver {
    /// An observer of gain `gain` (1/s) for `ctrl`'s robot, explaining what it sees as a wrench
    /// on `torso_frame`.
    pub fn new(ctrl: &Controller, gain: f64, torso_frame: &str) -> Result<Self, LabError> {
        let torso = BodyWrench::new(ctrl.model(), ctrl.model().frame_id(torso_frame)?);
        let nv = ctrl.model().nv;
        let observer = MomentumObserver::new(nv, gain)?;
        Ok(PlantObserver {
            observer,
            torso,
            contacts: Vec::new(),
            map: Vec::new(),
            forces: Vec::new(),
            known: DVector::zeros(nv),
        })
    }

    fn same_contacts(&self, ctrl: &Controller) -> bool {
        self.contacts.len() == ctrl.contacts().len()
            && self
                .contacts
                .iter()
                .zip(ctrl.contacts())
                .all(|((n, k), c)| *n == c.name && *k == c.n_points())
    }

    fn remap(&mut self, ctrl: &Controller, plant: &Simulator) {
        self.contacts = ctrl
            .contacts()
            .iter()
            .map(|c| (c.name.clone(), c.n_points()))
            .collect();
        self.map.clear();
        for (name, n) in &self.contacts {
            for k in 0..*n {
                let point = format!("{name}_{k}");
                self.map
                    .push(plant.contact_points().iter().position(|p| p.name == point));
            }
        }
        self.forces = vec![Vector3::zeros(); self.map.len()];
    }

    /// One period: the sensed velocity `v` (before [`Controller::step`]), the plant's contact
    /// forces now; sets the controller's external force to the new estimate.
    pub fn update(
        &mut self,
        ctrl: &mut Controller,
        plant: &Simulator,
        v: &[f64],
    ) -> Result<(), LabError> {
        if !self.same_contacts(ctrl) {
            self.remap(ctrl, plant);
        }
        let states = plant.contact_states();
        for (f, m) in self.forces.iter_mut().zip(&self.map) {
            *f = m.map_or(Vector3::zeros(), |i| states[i].force);
        }
        let forces = std::mem::take(&mut self.forces);
        let done = self.update_with_forces(ctrl, v, &forces, plant.config.control_period);
        self.forces = forces;
        done
    }

    /// One period from sensed forces of one's own: `forces` are the world contact forces at the
    /// controller's contact points, in its contact then point order (a foot's force/torque
    /// sensor distributed over its corners, or another simulator's contacts), `v` the sensed
    /// velocity before [`Controller::step`], `dt` the period (s). Sets the controller's external
    /// force to the new estimate.
    pub fn update_with_forces(
        &mut self,
        ctrl: &mut Controller,
        v: &[f64],
        forces: &[Vector3<f64>],
        dt: f64,
    ) -> Result<(), LabError> {
        let n: usize = ctrl.contacts().iter().map(|c| c.n_points()).sum();
        if forces.len() != n {
            return Err(LabError::Option {
                option: "forces",
                reason: format!(
                    "{} contact forces given, the controller has {n} contact points",
                    forces.len()
                ),
            });
        }
        ctrl.known_generalized_force(ctrl.command().tau.as_slice(), forces, &mut self.known);
        let estimate = self
            .observer
            .update(ctrl.data(), v, self.known.as_slice(), dt)?;
        let model = ctrl.model();
        let tau_ext = self.torso.project(model, ctrl.data(), estimate);
        ctrl.set_external_force(tau_ext.as_slice())?;
        Ok(())
    }
}

/// The closed loop, wired once: sense → the disturbance observer, if any → [`Controller::step`]
/// (both timed) → actuate one control period. With `compute_latency`, a tick that overran the
/// control period delays its command by the overrun. The command is then `ctrl.command()`, the
/// plant's period `plant.last_report()`.
pub fn closed_loop_step(
    ctrl: &mut Controller,
    plant: &mut Simulator,
    observer: Option<&mut PlantObserver>,
    compute_latency: bool,
) -> Result<SensedTick, LabError> {
    let (q, v) = plant.sense();
    let t0 = Instant::now();
    if let Some(o) = observer {
        o.update(ctrl, plant, v.as_slice())?;
    }
    let cmd = ctrl.step(q.as_slice(), v.as_slice())?;
    let tick_us = t0.elapsed().as_secs_f64() * 1e6;
    let overrun = if compute_latency {
        (tick_us * 1e-6 - plant.config.control_period).max(0.0)
    } else {
        0.0
    };
    plant.step_with_latency(cmd.tau.as_slice(), overrun)?;
    Ok(SensedTick { q, v, tick_us })
}

/// One tick of a trial: [`closed_loop_step`] and its metrics.
fn closed_loop_tick(
    ctrl: &mut Controller,
    plant: &mut Simulator,
    observer: Option<&mut PlantObserver>,
    metrics: &mut TrialMetrics,
    compute_latency: bool,
) -> Result<(), LabError> {
    let sensed = closed_loop_step(ctrl, plant, observer, compute_latency)?;
    let cmd = ctrl.command();
    metrics.record_command(sensed.tick_us, plant.config.control_period, cmd);
    metrics.record_prediction(plant, ctrl);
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
    end: TrialEnd,
    (recovery, bounds, steps): (Recovery, Bounds, Vec<StepRecord>),
    recording: Option<String>,
) -> TrialSummary {
    let impulse = opts.push_force.norm() * opts.push_duration;
    let (solve, assemble, log) = m.means_us();
    let (fell, interrupted) = match &end {
        TrialEnd::Completed => (None, None),
        TrialEnd::Fell(t, r) => (Some((*t, r.clone())), None),
        TrialEnd::Interrupted(t) => (None, Some(*t)),
    };
    let judged = opts.duration >= opts.push_start + opts.push_duration + opts.recovery.settle;
    let recovered = match (&end, judged) {
        (TrialEnd::Fell(..), _) => Some(false),
        (TrialEnd::Completed, true) => Some(recovery.failed.is_empty()),
        _ => None,
    };
    TrialSummary {
        robot: robot.name.clone(),
        survived: fell.is_none(),
        recovered,
        recovery,
        fell_at_s: fell.as_ref().map(|f| f.0),
        fall_reason: fell.map(|f| f.1),
        interrupted_at_s: interrupted,
        duration_s: m.ticks as f64 * 1e-3,
        push: PushSummary {
            force_n: [opts.push_force.x, opts.push_force.y, opts.push_force.z],
            start_s: opts.push_start,
            duration_s: opts.push_duration,
            impulse_ns: impulse,
            frame: opts
                .push_link
                .clone()
                .unwrap_or_else(|| robot.config.torso_frame.clone()),
            point: opts.push_point,
        },
        bounds_ns: bounds,
        capture_point_bound_ns: bounds.finite_push,
        impulse_to_bound: if bounds.finite_push > 0.0 {
            impulse / bounds.finite_push
        } else {
            f64::INFINITY
        },
        strategy: opts.strategy.name(),
        steps,
        plant_mismatch: !opts.plant.is_ideal(),
        peak_com_error_m: m.peak_com,
        peak_capture_point_excursion_m: m.peak_xi,
        min_capture_point_margin_m: m.min_margin,
        tick_us: TickTimes::of(&m.tick_us),
        contact_switch_tick_us: TickTimes::of(&m.switch_tick_us),
        contact_switches: m.switch_tick_us.len(),
        deadline_misses: m.deadline_misses,
        qp_iterations_mean: m.iterations_mean(),
        active_set_share: m.active_set_ticks as f64 / m.ticks.max(1) as f64,
        active_set_rounds_mean: m.active_set_rounds as f64 / m.ticks.max(1) as f64,
        qp_solve_us_mean: solve,
        assemble_us_mean: assemble,
        log_us_mean: log,
        qp_failures: m.failures,
        level_failures: m.level_failures,
        relaxed_ticks: m.relaxed_ticks,
        over_budget_ticks: m.over_budget_ticks,
        joint_bound_conflict_ticks: m.joint_bound_conflict_ticks,
        prediction_error: m.prediction(),
        recording,
        ticks: m.ticks,
    }
}
