//! `wbc study run|merge|plan`: a study file's trials in shards that resume, their merge, and a
//! plan with a time estimate (see [`crate::lab::study`]).

use super::sweep::{parse_shard, Bar};
use super::CliError;
use crate::lab::study::{self, Study};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

/// `wbc study` subcommands.
#[derive(clap::Subcommand)]
pub enum StudyCommand {
    /// Run a study's trials (one shard of them with --shard), appending each cell's result to
    /// OUT/results/shard-I.jsonl as it finishes; a re-run of the same command resumes.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Run shard I of N (cells k with k mod N = I), e.g. `--shard 0/4`.
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Merge shards into OUT/study.csv and study.json with recovery maps and summary plots;
    /// fails (exit 1) when a cell is missing or duplicated, after writing what there is.
    Merge {
        /// Run folders (one, or one per machine).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the merged files go (default: the first folder).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The cells and trials per shard, and the time they take estimated from one trial run now.
    Plan {
        /// The study file (TOML).
        study: PathBuf,
        /// Number of shards.
        #[arg(long, default_value_t = 1)]
        shards: usize,
        /// Worker threads per shard the estimate assumes (default: this machine's cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Skip the calibration trial (no time estimate).
        #[arg(long)]
        no_calibrate: bool,
    },
}

/// Runs a `wbc study` subcommand.
pub fn run(cmd: StudyCommand) -> Result<ExitCode, CliError> {
    match cmd {
        StudyCommand::Run {
            study,
            out,
            shard,
            jobs,
        } => {
            let shard = parse_shard(&shard)?;
            let s = Study::from_file(&study)?;
            super::sweep::set_jobs(jobs)?;
            super::install_interrupt_handler();
            let bar = ProgressBar::new(0);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            let t = std::time::Instant::now();
            let report = study::run(&s, &out, shard, &Bar(bar.clone()));
            bar.finish_and_clear();
            let report = report?;
            println!(
                "shard {}/{}: {} cells, {} already done, {} run in {:.1} s; results in {}",
                shard.0,
                shard.1,
                report.cells,
                report.resumed,
                report.ran,
                t.elapsed().as_secs_f64(),
                report.results.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        StudyCommand::Merge { dirs, out } => {
            let out = out.unwrap_or_else(|| dirs[0].clone());
            let r = study::merge(&dirs, &out)?;
            println!(
                "{} of {} cells merged into {}; {} plots",
                r.rows,
                r.cells,
                out.join("study.csv").display(),
                r.plots.len()
            );
            let list = |v: &[usize]| {
                v.iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            if !r.missing.is_empty() {
                println!("missing cells ({}): {}", r.missing.len(), list(&r.missing));
            }
            if !r.duplicated.is_empty() {
                println!(
                    "duplicated cells ({}, one row kept): {}",
                    r.duplicated.len(),
                    list(&r.duplicated)
                );
            }
            if !r.conflicting.is_empty() {
                println!(
                    "cells whose copies disagree ({}): {}",
                    r.conflicting.len(),
                    list(&r.conflicting)
                );
            }
            if r.foreign > 0 {
                println!("rows of no cell of this study (dropped): {}", r.foreign);
            }
            Ok(if r.complete() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        StudyCommand::Plan {
            study,
            shards,
            jobs,
            no_calibrate,
        } => {
            let s = Study::from_file(&study)?;
            let shards = shards.max(1);
            let jobs = jobs
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
                .max(1);
            let t = if no_calibrate {
                None
            } else {
                Some(study::calibrate(&s)?)
            };
            let steps = s.trials_per_cell();
            println!(
                "study '{}': {} cells × {} trials (+ up to 1 each for the bracket)",
                s.file.name,
                s.cells().len(),
                steps
            );
            if let Some(t) = t {
                println!("calibration: one trial of the first cell took {t:.2} s on one core");
            }
            for i in 0..shards {
                let cells = s.shard_cells((i, shards)).len();
                let trials = cells * (steps + 1);
                let eta = t.map_or(String::new(), |t| {
                    format!(
                        ", about {:.0} s on {jobs} cores",
                        trials as f64 * t / jobs.min(cells.max(1)) as f64
                    )
                });
                println!("shard {i}/{shards}: {cells} cells, ≤ {trials} trials{eta}");
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
