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
    /// Push-recovery balance run on the built-in biped (or a robot of your own): stand, push, keep
    /// balance, write a Rerun recording, print a summary.
    Balance(Box<BalanceArgs>),
    /// Largest survived impulse per push direction (bisection, parallel), with CSV, JSON and a
    /// polar recovery map beside the capture-point bound.
    PushSweep(Box<SweepArgs>),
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
    /// Survival rates under plant faults (noise, delay, saturation, low friction) at a fixed push.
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
    /// Robot config TOML (DESIGN.md format).
    #[arg(long)]
    robot_config: Option<PathBuf>,
}

impl RobotArgs {
    fn load(&self) -> Result<robots::Robot, String> {
        match &self.robot_config {
            Some(cfg) => {
                robots::Robot::from_files(cfg, self.urdf.as_deref()).map_err(|e| e.to_string())
            }
            None => robots::Robot::builtin(&self.robot).map_err(|e| e.to_string()),
        }
    }
}

#[derive(clap::Args)]
struct BalanceArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Push force FX,FY,FZ (N, world frame).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 120.0, 0.0], allow_hyphen_values = true)]
    push_force: Vec<f64>,
    /// Push start (s).
    #[arg(long, default_value_t = 1.0)]
    push_start: f64,
    /// Push duration (s).
    #[arg(long, default_value_t = 0.1)]
    push_duration: f64,
    /// Frame the push acts on (default: the config's torso_frame).
    #[arg(long)]
    push_link: Option<String>,
    /// Length of the run (s).
    #[arg(long, default_value_t = 4.0)]
    duration: f64,
    /// Ground friction coefficient (default: the config's per contact).
    #[arg(long)]
    friction: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Sensor noise on.
    #[arg(long)]
    noise: bool,
    /// Actuator delay in control periods.
    #[arg(long, default_value_t = 0)]
    delay: usize,
    /// Solve every tick with clarabel (the exact active-set solve off), for comparison.
    #[arg(long)]
    clarabel_only: bool,
    /// Recording file.
    #[arg(long, default_value = "balance.rrd")]
    save: PathBuf,
    /// Do not write a recording.
    #[arg(long, conflicts_with_all = ["spawn", "connect"])]
    no_save: bool,
    /// Stream to a newly spawned viewer instead of a file.
    #[arg(long)]
    spawn: bool,
    /// Stream to a running viewer (gRPC URL, loopback by default).
    #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    connect: Option<String>,
    /// Log every N ticks.
    #[arg(long, default_value_t = 1)]
    log_every: usize,
    /// Print the summary as JSON on stdout (human summary on stderr).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Number of push directions.
    #[arg(long, default_value_t = 16)]
    directions: usize,
    /// Push duration (s).
    #[arg(long, default_value_t = 0.1)]
    push_duration: f64,
    /// Bisection steps per direction.
    #[arg(long, default_value_t = 8)]
    steps: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run shard I of N (directions k with k mod N = I), e.g. `--shard 0/4`.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Trial length (s); the push starts at 0.5 s.
    #[arg(long, default_value_t = 2.5)]
    trial_duration: f64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Also write the recordings of the worst survived and the first failed trial per direction
    /// (into OUT/recordings).
    #[arg(long)]
    record_worst: bool,
}

