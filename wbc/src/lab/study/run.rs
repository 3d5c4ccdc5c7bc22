//! Running a study's shard: cells in parallel (rayon), each result appended to
//! `DIR/results/shard-I.jsonl` as soon as its cell finishes, and a re-run of the same shard
//! skipping the cells already there (resume).

use super::{Cell, CellResult, Study};
use crate::lab::sweep::{bisect, Progress};
use crate::lab::LabError;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// What a shard's run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// The shard's cells.
    pub cells: usize,
    /// Cells already done by an earlier run (skipped).
    pub resumed: usize,
    /// Cells run now.
    pub ran: usize,
    /// The shard's results file.
    pub results: PathBuf,
}

/// The results file of shard `i`.
pub fn shard_file(dir: &Path, i: usize) -> PathBuf {
    dir.join("results").join(format!("shard-{i}.jsonl"))
}

/// The results in a JSONL file: every line that parses (a line cut short by a killed run does
/// not, and is dropped).
pub fn read_results(path: &Path) -> Result<Vec<CellResult>, LabError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(LabError::io(path, e)),
    };
    Ok(text
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect())
}

/// Copies the study into `dir` at the first run; a later run (resume) or another shard must
/// bring the same study.
fn claim_dir(study: &Study, dir: &Path) -> Result<(), LabError> {
    std::fs::create_dir_all(dir.join("results")).map_err(|e| LabError::io(dir, e))?;
    let copy = dir.join("study.toml");
    match std::fs::read_to_string(&copy) {
        Ok(text) if text == study.text => Ok(()),
        Ok(_) => Err(LabError::Option {
            option: "--out",
            reason: format!("{} holds another study", dir.display()),
        }),
        Err(_) => std::fs::write(&copy, &study.text).map_err(|e| LabError::io(&copy, e)),
    }
}

/// Runs shard `shard = (i, n)` of `study` into `dir`: the cells not yet in the shard's results
/// file, in parallel; each finished cell's line is written and flushed before the next one
/// finishes (a killed run loses at most the cells in flight). A stop request (Ctrl-C) ends the
/// run after the cells in flight, with [`LabError::Interrupted`].
pub fn run(
    study: &Study,
    dir: &Path,
    shard: (usize, usize),
    progress: &dyn Progress,
) -> Result<RunReport, LabError> {
    claim_dir(study, dir)?;
    let path = shard_file(dir, shard.0);
    let cells = study.shard_cells(shard);
    // Keep the complete lines of an earlier run (rewritten, so a cut line does not glue onto
    // the next result), then append.
    let done: Vec<CellResult> = read_results(&path)?
        .into_iter()
        .filter(|r| cells.contains(&r.cell))
        .collect();
    let mut text = String::new();
    for r in &done {
        text.push_str(&line(r, &path)?);
    }
    let tmp = path.with_extension("jsonl.tmp");
    std::fs::write(&tmp, &text).map_err(|e| LabError::io(&tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| LabError::io(&path, e))?;
    let todo: Vec<&Cell> = cells
        .iter()
        .filter(|c| !done.iter().any(|r| r.cell == **c))
        .collect();
    progress.start((todo.len() * study.trials_per_cell()) as u64);
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(|e| LabError::io(&path, e))?;
    let file = Mutex::new(file);
    todo.par_iter()
        .map(|cell| {
            if crate::lab::stop_requested() {
                return Err(LabError::Interrupted);
            }
            let (robot, opts) = study.cell_options(cell)?;
            let (result, stats) = bisect(robot, cell.angle_deg, &opts, progress)?;
            let row = CellResult {
                cell: (*cell).clone(),
                result,
                stats,
            };
            let text = line(&row, &path)?;
            let mut f = file.lock().unwrap_or_else(|p| p.into_inner());
            f.write_all(text.as_bytes())
                .and_then(|_| f.flush())
                .map_err(|e| LabError::io(&path, e))
        })
        .collect::<Result<Vec<()>, _>>()?;
    Ok(RunReport {
        cells: cells.len(),
        resumed: done.len(),
        ran: todo.len(),
        results: path,
    })
}

/// A result as one JSON line.
fn line(r: &CellResult, path: &Path) -> Result<String, LabError> {
    let mut s = serde_json::to_string(r).map_err(|e| LabError::io(path, e))?;
    s.push('\n');
    Ok(s)
}

/// The wall time of one trial of the study's first cell at its bisection's first push (s),
/// measured: the calibration of `wbc study plan`.
pub fn calibrate(study: &Study) -> Result<f64, LabError> {
    let cell = study
        .cells()
        .into_iter()
        .next()
        .ok_or_else(|| LabError::Option {
            option: "study file",
            reason: "no cells".into(),
        })?;
    let (robot, opts) = study.cell_options(&cell)?;
    let trial = crate::lab::sweep::direction_trial(cell.angle_deg, 0.0, &opts);
    let t = Instant::now();
    crate::lab::trial::run_trial(robot, &trial, None)?;
    Ok(t.elapsed().as_secs_f64())
}
