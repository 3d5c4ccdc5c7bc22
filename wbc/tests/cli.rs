//! The command-line interface as scripts use it.

use std::path::PathBuf;
use std::process::Command;

/// A robot data file by name (`talos.json`, `panda.urdf`): the robots crate owns them.
fn data(name: &str) -> PathBuf {
    let (stem, ext) = name.rsplit_once('.').unwrap();
    robots::robot_file(stem, ext)
}

fn wbc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
}

/// `wbc balance --json ARGS…`: requires exit status 0 (whatever the trial's outcome) and returns
/// the summary printed on stdout.
fn balance_json<I, S>(args: I) -> serde_json::Value
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let mut all: Vec<std::ffi::OsString> = vec!["balance".into(), "--json".into()];
    all.extend(args.into_iter().map(|a| a.as_ref().to_os_string()));
    let out = run_ok(&all);
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Runs `wbc ARGS…` and requires exit status 0 (stderr in the message otherwise).
fn run_ok<I, S>(args: I) -> std::process::Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = wbc().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn check_dynamics_passes_on_every_reference_at_1e9() {
    let files = robots::CONFORMANCE_ROBOTS.map(|r| robots::robot_file(r, "json"));
    let out = wbc()
        .arg("check-dynamics")
        .args(&files)
        .args(["--tol", "1e-9"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for q in dynamics::conformance::QUANTITIES {
        assert!(
            text.lines()
                .any(|l| l.starts_with("talos") && l.split_whitespace().nth(1) == Some(q)),
            "{q} missing:\n{text}"
        );
    }
}

#[test]
fn check_dynamics_fails_when_tolerance_is_impossible() {
    // Round-off alone leaves ~1e-16 on Talos; 1e-30 cannot be met.
    let out = wbc()
        .arg("check-dynamics")
        .arg(data("talos.json"))
        .args(["--tol", "1e-30"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAIL"));
}

#[test]
fn check_dynamics_reports_a_missing_file() {
    let out = wbc()
        .arg("check-dynamics")
        .arg(robots::data_dir().join("nope.json"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.json"));
}

#[test]
fn info_lists_joints_masses_and_warnings() {
    let out = wbc().arg("info").arg(data("panda.urdf")).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(text.contains("nq = 9, nv = 9"), "{text}");
    assert!(text.contains("panda_joint1"));
    assert!(text.contains("mimic"), "mimic warning expected:\n{text}");
    let out = wbc()
        .args(["info", "--free-flyer"])
        .arg(data("talos.urdf"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("nq = 39, nv = 38"), "{text}");
    assert!(text.contains("total mass = 90.272192"), "{text}");
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wbc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn balance_json_reports_a_survived_default_run_and_its_recording_reads_back() {
    let rrd = tmp("default.rrd");
    let j = balance_json([
        "--duration".as_ref(),
        "2.0".as_ref(),
        "--save".as_ref(),
        rrd.as_os_str(),
    ]);
    for key in [
        "survived",
        "recovered",
        "recovery",
        "fell_at_s",
        "fall_reason",
        "interrupted_at_s",
        "duration_s",
        "push",
        "bounds_ns",
        "capture_point_bound_ns",
        "impulse_to_bound",
        "strategy",
        "steps",
        "deadline_misses",
        "active_set_share",
        "peak_com_error_m",
        "tick_us",
        "qp_iterations_mean",
        "qp_failures",
        "prediction_error",
        "recording",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(j["survived"], true);
    // 2 s with the push at 1 s: too short a settle window to judge recovery.
    assert!(j["recovered"].is_null(), "{}", j["recovered"]);
    assert!(j["fell_at_s"].is_null() && j["interrupted_at_s"].is_null());
    assert!((j["push"]["impulse_ns"].as_f64().unwrap() - 12.0).abs() < 1e-9);
    let b = &j["bounds_ns"];
    assert_eq!(j["capture_point_bound_ns"], b["finite_push"]);
    assert!(b["finite_push"].as_f64().unwrap() > b["impulsive"].as_f64().unwrap());
    // The biped's derived step limits, for this sideways push: one side step adds nothing to
    // the 0-step bound (the stance sole's CoP is on the far side during the swing), further
    // steps (a side shuffle) a little.
    let (fp, one, n) = (
        b["finite_push"].as_f64().unwrap(),
        b["one_step"].as_f64().unwrap(),
        b["n_step"].as_f64().unwrap(),
    );
    assert!((one - fp).abs() < 1e-9 && one < n, "{b}");
    assert_eq!(j["strategy"], "ankle");
    for key in [
        "com_speed_mps",
        "capture_point_margin_m",
        "max_slip_m",
        "joint_limit_excess_rad",
    ] {
        assert!(j["recovery"][key].is_number(), "recovery.{key}");
    }
    let p = &j["prediction_error"];
    assert!(
        p["coordinates"].as_array().unwrap().len() == 25
            && p["feet"].as_array().unwrap().len() == 2
    );
    for k in ["mean", "p99", "max"] {
        assert!(j["tick_us"][k].as_f64().unwrap() > 0.0);
    }
    // The recording: expected entity paths, one row per tick for a scalar series.
    let rows = wbc::record::readback::entity_rows(&rrd.to_string_lossy()).unwrap();
    let ticks = j["ticks"].as_u64().unwrap() as usize;
    assert_eq!(ticks, 2000);
    for path in [
        "/world/com",
        "/world/capture_point",
        "/world/support_polygon",
        "/world/robot/pelvis",
        "/world/contacts/left_foot_0",
        "/world/contacts_sim/right_foot_3",
        "/plots/qp/time_us",
        "/plots/qp/iterations",
        "/plots/prediction/qdd",
        "/plots/prediction/foot/left_foot",
        "/plots/support/left_foot",
    ] {
        assert!(
            rows.contains_key(path),
            "{path} missing; have {:?}",
            rows.keys().take(20).collect::<Vec<_>>()
        );
    }
    // One value per logged tick (+ the static series names of multi-series plots).
    assert_eq!(
        rows["/plots/qp/iterations"],
        ticks + 1,
        "one value per logged tick + names"
    );
    assert_eq!(
        rows["/plots/qp/time_us"],
        ticks + 1,
        "one solve-time value per logged tick + names"
    );
    assert_eq!(
        rows["/plots/support/left_foot"], ticks,
        "one bearing-point count per logged tick"
    );
    assert!(rows.contains_key("/plots/torque/applied") && rows.contains_key("/plots/tracking"));
}

#[test]
fn a_push_far_above_the_bound_is_reported_as_a_fall_not_a_crash() {
    // Exit status 0 whatever the outcome (checked by the helper).
    let j = balance_json(["--no-save", "--push-force", "0,900,0", "--duration", "3"]);
    assert_eq!(j["survived"], false);
    let t = j["fell_at_s"].as_f64().expect("fall time");
    assert!(t > 1.0 && t < 3.0, "fell at {t}");
    assert!(
        j["push"]["impulse_ns"].as_f64().unwrap()
            > 2.0 * j["capture_point_bound_ns"].as_f64().unwrap()
    );
}

#[test]
fn an_unwritable_recording_path_fails_before_the_run() {
    let out = wbc()
        .args(["balance", "--save", "/nonexistent-dir/x.rrd"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot write recording"), "{err}");
}

#[test]
fn a_soft_landing_speed_out_of_range_is_refused_by_name() {
    for speed in ["0", "-0.1", "nan", "inf"] {
        let out = wbc()
            .args([
                "balance",
                "--strategy",
                "step",
                "--no-save",
                "--duration",
                "0.2",
            ])
            .arg(format!("--soft-landing={speed}"))
            .output()
            .unwrap();
        assert!(!out.status.success(), "--soft-landing={speed} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("soft_landing.touchdown_speed") && err.contains("must be"),
            "{err}"
        );
    }
}

#[test]
fn an_interrupted_run_leaves_a_readable_recording() {
    let rrd = tmp("interrupted.rrd");
    let child = wbc()
        .args(["balance", "--duration", "60", "--save"])
        .arg(&rrd)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "the run stops cleanly on SIGINT");
    let rows = wbc::record::readback::entity_rows(&rrd.to_string_lossy())
        .expect("the interrupted recording decodes");
    let n = rows.get("/plots/qp/time_us").copied().unwrap_or(0);
    assert!(n > 100, "ticks logged before the interrupt: {n}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("biped"), "summary printed: {text}");
}

#[test]
fn bad_robot_configs_name_the_key() {
    let dir = tmp("cfg");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/biped/biped.urdf");
    let base = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/biped/biped.toml"),
    )
    .unwrap();
    let cases = [
        (
            base.replace("frame = \"l_sole\"", "frame = \"l_nope\""),
            "contacts[0].frame",
        ),
        (
            base.replace("friction = 0.8", "friction = 0.0"),
            "contacts[0].friction",
        ),
        (
            base.replace("kind = \"surface\"", "kind = \"blob\""),
            "kind",
        ),
        (
            base.replace("torso_frame = \"torso\"", "torso_frame = \"chest\""),
            "torso_frame",
        ),
        (
            base.replace("l_knee = 0.7", "l_kneee = 0.7"),
            "posture.l_kneee",
        ),
        (
            base.replace("size = [0.22, 0.12]", "size = [0.22, -0.12]"),
            "contacts[0].size",
        ),
    ];
    for (k, (text, key)) in cases.iter().enumerate() {
        let cfg = dir.join(format!("bad{k}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = wbc()
            .args(["balance", "--no-save", "--duration", "0.01", "--urdf"])
            .arg(&urdf)
            .arg("--robot-config")
            .arg(&cfg)
            .output()
            .unwrap();
        assert!(!out.status.success(), "case {k} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(key),
            "case {k}: error does not name `{key}`: {err}"
        );
    }
}

#[test]
fn solo12_config_works_with_the_same_commands() {
    let j = balance_json([
        "--robot",
        "solo12",
        "--no-save",
        "--push-force",
        "3,0,0",
        "--duration",
        "2",
    ]);
    assert_eq!(j["survived"], true, "{j}");
}

#[test]
fn ellipsoids_recording_has_one_pair_of_ellipsoids_per_step() {
    let rrd = tmp("ellipsoids.rrd");
    run_ok([
        "ellipsoids".as_ref(),
        "--steps".as_ref(),
        "30".as_ref(),
        "--save".as_ref(),
        rrd.as_os_str(),
    ]);
    let rows = wbc::record::readback::entity_rows(&rrd.to_string_lossy()).unwrap();
    assert_eq!(rows["/world/velocity_ellipsoid"], 30);
    assert_eq!(rows["/world/force_ellipsoid"], 30);
    assert_eq!(rows["/plots/manipulability"], 30);
}

#[test]
fn push_sweep_record_worst_writes_readable_recordings() {
    let dir = tmp("sweep_rec");
    let out = wbc()
        .args([
            "push-sweep",
            "--directions",
            "1",
            "--steps",
            "1",
            "--trial-duration",
            "1.5",
            "--record-worst",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for tag in ["recovered", "not_recovered"] {
        let f = dir.join(format!("recordings/dir_000.0_{tag}.rrd"));
        let rows = wbc::record::readback::entity_rows(&f.to_string_lossy()).unwrap();
        assert!(rows["/plots/qp/time_us"] > 100, "{tag}");
    }
    assert!(
        dir.join("sweep.json").exists()
            && dir.join("sweep.csv").exists()
            && dir.join("recovery_map.png").exists()
    );
}

#[test]
fn spawn_without_a_viewer_installed_says_so() {
    // An empty PATH: no `rerun` executable can be found.
    let out = wbc()
        .args(["balance", "--spawn", "--duration", "0.01"])
        .env("PATH", "")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("cannot spawn the Rerun viewer")
            && err.contains("pip install rerun-sdk==0.36.3"),
        "{err}"
    );
}

#[test]
fn a_recording_cut_short_still_holds_what_was_written_before_the_cut() {
    // A full disk or a killed writer leaves a truncated file: everything before the cut must decode.
    // (Checked by hand on a 256 kB tmpfs, where the run ends normally with a truncated file.)
    let rrd = tmp("cut.rrd");
    let out = wbc()
        .args(["balance", "--duration", "1.0", "--save"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(out.status.success());
    let full = std::fs::read(&rrd).unwrap();
    let (all, err) = wbc::record::readback::entity_rows_prefix(&rrd.to_string_lossy()).unwrap();
    assert!(err.is_none());
    let cut = tmp("cut_half.rrd");
    std::fs::write(&cut, &full[..full.len() * 6 / 10]).unwrap();
    let (rows, _) = wbc::record::readback::entity_rows_prefix(&cut.to_string_lossy()).unwrap();
    // Rows of all entities together: the logger batches each entity's rows into chunks on size
    // and time thresholds, so which entity's chunk lies before the cut varies from run to run.
    let (n, total): (usize, usize) = (rows.values().sum(), all.values().sum());
    assert!(
        n >= total / 5 && n <= total,
        "{n} of {total} rows readable after a cut at 60 %"
    );
    assert!(rows.contains_key("/world/robot/pelvis"));
}

#[test]
fn clarabel_only_turns_the_active_set_off_and_survives_the_same_push() {
    let run = |extra: &[&str]| {
        let base = ["--duration", "1.5", "--push-start", "0.5", "--no-save"];
        balance_json(base.iter().chain(extra))
    };
    let (fast, full) = (run(&[]), run(&["--clarabel-only"]));
    assert!(fast["active_set_share"].as_f64().unwrap() > 0.95, "{fast}");
    assert_eq!(full["active_set_share"].as_f64().unwrap(), 0.0);
    for j in [&fast, &full] {
        assert!(j["fell_at_s"].is_null(), "{j}");
        assert_eq!(j["qp_failures"].as_u64().unwrap(), 0);
    }
    // The same optimum each tick, clarabel's to its 1e-6 tolerance: the two closed loops stay
    // together (measured: peak CoM excursions 1.8e-4 apart, relative).
    let (a, b) = (
        fast["peak_com_error_m"].as_f64().unwrap(),
        full["peak_com_error_m"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-3 * b, "{a} vs {b}");
}

#[test]
fn the_default_run_recovers_and_says_so() {
    let j = balance_json(["--no-save"]);
    assert_eq!(j["recovered"], true, "{}", j["recovery"]);
    assert!(j["recovery"]["failed"].as_array().unwrap().is_empty());
    assert!(j["duration_s"].as_f64().unwrap() >= 4.1);
}

#[test]
fn an_interrupted_run_says_so_and_does_not_judge_recovery() {
    let child = wbc()
        .args(["balance", "--no-save", "--json", "--duration", "60"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = j["interrupted_at_s"].as_f64().expect("interrupted_at_s");
    assert!(t > 0.0 && t < 60.0, "{t}");
    assert!(j["recovered"].is_null());
    assert!((j["duration_s"].as_f64().unwrap() - t).abs() < 2e-3);
    assert!(String::from_utf8_lossy(&out.stderr).contains("INTERRUPTED at"));
}

#[test]
fn init_writes_a_config_that_balance_runs() {
    let out = tmp("init_biped.toml");
    let _ = std::fs::remove_file(&out);
    run_ok([
        "init".as_ref(),
        data("biped.urdf").as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    // A second run refuses to overwrite.
    let again = wbc()
        .args([
            "init".as_ref(),
            data("biped.urdf").as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(!again.status.success());
    let j = balance_json([
        "--urdf".as_ref(),
        data("biped.urdf").as_os_str(),
        "--robot-config".as_ref(),
        out.as_os_str(),
        "--no-save".as_ref(),
        "--push-force".as_ref(),
        "0,40,0".as_ref(),
    ]);
    assert_eq!(j["recovered"], true, "{}", j["recovery"]);
    assert_eq!(j["qp_failures"], 0);
}

/// `wbc bench-tick --json` reports the tick times in order (median ≤ p99 ≤ p99.9 ≤ max, all
/// positive) and how the ticks were solved: on the closed loop the active set settles nearly
/// every tick, clarabel alone none, and so it does on a three-level hierarchy, level by level;
/// an unsupported level count is a usage error.
#[test]
fn bench_tick_reports_percentiles_and_the_active_set_share() {
    let bench = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["bench-tick", "--robot", "biped", "--json"];
        args.extend_from_slice(extra);
        if !extra.contains(&"--ticks") {
            args.extend_from_slice(&["--ticks", "300"]);
        }
        let out = run_ok(args);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let f = |j: &serde_json::Value, k: &str| j[k].as_f64().unwrap();
    let fast = bench(&[]);
    assert_eq!(fast["ticks"], 300);
    assert_eq!(fast["failed_ticks"], 0);
    let order = ["median_us", "p99_us", "p999_us", "max_us"];
    for w in order.windows(2) {
        assert!(
            f(&fast, w[0]) > 0.0 && f(&fast, w[0]) <= f(&fast, w[1]),
            "{fast}"
        );
    }
    assert!(f(&fast, "active_set_share") >= 0.95, "{fast}");
    let clarabel = bench(&["--solver", "clarabel", "--states", "random"]);
    assert_eq!(f(&clarabel, "active_set_share"), 0.0);
    assert_eq!(clarabel["failed_ticks"], 0);
    let levels = bench(&["--levels", "3", "--ticks", "50"]);
    assert!(f(&levels, "active_set_share") >= 0.95, "{levels}");
    assert_eq!(levels["failed_ticks"], 0);
    let out = wbc()
        .args(["bench-tick", "--levels", "2", "--ticks", "5"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--levels"));
}
