//! Merging a study's shards (from one folder or several machines' folders) into `study.csv` and
//! `study.json`, checking that every cell is there exactly once, with one recovery map per
//! (robot, strategy, parameter values) and a summary plot of the ratio against each parameter.

use super::run::read_results;
use super::{Cell, CellResult, Study};
use crate::lab::sweep::{DirectionResult, SweepResult};
use crate::lab::LabError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// What a merge found.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct MergeReport {
    /// Cells the study has.
    pub cells: usize,
    /// Rows written (one per cell present).
    pub rows: usize,
    /// Indices of the cells no shard has.
    pub missing: Vec<usize>,
    /// Indices of the cells found more than once (one row kept).
    pub duplicated: Vec<usize>,
    /// Of those, the cells whose copies disagree beyond tick times (a changed build or study).
    pub conflicting: Vec<usize>,
    /// Rows of no cell of this study (another study's, or an edited file): dropped.
    pub foreign: usize,
    /// The plots written.
    pub plots: Vec<PathBuf>,
}

impl MergeReport {
    /// Whether every cell is present exactly once.
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && self.duplicated.is_empty() && self.foreign == 0
    }
}

/// The study of a run folder (`DIR/study.toml`).
fn study_of(dir: &Path) -> Result<(String, Study), LabError> {
    let path = dir.join("study.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| LabError::io(&path, e))?;
    let study = Study::parse_cells(&text)?;
    Ok((text, study))
}

/// Every results file of a run folder.
fn result_files(dir: &Path) -> Result<Vec<PathBuf>, LabError> {
    let results = dir.join("results");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&results)
        .map_err(|e| LabError::io(&results, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    files.sort();
    Ok(files)
}

/// Merges the shards in `dirs` (all of one study) into `out`: `study.csv`, `study.json`,
/// `maps/*.png` and `summary_*.png`. The rows are in cell order; the report says what is
/// missing or duplicated (the files are written either way, with the rows there are).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport, LabError> {
    let first = dirs.first().ok_or_else(|| LabError::Option {
        option: "study merge",
        reason: "no folder given".into(),
    })?;
    let (text, study) = study_of(first)?;
    for d in &dirs[1..] {
        if study_of(d)?.0 != text {
            return Err(LabError::Option {
                option: "study merge",
                reason: format!(
                    "{} holds another study than {}",
                    d.display(),
                    first.display()
                ),
            });
        }
    }
    let cells = study.cells();
    let mut found: BTreeMap<usize, CellResult> = BTreeMap::new();
    let mut report = MergeReport {
        cells: cells.len(),
        ..MergeReport::default()
    };
    for d in dirs {
        for f in result_files(d)? {
            for row in read_results(&f)? {
                let i = row.cell.index;
                if cells.get(i) != Some(&row.cell) {
                    report.foreign += 1;
                    continue;
                }
                match found.get(&i) {
                    Some(kept) => {
                        report.duplicated.push(i);
                        if !kept.same_outcome(&row) {
                            report.conflicting.push(i);
                        }
                    }
                    None => {
                        found.insert(i, row);
                    }
                }
            }
        }
    }
    report.duplicated.sort_unstable();
    report.duplicated.dedup();
    report.conflicting.sort_unstable();
    report.conflicting.dedup();
    report.missing = (0..cells.len())
        .filter(|i| !found.contains_key(i))
        .collect();
    report.rows = found.len();
    let rows: Vec<&CellResult> = found.values().collect();
    std::fs::create_dir_all(out).map_err(|e| LabError::io(out, e))?;
    write_json(&study, &rows, &report, &out.join("study.json"))?;
    write_csv(&rows, &out.join("study.csv"))?;
    report.plots = plots(&study, &rows, out)?;
    Ok(report)
}

fn write_json(
    study: &Study,
    rows: &[&CellResult],
    report: &MergeReport,
    path: &Path,
) -> Result<(), LabError> {
    #[derive(Serialize)]
    struct Doc<'a> {
        study: &'a str,
        missing: &'a [usize],
        duplicated: &'a [usize],
        rows: &'a [&'a CellResult],
    }
    let doc = Doc {
        study: &study.file.name,
        missing: &report.missing,
        duplicated: &report.duplicated,
        rows,
    };
    let text = serde_json::to_string_pretty(&doc).map_err(|e| LabError::io(path, e))?;
    std::fs::write(path, text).map_err(|e| LabError::io(path, e))
}

/// The columns of `study.csv` around a direction's ([`DirectionResult::CSV_HEADER`]).
const CELL_COLUMNS: &str = "cell,robot,strategy,friction,push_duration_s,plant";
const STATS_COLUMNS: &str = "trials,active_set_share,qp_failures,tick_median_us,tick_p99_us";

