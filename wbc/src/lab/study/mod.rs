//! Studies: a grid of push sweeps (robots × strategies × parameters × directions) described by
//! one TOML file, run in shards that resume, and merged.
//!
//! A study's unit is the **cell**: one robot, strategy and parameter value each, and one push
//! direction; its result is that direction's bisection ([`super::sweep::bisect`]): the largest
//! impulse recovered, beside the bounds. Cells are numbered in one fixed order (robots, then
//! strategies, frictions, push durations, plants, directions: the last varies fastest), shard
//! `I/N` runs the cells `k` with `k mod N = I`, and a cell's trials depend only on the study
//! file and the cell (its seed is derived from both, [`Cell::seed`]) — so sharded and merged
//! equals unsharded, row for row.
//!
//! ```toml
//! name = "friction"
//! robots = ["biped", "robots/talos/talos.toml"]   # built-in names or config paths
//! strategy = ["ankle", "step"]
//! directions = 8
//! bisection_steps = 6
//! verify = 4                                       # pushes checked below each edge (the floor)
//! duration_s = 3.6                                 # trial length (the push starts at 0.5 s)
//! seed = 0
//!
//! [grid]
//! friction = [0.4, 0.8]                            # a list, or a range:
//! push_duration_s = { from = 0.1, to = 0.3, steps = 3 }
//! plant = ["ideal", "robots/biped/plant_mismatch.toml"]
//! ```
//!
//! Files ([`run`], [`merge`]): `DIR/study.toml` (the study, copied at the first run),
//! `DIR/results/shard-I.jsonl` (one [`CellResult`] per line, appended as each cell finishes).

mod merge;
mod run;

pub use merge::{merge, MergeReport};
pub use run::{calibrate, read_results, run, shard_file, RunReport};

use super::plant::PlantConfig;
use super::sweep::{BisectionStats, DirectionResult, SweepOptions};
use super::trial::{PushPoint, Strategy};
use super::LabError;
use robots::Robot;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A study file as written (see the module docs); [`Study::parse`] checks it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The study's name (plot titles, file names).
    pub name: String,
    /// Built-in robot names or robot config paths (relative to the study file).
    pub robots: Vec<String>,
    /// "ankle" and/or "step" (default: ankle).
    #[serde(default = "ankle")]
    pub strategy: Vec<String>,
    /// Push directions over 360°.
    pub directions: usize,
    /// Bisection trials per cell.
    pub bisection_steps: usize,
    /// Pushes checked below each cell's bisected edge, for its floor (`push-sweep --verify`,
    /// [`SweepOptions::verify`], [`DirectionResult::floor_ns`]; default 0: no check).
    #[serde(default)]
    pub verify: usize,
    /// Trial length (s): the push starts at 0.5 s and recovery is judged 3 s after it ends.
    #[serde(default = "trial_duration")]
    pub duration_s: f64,
    /// The study's seed (each cell's seed derives from it and the cell's index).
    #[serde(default)]
    pub seed: u64,
    /// Where the pushes act: "com" (through the standing CoM, the bounds' experiment; default)
    /// or "frame" (the torso frame's origin).
    #[serde(default = "com")]
    pub push_point: String,
    /// Whether the controller runs its disturbance observer (default: yes).
    #[serde(default = "yes")]
    pub observer: bool,
    /// The parameter grid.
    #[serde(default)]
    pub grid: GridFile,
}

fn ankle() -> Vec<String> {
    vec!["ankle".into()]
}
fn trial_duration() -> f64 {
    3.6
}
fn com() -> String {
    "com".into()
}
fn yes() -> bool {
    true
}

/// The `[grid]` table: one list (or range) per parameter; a parameter left out keeps its
/// default (the config's friction, a 0.1 s push, the model's twin as the plant).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    /// Ground friction coefficients (plant and contacts alike).
    pub friction: Option<Values>,
    /// Push durations (s).
    pub push_duration_s: Option<Values>,
    /// Plant tables (`--plant` files, relative to the study file); "ideal" is the model's twin.
    pub plant: Option<Vec<String>>,
}

