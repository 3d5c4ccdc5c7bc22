//! Gains derived from the robot: the built-in biped's derived gains are its hand-tuned ones, the
//! scale is read from the standing robot, stated keys win, and `wbc init` writes the derived table.

use robots::{parse_config, GainsConfig, Robot};

#[test]
fn the_standing_scale_is_the_pendulum_of_the_standing_robot() {
    let biped = Robot::builtin("biped").unwrap();
    let s = biped.standing_scale();
    // The URDF's link masses sum to 49.0 kg; its CoM stands 0.756 m above the soles (z = 0).
    assert!((s.mass - 49.0).abs() < 0.05, "{s:?}");
    assert!((s.com_height - 0.756).abs() < 0.005, "{s:?}");
    assert!((s.omega() - (9.81f64 / s.com_height).sqrt()).abs() < 1e-12);
    // A quadruped: Solo-12 is 2.5 kg with its CoM 0.2 m up.
    let solo = Robot::builtin("solo12").unwrap().standing_scale();
    assert!(
        (solo.mass - 2.5).abs() < 0.1 && (solo.com_height - 0.2).abs() < 0.01,
        "{solo:?}"
    );
}

#[test]
fn the_bipeds_derived_gains_are_its_tuned_ones() {
    // The hand-tuned values the biped ran with before the gains were derived (com_kp 100,
    // torso_kp 100, posture_kp 30, angular-momentum kd 5 and weight 0.05, force weight 1e-6).
    let g = Robot::builtin("biped").unwrap().gains();
    for (derived, tuned) in [
        (g.com_kp, 100.0),
        (g.torso_kp, 100.0),
        (g.posture_kp, 30.0),
        (g.angular_momentum_kd, 5.0),
        (g.angular_momentum_weight, 0.05),
        (g.force_weight, 1e-6),
    ] {
        assert!((derived / tuned - 1.0).abs() < 0.09, "{derived} vs {tuned}");
    }
}

#[test]
fn a_stated_key_wins_and_a_bad_one_is_an_error_naming_it() {
    let solo = Robot::builtin("solo12").unwrap();
    let stated = &solo.config.gains;
    let g = solo.gains();
    assert_eq!(Some(g.com_kp), stated.com_kp);
    let derived = GainsConfig::default().resolve(&solo.standing_scale());
    assert_eq!(g.angular_momentum_weight, derived.angular_momentum_weight);
    let text = std::fs::read_to_string(robots::robot_file("biped", "toml")).unwrap()
        + "\n[gains]\nposture_kp = -1.0\n";
    let cfg = parse_config(&text, "biped.toml").unwrap();
    let mut model = Robot::builtin("biped").unwrap().model;
    let err = robots::validate(&cfg, &mut model).unwrap_err().to_string();
    assert!(err.contains("gains.posture_kp"), "{err}");
    let typo = std::fs::read_to_string(robots::robot_file("biped", "toml")).unwrap()
        + "\n[gains]\ncom_kpp = 1.0\n";
    let err = parse_config(&typo, "biped.toml").unwrap_err().to_string();
    assert!(err.contains("com_kpp"), "{err}");
}

#[test]
fn a_starter_config_lists_the_derived_gains_commented_out() {
    use robots::starter::{starter_config, StarterOptions};
    let urdf = std::fs::read_to_string(robots::robot_file("biped", "urdf")).unwrap();
    let text = starter_config(&urdf, "biped.urdf", &StarterOptions::default()).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    assert_eq!(
        cfg.gains,
        GainsConfig::default(),
        "commented out: nothing stated"
    );
    let com_kp: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("# com_kp = "))
        .expect("a com_kp line")
        .parse()
        .unwrap();
    // The starter stands on the collision boxes' corners with a zero posture: its own scale.
    let uncommented = text
        .replace("\n# [gains]\n", "\n[gains]\n")
        .replace("# com_kp", "com_kp");
    let cfg2 = parse_config(&uncommented, "starter").unwrap();
    assert_eq!(cfg2.gains.com_kp, Some(com_kp));
    assert!(com_kp > 50.0 && com_kp < 200.0, "{com_kp}");
}
