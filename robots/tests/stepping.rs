//! `[stepping]`: limits derived from the standing geometry where the table is silent, stated keys
//! winning, errors that name the key, and the step reach along a direction.

use robots::{parse_config, Robot, StepGeometry, SteppingConfig};

fn biped_text(extra: &str) -> String {
    std::fs::read_to_string(robots::robot_file("biped", "toml")).unwrap() + extra
}

fn validation_error(extra: &str) -> String {
    let cfg = parse_config(&biped_text(extra), "biped.toml").unwrap();
    let mut model = Robot::builtin("biped").unwrap().model;
    robots::validate(&cfg, &mut model).unwrap_err().to_string()
}

#[test]
fn the_bipeds_limits_are_derived_from_its_standing_geometry() {
    let biped = Robot::builtin("biped").unwrap();
    assert!(
        biped.config.stepping.is_none(),
        "the biped's config has no table"
    );
    let s = biped.step_limits().expect("two feet: derived limits");
    let g = s.geometry;
    // The base stands at the standing configuration's height; the soles (0.22 × 0.12 m) sit at
    // y = ±0.1 m under the hips (biped.urdf).
    let q0 = biped.standing_configuration();
    assert_eq!(g.leg_length, q0[2]);
    assert!((g.standing_width - 0.2).abs() < 1e-9, "{g:?}");
    assert!((g.sole_width - 0.12).abs() < 1e-9, "{g:?}");
    // The legs' reach: the hip 0.08 m below the base, the straight leg 0.35 + 0.35 m to the
    // ankle and the sole (0.03, 0, −0.06) from it, against the hip's standing height above the
    // sole (on the ground, z = 0).
    let l = g.leg_length;
    let straight = 0.03f64.hypot(0.35 + 0.35 + 0.06);
    let h = q0[2] - 0.08;
    assert!(
        (g.leg_reach - (straight * straight - h * h).sqrt()).abs() < 1e-9,
        "{g:?}"
    );
    assert_eq!(s.max_step_length, 1.6 * g.leg_reach);
    assert_eq!(s.max_step_width, 0.2 + 0.8 * g.leg_reach);
    assert!((s.min_step_width - 0.14).abs() < 1e-9);
    assert_eq!(s.lift_height, 0.05 * l);
    assert_eq!(
        (s.swing_time, s.unload_time, s.load_time),
        (0.25, 0.05, 0.05)
    );
    assert_eq!(s.time_to_touchdown(), 0.3);
    assert_eq!(s.feet, ["left_foot".to_string(), "right_foot".to_string()]);
}

#[test]
fn stated_keys_win_and_feet_can_be_named() {
    let cfg = parse_config(
        &biped_text("\n[stepping]\nmax_step_length = 0.3\nswing_time = 0.4\nfeet = [\"right_foot\", \"left_foot\"]\n"),
        "biped.toml",
    )
    .unwrap();
    let g = StepGeometry {
        leg_length: 0.8,
        standing_width: 0.2,
        sole_width: 0.12,
        leg_reach: 0.25,
    };
    let st = cfg.stepping.clone().unwrap();
    let s = st.resolve(st.feet.clone().unwrap(), g);
    assert_eq!((s.max_step_length, s.swing_time), (0.3, 0.4));
    assert_eq!(s.max_step_width, 0.2 + 0.8 * 0.25);
    assert_eq!(s.feet[0], "right_foot");
    let talos = Robot::builtin("talos").unwrap();
    let stated = talos
        .config
        .stepping
        .clone()
        .expect("Talos's config has a table");
    let limits = talos.step_limits().unwrap();
    assert_eq!(Some(limits.max_step_length), stated.max_step_length);
    assert_eq!(Some(limits.swing_time), stated.swing_time);
}

