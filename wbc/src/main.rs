//! The `wbc` binary.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use wbc::cli;

#[derive(Parser)]
#[command(
    name = "wbc",
    version,
    about = "Whole-body force control for legged robots: balance, push recovery, dynamics checks"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compare the dynamics with Pinocchio reference files (URDF found next to each JSON).
    CheckDynamics {
        /// Reference JSON files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Largest relative error accepted.
        #[arg(long, default_value_t = 1e-8)]
        tol: f64,
    },
    /// Describe a URDF: joints, limits, bodies, masses, frames, warnings.
    Info {
        /// The URDF file.
        file: PathBuf,
        /// Add a free-flyer root joint.
        #[arg(long)]
        free_flyer: bool,
    },
}

fn main() -> ExitCode {
    let args = Args::parse();
    match args.command {
        Command::CheckDynamics { files, tol } => {
            let mut failed = false;
            println!(
                "{:<28} {:<16} {:>12} {:>12}  {}",
                "robot", "quantity", "max abs", "max rel", "verdict"
            );
            for f in &files {
                match cli::conformance::check_file(f) {
                    Ok(r) => {
                        for q in &r.quantities {
                            let ok = q.max_rel <= tol;
                            failed |= !ok;
                            println!(
                                "{:<28} {:<16} {:>12.3e} {:>12.3e}  {}",
                                r.robot,
                                q.quantity,
                                q.max_abs,
                                q.max_rel,
                                if ok { "ok" } else { "FAIL" }
                            );
                        }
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
        Command::Info { file, free_flyer } => {
            match dynamics::Model::from_urdf_file(&file, free_flyer) {
                Ok(m) => {
                    print!("{}", cli::info::report(&m));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {}: {e}", file.display());
                    ExitCode::FAILURE
                }
            }
        }
    }
}