/// A parameter's values: a list, or `{ from, to, steps }` (`steps` values, ends included).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Values {
    /// The values.
    List(Vec<f64>),
    /// `steps` evenly spaced values from `from` to `to`.
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (≥ 1; 1 gives `from`).
        steps: usize,
    },
}

impl Values {
    /// The values, or an error naming `key` when there are none or one is not finite.
    fn expand(&self, key: &'static str) -> Result<Vec<f64>, LabError> {
        let v: Vec<f64> = match self {
            Values::List(v) => v.clone(),
            Values::Range { from, to, steps } => (0..*steps)
                .map(|i| {
                    if *steps == 1 {
                        *from
                    } else {
                        from + (to - from) * i as f64 / (*steps - 1) as f64
                    }
                })
                .collect(),
        };
        if v.is_empty() {
            return Err(bad(key, "an empty list or range".into()));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite() || **x <= 0.0) {
            return Err(bad(key, format!("{x} is not a positive number")));
        }
        Ok(v)
    }
}

fn bad(key: &'static str, reason: String) -> LabError {
    LabError::Option {
        option: key,
        reason,
    }
}

/// A checked study: its robots loaded, its grid expanded.
#[derive(Clone, Debug)]
pub struct Study {
    /// The file as written.
    pub file: StudyFile,
    /// The study file's text (copied into the output folder, compared on resume and merge).
    pub text: String,
    /// The robots, in the file's order.
    pub robots: Vec<Robot>,
    /// The strategies.
    pub strategies: Vec<Strategy>,
    /// Friction values (`None`: the config's).
    pub frictions: Vec<Option<f64>>,
    /// Push durations (s).
    pub push_durations: Vec<f64>,
    /// Plants: the name as written and its configuration (`None`: the robot config's own
    /// `[plant]`, the model's twin when it has none).
    pub plants: Plants,
    /// Where pushes act.
    pub push_point: PushPoint,
}

/// One cell of a study: which trials it runs.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Cell {
    /// Its index in the study's order.
    pub index: usize,
    /// The robot as the study names it.
    pub robot: String,
    /// "ankle" or "step".
    pub strategy: String,
    /// Ground friction (`None`: the robot config's).
    pub friction: Option<f64>,
    /// Push duration (s).
    pub push_duration_s: f64,
    /// The plant table (`None`: the model's twin).
    pub plant: Option<String>,
    /// Push direction (degrees from +x, counter-clockwise).
    pub angle_deg: f64,
}

impl Cell {
    /// The cell's seed: the study's seed and the cell's index through SplitMix64, so every
    /// cell draws its own numbers whatever shard runs it.
    pub fn seed(&self, study_seed: u64) -> u64 {
        let mut z =
            study_seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(self.index as u64 + 1));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// One line of a shard's results (a row of `study.csv`): the cell, its bisection's result and
/// what its trials did.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct CellResult {
    /// The cell.
    pub cell: Cell,
    /// The bisection's result (recovered impulse, bounds, ratios, steps).
    pub result: DirectionResult,
    /// The trials' solver figures and tick times.
    pub stats: BisectionStats,
}

impl CellResult {
    /// Whether two results are the same up to wall-clock tick times (the only figures a
    /// re-run may change).
    pub fn same_outcome(&self, other: &CellResult) -> bool {
        let strip = |r: &CellResult| {
            let mut r = r.clone();
            r.stats.tick_median_us = 0.0;
            r.stats.tick_p99_us = 0.0;
            r
        };
        strip(self) == strip(other)
    }
}

