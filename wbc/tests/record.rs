//! Mesh visuals in recordings: a `package://` STL found beside the URDF is logged as a 3-D asset
//! once; a missing one is a warning, and its link is drawn by its collision primitives.

use wbc::record::{readback, MeshSearch, Recorder};

const CUBE_STL: &str = "solid cube
facet normal 0 0 1
outer loop
vertex 0 0 1
vertex 1 0 1
vertex 0 1 1
endloop
endfacet
endsolid cube
";

#[test]
fn mesh_visuals_are_logged_and_missing_ones_fall_back_to_collision() {
    let root = std::env::temp_dir().join(format!("wbc-rec-meshes-{}", std::process::id()));
    let pkg = root.join("my_robot");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::write(pkg.join("meshes/cube.stl"), CUBE_STL).unwrap();
    let urdf = r#"<robot name="r">
      <link name="base"/>
      <link name="arm">
        <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
        <visual><geometry><mesh filename="package://my_robot/meshes/cube.stl" scale="0.5 0.5 0.5"/></geometry></visual>
      </link>
      <link name="hand">
        <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
        <visual><geometry><mesh filename="package://my_robot/meshes/missing.stl"/></geometry></visual>
        <collision><geometry><sphere radius="0.05"/></geometry></collision>
      </link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
    </robot>"#;
    let model = dynamics::Model::from_urdf_str(urdf, dynamics::BuildOptions::default()).unwrap();
    let path = root.join("meshes.rrd");
    let meshes = MeshSearch {
        urdf_dir: Some(pkg.join("urdf")),
        package_paths: vec![],
    };
    let rec = Recorder::create_with_meshes(&path.to_string_lossy(), &model, urdf, &meshes).unwrap();
    assert_eq!(rec.warnings().len(), 1, "{:?}", rec.warnings());
    assert!(rec.warnings()[0].contains("missing.stl"));
    rec.flush().unwrap();
    drop(rec);
    let rows = readback::entity_rows(&path.to_string_lossy()).unwrap();
    // The mesh: its placement (with the URDF's scale) and the asset.
    assert!(
        rows.get("/world/robot/arm/visual_0").copied().unwrap_or(0) >= 2,
        "{rows:?}"
    );
    // The missing mesh: only its placement; the collision sphere drawn instead.
    assert_eq!(
        rows.get("/world/robot/hand/visual_0").copied(),
        Some(1),
        "{rows:?}"
    );
    assert!(
        rows.get("/world/robot/hand/collision_0")
            .copied()
            .unwrap_or(0)
            >= 2,
        "{rows:?}"
    );
}

/// The angle (rad) between the eye's view axis and the ray from the eye to `p`.
fn off_axis(eye: &wbc::record::Eye, p: &[f64; 3]) -> f64 {
    let e = eye.position.map(f64::from);
    let t = eye.look_target.map(f64::from);
    let axis: [f64; 3] = std::array::from_fn(|k| t[k] - e[k]);
    let ray: [f64; 3] = std::array::from_fn(|k| p[k] - e[k]);
    let dot: f64 = (0..3).map(|k| axis[k] * ray[k]).sum();
    let n = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (dot / (n(&axis) * n(&ray))).clamp(-1.0, 1.0).acos()
}

#[test]
fn the_first_tick_frames_the_whole_robot_and_its_support_polygon() {
    use wbc::record::{Eye, TickFrame};
    // The framing: every point inside a cone of half-angle 25° (the viewer's 3-D field of view is
    // wider), for a humanoid's and a small quadruped's extents alike.
    for points in [
        vec![
            [0.1, 0.1, 0.0],
            [-0.1, -0.1, 0.0],
            [0.0, 0.0, 1.7],
            [0.0, 0.3, 1.2],
        ],
        vec![[0.2, 0.15, 0.0], [-0.2, -0.15, 0.0], [0.0, 0.0, 0.25]],
    ] {
        let eye = Eye::framing(&points).unwrap();
        for p in &points {
            assert!(
                off_axis(&eye, p) < 25f64.to_radians(),
                "{p:?} outside {eye:?}"
            );
        }
        assert!(
            eye.position[2] > eye.look_target[2],
            "the eye looks down on the robot"
        );
    }
    assert!(Eye::framing(&[[f64::NAN, 0.0, 0.0]]).is_none());
    // A recording whose first tick was logged carries the 3-D view's eye in its layout.
    let robot = robots::Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    ctrl.step(q0.as_slice(), &vec![0.0; robot.model.nv])
        .unwrap();
    let path = std::env::temp_dir().join(format!("wbc-rec-eye-{}.rrd", std::process::id()));
    let mut rec =
        wbc::record::Recorder::create(&path.to_string_lossy(), &robot.model, &robot.urdf_text)
            .unwrap();
    rec.log_tick(&TickFrame::of_controller(0, 0.0, &ctrl));
    rec.flush().unwrap();
    drop(rec);
    let rows = wbc::record::readback::entity_rows(&path.to_string_lossy()).unwrap();
    let eyes: Vec<&String> = rows
        .keys()
        .filter(|k| k.ends_with("/EyeControls3D"))
        .collect();
    assert_eq!(eyes.len(), 1, "{rows:?}");
    assert!(rows.keys().any(|k| k == "/viewport"), "{rows:?}");
}
