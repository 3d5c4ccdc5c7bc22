//! `wbc soak --ticks N`: a long run of the biped with random pushes and sensor noise, counting
//! non-finite outputs, QP failures and falls (the robot is reset to standing after a fall), with
//! resident memory at the start, peak and end and tick-time percentiles.

use super::setup;
use nalgebra::{Vector2, Vector3};
use rand::{Rng, SeedableRng};
use robots::Robot;
use serde::Serialize;
use sim::{Push, SimConfig};
use std::time::Instant;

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

/// Runs the soak on `robot`.
pub fn soak(robot: &Robot, ticks: u64, seed: u64) -> Result<SoakReport, String> {
    let q0 = robot.standing_configuration();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let config = || SimConfig {
        seed,
        sensors: sim::Sensors {
            q_std: 5e-4,
            v_std: 5e-3,
            orientation_std: 1e-3,
            gyro_std: 5e-3,
        },
        ..SimConfig::default()
    };
    let mut ctrl =
        setup::balance_controller(robot, q0.as_slice(), 1e-3).map_err(|e| e.to_string())?;
    let mut plant =
        setup::simulator(robot, q0.as_slice(), config(), None).map_err(|e| e.to_string())?;
    let torso = robot
        .model
        .frame_id(&robot.config.torso_frame)
        .map_err(|e| e.to_string())?;
    let body = robot.model.frames[torso].parent.unwrap_or(0);
    let bound = super::balance::standing_bound(robot, &Vector2::new(0.0, 1.0));
    let mut rss0 = rss_kb("VmRSS:");
    // Tick-time histogram: 1 µs bins up to 50 ms, the last bin collects the rest.
    let mut hist = vec![0u64; 50_001];
    let mut max_us = 0.0f64;
    let mut n = 0u64;
    let (mut non_finite, mut failures, mut falls, mut pushes) = (0, 0, 0, 0);
    let mut next_push = 1.0;
    for tick in 0..ticks {
        if tick == ticks / 10 {
            rss0 = rss_kb("VmRSS:");
        }
        let t = plant.time();
        if t >= next_push {
            let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let impulse = rng.random_range(0.1..0.5) * bound;
            let f = impulse / 0.1;
            plant.add_push(Push {
                body,
                point: robot.model.frames[torso].placement.translation,
                force: Vector3::new(f * angle.cos(), f * angle.sin(), 0.0),
                start: t,
                duration: 0.1,
            });
            pushes += 1;
            next_push = t + rng.random_range(1.5..3.0);
        }
        let (q, v) = plant.sense();
        let start = Instant::now();
        let cmd = ctrl
            .step(q.as_slice(), v.as_slice())
            .map_err(|e| e.to_string())?;
        let us = start.elapsed().as_secs_f64() * 1e6;
        let bin = (us as usize).min(hist.len() - 1);
        hist[bin] += 1;
        max_us = max_us.max(us);
        n += 1;
        if !cmd.tau.iter().all(|x| x.is_finite()) {
            non_finite += 1;
        }
        if !cmd.status.is_solved() {
            failures += 1;
        }
        let tau = cmd.tau.clone_owned();
        plant.step(tau.as_slice()).map_err(|e| e.to_string())?;
        if plant.fallen().is_some() || plant.pushes().len() > 64 {
            if plant.fallen().is_some() {
                falls += 1;
            }
            // Reset: a fresh plant (its push list too) and controller state.
            plant = setup::simulator(robot, q0.as_slice(), config(), None)
                .map_err(|e| e.to_string())?;
            ctrl =
                setup::balance_controller(robot, q0.as_slice(), 1e-3).map_err(|e| e.to_string())?;
            next_push = 1.0;
        }
        if super::interrupted() {
            break;
        }
    }
    let pct = |p: f64| {
        let target = ((n as f64 * p).ceil() as u64).max(1);
        let mut acc = 0;
        for (us, c) in hist.iter().enumerate() {
            acc += c;
            if acc >= target {
                return us as f64 + 0.5;
            }
        }
        max_us
    };
    Ok(SoakReport {
        ticks: n,
        non_finite_outputs: non_finite,
        qp_failures: failures,
        falls,
        pushes,
        rss_kb: [rss0, rss_kb("VmHWM:"), rss_kb("VmRSS:")],
        tick_us: [pct(0.5), pct(0.99), pct(0.999), max_us],
    })
}
