//! What a closed-loop trial measures, tick by tick: controller tick times, deadline misses and
//! solve paths; the plant against the QP's prediction (per coordinate, relative to the signal,
//! and per foot as a wrench and a CoP); the balance quantities (CoM and capture-point excursion,
//! capture-point margin inside the support polygon).

use super::bounds;
use crate::contact_wrench::{foot_wrench, wrench_error};
use crate::{Command, Controller};
use nalgebra::{Vector2, Vector3};
use serde::Serialize;
use sim::Simulator;

/// Tick time statistics (µs).
#[derive(Clone, Debug, Serialize)]
pub struct TickTimes {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// Maximum.
    pub max: f64,
}

impl TickTimes {
    /// Statistics of a set of tick times (µs); zeros when empty.
    pub fn of(times: &[f64]) -> TickTimes {
        let mut sorted = times.to_vec();
        sorted.sort_by(f64::total_cmp);
        TickTimes::of_sorted(&sorted)
    }

    /// [`TickTimes::of`] times already sorted in ascending order.
    pub fn of_sorted(sorted: &[f64]) -> TickTimes {
        TickTimes {
            mean: sorted.iter().sum::<f64>() / sorted.len().max(1) as f64,
            median: percentile(sorted, 0.5),
            p99: percentile(sorted, 0.99),
            p999: percentile(sorted, 0.999),
            max: sorted.last().copied().unwrap_or(0.0),
        }
    }
}

/// The `q`-quantile of ascending `sorted` values, the entry at index ⌊q n⌋ (clamped to the last);
/// 0 when empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let k = ((sorted.len() as f64 * q) as usize).min(sorted.len().saturating_sub(1));
    sorted.get(k).copied().unwrap_or(0.0)
}

/// One velocity coordinate's prediction error: the plant's mean acceleration over the period
/// against the QP's q̈.
#[derive(Clone, Debug, Serialize)]
pub struct CoordinateError {
    /// `base_vx` … `base_wz` (root frame), then the joint names.
    pub name: String,
    /// RMS of plant − prediction (m/s² or rad/s²).
    pub error_rms: f64,
    /// RMS of the plant's signal itself.
    pub signal_rms: f64,
    /// `error_rms / max(signal_rms, 0.1)` (a floor so that a joint at rest does not divide by 0).
    pub relative: f64,
}

/// One foot's prediction error: the plant's net contact wrench and CoP against the QP's.
#[derive(Clone, Debug, Serialize)]
pub struct FootError {
    /// The contact's name.
    pub contact: String,
    /// RMS of the net-force error (N).
    pub force_rms_n: f64,
    /// RMS of the moment error about the points' centroid (N·m).
    pub moment_rms_nm: f64,
    /// RMS of the CoP error over the ticks both CoPs are defined (m).
    pub cop_rms_m: f64,
}

/// Plant-versus-prediction error, over the solved ticks after the settle time without an active
/// push (the QP cannot know the push).
#[derive(Clone, Debug, Serialize)]
pub struct PredictionError {
    /// Ticks before this time (s) are the standing start's transient and are not counted.
    pub settle_s: f64,
    /// Ticks compared.
    pub ticks: usize,
    /// Per velocity coordinate.
    pub coordinates: Vec<CoordinateError>,
    /// The coordinate with the largest relative error.
    pub worst_coordinate: String,
    /// Its relative error.
    pub worst_relative: f64,
    /// The median relative error over the coordinates.
    pub median_relative: f64,
    /// Per foot.
    pub feet: Vec<FootError>,
}

/// A sum of squares and its count, for an RMS.
#[derive(Clone, Copy, Debug, Default)]
struct Rms {
    sum: f64,
    n: usize,
}

impl Rms {
    fn add(&mut self, e: f64) {
        self.sum += e * e;
        self.n += 1;
    }
    fn value(&self) -> f64 {
        (self.sum / self.n.max(1) as f64).sqrt()
    }
}

/// Relative errors are divided by at least this signal RMS (m/s² or rad/s²).
const SIGNAL_FLOOR: f64 = 0.1;

/// The per-foot accumulators and each foot's point range.
#[derive(Clone, Debug, Default)]
struct FootAccumulator {
    name: String,
    points: std::ops::Range<usize>,
    force: Rms,
    moment: Rms,
    cop: Rms,
}