fn write_csv(rows: &[&CellResult], path: &Path) -> Result<(), LabError> {
    let mut csv = format!(
        "{CELL_COLUMNS},{},{STATS_COLUMNS}\n",
        DirectionResult::CSV_HEADER
    );
    for r in rows {
        let (c, s) = (&r.cell, &r.stats);
        csv.push_str(&format!(
            "{},{},{},{},{:.4},{},{},{},{:.6},{},{:.2},{:.2}\n",
            c.index,
            c.robot,
            c.strategy,
            c.friction.map_or(String::new(), |f| format!("{f:.6}")),
            c.push_duration_s,
            c.plant.as_deref().unwrap_or(""),
            r.result.csv_fields(),
            s.trials,
            s.active_set_share,
            s.qp_failures,
            s.tick_median_us,
            s.tick_p99_us
        ));
    }
    std::fs::write(path, csv).map_err(|e| LabError::io(path, e))
}

/// The cell's sweep: everything but the direction.
fn sweep_key(c: &Cell) -> String {
    let mut k = format!("{}_{}", file_safe(&c.robot), c.strategy);
    if let Some(f) = c.friction {
        k.push_str(&format!("_mu{f}"));
    }
    k.push_str(&format!("_T{}", c.push_duration_s));
    if let Some(p) = &c.plant {
        k.push_str(&format!("_{}", file_safe(p)));
    }
    k
}

fn file_safe(s: &str) -> String {
    let base = Path::new(s)
        .file_stem()
        .map_or(s.to_string(), |x| x.to_string_lossy().to_string());
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One recovery map per sweep of the study (`OUT/maps/KEY.png`) and, per parameter with more than
/// one value, the mean ratio to the finite-push bound against it, one line per robot and
/// strategy (`OUT/summary_PARAM.png`).
fn plots(study: &Study, rows: &[&CellResult], out: &Path) -> Result<Vec<PathBuf>, LabError> {
    let mut sweeps: BTreeMap<String, SweepResult> = BTreeMap::new();
    for r in rows {
        let c = &r.cell;
        sweeps
            .entry(sweep_key(c))
            .or_insert_with(|| SweepResult {
                robot: c.robot.clone(),
                strategy: c.strategy.clone(),
                push_duration_s: c.push_duration_s,
                plant_mismatch: c.plant.as_deref().is_some_and(|p| p != "ideal"),
                directions: Vec::new(),
                plant: None,
            })
            .directions
            .push(r.result.clone());
    }
    let maps = out.join("maps");
    std::fs::create_dir_all(&maps).map_err(|e| LabError::io(&maps, e))?;
    let mut written = Vec::new();
    for (key, sweep) in &sweeps {
        if sweep.directions.len() >= 3 {
            let path = maps.join(format!("{key}.png"));
            crate::lab::plot::recovery_map(sweep, None, &path)?;
            written.push(path);
        }
    }
    type Param = (&'static str, fn(&Cell) -> Option<f64>);
    let params: [Param; 2] = [
        ("friction", |c| c.friction),
        ("push_duration_s", |c| Some(c.push_duration_s)),
    ];
    for (name, value) in params {
        let mut lines: BTreeMap<String, BTreeMap<u64, (f64, usize)>> = BTreeMap::new();
        for r in rows {
            let Some(x) = value(&r.cell) else { continue };
            let e = lines
                .entry(format!("{} {}", r.cell.robot, r.cell.strategy))
                .or_default()
                .entry(x.to_bits())
                .or_insert((0.0, 0));
            e.0 += r.result.ratio;
            e.1 += 1;
        }
        let values: usize = lines.values().map(|l| l.len()).max().unwrap_or(0);
        if values < 2 {
            continue;
        }
        let path = out.join(format!("summary_{name}.png"));
        summary_plot(&study.file.name, name, &lines, &path)
            .map_err(|e| LabError::Plot(format!("{}: {e}", path.display())))?;
        written.push(path);
    }
    Ok(written)
}

/// The mean ratio against one parameter, a line per robot and strategy.
fn summary_plot(
    study: &str,
    param: &str,
    lines: &BTreeMap<String, BTreeMap<u64, (f64, usize)>>,
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let pts: BTreeMap<&String, Vec<(f64, f64)>> = lines
        .iter()
        .map(|(k, l)| {
            let mut v: Vec<(f64, f64)> = l
                .iter()
                .map(|(x, (sum, n))| (f64::from_bits(*x), sum / *n as f64))
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            (k, v)
        })
        .collect();
    let all = pts.values().flatten();
    let (x0, x1) = all
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let y1 = all.fold(1.0f64, |a, p| a.max(p.1)) * 1.15;
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let pad = 0.05 * (x1 - x0).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{study}: recovered / finite-push bound, mean over directions"),
            ("sans-serif", 20),
        )
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc(param)
        .y_desc("ratio")
        .draw()?;
    for (k, (name, p)) in pts.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(p.clone(), color.stroke_width(2)))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        chart.draw_series(p.iter().map(|q| Circle::new(*q, 4, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
