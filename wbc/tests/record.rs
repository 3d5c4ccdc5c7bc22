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
