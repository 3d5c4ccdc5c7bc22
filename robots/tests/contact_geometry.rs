//! Contact geometry a user can state: a rectangle placed by `offset` and `rpy`, explicit points,
//! and points from the link's collision geometry, against the built-in biped's sole frames.

use nalgebra::Vector3;
use robots::{parse_config, Robot};

/// The biped's config with its feet given on `l_foot`/`r_foot` (the ankle-roll links, 6 cm
/// above the soles) by `left` and `right` (TOML lines of a `[[contacts]]` entry).
fn biped_with(feet: &str) -> Result<Robot, robots::ConfigError> {
    let builtin = std::fs::read_to_string(robots::robot_file("biped", "toml")).unwrap();
    let posture = &builtin[builtin.find("[posture]").unwrap()..];
    let text = format!("urdf = \"biped.urdf\"\ntorso_frame = \"torso\"\n{feet}\n{posture}");
    let dir = std::env::temp_dir().join(format!("wbc-geom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("biped_{}.toml", text.len()));
    std::fs::write(&path, text).unwrap();
    Robot::from_files(&path, Some(&robots::robot_file("biped", "urdf")))
}

fn contact(name: &str, frame: &str, body: &str) -> String {
    format!("[[contacts]]\nname = \"{name}\"\nframe = \"{frame}\"\nkind = \"surface\"\nfriction = 0.8\n{body}\n")
}

/// Sorted so that two point sets compare regardless of order.
fn sorted(mut p: Vec<Vector3<f64>>) -> Vec<Vector3<f64>> {
    p.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    p
}

fn close(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).norm() < 1e-12)
}

#[test]
fn collision_boxes_give_the_sole_corners_and_an_offset_rectangle_gives_them_too() {
    let builtin = Robot::builtin("biped").unwrap();
    // The sole frame is the ankle-roll link's frame moved by (0.03, 0, −0.06): the same corners,
    // expressed on l_foot.
    let sole: Vec<Vector3<f64>> = builtin.config.contacts[0]
        .points()
        .iter()
        .map(|p| p + Vector3::new(0.03, 0.0, -0.06))
        .collect();
    let from_collision = biped_with(&format!(
        "{}{}",
        contact("left_foot", "l_foot", "from_collision = true"),
        contact("right_foot", "r_foot", "from_collision = true")
    ))
    .unwrap();
    let c = &from_collision.config.contacts[0];
    assert!(
        close(&sorted(c.points()), &sorted(sole.clone())),
        "{:?}",
        c.points()
    );
    assert!(
        (c.local_normal() - Vector3::z()).norm() < 1e-9,
        "{}",
        c.local_normal()
    );
    let offset = biped_with(&format!(
        "{}{}",
        contact(
            "left_foot",
            "l_foot",
            "size = [0.22, 0.12]\noffset = [0.03, 0.0, -0.06]"
        ),
        contact(
            "right_foot",
            "r_foot",
            "size = [0.22, 0.12]\noffset = [0.03, 0.0, -0.06]"
        )
    ))
    .unwrap();
    assert!(close(
        &sorted(offset.config.contacts[0].points()),
        &sorted(sole)
    ));
    // Both stand exactly where the built-in biped stands.
    let q0 = builtin.standing_configuration();
    for r in [&from_collision, &offset] {
        assert!((r.standing_configuration() - &q0).amax() < 1e-12);
    }
}

#[test]
fn a_rotated_rectangle_and_explicit_points() {
    // Yawed by 90°: the 0.22 m side runs along the frame's y axis.
    let r = biped_with(&format!(
        "{}{}",
        contact(
            "left_foot",
            "l_sole",
            "size = [0.22, 0.12]\nrpy = [0.0, 0.0, 1.5707963267948966]"
        ),
        contact(
            "right_foot",
            "r_sole",
            "points = [[0.1, 0.05, 0.0], [0.1, -0.05, 0.0], [-0.1, 0.0, 0.0]]"
        )
    ))
    .unwrap();
    let left = r.config.contacts[0].points();
    let ys: Vec<f64> = left.iter().map(|p| p.y.abs()).collect();
    let xs: Vec<f64> = left.iter().map(|p| p.x.abs()).collect();
    assert!(ys.iter().all(|y| (y - 0.11).abs() < 1e-12), "{left:?}");
    assert!(xs.iter().all(|x| (x - 0.06).abs() < 1e-12), "{left:?}");
    assert!((r.config.contacts[0].local_normal() - Vector3::z()).norm() < 1e-12);
    let right = &r.config.contacts[1];
    assert_eq!(right.points().len(), 3);
    // Explicit points get the frame's up direction in the standing posture: z for a flat sole.
    assert!((right.local_normal() - Vector3::z()).norm() < 1e-9);
}