fn push_sweep(a: SweepArgs) -> Result<(), String> {
    let robot = a.robot.load()?;
    let shard = a
        .shard
        .split_once('/')
        .and_then(|(i, n)| Some((i.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
        .filter(|(i, n)| *n > 0 && i < n)
        .ok_or_else(|| format!("--shard must be I/N with 0 ≤ I < N, got '{}'", a.shard))?;
    if let Some(j) = a.jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global()
            .map_err(|e| e.to_string())?;
    }
    let opts = cli::sweep::SweepOptions {
        directions: a.directions.max(1),
        push_duration: a.push_duration,
        steps: a.steps,
        shard,
        trial_duration: a.trial_duration,
        progress: true,
        record_dir: a.record_worst.then(|| a.out.join("recordings")),
    };
    let t = std::time::Instant::now();
    let result = cli::sweep::run_sweep(&robot, &opts);
    cli::sweep::write_outputs(&result, &a.out)?;
    println!(
        "{:>9} {:>12} {:>10} {:>7}",
        "angle", "survived", "bound", "ratio"
    );
    for d in &result.directions {
        println!(
            "{:>8.1}° {:>9.2} N·s {:>6.2} N·s {:>7.2}",
            d.angle_deg, d.survived_ns, d.bound_ns, d.ratio
        );
    }
    let worst = result
        .directions
        .iter()
        .map(|d| d.ratio)
        .fold(f64::INFINITY, f64::min);
    println!(
        "worst ratio {worst:.2}; {} directions in {:.1} s; wrote {}",
        result.directions.len(),
        t.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

fn balance(a: BalanceArgs) -> Result<(), String> {
    let robot = a.robot.load()?;
    if a.push_force.len() != 3 {
        return Err(format!(
            "--push-force takes FX,FY,FZ, got {} values",
            a.push_force.len()
        ));
    }
    let opts = cli::balance::TrialOptions {
        push_force: nalgebra::Vector3::new(a.push_force[0], a.push_force[1], a.push_force[2]),
        push_start: a.push_start,
        push_duration: a.push_duration,
        push_link: a.push_link.clone(),
        duration: a.duration,
        friction: a.friction,
        seed: a.seed,
        noise: a.noise,
        delay: a.delay,
        log_every: a.log_every,
        clarabel_only: a.clarabel_only,
        ..Default::default()
    };
    let names: Vec<String> = cli::setup::contact_points(&robot)
        .map_err(|e| e.to_string())?
        .into_iter()
        .map(|p| p.name)
        .collect();
    let mut recorder = if a.no_save {
        None
    } else if a.spawn || a.connect.is_some() {
        Some(cli::record::Recorder::live(
            a.spawn,
            a.connect.as_deref(),
            &robot.model,
            &robot.urdf_text,
            names,
        )?)
    } else {
        Some(cli::record::Recorder::create(
            &a.save.to_string_lossy(),
            &robot.model,
            &robot.urdf_text,
            names,
        )?)
    };
    cli::install_interrupt_handler();
    let summary = cli::balance::run_trial(&robot, &opts, recorder.as_mut())?;
    if let Some(r) = recorder.as_ref() {
        if let Err(e) = r.flush() {
            eprintln!("warning: {e}");
        }
    }
    drop(recorder);
    let text = cli::balance::describe(&summary);
    if a.json {
        eprintln!("{text}");
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
        );
    } else {
        println!("{text}");
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match args.command {
        Command::Balance(a) => match balance(*a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::CheckDynamics { files, tol } => {
            let mut failed = false;
            println!(
                "{:<28} {:<16} {:>12} {:>12}  verdict",
                "robot", "quantity", "max abs", "max rel"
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
        Command::PushSweep(a) => match push_sweep(*a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::BenchDynamics {
            urdf,
            free_flyer,
            states,
            json,
        } => match dynamics::Model::from_urdf_file(&urdf, free_flyer) {
            Ok(m) => {
                let r = cli::bench::bench_dynamics(&m, states.max(1));
                if json {
                    println!("{}", serde_json::to_string_pretty(&r).unwrap_or_default());
                } else {
                    for (k, v) in &r {
                        println!("{k:<26} {v:>10.0}");
                    }
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {}: {e}", urdf.display());
                ExitCode::FAILURE
            }
        },
        Command::Ellipsoids { save, steps } => {
            match cli::ellipsoids::record_2r_ellipsoids(&save.to_string_lossy(), steps) {
                Ok(()) => {
                    println!("wrote {}", save.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Soak { robot, ticks, seed } => {
            cli::install_interrupt_handler();
            match robot.load().and_then(|r| cli::soak::soak(&r, ticks, seed)) {
                Ok(rep) => {
                    println!("{}", serde_json::to_string_pretty(&rep).unwrap_or_default());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Faults {
            robot,
            directions,
            fraction,
            qp_states,
        } => match robot.load() {
            Ok(r) => {
                if qp_states > 0 {
                    let res = cli::faults::controller_campaign(&r, qp_states, 0);
                    println!("{}", serde_json::to_string_pretty(&res).unwrap_or_default());
                }
                let res = cli::faults::campaign(&r, directions.max(1), fraction);
                println!("{}", serde_json::to_string_pretty(&res).unwrap_or_default());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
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
