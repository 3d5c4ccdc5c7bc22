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