/// The accumulator of a trial's per-tick figures.
#[derive(Clone, Debug, Default)]
pub struct TrialMetrics {
    /// Controller tick times (µs).
    pub tick_us: Vec<f64>,
    /// The times of the ticks whose contact set changed since the tick before (µs): a contact
    /// made or broken (touchdown, lift-off).
    pub switch_tick_us: Vec<f64>,
    /// The number of contact points at the last tick.
    contact_points: usize,
    /// Ticks run.
    pub ticks: usize,
    /// Ticks longer than the control period.
    pub deadline_misses: usize,
    /// Ticks whose QP did not solve (fallbacks).
    pub failures: usize,
    /// Ticks a strict hierarchy's lower level failed (the higher levels' solution was used).
    pub level_failures: usize,
    /// Ticks the hard problem was infeasible and the relaxed one was applied.
    pub relaxed_ticks: usize,
    /// Ticks whose budget ran out (a fallback command, counted in `failures` too).
    pub over_budget_ticks: usize,
    /// Ticks the active set settled.
    pub active_set_ticks: usize,
    /// Active-set rounds (KKT solves) over all ticks, settled or not.
    pub active_set_rounds: u64,
    /// Ticks whose joint bounds had a velocity/position conflict.
    pub joint_bound_conflict_ticks: usize,
    iterations: f64,
    solved: usize,
    solve_us: f64,
    assemble_us: f64,
    /// Time spent logging (µs, outside the tick).
    pub log_us: f64,
    settle_s: f64,
    names: Vec<String>,
    error: Vec<Rms>,
    signal: Vec<Rms>,
    feet: Vec<FootAccumulator>,
    /// The plant's contact points (world) of the tick being compared, reused tick to tick.
    points: Vec<Vector3<f64>>,
    compared: usize,
    com0: Option<Vector3<f64>>,
    xi0: Option<Vector2<f64>>,
    /// Peak CoM distance from its initial position (m).
    pub peak_com: f64,
    /// Peak capture-point excursion from its initial position (m).
    pub peak_xi: f64,
    /// Smallest capture-point margin inside the support polygon (m; negative outside).
    pub min_margin: f64,
}

/// The names of the velocity coordinates: the free-flyer's six (root frame), then the joints.
fn coordinate_names(ctrl: &Controller) -> Vec<String> {
    let model = ctrl.model();
    let mut names = Vec::with_capacity(model.nv);
    if model.has_free_flyer() {
        for n in [
            "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
        ] {
            names.push(n.to_string());
        }
    }
    for i in 0..model.n_actuated() {
        names.push(model.actuated_joint(i).name.clone());
    }
    names
}

/// The range of contact `name`'s points in the command's forces (contacts in the controller's
/// order), if it is a contact now.
fn command_range(ctrl: &Controller, name: &str) -> Option<std::ops::Range<usize>> {
    let mut start = 0;
    for c in ctrl.contacts() {
        let n = c.n_points();
        if c.name == name {
            return Some(start..start + n);
        }
        start += n;
    }
    None
}

impl TrialMetrics {
    /// An accumulator for up to `ticks` ticks of `ctrl`'s robot; the prediction is compared
    /// from `settle_s` on.
    pub fn new(ctrl: &Controller, ticks: usize, settle_s: f64) -> Self {
        let names = coordinate_names(ctrl);
        let mut start = 0;
        let feet = ctrl
            .contacts()
            .iter()
            .map(|c| {
                let n = c.local_points().len();
                start += n;
                FootAccumulator {
                    name: c.name.clone(),
                    points: start - n..start,
                    ..Default::default()
                }
            })
            .collect();
        TrialMetrics {
            tick_us: Vec::with_capacity(ticks),
            min_margin: f64::INFINITY,
            settle_s,
            error: vec![Rms::default(); names.len()],
            signal: vec![Rms::default(); names.len()],
            names,
            feet,
            ..Default::default()
        }
    }

    /// One controller tick of `us` microseconds that produced `cmd`, with control period `dt`.
    pub fn record_command(&mut self, us: f64, dt: f64, cmd: &Command) {
        self.tick_us.push(us);
        if self.ticks > 0 && cmd.forces.len() != self.contact_points {
            self.switch_tick_us.push(us);
        }
        self.contact_points = cmd.forces.len();
        self.ticks += 1;
        self.deadline_misses += (us > dt * 1e6) as usize;
        self.solve_us += cmd.stats.solve_us;
        self.assemble_us += cmd.stats.assemble_us;
        self.active_set_ticks += (cmd.stats.path == crate::SolvePath::ActiveSet) as usize;
        self.active_set_rounds += u64::from(cmd.stats.active_set_rounds);
        self.joint_bound_conflict_ticks += (cmd.stats.joint_bound_conflicts > 0) as usize;
        self.level_failures += matches!(cmd.status, crate::Status::LevelFailed { .. }) as usize;
        self.relaxed_ticks += matches!(cmd.status, crate::Status::Relaxed { .. }) as usize;
        self.over_budget_ticks += (cmd.status == crate::Status::OverBudget) as usize;
        if cmd.status.is_solved() {
            self.iterations += cmd.stats.iterations as f64;
            self.solved += 1;
        } else {
            self.failures += 1;
        }
    }

