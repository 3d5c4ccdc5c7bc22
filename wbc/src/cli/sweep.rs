//! `wbc push-sweep`: per push direction, the largest impulse the robot survives, found by bisection
//! over the push magnitude at a fixed duration; trials run in parallel (rayon) with a progress bar,
//! the sweep can be split into shards for a cluster's job array, and the result is written as JSON,
//! CSV and a polar recovery map beside the capture-point bound.

use super::balance::{run_trial, standing_bound, TrialOptions};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{Vector2, Vector3};
use rayon::prelude::*;
use robots::Robot;
use serde::Serialize;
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
    /// Shard `(i, n)`: this process runs directions k with k mod n = i.
    pub shard: (usize, usize),
    /// Trial length (s); the push starts at 0.5 s.
    pub trial_duration: f64,
    /// Show a progress bar.
    pub progress: bool,
    /// Write the recordings of the worst survived and the first failed trial per direction here.
    pub record_dir: Option<std::path::PathBuf>,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            directions: 16,
            push_duration: 0.1,
            steps: 8,
            shard: (0, 1),
            trial_duration: 2.5,
            progress: true,
            record_dir: None,
        }
    }
}

/// One direction's result.
#[derive(Clone, Debug, Serialize)]
pub struct DirectionResult {
    /// Push direction (degrees from +x, counter-clockwise).
    pub angle_deg: f64,
    /// Largest survived impulse found (N·s).
    pub survived_ns: f64,
    /// Capture-point bound for the direction (N·s).
    pub bound_ns: f64,
    /// survived / bound.
    pub ratio: f64,
}

/// A sweep's result (`sweep.json`).
#[derive(Clone, Debug, Serialize)]
pub struct SweepResult {
    /// Robot name.
    pub robot: String,
    /// Push duration (s).
    pub push_duration_s: f64,
    /// Per direction.
    pub directions: Vec<DirectionResult>,
}

fn trial(angle: f64, impulse: f64, opts: &SweepOptions) -> TrialOptions {
    let f = impulse / opts.push_duration;
    TrialOptions {
        push_force: Vector3::new(f * angle.cos(), f * angle.sin(), 0.0),
        push_start: 0.5,
        push_duration: opts.push_duration,
        duration: opts.trial_duration,
        ..TrialOptions::default()
    }
}

fn survives(robot: &Robot, angle: f64, impulse: f64, opts: &SweepOptions) -> bool {
    run_trial(robot, &trial(angle, impulse, opts), None)
        .map(|s| s.survived)
        .unwrap_or(false)
}

/// Re-runs one trial with a recording at `path`.
fn record(
    robot: &Robot,
    angle: f64,
    impulse: f64,
    opts: &SweepOptions,
    path: &Path,
) -> Result<(), String> {
    let names = super::setup::contact_points(robot)
        .map_err(|e| e.to_string())?
        .into_iter()
        .map(|p| p.name)
        .collect();
    let mut rec = super::record::Recorder::create(
        &path.to_string_lossy(),
        &robot.model,
        &robot.urdf_text,
        names,
    )?;
    run_trial(robot, &trial(angle, impulse, opts), Some(&mut rec)).map(|_| ())
}

