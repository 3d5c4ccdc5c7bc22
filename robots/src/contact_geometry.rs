//! Contact geometry a user can state without editing the vendor URDF: a contact's points from the
//! link's collision geometry (`from_collision = true`), and the contact normal of explicit points.
//!
//! Vendor URDFs rarely have a sole frame; they mark a foot's corners with small collision spheres,
//! or give it a collision box. In the standing posture (the config's `[posture]`, base upright),
//! each sphere contributes its lowest point `c − r ẑ`, each box its eight corners, each cylinder
//! sixteen points on its two rims, each capsule its two end spheres' lowest points; the points
//! within [`BOTTOM_TOLERANCE`] of the lowest one are the contact points, expressed in the
//! contact frame. Explicit or collision points get, unless `normal` is given, the frame direction
//! that points up in that posture as their contact normal.

use crate::{ConfigError, RobotConfig};
use dynamics::{Model, Se3};
use nalgebra::{Rotation3, Vector3};

/// Candidate points within this height of the lowest one are kept (m).
pub const BOTTOM_TOLERANCE: f64 = 2e-3;

fn invalid(k: usize, key: &str, reason: String) -> ConfigError {
    ConfigError::Invalid {
        key: format!("contacts[{k}].{key}"),
        reason,
    }
}

/// The configuration of the nominal posture with the base at the origin, upright.
fn posture_configuration(model: &Model, config: &RobotConfig) -> nalgebra::DVector<f64> {
    let mut q = dynamics::neutral(model);
    for (name, value) in &config.posture {
        if let Ok(j) = model.joint_id(name) {
            q[model.joints[j].idx_q] = *value;
        }
    }
    q
}

/// Candidate points of one collision element, in its link's frame.
fn candidates(
    collision: &urdf_rs::Collision,
    up_in_link: &Vector3<f64>,
) -> Option<Vec<Vector3<f64>>> {
    let o = &collision.origin;
    let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
    let c = Vector3::from(*o.xyz);
    let at = |p: Vector3<f64>| c + r * p;
    let sphere = |centre: Vector3<f64>, radius: f64| centre - up_in_link * radius;
    Some(match &collision.geometry {
        urdf_rs::Geometry::Sphere { radius } => vec![sphere(c, *radius)],
        urdf_rs::Geometry::Box { size } => {
            let h = Vector3::from(**size) / 2.0;
            let mut pts = Vec::with_capacity(8);
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        pts.push(at(Vector3::new(sx * h.x, sy * h.y, sz * h.z)));
                    }
                }
            }
            pts
        }
        urdf_rs::Geometry::Cylinder { radius, length } => (0..8)
            .flat_map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 8.0;
                let (x, y) = (radius * a.cos(), radius * a.sin());
                [
                    at(Vector3::new(x, y, -length / 2.0)),
                    at(Vector3::new(x, y, length / 2.0)),
                ]
            })
            .collect(),
        urdf_rs::Geometry::Capsule { radius, length } => vec![
            sphere(at(Vector3::new(0.0, 0.0, -length / 2.0)), *radius),
            sphere(at(Vector3::new(0.0, 0.0, length / 2.0)), *radius),
        ],
        urdf_rs::Geometry::Mesh { .. } => return None,
    })
}

/// The contact points of contact `k` from the collision geometry of the link its frame names,
/// expressed in that frame; `placement` is the frame's world placement in the standing posture.
fn collision_points(
    k: usize,
    robot: &urdf_rs::Robot,
    frame: &str,
    placement: &Se3,
) -> Result<Vec<Vector3<f64>>, ConfigError> {
    let link = robot
        .links
        .iter()
        .find(|l| l.name == frame)
        .ok_or_else(|| {
            invalid(
                k,
                "from_collision",
                format!("needs `frame` to name a URDF link; '{frame}' is not one"),
            )
        })?;
    // The frame is the link's own frame: collision origins are in it.
    let up_in_link = placement.rotation.transpose() * Vector3::z();
    let mut world = Vec::new();
    for c in &link.collision {
        if let Some(pts) = candidates(c, &up_in_link) {
            world.extend(pts.into_iter().map(|p| placement.act_point(&p)));
        }
    }
    let lowest = world.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    if !lowest.is_finite() {
        return Err(invalid(
            k,
            "from_collision",
            format!("link '{frame}' has no sphere, box, cylinder or capsule collision geometry"),
        ));
    }
    let inv = placement.inverse();
    Ok(world
        .iter()
        .filter(|p| p.z <= lowest + BOTTOM_TOLERANCE)
        .map(|p| inv.act_point(p))
        .collect())
}

