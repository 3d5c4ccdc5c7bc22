//! The command-line interface as scripts use it.

use std::path::PathBuf;
use std::process::Command;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/conformance")
        .join(name)
}

fn wbc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
}

#[test]
fn check_dynamics_passes_on_every_reference_at_1e9() {
    let files = [
        "talos.json",
        "solo12.json",
        "panda.json",
        "double_pendulum_continuous.json",
    ]
    .map(data);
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
    for q in [
        "M",
        "nle",
        "g",
        "tau_rnea",
        "ddq_aba",
        "com",
        "frame_poses",
        "frame_jacobians",
    ] {
        assert!(
            text.lines()
                .any(|l| l.starts_with("talos") && l.split_whitespace().nth(1) == Some(q)),
            "{q} missing:\n{text}"
        );
    }
}

#[test]
fn check_dynamics_fails_when_tolerance_is_impossible() {
    // Round-off alone is ~1e-16; a negative tolerance can never be met.
    let out = wbc()
        .arg("check-dynamics")
        .arg(data("talos.json"))
        .args(["--tol", "-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAIL"));
}

#[test]
fn check_dynamics_reports_a_missing_file() {
    let out = wbc()
        .arg("check-dynamics")
        .arg(data("nope.json"))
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
