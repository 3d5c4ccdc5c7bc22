//! `wbc soak --ticks N`: a long run of the biped with random pushes and sensor noise, counting
//! non-finite outputs, QP failures and falls (the robot is reset to standing after a fall), with
//! resident memory at the start, peak and end and tick-time percentiles.

use super::trial::closed_loop_step;
use super::{scenario, LabError};
use nalgebra::{Vector2, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;
use serde::Serialize;
use sim::{SimConfig, Simulator};

/// Soak figures.
#[derive(Clone, Debug, Serialize)]
pub struct SoakReport {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks whose torque output had a non-finite entry (must be 0).
    pub non_finite_outputs: u64,
    /// Ticks that fell back (QP not solved).
    pub qp_failures: u64,
    /// Falls (followed by a reset).
    pub falls: u64,
    /// Pushes applied.
    pub pushes: u64,
    /// Resident memory after the first 10 % of the ticks, at the peak and at the end (kB, from
    /// /proc/self/status). Tick times go into a fixed histogram, so nothing grows with N.
    pub rss_kb: [u64; 3],
    /// Tick-time percentiles p50, p99, p99.9 and max (µs).
    pub tick_us: [f64; 4],
}

fn rss_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// Tick times in 1 µs bins up to 50 ms (the last bin collects the rest): fixed memory whatever
/// the number of ticks.
struct Histogram {
    bins: Vec<u64>,
    n: u64,
    max_us: f64,
}

impl Histogram {
    fn new() -> Self {
        Histogram {
            bins: vec![0; 50_001],
            n: 0,
            max_us: 0.0,
        }
    }

    fn add(&mut self, us: f64) {
        let bin = (us as usize).min(self.bins.len() - 1);
        self.bins[bin] += 1;
        self.max_us = self.max_us.max(us);
        self.n += 1;
    }

    /// The p-quantile (bin centre), the maximum beyond the last bin.
    fn percentile(&self, p: f64) -> f64 {
        let target = ((self.n as f64 * p).ceil() as u64).max(1);
        let mut acc = 0;
        for (us, c) in self.bins.iter().enumerate() {
            acc += c;
            if acc >= target {
                return us as f64 + 0.5;
            }
        }
        self.max_us
    }
}

/// The soak's plant: seeded sensor noise on a standing robot.
fn soak_plant(robot: &Robot, seed: u64) -> Result<Simulator, LabError> {
    let config = SimConfig {
        seed,
        sensors: sim::Sensors {
            q_std: 5e-4,
            v_std: 5e-3,
            orientation_std: 1e-3,
            gyro_std: 5e-3,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let q0 = robot.standing_configuration();
    Ok(scenario::simulator(robot, q0.as_slice(), config, None)?)
}

/// Runs the soak on `robot`: `ticks` control ticks with random pushes of 0.1–0.5 × the lateral
/// capture-point bound every 1.5–3 s and sensor noise; a fall (or 64 pushes) resets the plant
/// and the controller.
pub fn soak(robot: &Robot, ticks: u64, seed: u64) -> Result<SoakReport, LabError> {
    let q0 = robot.standing_configuration();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut ctrl = scenario::balance_controller(robot, q0.as_slice(), 1e-3)?;
    let mut plant = soak_plant(robot, seed)?;
    let bound = super::bounds::standing_bound(robot, &Vector2::new(0.0, 1.0));
    let mut rss0 = rss_kb("VmRSS:");
    let mut hist = Histogram::new();
    let (mut non_finite, mut failures, mut falls, mut pushes) = (0, 0, 0, 0);
    let mut next_push = 1.0;
    for tick in 0..ticks {
        if tick == ticks / 10 {
            rss0 = rss_kb("VmRSS:");
        }
        let t = plant.time();
        if t >= next_push {
            let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let f = rng.random_range(0.1..0.5) * bound / 0.1;
            let force = Vector3::new(f * angle.cos(), f * angle.sin(), 0.0);
            plant.add_push(scenario::torso_push(robot, force, t, 0.1)?);
            pushes += 1;
            next_push = t + rng.random_range(1.5..3.0);
        }
        hist.add(closed_loop_step(&mut ctrl, &mut plant, None, false)?.tick_us);
        let cmd = ctrl.command();
        non_finite += !cmd.tau.iter().all(|x| x.is_finite()) as u64;
        failures += !cmd.status.is_solved() as u64;
        if plant.fallen().is_some() || plant.pushes().len() > 64 {
            falls += plant.fallen().is_some() as u64;
            // Reset: a fresh plant (its push list too) and controller state.
            plant = soak_plant(robot, seed)?;
            ctrl = scenario::balance_controller(robot, q0.as_slice(), 1e-3)?;
            next_push = 1.0;
        }
        if super::stop_requested() {
            break;
        }
    }
    Ok(SoakReport {
        ticks: hist.n,
        non_finite_outputs: non_finite,
        qp_failures: failures,
        falls,
        pushes,
        rss_kb: [rss0, rss_kb("VmHWM:"), rss_kb("VmRSS:")],
        tick_us: [
            hist.percentile(0.5),
            hist.percentile(0.99),
            hist.percentile(0.999),
            hist.max_us,
        ],
    })
}