#[test]
fn bad_contact_geometry_is_an_error_naming_the_key() {
    let cases = [
        (
            contact("left_foot", "l_ankle_roll", "from_collision = true"),
            "contacts[0].from_collision",
        ),
        (
            contact("left_foot", "l_sole", "from_collision = true"),
            "contacts[0].from_collision",
        ),
        (
            contact(
                "left_foot",
                "l_foot",
                "size = [0.2, 0.1]\npoints = [[0.0, 0.0, 0.0]]",
            ),
            "contacts[0].size",
        ),
        (
            contact("left_foot", "l_foot", "points = []"),
            "contacts[0].points",
        ),
        (
            contact(
                "left_foot",
                "l_foot",
                "size = [0.2, 0.1]\noffset = [0.0, nan, 0.0]",
            ),
            "contacts[0].offset",
        ),
    ];
    for (feet, key) in cases {
        let err = biped_with(&feet).unwrap_err().to_string();
        assert!(err.contains(key), "{feet}: {err}");
    }
    // The key names itself in TOML errors too.
    assert!(parse_config(
        "urdf = \"x\"\ntorso_frame = \"t\"\ncontacts = []\nsole = 1",
        "x"
    )
    .unwrap_err()
    .to_string()
    .contains("sole"));
}

#[test]
fn a_starter_config_finds_the_feet_and_reads_back() {
    use robots::starter::{starter_config, StarterOptions};
    let urdf = std::fs::read_to_string(robots::robot_file("biped", "urdf")).unwrap();
    let srdf = r#"<robot name="biped"><group_state name="crouch" group="all">
        <joint name="l_knee" value="0.7"/><joint name="r_knee" value="0.7"/>
        <joint name="l_hip_pitch" value="-0.35"/><joint name="r_hip_pitch" value="-0.35"/>
        <joint name="l_ankle_pitch" value="-0.35"/><joint name='r_ankle_pitch' value='-0.35'/>
        </group_state></robot>"#;
    let opts = StarterOptions {
        srdf_state: Some((srdf.to_string(), "crouch".into())),
        ..Default::default()
    };
    let text = starter_config(&urdf, "biped.urdf", &opts).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    assert!(cfg.floating_base);
    assert_eq!(cfg.torso_frame, "pelvis");
    let feet: Vec<&str> = cfg.contacts.iter().map(|c| c.frame.as_str()).collect();
    assert_eq!(feet, ["l_foot", "r_foot"], "{text}");
    assert!(cfg.contacts.iter().all(|c| c.from_collision));
    assert_eq!(cfg.posture["l_knee"], 0.7);
    assert_eq!(cfg.posture["r_ankle_pitch"], -0.35);
    assert_eq!(cfg.posture["waist_yaw"], 0.0);
    // Quadruped feet with mesh-only collision: point contacts at the foot links.
    let solo = std::fs::read_to_string(robots::robot_file("solo12", "urdf")).unwrap();
    let text = starter_config(&solo, "solo12.urdf", &StarterOptions::default()).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    let mut feet: Vec<String> = cfg.contacts.iter().map(|c| c.frame.clone()).collect();
    feet.sort();
    assert_eq!(feet, ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"], "{text}");
    assert!(cfg
        .contacts
        .iter()
        .all(|c| c.kind == robots::ContactKind::Point));
    // An unknown SRDF state is an error naming it.
    let bad = StarterOptions {
        srdf_state: Some((srdf.to_string(), "nope".into())),
        ..Default::default()
    };
    let err = starter_config(&urdf, "biped.urdf", &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("nope"), "{err}");
}

/// A leg of the synthetic biped below: hip pitch → shank → ankle pitch (a massive link at the
/// ankle, no geometry) → ankle roll → foot (mesh `foot.obj` only) with a massless IMU link 3 cm
/// below the ankle.
fn mesh_leg(side: &str, y: f64) -> String {
    format!(
        r#"<link name="{side}_shank"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="{side}_ankle"><inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="{side}_foot"><inertial><mass value="1"/><inertia ixx="0.002" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.05 0 -0.04" rpy="0 0 0"/><geometry><mesh filename="package://meshbot/meshes/foot.obj" scale="0.2 0.05 0.04"/></geometry></visual></link>
  <link name="{side}_foot_imu"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="{side}_hip" type="revolute"><parent link="pelvis"/><child link="{side}_shank"/><origin xyz="0 {y} -0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="{side}_ankle_pitch" type="revolute"><parent link="{side}_shank"/><child link="{side}_ankle"/><origin xyz="0 0 -0.6"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="{side}_ankle_roll" type="revolute"><parent link="{side}_ankle"/><child link="{side}_foot"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
  <joint name="{side}_imu" type="fixed"><parent link="{side}_foot"/><child link="{side}_foot_imu"/><origin xyz="-0.02 0 -0.03"/></joint>"#
    )
}

/// `wbc init` on feet with only a mesh (a unit cube scaled to 0.2 × 0.1 × 0.04 m, 5 cm ahead of
/// the ankle, its bottom 6 cm below): the sole is the mesh's bottom face; the massless IMU link
/// below the ankle and the massive ankle link above the foot in the chain are no feet. Without
/// the meshes, the foot link gets the placeholder sole and the comment says why.
#[test]
fn a_starter_config_takes_a_mesh_only_foot_sole_from_its_mesh() {
    use robots::meshes::MeshSearch;
    use robots::starter::{starter_config, StarterOptions};
    let dir = std::env::temp_dir().join(format!("wbc-meshbot-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshbot/meshes")).unwrap();
    let mut cube = String::new();
    for k in 0..8 {
        let s = |b: usize| if k & b == 0 { -0.5 } else { 0.5 };
        cube += &format!("v {} {} {}\n", s(1), s(2), s(4));
    }
    cube += "f 1 2 4 3\nf 5 6 8 7\nf 1 2 6 5\nf 3 4 8 7\nf 1 3 7 5\nf 2 4 8 6\n";
    std::fs::write(dir.join("meshbot/meshes/foot.obj"), cube).unwrap();
    let urdf = format!(
        r#"<robot name="meshbot"><link name="pelvis"><inertial><mass value="10"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  {}
  {}</robot>"#,
        mesh_leg("l", 0.1),
        mesh_leg("r", -0.1)
    );
    let opts = StarterOptions {
        meshes: MeshSearch::new(None, vec![dir.clone()]),
        ..Default::default()
    };
    let text = starter_config(&urdf, "meshbot.urdf", &opts).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    let feet: Vec<&str> = cfg.contacts.iter().map(|c| c.frame.as_str()).collect();
    assert_eq!(feet, ["l_foot", "r_foot"], "{text}");
    for c in &cfg.contacts {
        assert_eq!(c.kind, robots::ContactKind::Surface);
        let pts = c.points();
        assert_eq!(pts.len(), 4, "{text}");
        let (lo, hi) = pts.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        // Printed to 0.1 mm.
        assert!(
            (lo - Vector3::new(-0.05, -0.025, -0.06)).amax() < 1e-4,
            "{lo}"
        );
        assert!(
            (hi - Vector3::new(0.15, 0.025, -0.06)).amax() < 1e-4,
            "{hi}"
        );
    }
    assert!(text.contains("0.200 × 0.050 m"), "{text}");
    // Meshes not found: the foot links with a placeholder sole, and the reason.
    let text = starter_config(&urdf, "meshbot.urdf", &StarterOptions::default()).unwrap();
    let cfg = parse_config(&text, "starter").unwrap();
    let feet: Vec<&str> = cfg.contacts.iter().map(|c| c.frame.as_str()).collect();
    assert_eq!(feet, ["l_foot", "r_foot"], "{text}");
    assert!(cfg.contacts.iter().all(|c| c.size.is_some()));
    assert!(text.contains("foot.obj not found"), "{text}");
}

/// The README's example: Talos's feet stated on its ankle links with the sole's offset stand
/// exactly where the built-in config (on the sole frames) stands.
#[test]
fn talos_feet_on_the_ankle_links_with_an_offset() {
    let text = std::fs::read_to_string(robots::robot_file("talos", "toml")).unwrap();
    let text = text
        .replace(
            "frame = \"left_sole_link\"",
            "frame = \"leg_left_6_link\"\noffset = [0.0, 0.0, -0.107]",
        )
        .replace(
            "frame = \"right_sole_link\"",
            "frame = \"leg_right_6_link\"\noffset = [0.0, 0.0, -0.107]",
        );
    let dir = std::env::temp_dir().join(format!("wbc-talos-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("talos_ankle.toml");
    std::fs::write(&path, text).unwrap();
    let ankle = Robot::from_files(&path, Some(&robots::robot_file("talos", "urdf"))).unwrap();
    let builtin = Robot::builtin("talos").unwrap();
    assert!((ankle.standing_configuration() - builtin.standing_configuration()).amax() < 1e-12);
}
