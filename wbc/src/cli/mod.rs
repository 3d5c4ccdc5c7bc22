//! The `wbc` command line (feature `cli`): argument parsing, calls into [`crate::lab`],
//! [`crate::record`] and `dynamics`, and printing. Nothing here is an experiment of its own.

mod balance;
mod commands;
pub mod info;
mod study;
mod sweep;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use thiserror::Error;

/// Why a command could not run (its outcome, a fall say, is not an error).
#[derive(Debug, Error)]
pub enum CliError {
    /// An experiment could not run.
    #[error(transparent)]
    Lab(#[from] crate::lab::LabError),
    /// A recording could not be written.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// The robot config.
    #[error(transparent)]
    Config(#[from] robots::ConfigError),
    /// A URDF or a dynamics call.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// A URDF file that does not build.
    #[error("{path}: {source}")]
    Urdf {
        /// The file.
        path: String,
        /// Why.
        source: dynamics::Error,
    },
    /// A flag's value.
    #[error("{flag}: {reason}")]
    Usage {
        /// The flag.
        flag: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Output could not be serialised.
    #[error("JSON output: {0}")]
    Json(#[from] serde_json::Error),
}

/// The stepper's settings: the defaults, with a soft landing at `soft_landing` m/s if given
/// (`--soft-landing`).
fn stepper_settings(soft_landing: Option<f64>) -> crate::lab::stepping::StepperSettings {
    crate::lab::stepping::StepperSettings {
        soft_landing: soft_landing.map(|touchdown_speed| crate::lab::stepping::SoftLanding {
            touchdown_speed,
            ..Default::default()
        }),
        ..Default::default()
    }
}

/// The plant of a run: `--plant FILE` if given, else the robot config's `[plant]` table (else the
/// model's twin); `--noise` adds typical sensor noise, `--delay N` N control periods of latency.
fn plant_config(
    robot: &robots::Robot,
    file: Option<&std::path::Path>,
    noise: bool,
    delay: usize,
) -> Result<crate::lab::plant::PlantConfig, CliError> {
    use crate::lab::plant::{PlantConfig, StateNoise};
    let mut p = match file {
        Some(path) => PlantConfig::from_file(path)?,
        None => PlantConfig::of_robot(robot)?,
    };
    if noise {
        let t = StateNoise::typical();
        let n = &mut p.state_noise;
        n.q_std = n.q_std.max(t.q_std);
        n.v_std = n.v_std.max(t.v_std);
        n.orientation_std = n.orientation_std.max(t.orientation_std);
        n.gyro_std = n.gyro_std.max(t.gyro_std);
    }
    p.latency += delay as f64 * 1e-3;
    Ok(p)
}

/// The `wbc` command line.
#[derive(Parser)]
#[command(
    name = "wbc",
    version,
    about = "Whole-body force control for legged robots: balance, push recovery, dynamics checks"
)]
pub struct Args {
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
    /// Write a starter robot config for a URDF: floating base or not, the feet (the lowest links,
    /// their collision geometry as contact points), the torso frame, the posture.
    Init(Box<commands::InitArgs>),
    /// Push-recovery balance run on the built-in biped (or a robot of your own): stand, push, keep
    /// balance, write a Rerun recording, print a summary.
    Balance(Box<balance::BalanceArgs>),
    /// Largest recovered impulse per push direction (bisection, parallel), with CSV, JSON and a
    /// polar recovery map beside the 0-step bounds.
    PushSweep(Box<sweep::SweepArgs>),
    /// Studies: a grid of sweeps (robots × strategies × parameters × directions) from a TOML
    /// file, in shards that resume (`run`), merged into one table with plots (`merge`), planned
    /// with a time estimate (`plan`).
    #[command(subcommand)]
    Study(study::StudyCommand),
    /// Median nanoseconds per dynamics algorithm over random states.
    BenchDynamics {
        /// The URDF file.
        #[arg(long)]
        urdf: PathBuf,
        /// Add a free-flyer root joint.
        #[arg(long)]
        free_flyer: bool,
        /// Number of random states.
        #[arg(long, default_value_t = 100)]
        states: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Time the control tick over a state set: median, p99, p99.9 and max µs, and the share the
    /// active set settled.
    BenchTick {
        #[command(flatten)]
        robot: RobotArgs,
        /// The states: a closed-loop push trial replayed in order, or independent random states.
        #[arg(long, value_enum, default_value = "closed-loop")]
        states: commands::TickStates,
        /// Strict levels of the default tasks: 1, 3 (CoM and angular momentum; torso; posture) or
        /// 4 (CoM; angular momentum; torso; posture).
        #[arg(long, default_value_t = 1)]
        levels: usize,
        /// The solver tried first (clarabel decides what the active set does not settle).
        #[arg(long, value_enum, default_value = "active-set")]
        solver: commands::TickSolver,
        /// Ticks timed.
        #[arg(long, default_value_t = 2000)]
        ticks: usize,
        /// The closed-loop trial's lateral push (N, 0.1 s from 0.3 s); default 10 % of the weight.
        #[arg(long)]
        push: Option<f64>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Record the 2R arm's velocity and force ellipsoids across its workspace (Rerun file).
    Ellipsoids {
        /// Recording file.
        #[arg(long, default_value = "ellipsoids.rrd")]
        save: PathBuf,
        /// Number of elbow angles.
        #[arg(long, default_value_t = 200)]
        steps: usize,
    },
    /// Long run with random pushes and sensor noise: non-finite outputs, QP failures, memory, tick
    /// percentiles.
    Soak {
        #[command(flatten)]
        robot: RobotArgs,
        /// Number of control ticks.
        #[arg(long, default_value_t = 100_000)]
        ticks: u64,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Recovery rates under plant faults and model mismatch (noise, latency, saturation,
    /// friction, masses, ground) at a fixed push.
    Faults {
        #[command(flatten)]
        robot: RobotArgs,
        /// Push directions (trials per fault).
        #[arg(long, default_value_t = 8)]
        directions: usize,
        /// Push impulse as a fraction of the capture-point bound.
        #[arg(long, default_value_t = 0.6)]
        fraction: f64,
        /// Also run the controller campaign with this many random states per scenario.
        #[arg(long, default_value_t = 0)]
        qp_states: usize,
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

/// Robot selection flags shared by the experiment commands.
#[derive(clap::Args, Clone)]
struct RobotArgs {
    /// Built-in robot: biped, solo12 or talos.
    #[arg(long, default_value = "biped", conflicts_with = "robot_config")]
    robot: String,
    /// URDF of your own robot (with --robot-config; overrides the config's `urdf` key).
    #[arg(long, requires = "robot_config")]
    urdf: Option<PathBuf>,
    /// Robot config TOML (the format of the README's "Bring your own robot").
    #[arg(long)]
    robot_config: Option<PathBuf>,
}

impl RobotArgs {
    fn load(&self) -> Result<robots::Robot, CliError> {
        Ok(match &self.robot_config {
            Some(cfg) => robots::Robot::from_files(cfg, self.urdf.as_deref())?,
            None => robots::Robot::builtin(&self.robot)?,
        })
    }
}

/// Installs a Ctrl-C / SIGTERM handler that asks running trials to stop (so recordings are
/// flushed and closed).
fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(crate::lab::request_stop);
}

/// Runs one command; the exit status is failure only where the command's contract says so
/// (`check-dynamics` above its tolerance).
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    match args.command {
        Command::Balance(a) => balance::run(*a),
        Command::Init(a) => commands::init(&a),
        Command::PushSweep(a) => sweep::run(*a),
        Command::Study(c) => study::run(c),
        Command::CheckDynamics { files, tol } => Ok(commands::check_dynamics(&files, tol)),
        Command::BenchDynamics {
            urdf,
            free_flyer,
            states,
            json,
        } => commands::bench_dynamics(&urdf, free_flyer, states, json),
        Command::BenchTick {
            robot,
            states,
            levels,
            solver,
            ticks,
            push,
            json,
        } => commands::bench_tick(&robot.load()?, states, levels, solver, ticks, push, json),
        Command::Ellipsoids { save, steps } => commands::ellipsoids(&save, steps),
        Command::Soak { robot, ticks, seed } => {
            install_interrupt_handler();
            commands::soak(&robot.load()?, ticks, seed)
        }
        Command::Faults {
            robot,
            directions,
            fraction,
            qp_states,
        } => commands::faults(&robot.load()?, directions, fraction, qp_states),
        Command::Info { file, free_flyer } => commands::info(&file, free_flyer),
    }
}
