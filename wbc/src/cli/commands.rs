//! The small commands: check-dynamics, bench-dynamics, ellipsoids, soak, faults, info.

use super::CliError;
use dynamics::BuildOptions;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `wbc check-dynamics`: per robot and quantity the largest errors; failure when any relative
/// error is above `tol` or a file does not load.
pub fn check_dynamics(files: &[PathBuf], tol: f64) -> ExitCode {
    let mut failed = false;
    println!(
        "{:<28} {:<16} {:>12} {:>12}  verdict",
        "robot", "quantity", "max abs", "max rel"
    );
    for f in files {
        match dynamics::conformance::check_file(f) {
            Ok(r) => {
                for q in &r.quantities {
                    let ok = q.max_rel <= tol;
                    println!(
                        "{:<28} {:<16} {:>12.3e} {:>12.3e}  {}",
                        r.robot,
                        q.quantity,
                        q.max_abs,
                        q.max_rel,
                        if ok { "ok" } else { "FAIL" }
                    );
                }
                failed |= r.worst() > tol;
            }
            Err(e) => {
                failed = true;
                eprintln!("{}: {e}", f.display());
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// `wbc bench-dynamics`.
pub fn bench_dynamics(
    urdf: &Path,
    free_flyer: bool,
    states: usize,
    json: bool,
) -> Result<ExitCode, CliError> {
    let model =
        dynamics::Model::from_urdf_file(urdf, free_flyer).map_err(|source| CliError::Urdf {
            path: urdf.display().to_string(),
            source,
        })?;
    let r = crate::lab::bench::bench_dynamics(&model, states.max(1));
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        for (k, v) in &r {
            println!("{k:<26} {v:>10.0}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `wbc bench-tick --states`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum TickStates {
    /// A closed-loop push trial's sensed states, in order.
    ClosedLoop,
    /// Independent random perturbations of the standing posture, feet kept on the ground.
    Random,
    /// A live closed-loop stepping trial (a forward push beyond the ankle's bound), contact
    /// switches included.
    Stepping,
}

/// `wbc bench-tick --solver`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum TickSolver {
    /// The exact active set, clarabel where it does not settle.
    ActiveSet,
    /// Clarabel alone.
    Clarabel,
}

/// `wbc bench-tick`.
pub fn bench_tick(
    robot: &robots::Robot,
    states: TickStates,
    levels: usize,
    solver: TickSolver,
    ticks: usize,
    push: Option<f64>,
    json: bool,
) -> Result<ExitCode, CliError> {
    use crate::lab::tick_bench::{bench_tick, StateSet, TickBenchOptions};
    let weight = robot.model.total_mass() * -robot.model.gravity.z;
    let opts = TickBenchOptions {
        states: match states {
            TickStates::ClosedLoop => StateSet::ClosedLoop,
            TickStates::Random => StateSet::Random,
            TickStates::Stepping => StateSet::Stepping,
        },
        ticks,
        levels,
        active_set: matches!(solver, TickSolver::ActiveSet),
        push: push.unwrap_or(0.1 * weight),
    };
    let r = bench_tick(robot, &opts)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "{} ticks: median {:.1} µs, p99 {:.1} µs, p99.9 {:.1} µs, max {:.1} µs; active set {:.1} %, {:.2} rounds per tick, {} failed{}",
            r.ticks,
            r.median_us,
            r.p99_us,
            r.p999_us,
            r.max_us,
            100.0 * r.active_set_share,
            r.rounds_mean,
            r.failed_ticks,
            r.contact_switches.map_or(String::new(), |(n, max)| format!(
                "; {n} contact-switch ticks, the slowest {max:.1} µs"
            ))
        );
        if let Some(levels) = r.level_median_us.as_ref().filter(|l| l.len() > 1) {
            let each: Vec<String> = levels
                .iter()
                .enumerate()
                .map(|(k, t)| format!("level {k} {t:.1} µs"))
                .collect();
            println!("median per level: {}", each.join(", "));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `wbc ellipsoids`.
pub fn ellipsoids(save: &Path, steps: usize) -> Result<ExitCode, CliError> {
    let model =
        dynamics::Model::from_urdf_str(robots::course::ARM_2R_URDF, BuildOptions::default())?;
    crate::record::ellipsoids::record_2r_ellipsoids(&model, &save.to_string_lossy(), steps)?;
    println!("wrote {}", save.display());
    Ok(ExitCode::SUCCESS)
}

/// `wbc soak`.
pub fn soak(robot: &robots::Robot, ticks: u64, seed: u64) -> Result<ExitCode, CliError> {
    let rep = crate::lab::soak::soak(robot, ticks, seed)?;
    println!("{}", serde_json::to_string_pretty(&rep)?);
    Ok(ExitCode::SUCCESS)
}

/// `wbc faults`.
pub fn faults(
    robot: &robots::Robot,
    directions: usize,
    fraction: f64,
    qp_states: usize,
) -> Result<ExitCode, CliError> {
    if qp_states > 0 {
        let res = crate::lab::faults::controller_campaign(robot, qp_states, 0)?;
        println!("{}", serde_json::to_string_pretty(&res)?);
    }
    let res = crate::lab::faults::campaign(robot, directions.max(1), fraction)?;
    println!("{}", serde_json::to_string_pretty(&res)?);
    Ok(ExitCode::SUCCESS)
}

/// `wbc info`.
pub fn info(file: &Path, free_flyer: bool) -> Result<ExitCode, CliError> {
    let parsed = dynamics::parsers::urdf::parse_file(
        file,
        BuildOptions {
            floating_base: free_flyer,
        },
    )
    .map_err(|source| CliError::Urdf {
        path: file.display().to_string(),
        source,
    })?;
    print!("{}", super::info::report(&parsed));
    Ok(ExitCode::SUCCESS)
}

/// Flags of `wbc init`.
#[derive(clap::Args)]
pub struct InitArgs {
    /// The URDF.
    urdf: std::path::PathBuf,
    /// Where to write the config (default: the URDF's name with `.toml`, in the current folder).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Take the posture from this SRDF's `group_state` (with `--state`).
    #[arg(long, requires = "state")]
    srdf: Option<std::path::PathBuf>,
    /// The SRDF state's name (e.g. `half_sitting`, `standing`).
    #[arg(long, requires = "srdf")]
    state: Option<String>,
    /// A fixed base (default: floating unless the URDF has a `world` link).
    #[arg(long, conflicts_with = "floating_base")]
    fixed_base: bool,
    /// A floating base.
    #[arg(long)]
    floating_base: bool,
    /// Overwrite an existing file.
    #[arg(long)]
    force: bool,
    /// A folder holding the packages that `package://` mesh paths name (repeatable; also
    /// `ROS_PACKAGE_PATH`, and the URDF's folder and its ancestors): a foot without primitive
    /// collision geometry gets its sole from its mesh.
    #[arg(long, value_name = "DIR")]
    package_path: Vec<std::path::PathBuf>,
}

/// `wbc init`: writes the starter config and says where; refuses to overwrite without `--force`.
pub fn init(a: &InitArgs) -> Result<ExitCode, CliError> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| crate::lab::LabError::io(p, e));
    let urdf = read(&a.urdf)?;
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = a.urdf.file_stem().unwrap_or_default().to_string_lossy();
        std::path::PathBuf::from(format!("{stem}.toml"))
    });
    if out.exists() && !a.force {
        return Err(CliError::Usage {
            flag: "--out",
            reason: format!("{} exists (use --force to overwrite)", out.display()),
        });
    }
    let srdf_state = match (&a.srdf, &a.state) {
        (Some(p), Some(name)) => Some((read(p)?, name.clone())),
        _ => None,
    };
    let opts = robots::starter::StarterOptions {
        srdf_state,
        floating_base: match (a.fixed_base, a.floating_base) {
            (true, _) => Some(false),
            (_, true) => Some(true),
            _ => None,
        },
        meshes: robots::meshes::MeshSearch::new(
            a.urdf.parent().map(Path::to_path_buf),
            a.package_path.clone(),
        ),
    };
    let key = urdf_key(&a.urdf, &out);
    let text = robots::starter::starter_config(&urdf, &key, &opts)?;
    std::fs::write(&out, &text).map_err(|e| crate::lab::LabError::io(&out, e))?;
    println!(
        "wrote {}; try: wbc balance --urdf {} --robot-config {}",
        out.display(),
        a.urdf.display(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The config's `urdf` key: the URDF's path relative to the config's folder when it lies below
/// it, else its absolute path.
fn urdf_key(urdf: &Path, config: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let u = abs(urdf);
    let dir = config
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map(abs)
        .unwrap_or_else(|| abs(Path::new(".")));
    u.strip_prefix(&dir)
        .map(|r| r.to_string_lossy().to_string())
        .unwrap_or_else(|_| u.to_string_lossy().to_string())
}