/// Resolves every contact's `from_collision` into explicit `points`, and gives explicit points
/// without a `normal` the frame's up direction in the standing posture.
pub fn resolve(config: &mut RobotConfig, model: &Model, urdf: &str) -> Result<(), ConfigError> {
    let needs = config
        .contacts
        .iter()
        .any(|c| c.from_collision || (c.points.is_some() && c.normal.is_none()));
    if !needs {
        return Ok(());
    }
    let q = posture_configuration(model, config);
    let mut data = dynamics::Data::new(model);
    dynamics::update_placements(model, &mut data, q.as_slice()).map_err(|source| {
        ConfigError::Model {
            path: config.urdf.clone(),
            source,
        }
    })?;
    let parsed = if config.contacts.iter().any(|c| c.from_collision) {
        Some(
            dynamics::parsers::urdf::read(urdf).map_err(|source| ConfigError::Model {
                path: config.urdf.clone(),
                source,
            })?,
        )
    } else {
        None
    };
    for (k, c) in config.contacts.iter_mut().enumerate() {
        // The frame was validated against the model before.
        let Ok(f) = model.frame_id(&c.frame) else {
            continue;
        };
        let placement = dynamics::kinematics::frame_placement_of(model, &data, f);
        if let (true, Some(robot)) = (c.from_collision, parsed.as_ref()) {
            let pts = collision_points(k, robot, &c.frame, &placement)?;
            c.points = Some(pts.iter().map(|p| [p.x, p.y, p.z]).collect());
        }
        if c.points.is_some() && c.normal.is_none() {
            let up = placement.rotation.transpose() * Vector3::z();
            c.normal = Some([up.x, up.y, up.z]);
        }
    }
    Ok(())
}

/// Points of every body's collision geometry in the body frame, per body (joint index), for the
/// plant's fall detector: each box's corners, each sphere's 14 extreme points (axes and
/// diagonals), each cylinder's rim points, each capsule's end spheres; meshes add none (such a
/// body is judged by its origin). An unreadable URDF gives no probes.
pub fn body_probes(urdf: &str, model: &Model) -> Vec<Vec<Vector3<f64>>> {
    let mut probes = vec![Vec::new(); model.njoints()];
    let Ok(robot) = dynamics::parsers::urdf::read(urdf) else {
        return probes;
    };
    let mut dirs: Vec<Vector3<f64>> = Vec::with_capacity(14);
    for k in 0..3 {
        for s in [-1.0, 1.0] {
            let mut d = Vector3::zeros();
            d[k] = s;
            dirs.push(d);
        }
    }
    for k in 0..8 {
        let s = |b: usize| if k & b == 0 { -1.0 } else { 1.0 };
        dirs.push(Vector3::new(s(1), s(2), s(4)).normalize());
    }
    for link in &robot.links {
        let Ok(f) = model.frame_id(&link.name) else {
            continue;
        };
        let Some(body) = model.frames[f].parent else {
            continue;
        };
        let in_body = model.frames[f].placement;
        for c in &link.collision {
            let o = &c.origin;
            let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
            let at = |p: Vector3<f64>| Vector3::from(*o.xyz) + r * p;
            let sphere = |centre: Vector3<f64>, radius: f64| -> Vec<Vector3<f64>> {
                dirs.iter().map(|d| centre + d * radius).collect()
            };
            let pts: Vec<Vector3<f64>> = match &c.geometry {
                urdf_rs::Geometry::Sphere { radius } => sphere(at(Vector3::zeros()), *radius),
                urdf_rs::Geometry::Capsule { radius, length } => [-0.5, 0.5]
                    .iter()
                    .flat_map(|h| sphere(at(Vector3::new(0.0, 0.0, h * length)), *radius))
                    .collect(),
                // Box corners and cylinder rims: the extreme points of `candidates` (with no
                // "down" needed).
                other => {
                    let probe = urdf_rs::Collision {
                        name: None,
                        origin: o.clone(),
                        geometry: other.clone(),
                    };
                    candidates(&probe, &Vector3::zeros()).unwrap_or_default()
                }
            };
            probes[body].extend(pts.iter().map(|p| in_body.act_point(p)));
        }
    }
    probes
}