impl Study {
    /// Reads and checks a study file: unknown keys, empty lists or ranges, unknown strategies,
    /// robots that do not load and plant tables that do not parse are errors naming the key,
    /// before any trial runs.
    pub fn from_file(path: &Path) -> Result<Study, LabError> {
        let text = std::fs::read_to_string(path).map_err(|e| LabError::io(path, e))?;
        Study::parse(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses a study's text; relative paths are relative to `dir`.
    pub fn parse(text: &str, dir: &Path) -> Result<Study, LabError> {
        Study::parse_with(text, Some(dir))
    }

    /// Parses a study's cells only (for merging): the robots are not loaded and the plant tables
    /// not read, so a study copied into its output folder parses there.
    pub fn parse_cells(text: &str) -> Result<Study, LabError> {
        Study::parse_with(text, None)
    }

    /// Parses, loading the robots and plants from `dir` when given.
    fn parse_with(text: &str, dir: Option<&Path>) -> Result<Study, LabError> {
        let file: StudyFile = toml::from_str(text).map_err(|e| LabError::Option {
            option: "study file",
            reason: e.message().to_string(),
        })?;
        if file.robots.is_empty() {
            return Err(bad("robots", "an empty list".into()));
        }
        if file.strategy.is_empty() {
            return Err(bad("strategy", "an empty list".into()));
        }
        if file.directions == 0 {
            return Err(bad("directions", "must be at least 1".into()));
        }
        if file.bisection_steps == 0 {
            return Err(bad("bisection_steps", "must be at least 1".into()));
        }
        if !(file.duration_s.is_finite() && file.duration_s > 0.0) {
            return Err(bad("duration_s", "must be a positive number".into()));
        }
        let robots = match dir {
            Some(dir) => file
                .robots
                .iter()
                .map(|r| load_robot(r, dir))
                .collect::<Result<Vec<_>, _>>()?,
            None => Vec::new(),
        };
        let strategies = strategies_of(&file.strategy, &robots)?;
        let GridValues {
            frictions,
            push_durations,
            plants,
        } = file.grid.expand(dir)?;
        let push_point = match file.push_point.as_str() {
            "com" => PushPoint::Com,
            "frame" => PushPoint::Frame,
            other => {
                return Err(bad(
                    "push_point",
                    format!("'{other}' is not one of com, frame"),
                ))
            }
        };
        Ok(Study {
            text: text.to_string(),
            file,
            robots,
            strategies,
            frictions,
            push_durations,
            plants,
            push_point,
        })
    }

    /// Every cell, in the study's order.
    pub fn cells(&self) -> Vec<Cell> {
        let mut out = Vec::new();
        for robot in &self.file.robots {
            for strategy in &self.strategies {
                for friction in &self.frictions {
                    for duration in &self.push_durations {
                        for (plant, _) in &self.plants {
                            for k in 0..self.file.directions {
                                out.push(Cell {
                                    index: out.len(),
                                    robot: robot.clone(),
                                    strategy: strategy.name().to_string(),
                                    friction: *friction,
                                    push_duration_s: *duration,
                                    plant: plant.clone(),
                                    angle_deg: 360.0 * k as f64 / self.file.directions as f64,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// Trials per cell, the bracket's extra one aside: the bisection's and the check below
    /// its edge.
    pub fn trials_per_cell(&self) -> usize {
        self.file.bisection_steps + self.file.verify
    }

    /// The cells of shard `i` of `n`.
    pub fn shard_cells(&self, (i, n): (usize, usize)) -> Vec<Cell> {
        self.cells()
            .into_iter()
            .filter(|c| c.index % n.max(1) == i)
            .collect()
    }

    /// The robot and sweep options that run `cell` (a study parsed with its robots).
    pub fn cell_options(&self, cell: &Cell) -> Result<(&Robot, SweepOptions), LabError> {
        let robot = self
            .file
            .robots
            .iter()
            .position(|r| *r == cell.robot)
            .and_then(|r| self.robots.get(r))
            .ok_or_else(|| bad("robots", format!("no robot '{}' loaded", cell.robot)))?;
        let plant = match self.plants.iter().find(|(name, _)| *name == cell.plant) {
            Some((_, Some(p))) => p.clone(),
            _ => PlantConfig::of_robot(robot)?,
        };
        let strategy = if cell.strategy == "step" {
            Strategy::Step
        } else {
            Strategy::Ankle
        };
        let opts = SweepOptions {
            directions: self.file.directions,
            push_duration: cell.push_duration_s,
            steps: self.file.bisection_steps,
            verify: self.file.verify,
            trial_duration: self.file.duration_s,
            plant,
            friction: cell.friction,
            push_point: self.push_point,
            observer_gain: self
                .file
                .observer
                .then_some(crate::estimation::DEFAULT_OBSERVER_GAIN),
            strategy,
            seed: cell.seed(self.file.seed),
            ..SweepOptions::default()
        };
        Ok((robot, opts))
    }
}

/// The strategies by name; stepping needs every robot to have step limits.
fn strategies_of(names: &[String], robots: &[Robot]) -> Result<Vec<Strategy>, LabError> {
    let strategies = names
        .iter()
        .map(|s| match s.as_str() {
            "ankle" => Ok(Strategy::Ankle),
            "step" => Ok(Strategy::Step),
            other => Err(bad(
                "strategy",
                format!("'{other}' is not one of ankle, step"),
            )),
        })
        .collect::<Result<Vec<_>, _>>()?;
    if strategies.contains(&Strategy::Step) {
        if let Some(r) = robots.iter().find(|r| r.step_limits().is_none()) {
            return Err(bad(
                "strategy",
                format!("robot '{}' has no step limits to step with", r.name),
            ));
        }
    }
    Ok(strategies)
}

/// A study's plants: the name as written and its configuration (see [`Study::plants`]).
type Plants = Vec<(Option<String>, Option<PlantConfig>)>;

/// The grid's values per parameter (see [`Study`]'s fields of the same names).
struct GridValues {
    frictions: Vec<Option<f64>>,
    push_durations: Vec<f64>,
    plants: Plants,
}

impl GridFile {
    /// The frictions, push durations and plants of the grid (a parameter left out: its one
    /// default value); the plant tables are read from `dir` when given.
    fn expand(&self, dir: Option<&Path>) -> Result<GridValues, LabError> {
        let frictions = match &self.friction {
            Some(v) => v.expand("grid.friction")?.into_iter().map(Some).collect(),
            None => vec![None],
        };
        let push_durations = match &self.push_duration_s {
            Some(v) => v.expand("grid.push_duration_s")?,
            None => vec![0.1],
        };
        let plants = match &self.plant {
            Some(list) if list.is_empty() => {
                return Err(bad("grid.plant", "an empty list".into()));
            }
            Some(list) => list
                .iter()
                .map(|p| match dir {
                    Some(dir) if p != "ideal" => {
                        PlantConfig::from_file(&dir.join(p)).map(|c| (Some(p.clone()), Some(c)))
                    }
                    _ => Ok((Some(p.clone()), Some(PlantConfig::ideal()))),
                })
                .collect::<Result<Vec<_>, _>>()?,
            None => vec![(None, None)],
        };
        Ok(GridValues {
            frictions,
            push_durations,
            plants,
        })
    }
}

/// A robot by built-in name or config path (relative to the study file's folder).
fn load_robot(spec: &str, dir: &Path) -> Result<Robot, LabError> {
    if spec.ends_with(".toml") {
        let path: PathBuf = dir.join(spec);
        Robot::from_files(&path, None).map_err(|e| bad("robots", e.to_string()))
    } else {
        Robot::builtin(spec).map_err(|e| bad("robots", e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::Study;
    use std::path::Path;

    const STUDY: &str = "name = \"t\"\nrobots = [\"biped\"]\ndirections = 2\nbisection_steps = 5\n";

    #[test]
    fn verify_reaches_every_cell_s_sweep_options_and_defaults_to_no_check() {
        let plain = Study::parse(STUDY, Path::new(".")).unwrap();
        let cell = &plain.cells()[1];
        assert_eq!(plain.cell_options(cell).unwrap().1.verify, 0);
        assert_eq!(plain.trials_per_cell(), 5);
        let checked = Study::parse(&format!("{STUDY}verify = 3\n"), Path::new(".")).unwrap();
        let (_, opts) = checked.cell_options(&checked.cells()[1]).unwrap();
        assert_eq!((opts.verify, opts.steps), (3, 5));
        assert_eq!(checked.trials_per_cell(), 8);
    }
}
