//! The static scene: view coordinates, the default layout, the plots' series names and the
//! robot's visual geometry from its URDF: boxes, cylinders, capsules, spheres, and mesh files
//! (found by [`MeshSearch`]); a mesh that cannot be found is a warning, and its link is drawn by
//! its collision primitives instead.

use super::layout::{send_default_layout, series_names};
use super::{rerun_error, RecordError};
use dynamics::Model;
use nalgebra::Vector3;
use robots::meshes::MeshSearch;

/// A rotation matrix as a Rerun quaternion.
pub fn quat(r: &nalgebra::Matrix3<f64>) -> rerun::Quaternion {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*r),
    );
    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// A vector as Rerun's `[f32; 3]`.
pub fn v3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The static scene's result: each drawn link's frame and entity path, and the warnings (meshes
/// not found).
pub struct StaticScene {
    /// `(frame id, entity path)` per drawn link.
    pub link_frames: Vec<(usize, String)>,
    /// What could not be drawn as the URDF asks.
    pub warnings: Vec<String>,
}

/// Logs the static scene.
pub fn log_static_scene(
    rec: &rerun::RecordingStream,
    path: &str,
    model: &Model,
    urdf_text: &str,
    meshes: &MeshSearch,
) -> Result<StaticScene, RecordError> {
    let robot =
        dynamics::parsers::urdf::read(urdf_text).map_err(|e| RecordError::Urdf(e.to_string()))?;
    let log = |r: Result<(), rerun::RecordingStreamError>| r.map_err(|e| rerun_error(path, e));
    log(rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP()))?;
    log(send_default_layout(rec, None))?;
    let mut scene = StaticScene {
        link_frames: Vec::new(),
        warnings: Vec::new(),
    };
    for link in &robot.links {
        let Ok(fid) = model.frame_id(&link.name) else {
            continue;
        };
        let base = format!("world/robot/{}", link.name);
        let mut missing = false;
        for (k, vis) in link.visual.iter().enumerate() {
            let ent = format!("{base}/visual_{k}");
            match log_visual(rec, &ent, vis, meshes) {
                Ok(true) => {}
                Ok(false) => {
                    missing = true;
                    if let urdf_rs::Geometry::Mesh { filename, .. } = &vis.geometry {
                        scene.warnings.push(format!(
                            "link '{}': mesh {filename} not found (drawn by its collision primitives; --package-path DIR or ROS_PACKAGE_PATH)",
                            link.name
                        ));
                    }
                }
                Err(e) => return Err(rerun_error(path, e)),
            }
        }
        if missing {
            for (k, c) in link.collision.iter().enumerate() {
                let vis = urdf_rs::Visual {
                    name: None,
                    origin: c.origin.clone(),
                    geometry: c.geometry.clone(),
                    material: None,
                };
                log(log_visual(rec, &format!("{base}/collision_{k}"), &vis, meshes).map(|_| ()))?;
            }
        }
        scene.link_frames.push((fid, base));
    }
    for (entity, names) in series_names(model) {
        log(rec.log_static(entity, &rerun::SeriesLines::new().with_names(names)))?;
    }
    Ok(scene)
}

/// One visual: its placement in the link and its primitive or mesh; `Ok(false)` when its mesh
/// file cannot be found or read.
fn log_visual(
    rec: &rerun::RecordingStream,
    ent: &str,
    vis: &urdf_rs::Visual,
    meshes: &MeshSearch,
) -> Result<bool, rerun::RecordingStreamError> {
    let o = &vis.origin;
    let r = dynamics::spatial::rpy_to_matrix(&Vector3::new(o.rpy[0], o.rpy[1], o.rpy[2]));
    let t = [o.xyz[0] as f32, o.xyz[1] as f32, o.xyz[2] as f32];
    let mut placement = rerun::Transform3D::from_translation_rotation(t, quat(&r));
    if let urdf_rs::Geometry::Mesh { scale: Some(s), .. } = &vis.geometry {
        placement = placement.with_scale([s[0] as f32, s[1] as f32, s[2] as f32]);
    }
    rec.log_static(ent, &placement)?;
    let color = vis
        .material
        .as_ref()
        .and_then(|m| m.color.as_ref())
        .map(|c| {
            rerun::Color::from_unmultiplied_rgba(
                (c.rgba[0] * 255.0) as u8,
                (c.rgba[1] * 255.0) as u8,
                (c.rgba[2] * 255.0) as u8,
                255,
            )
        })
        .unwrap_or(rerun::Color::from_rgb(160, 160, 170));
    let drawn = match &vis.geometry {
        urdf_rs::Geometry::Box { size } => rec.log_static(
            ent,
            &rerun::Boxes3D::from_half_sizes([[
                size[0] as f32 / 2.0,
                size[1] as f32 / 2.0,
                size[2] as f32 / 2.0,
            ]])
            .with_colors([color])
            .with_fill_mode(rerun::FillMode::Solid),
        ),
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => rec.log_static(
            ent,
            &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_colors([color]),
        ),
        urdf_rs::Geometry::Sphere { radius } => rec.log_static(
            ent,
            &rerun::Ellipsoids3D::from_radii([*radius as f32])
                .with_colors([color])
                .with_fill_mode(rerun::FillMode::Solid),
        ),
        urdf_rs::Geometry::Mesh { filename, .. } => {
            let Some(asset) = meshes
                .resolve(filename)
                .and_then(|p| rerun::Asset3D::from_file_path(p).ok())
            else {
                return Ok(false);
            };
            rec.log_static(ent, &asset)
        }
    };
    drawn.map(|()| true)
}
