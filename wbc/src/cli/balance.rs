//! The push-recovery trial: stand, push, keep balance, report.

use super::capture_point;
use super::record::Recorder;
use super::setup;
use crate::Status;
use nalgebra::{Vector2, Vector3};
use robots::Robot;
use serde::Serialize;
use sim::{Push, SimConfig};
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

/// Tick time statistics (µs).
#[derive(Clone, Debug, Serialize)]
pub struct TickTimes {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

/// Plant-versus-prediction error.
#[derive(Clone, Debug, Serialize)]
pub struct PredictionError {
    /// RMS of the plant's mean acceleration over the period minus the QP's q̈.
    pub qdd_rms: f64,
    /// The same over the ticks without an active push (the QP cannot know the push).
    pub qdd_rms_without_push: f64,
    /// RMS of the plant's mean contact force minus the QP's force (N, per point component).
    pub force_rms_n: f64,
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

/// The capture-point bound at the standing start for a push direction.
pub fn standing_bound(robot: &Robot, direction: &Vector2<f64>) -> f64 {
    let q0 = robot.standing_configuration();
    let model = &robot.model;
    let mut data = dynamics::Data::new(model);
    let v0 = vec![0.0; model.nv];
    if dynamics::compute_all_terms(model, &mut data, q0.as_slice(), &v0).is_err() {
        return 0.0;
    }
    let mut pts = Vec::new();
    for cc in &robot.config.contacts {
        if let Ok(f) = model.frame_id(&cc.frame) {
            let m = dynamics::kinematics::frame_placement_of(model, &data, f);
            for p in cc.points() {
                let w = m.act_point(&p);
                pts.push(Vector2::new(w.x, w.y));
            }
        }
    }
    let hull = capture_point::convex_hull(&pts);
    let xi = Vector2::new(data.com.x, data.com.y);
    capture_point::impulse_bound(
        model.total_mass(),
        -model.gravity.z,
        data.com.z,
        &hull,
        &xi,
        direction,
    )
}

/// Runs one trial. `recorder` logs every `log_every` ticks after the controller has returned.
pub fn run_trial(
    robot: &Robot,
    opts: &TrialOptions,
    mut recorder: Option<&mut Recorder>,
) -> Result<TrialSummary, String> {
    let q0 = robot.standing_configuration();
    let dt = 1e-3;
    let mut ctrl =
        setup::balance_controller(robot, q0.as_slice(), dt).map_err(|e| e.to_string())?;
    ctrl.settings.active_set = !opts.clarabel_only;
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
        let off = m.actuated_offset();
        config.actuators.effort_limits = Some(
            (0..m.n_actuated())
                .map(|i| m.joints[m.dof_joint[off + i]].effort_limit * opts.effort_scale)
                .collect(),
        );
    }
    let mut plant =
        setup::simulator(robot, q0.as_slice(), config, opts.friction).map_err(|e| e.to_string())?;
    if let Some((name, mu)) = &opts.patch {
        let prefix = format!("{name}_");
        let idx: Vec<usize> = plant
            .contact_points()
            .iter()
            .enumerate()
            .filter(|(_, p)| p.name.starts_with(&prefix))
            .map(|(i, _)| i)
            .collect();
        if idx.is_empty() {
            return Err(format!("low-friction patch: no contact named '{name}'"));
        }
        for i in idx {
            plant.set_point_friction(i, Some(*mu));
        }
    }
    let model = robot.model.clone();
    let push_frame = opts
        .push_link
        .clone()
        .unwrap_or_else(|| robot.config.torso_frame.clone());
    let fid = model
        .frame_id(&push_frame)
        .map_err(|e| format!("--push-link: {e}"))?;
    let frame = &model.frames[fid];
    let body = frame
        .parent
        .ok_or_else(|| format!("--push-link: frame '{push_frame}' is fixed to the world"))?;
    plant.add_push(Push {
        body,
        point: frame.placement.translation,
        force: opts.push_force,
        start: opts.push_start,
        duration: opts.push_duration,
    });
    let impulse = opts.push_force.norm() * opts.push_duration;
    let dir = Vector2::new(opts.push_force.x, opts.push_force.y);
    let bound = standing_bound(robot, &dir);
    let ticks = (opts.duration / dt).round() as usize;
    let mut tick_times = Vec::with_capacity(ticks);
    let (mut iters, mut solved, mut failures) = (0.0, 0usize, 0usize);
    let (mut solve_sum, mut assemble_sum, mut log_sum) = (0.0, 0.0, 0.0);
    let mut active_set_ticks = 0usize;
    let (mut qdd_se, mut qdd_n, mut f_se, mut f_n) = (0.0, 0usize, 0.0, 0usize);
    let (mut quiet_se, mut quiet_n) = (0.0, 0usize);
    let mut fell: Option<(f64, String)> = None;
    let mass = model.total_mass();
    let g = -model.gravity.z;
    let (mut com0, mut xi0) = (None, None);
    let (mut peak_com, mut peak_xi, mut min_margin) = (0.0f64, 0.0f64, f64::INFINITY);
    let mut ran = 0;
    let ramp_tick = opts
        .ramp_at_push
        .map(|_| (opts.push_start / dt).round() as usize);
    for tick in 0..ticks {
        if Some(tick) == ramp_tick {
            if let (Some(ramp), Some(c)) = (opts.ramp_at_push, ctrl.contacts().first().cloned()) {
                ctrl.remove_contact(&c.name, 0.0)
                    .map_err(|e| e.to_string())?;
                ctrl.add_contact(c, ramp).map_err(|e| e.to_string())?;
            }
        }
        let (q, v) = plant.sense();
        let t0 = Instant::now();
        let cmd = ctrl
            .step(q.as_slice(), v.as_slice())
            .map_err(|e| e.to_string())?;
        tick_times.push(t0.elapsed().as_secs_f64() * 1e6);
        let cmd = cmd.clone();
        solve_sum += cmd.stats.solve_us;
        assemble_sum += cmd.stats.assemble_us;
        active_set_ticks += (cmd.stats.path == crate::SolvePath::ActiveSet) as usize;
        if cmd.status.is_solved() {
            iters += cmd.stats.iterations as f64;
            solved += 1;
        } else {
            failures += 1;
        }
        plant.step(cmd.tau.as_slice()).map_err(|e| e.to_string())?;
        ran += 1;
        // Prediction error (only for solved ticks and when the plant applied what was commanded).
        if cmd.status.is_solved() && opts.delay == 0 {
            let rep = plant.last_report();
            for i in 0..model.nv {
                qdd_se += (rep.qdd_mean[i] - cmd.qdd[i]).powi(2);
            }
            qdd_n += model.nv;
            for (fp, fq) in plant.mean_contact_forces().iter().zip(&cmd.forces) {
                f_se += (fp - fq).norm_squared();
                f_n += 3;
            }
            if !plant.pushes().iter().any(|p| p.active(plant.time() - dt)) {
                for i in 0..model.nv {
                    quiet_se += (rep.qdd_mean[i] - cmd.qdd[i]).powi(2);
                }
                quiet_n += model.nv;
            }
        }
        // Balance metrics from the controller's data (true state: the controller saw q, v).
        let d = ctrl.data();
        let omega = (g / d.com.z.max(1e-3)).sqrt();
        let xi = Vector2::new(d.com.x + d.vcom.x / omega, d.com.y + d.vcom.y / omega);
        let c = *com0.get_or_insert(d.com);
        let x0 = *xi0.get_or_insert(xi);
        peak_com = peak_com.max((d.com - c).norm());
        peak_xi = peak_xi.max((xi - x0).norm());
        let support = setup::support_points(&plant);
        let hull = capture_point::convex_hull(&support);
        if hull.len() >= 3 && capture_point::area(&hull) > 1e-4 {
            min_margin = min_margin.min(capture_point::margin(&hull, &xi));
        }
        if let Some(rec) = recorder.as_deref_mut() {
            if tick % opts.log_every.max(1) == 0 {
                let t_log = Instant::now();
                rec.log_tick(tick, plant.time(), &ctrl, &cmd, &plant, &hull, &xi, mass);
                log_sum += t_log.elapsed().as_secs_f64() * 1e6;
            }
        }
        if let Some(reason) = plant.fallen() {
            fell = Some((plant.time(), reason.to_string()));
            break;
        }
        if super::interrupted() {
            break;
        }
    }
    let mut sorted = tick_times.clone();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted
        .get(((sorted.len() as f64) * 0.99) as usize)
        .copied()
        .unwrap_or(0.0);
    let mean = sorted.iter().sum::<f64>() / sorted.len().max(1) as f64;
    Ok(TrialSummary {
        robot: robot.name.clone(),
        survived: fell.is_none() && ran == ticks,
        fell_at_s: fell.as_ref().map(|f| f.0),
        fall_reason: fell.map(|f| f.1),
        duration_s: ran as f64 * dt,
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
        peak_com_error_m: peak_com,
        peak_capture_point_excursion_m: peak_xi,
        min_capture_point_margin_m: min_margin,
        tick_us: TickTimes {
            mean,
            median: sorted.get(sorted.len() / 2).copied().unwrap_or(0.0),
            p99,
            max: sorted.last().copied().unwrap_or(0.0),
        },
        qp_iterations_mean: if solved > 0 {
            iters / solved as f64
        } else {
            0.0
        },
        active_set_share: active_set_ticks as f64 / ran.max(1) as f64,
        qp_solve_us_mean: solve_sum / ran.max(1) as f64,
        assemble_us_mean: assemble_sum / ran.max(1) as f64,
        log_us_mean: log_sum / ran.max(1) as f64,
        qp_failures: failures,
        prediction_error: PredictionError {
            qdd_rms: (qdd_se / qdd_n.max(1) as f64).sqrt(),
            qdd_rms_without_push: (quiet_se / quiet_n.max(1) as f64).sqrt(),
            force_rms_n: (f_se / f_n.max(1) as f64).sqrt(),
        },
        recording: recorder.map(|r| r.path().to_string()),
        ticks: ran,
    })
}

/// The human summary.
pub fn describe(s: &TrialSummary) -> String {
    let outcome = match (&s.fell_at_s, &s.fall_reason) {
        (Some(t), Some(r)) => format!("FELL at {t:.3} s ({r})"),
        _ => "SURVIVED".to_string(),
    };
    format!(
        "{robot}: {outcome}\n  push {:.1} N for {:.3} s at {:.2} s = {:.2} N·s; capture-point bound {:.2} N·s (ratio {:.2})\n  \
         peak CoM excursion {:.4} m, peak capture-point excursion {:.4} m, min capture-point margin {:.4} m\n  \
         tick {:.0} µs mean ({:.0} assembly + {:.0} solve), {:.0} µs median, {:.0} µs p99, {:.0} µs max; {:.2} % settled by the active set, {:.1} clarabel iterations per tick; {} QP failures over {} ticks\n  \
         plant vs prediction: q̈ RMS {:.3e} ({:.3e} without the push), force RMS {:.3} N{}",
        (s.push.force_n[0].powi(2) + s.push.force_n[1].powi(2) + s.push.force_n[2].powi(2)).sqrt(),
        s.push.duration_s,
        s.push.start_s,
        s.push.impulse_ns,
        s.capture_point_bound_ns,
        s.impulse_to_bound,
        s.peak_com_error_m,
        s.peak_capture_point_excursion_m,
        s.min_capture_point_margin_m,
        s.tick_us.mean,
        s.assemble_us_mean,
        s.qp_solve_us_mean,
        s.tick_us.median,
        s.tick_us.p99,
        s.tick_us.max,
        100.0 * s.active_set_share,
        s.qp_iterations_mean,
        s.qp_failures,
        s.ticks,
        s.prediction_error.qdd_rms,
        s.prediction_error.qdd_rms_without_push,
        s.prediction_error.force_rms_n,
        s.recording.as_ref().map(|r| format!("\n  recording: {r} (logging {:.0} µs per tick, outside the tick)", s.log_us_mean)).unwrap_or_default(),
        robot = s.robot,
    )
}

/// Status counts helper for reports.
pub fn status_label(s: Status) -> &'static str {
    match s {
        Status::Solved => "solved",
        Status::AlmostSolved => "almost_solved",
        Status::FallbackLastCommand => "fallback_last_command",
        Status::FallbackZero => "fallback_zero",
    }
}
