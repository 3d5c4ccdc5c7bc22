//! `wbc study`: a study run whole and as three merged shards gives the same rows; a shard killed
//! mid-run and re-run completes with no duplicate and no missing cell; a bad study file fails
//! before any trial, naming the key; push-sweep shards (with their floors) merge like a study's.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn wbc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
}

/// A fresh folder under the target directory.
fn fresh(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("study_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 2 strategies × 2 frictions × 4 directions = 16 cells, 2 bisection trials each.
const STUDY: &str = r#"
name = "small"
robots = ["biped"]
strategy = ["ankle", "step"]
directions = 4
bisection_steps = 2
duration_s = 3.6
seed = 7

[grid]
friction = [0.5, 0.8]
"#;

fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The merged rows without their wall-clock tick times (the only figures a re-run changes).
fn rows(dir: &Path) -> Vec<Value> {
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
    doc["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r["stats"]["tick_median_us"] = Value::Null;
            r["stats"]["tick_p99_us"] = Value::Null;
            r
        })
        .collect()
}

#[test]
fn sharded_and_merged_equals_unsharded_and_a_killed_shard_resumes() {
    let base = fresh("shards");
    let study = write_study(&base, STUDY);
    // Unsharded.
    let whole = base.join("whole");
    ok(wbc()
        .arg("study")
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&whole));
    ok(wbc().args(["study", "merge"]).arg(&whole));
    let expected = rows(&whole);
    assert_eq!(expected.len(), 16);
    let indices: Vec<u64> = expected
        .iter()
        .map(|r| r["cell"]["index"].as_u64().unwrap())
        .collect();
    assert_eq!(indices, (0..16).collect::<Vec<_>>());
    // The cells are real bisections: some recover more than others.
    let survived: Vec<f64> = expected
        .iter()
        .map(|r| r["result"]["survived_ns"].as_f64().unwrap())
        .collect();
    assert!(survived.iter().any(|&s| s > 0.0));

    // Three shards in three folders (three machines), merged.
    let dirs: Vec<PathBuf> = (0..3).map(|i| base.join(format!("m{i}"))).collect();
    for (i, d) in dirs.iter().enumerate() {
        ok(wbc()
            .arg("study")
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(d)
            .arg("--shard")
            .arg(format!("{i}/3")));
    }
    let merged = base.join("merged");
    let out = ok(wbc()
        .args(["study", "merge"])
        .args(&dirs)
        .arg("--out")
        .arg(&merged));
    assert!(out.contains("16 of 16 cells"), "{out}");
    assert_eq!(rows(&merged), expected, "sharded + merged = unsharded");

    // Merging a shard twice reports the duplicates and fails.
    let twice = wbc()
        .args(["study", "merge"])
        .arg(&dirs[0])
        .arg(&dirs[0])
        .arg(&dirs[1])
        .arg("--out")
        .arg(base.join("twice"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&twice.stdout);
    assert!(!twice.status.success());
    assert!(
        text.contains("duplicated cells") && text.contains("missing cells"),
        "{text}"
    );

    // A shard killed mid-run (SIGKILL once its first cell is written), then re-run.
    let killed = base.join("killed");
    let mut child = wbc()
        .arg("study")
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&killed)
        .args(["--jobs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let results = killed.join("results").join("shard-0.jsonl");
    let t = Instant::now();
    loop {
        let n = std::fs::read_to_string(&results)
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if n >= 1 || t.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = std::fs::read_to_string(&results).unwrap().lines().count();
    assert!((1..16).contains(&done), "killed after {done} cells");
    let out = ok(wbc()
        .arg("study")
        .arg("run")
        .arg(&study)
        .arg("--out")
        .arg(&killed));
    assert!(out.contains(&format!("{done} already done")), "{out}");
    let out = ok(wbc().args(["study", "merge"]).arg(&killed));
    assert!(out.contains("16 of 16 cells"), "{out}");
    assert_eq!(rows(&killed), expected, "resumed = uninterrupted");
    let map = merged.join("maps").join("biped_step_mu0.5_T0.1.png");
    for f in [
        merged.join("study.csv"),
        merged.join("summary_friction.png"),
        map,
    ] {
        assert!(f.exists(), "{}", f.display());
    }
}

#[test]
fn a_bad_study_fails_before_any_trial_naming_the_key() {
    let base = fresh("bad");
    for (text, key) in [
        (STUDY.replace("friction = [", "frcition = ["), "frcition"),
        (
            STUDY.replace(
                "friction = [0.5, 0.8]",
                "friction = { from = 0.4, to = 0.8, steps = 0 }",
            ),
            "grid.friction",
        ),
        (
            STUDY.replace("[\"ankle\", \"step\"]", "[\"ankle\", \"hop\"]"),
            "strategy",
        ),
        (STUDY.replace("[\"biped\"]", "[]"), "robots"),
        (
            STUDY.replace("directions = 4", "directions = 4\nbogus = 1"),
            "bogus",
        ),
    ] {
        let study = write_study(&base, &text);
        let out_dir = base.join("out");
        let out = wbc()
            .arg("study")
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{key}");
        assert!(err.contains(key), "{key}: {err}");
        assert!(
            !out_dir.exists(),
            "{key}: nothing is written before the study checks out"
        );
    }
}

#[test]
fn push_sweep_shards_merge_like_a_study() {
    let base = fresh("push_sweep");
    let dirs: Vec<PathBuf> = (0..2).map(|i| base.join(format!("s{i}"))).collect();
    for (i, d) in dirs.iter().enumerate() {
        ok(wbc()
            .args([
                "push-sweep",
                "--directions",
                "4",
                "--steps",
                "1",
                "--verify",
                "1",
            ])
            .arg("--shard")
            .arg(format!("{i}/2"))
            .arg("--out")
            .arg(d));
    }
    let merged = base.join("merged");
    let out = ok(wbc()
        .args(["study", "merge"])
        .args(&dirs)
        .arg("--out")
        .arg(&merged));
    assert!(out.contains("4 of 4 cells"), "{out}");
    // The merged rows are the shards' sweep.json rows.
    let mut from_sweeps: Vec<Value> = Vec::new();
    for d in &dirs {
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("sweep.json")).unwrap()).unwrap();
        from_sweeps.extend(s["directions"].as_array().unwrap().iter().cloned());
    }
    from_sweeps.sort_by(|a, b| {
        a["angle_deg"]
            .as_f64()
            .unwrap()
            .total_cmp(&b["angle_deg"].as_f64().unwrap())
    });
    let merged_rows: Vec<Value> = rows(&merged).iter().map(|r| r["result"].clone()).collect();
    assert_eq!(merged_rows, from_sweeps);
    // The shards' study carries --verify, and every merged row its floor.
    let study = std::fs::read_to_string(dirs[0].join("study.toml")).unwrap();
    assert!(study.contains("verify = 1"), "{study}");
    for r in &merged_rows {
        let (floor, edge) = (
            r["floor_ns"].as_f64().unwrap(),
            r["survived_ns"].as_f64().unwrap(),
        );
        assert!(floor <= edge, "{r}");
    }
}