#[test]
fn bad_stepping_keys_are_errors_naming_them() {
    let err = validation_error("\n[stepping]\nswing_time = -0.1\n");
    assert!(err.contains("stepping.swing_time"), "{err}");
    let err = validation_error("\n[stepping]\nmin_step_width = 0.5\nmax_step_width = 0.3\n");
    assert!(err.contains("stepping.min_step_width"), "{err}");
    let err = validation_error("\n[stepping]\nfeet = [\"left_foot\", \"nose\"]\n");
    assert!(
        err.contains("stepping.feet") && err.contains("nose"),
        "{err}"
    );
    let err = validation_error("\n[stepping]\nfeet = [\"left_foot\", \"left_foot\"]\n");
    assert!(err.contains("stepping.feet"), "{err}");
    let err = parse_config(&biped_text("\n[stepping]\nswing_tme = 0.3\n"), "biped.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("swing_tme"), "{err}");
}

#[test]
fn a_quadruped_without_a_table_has_no_step_limits() {
    assert!(Robot::builtin("solo12").unwrap().step_limits().is_none());
}

#[test]
fn the_reach_is_the_ellipse_of_the_step_limits() {
    let g = StepGeometry {
        leg_length: 0.8,
        standing_width: 0.2,
        sole_width: 0.12,
        leg_reach: 0.25,
    };
    let cfg = SteppingConfig {
        max_step_length: Some(0.3),
        max_step_width: Some(0.4),
        ..SteppingConfig::default()
    };
    let s = cfg.resolve(["a".into(), "b".into()], g);
    assert!((s.reach([1.0, 0.0]) - 0.3).abs() < 1e-15);
    assert!((s.reach([-1.0, 0.0]) - 0.3).abs() < 1e-15);
    assert!((s.reach([0.0, 1.0]) - 0.2).abs() < 1e-15);
    // On the diagonal, the ellipse x²/0.3² + y²/0.2² = 1 at x = y = r/√2.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let r = s.reach([h, h]);
    assert!(((r * h / 0.3).powi(2) + (r * h / 0.2).powi(2) - 1.0).abs() < 1e-12);
    // No lateral room: no sideways reach.
    let narrow = SteppingConfig {
        max_step_width: Some(0.2),
        ..SteppingConfig::default()
    }
    .resolve(["a".into(), "b".into()], g);
    assert_eq!(narrow.reach([0.0, 1.0]), 0.0);
    assert_eq!(narrow.reach([h, h]), 0.0);
    assert!((narrow.reach([1.0, 0.0]) - 1.6 * 0.25).abs() < 1e-12);
}

#[test]
fn a_starter_config_lists_the_derived_step_limits_commented_out() {
    use robots::starter::{starter_config, StarterOptions};
    let urdf = std::fs::read_to_string(robots::robot_file("biped", "urdf")).unwrap();
    let text = starter_config(&urdf, "biped.urdf", &StarterOptions::default()).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    assert!(cfg.stepping.is_none(), "commented out: no table");
    // Uncommented, the table states what was derived: the same limits.
    let path = std::env::temp_dir().join(format!("wbc-starter-{}.toml", std::process::id()));
    std::fs::write(&path, &text).unwrap();
    let urdf_path = robots::robot_file("biped", "urdf");
    let robot = Robot::from_files(&path, Some(urdf_path.as_path())).unwrap();
    let _ = std::fs::remove_file(&path);
    let derived = robot.step_limits().expect("two feet");
    let mut table = String::new();
    let mut inside = false;
    for line in text.lines() {
        if line == "# [stepping]" {
            inside = true;
        }
        if inside {
            table.push_str(line.strip_prefix("# ").unwrap_or(line));
            table.push('\n');
        }
    }
    let stated: SteppingConfig = toml::from_str(table.trim_start_matches("[stepping]\n")).unwrap();
    let resolved = stated.resolve(derived.feet.clone(), derived.geometry);
    for ((key, a), (_, b)) in resolved.entries().iter().zip(derived.entries()) {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs().max(1e-3),
            "{key}: {a} vs {b}"
        );
    }
    assert_eq!(resolved.feet, derived.feet);
}