/// Runs the sweep (this shard's directions).
pub fn run_sweep(robot: &Robot, opts: &SweepOptions) -> SweepResult {
    let (i, n) = opts.shard;
    let ks: Vec<usize> = (0..opts.directions).filter(|k| k % n.max(1) == i).collect();
    let bar = if opts.progress {
        ProgressBar::new((ks.len() * opts.steps) as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut results: Vec<DirectionResult> = ks
        .par_iter()
        .map(|&k| {
            let angle = std::f64::consts::TAU * k as f64 / opts.directions as f64;
            let bound = standing_bound(robot, &Vector2::new(angle.cos(), angle.sin()));
            // Bracket [lo survived, hi fell]; start above the LIP bound, grow while it survives.
            let (mut lo, mut hi) = (0.0, 2.0 * bound.max(1.0));
            let mut steps = 0;
            while steps < opts.steps && survives(robot, angle, hi, opts) {
                lo = hi;
                hi *= 2.0;
                steps += 1;
                bar.inc(1);
            }
            while steps < opts.steps {
                let mid = 0.5 * (lo + hi);
                if survives(robot, angle, mid, opts) {
                    lo = mid;
                } else {
                    hi = mid;
                }
                steps += 1;
                bar.inc(1);
            }
            if let Some(dir) = &opts.record_dir {
                let deg = angle.to_degrees();
                let _ = std::fs::create_dir_all(dir);
                for (tag, j) in [("survived", lo), ("fell", hi)] {
                    if let Err(e) = record(
                        robot,
                        angle,
                        j,
                        opts,
                        &dir.join(format!("dir_{deg:05.1}_{tag}.rrd")),
                    ) {
                        eprintln!("recording {deg:.1}° {tag}: {e}");
                    }
                }
            }
            DirectionResult {
                angle_deg: angle.to_degrees(),
                survived_ns: lo,
                bound_ns: bound,
                ratio: if bound > 0.0 {
                    lo / bound
                } else {
                    f64::INFINITY
                },
            }
        })
        .collect();
    bar.finish_and_clear();
    results.sort_by(|a, b| a.angle_deg.total_cmp(&b.angle_deg));
    SweepResult {
        robot: robot.name.clone(),
        push_duration_s: opts.push_duration,
        directions: results,
    }
}

/// Writes `sweep.json`, `sweep.csv` and `recovery_map.png` into `dir`.
pub fn write_outputs(result: &SweepResult, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let json = serde_json::to_string_pretty(result).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("sweep.json"), json).map_err(|e| e.to_string())?;
    let mut csv = String::from("angle_deg,survived_ns,bound_ns,ratio\n");
    for d in &result.directions {
        csv.push_str(&format!(
            "{:.3},{:.6},{:.6},{:.6}\n",
            d.angle_deg, d.survived_ns, d.bound_ns, d.ratio
        ));
    }
    std::fs::write(dir.join("sweep.csv"), csv).map_err(|e| e.to_string())?;
    recovery_map(result, &dir.join("recovery_map.png"))
}

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The polar recovery map: survived impulse per direction (blue) beside the capture-point bound
/// (red), both as closed curves in the (x, y) impulse plane.
pub fn recovery_map(result: &SweepResult, path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let root = BitMapBackend::new(path, (800, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let r = result
        .directions
        .iter()
        .map(|d| d.survived_ns.max(d.bound_ns))
        .fold(1.0, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: survived impulse vs capture-point bound ({} s pushes)",
                result.robot, result.push_duration_s
            ),
            ("sans-serif", 20),
        )
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-r..r, -r..r)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("impulse x (N·s)")
        .y_desc("impulse y (N·s)")
        .draw()
        .map_err(|e| e.to_string())?;
    let curve = |f: &dyn Fn(&DirectionResult) -> f64| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = result
            .directions
            .iter()
            .map(|d| {
                let a = d.angle_deg.to_radians();
                (f(d) * a.cos(), f(d) * a.sin())
            })
            .collect();
        if let Some(first) = pts.first().copied() {
            pts.push(first);
        }
        pts
    };
    chart
        .draw_series(LineSeries::new(curve(&|d| d.bound_ns), RED.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label("capture-point bound (LIP, no stepping)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    chart
        .draw_series(LineSeries::new(
            curve(&|d| d.survived_ns),
            BLUE.stroke_width(3),
        ))
        .map_err(|e| e.to_string())?
        .label("survived (wbc, bisection)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart
        .draw_series(
            curve(&|d| d.survived_ns)
                .into_iter()
                .map(|p| Circle::new(p, 4, BLUE.filled())),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