    /// The plant's period (after `plant.step`) against the command that drove it, when the
    /// tick is past the settle time, no push acted during it and the command solved.
    pub fn record_prediction(&mut self, plant: &Simulator, ctrl: &Controller) {
        let cmd = ctrl.command();
        let dt = plant.config.control_period;
        let t0 = plant.time() - dt;
        let pushed = plant.pushes().iter().any(|p| p.active(t0));
        if t0 < self.settle_s || pushed || !cmd.status.is_solved() {
            return;
        }
        self.compared += 1;
        let rep = plant.last_report();
        for (k, (a, b)) in rep.qdd_mean.iter().zip(cmd.qdd.iter()).enumerate() {
            if let (Some(e), Some(s)) = (self.error.get_mut(k), self.signal.get_mut(k)) {
                e.add(a - b);
                s.add(*a);
            }
        }
        let d = plant.data();
        let mut points = std::mem::take(&mut self.points);
        points.clear();
        points.extend(
            plant
                .contact_points()
                .iter()
                .map(|p| d.o_m_i[p.body].act_point(&p.point)),
        );
        let plant_forces = plant.mean_contact_forces();
        for foot in &mut self.feet {
            // The foot's points in the plant (fixed) and in the command (the controller's
            // contacts in their current order; a foot in the air is not compared).
            let r = foot.points.clone();
            let Some(rc) = command_range(ctrl, &foot.name) else {
                continue;
            };
            if rc.len() != r.len()
                || r.end > points.len()
                || rc.end > cmd.forces.len()
                || r.end > plant_forces.len()
            {
                continue;
            }
            let a = foot_wrench(&points[r.clone()], &plant_forces[r.clone()]);
            let b = foot_wrench(&points[r], &cmd.forces[rc]);
            let (ef, em, ec) = wrench_error(&a, &b);
            foot.force.add(ef);
            foot.moment.add(em);
            if let Some(c) = ec {
                foot.cop.add(c);
            }
        }
        self.points = points;
    }

    /// The balance quantities of this tick: CoM, capture point and support polygon.
    pub fn record_balance(&mut self, com: &Vector3<f64>, xi: &Vector2<f64>, hull: &[Vector2<f64>]) {
        let c = *self.com0.get_or_insert(*com);
        let x0 = *self.xi0.get_or_insert(*xi);
        self.peak_com = self.peak_com.max((com - c).norm());
        self.peak_xi = self.peak_xi.max((xi - x0).norm());
        if hull.len() >= 3 && bounds::area(hull) > 1e-4 {
            self.min_margin = self.min_margin.min(bounds::margin(hull, xi));
        }
    }

    /// Mean clarabel iterations per solved tick.
    pub fn iterations_mean(&self) -> f64 {
        self.iterations / self.solved.max(1) as f64
    }

    /// Mean solve, assembly and logging time per tick (µs).
    pub fn means_us(&self) -> (f64, f64, f64) {
        let n = self.ticks.max(1) as f64;
        (self.solve_us / n, self.assemble_us / n, self.log_us / n)
    }

    /// The prediction errors.
    pub fn prediction(&self) -> PredictionError {
        let coordinates: Vec<CoordinateError> = self
            .names
            .iter()
            .zip(self.error.iter().zip(&self.signal))
            .map(|(name, (e, s))| CoordinateError {
                name: name.clone(),
                error_rms: e.value(),
                signal_rms: s.value(),
                relative: e.value() / s.value().max(SIGNAL_FLOOR),
            })
            .collect();
        let worst = coordinates
            .iter()
            .max_by(|a, b| a.relative.total_cmp(&b.relative));
        let mut rel: Vec<f64> = coordinates.iter().map(|c| c.relative).collect();
        rel.sort_by(f64::total_cmp);
        PredictionError {
            settle_s: self.settle_s,
            ticks: self.compared,
            worst_coordinate: worst.map_or(String::new(), |c| c.name.clone()),
            worst_relative: worst.map_or(0.0, |c| c.relative),
            median_relative: rel.get(rel.len() / 2).copied().unwrap_or(0.0),
            coordinates,
            feet: self
                .feet
                .iter()
                .map(|f| FootError {
                    contact: f.name.clone(),
                    force_rms_n: f.force.value(),
                    moment_rms_nm: f.moment.value(),
                    cop_rms_m: f.cop.value(),
                })
                .collect(),
        }
    }
}
