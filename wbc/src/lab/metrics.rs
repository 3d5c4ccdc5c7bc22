//! What a closed-loop trial measures, tick by tick: controller tick times and solve paths, the
//! plant against the QP's prediction, and the balance quantities (CoM and capture-point excursion,
//! capture-point margin inside the support polygon).

use super::bounds;
use crate::Command;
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
    /// Maximum.
    pub max: f64,
}

impl TickTimes {
    /// Statistics of a set of tick times (µs); zeros when empty.
    pub fn of(times: &[f64]) -> TickTimes {
        let mut sorted = times.to_vec();
        sorted.sort_by(f64::total_cmp);
        let at = |k: usize| sorted.get(k).copied().unwrap_or(0.0);
        TickTimes {
            mean: sorted.iter().sum::<f64>() / sorted.len().max(1) as f64,
            median: at(sorted.len() / 2),
            p99: at(((sorted.len() as f64) * 0.99) as usize),
            max: sorted.last().copied().unwrap_or(0.0),
        }
    }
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

/// The accumulator of a trial's per-tick figures.
#[derive(Clone, Debug, Default)]
pub struct TrialMetrics {
    /// Controller tick times (µs).
    pub tick_us: Vec<f64>,
    /// Ticks run.
    pub ticks: usize,
    /// Ticks whose QP did not solve.
    pub failures: usize,
    /// Ticks the active set settled.
    pub active_set_ticks: usize,
    iterations: f64,
    solved: usize,
    solve_us: f64,
    assemble_us: f64,
    /// Time spent logging (µs, outside the tick).
    pub log_us: f64,
    qdd: Rms,
    qdd_quiet: Rms,
    force: Rms,
    com0: Option<Vector3<f64>>,
    xi0: Option<Vector2<f64>>,
    /// Peak CoM distance from its initial position (m).
    pub peak_com: f64,
    /// Peak capture-point excursion from its initial position (m).
    pub peak_xi: f64,
    /// Smallest capture-point margin inside the support polygon (m; negative outside).
    pub min_margin: f64,
}

impl TrialMetrics {
    /// An accumulator for up to `ticks` ticks.
    pub fn with_capacity(ticks: usize) -> Self {
        TrialMetrics {
            tick_us: Vec::with_capacity(ticks),
            min_margin: f64::INFINITY,
            ..Default::default()
        }
    }

    /// One controller tick of `us` microseconds that produced `cmd`.
    pub fn record_command(&mut self, us: f64, cmd: &Command) {
        self.tick_us.push(us);
        self.ticks += 1;
        self.solve_us += cmd.stats.solve_us;
        self.assemble_us += cmd.stats.assemble_us;
        self.active_set_ticks += (cmd.stats.path == crate::SolvePath::ActiveSet) as usize;
        if cmd.status.is_solved() {
            self.iterations += cmd.stats.iterations as f64;
            self.solved += 1;
        } else {
            self.failures += 1;
        }
    }

    /// The plant's period (after `plant.step`) against the command that drove it; `pushed`
    /// whether a push acted during it.
    pub fn record_prediction(&mut self, plant: &Simulator, cmd: &Command, pushed: bool) {
        let rep = plant.last_report();
        for (a, b) in rep.qdd_mean.iter().zip(cmd.qdd.iter()) {
            self.qdd.add(a - b);
            if !pushed {
                self.qdd_quiet.add(a - b);
            }
        }
        for (fp, fq) in plant.mean_contact_forces().iter().zip(&cmd.forces) {
            for k in 0..3 {
                self.force.add(fp[k] - fq[k]);
            }
        }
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
        PredictionError {
            qdd_rms: self.qdd.value(),
            qdd_rms_without_push: self.qdd_quiet.value(),
            force_rms_n: self.force.value(),
        }
    }
}
